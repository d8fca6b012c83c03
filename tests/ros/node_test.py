#!/usr/bin/env python3
"""oe3d_ros against `oe3d scene recognize`, with a real roscore (docs/ros.md).

A roscore on a free loopback port (ROS_MASTER_URI=http://127.0.0.1:PORT, ROS_HOME and the logs
in a temporary folder), a memory made with `oe3d scene teach --create` from learn33, the node on
it, and mOSD learn scenes converted to sensor_msgs/PointCloud2 (oe3d_ros_cloud) written to bags
with rosbag's Python API and played with `rosbag play`. It checks that:

  - the node's objects for each scene equal `oe3d scene recognize --json` on the same file and
    memory (count, category, distance, points, centroid, bounds, image box, height);
  - each bad cloud (empty, wrong encoding, wrong field layout, unorganized, no colour,
    NaN-only), sent twice, is answered with a status, logged once per reason, and the next
    cloud is answered;
  - an object taught through ~teach (by index) and ~correct (by pixel) is in `oe3d categories`
    and recognized in another scene, as `oe3d scene recognize` then recognizes it; a teach by
    another process (`oe3d scene teach`) is picked up at the next cloud; a teach through the
    node while `oe3d scene recognize` reads the memory succeeds for both;
  - ~rename, ~forget and ~list_categories change and show the memory as `oe3d categories` does;
  - a burst of clouds faster than the node drops old clouds and answers the newest;
  - ~get_object_clouds sends each object's points; the markers are a DELETEALL then a box and a
    label per object;
  - bad parameters and a missing memory stop the node at start-up with a one-line message.

Exit 77 (SKIPPED) when ROS or the data is missing, unless OE3D_REQUIRE_ROS=1 (or
OE3D_REQUIRE_DATA=1 for the data), when it fails instead.
"""
import argparse
import json
import os
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time

FAILURES = []
SCENES = ["learn0", "learn13", "learn21", "learn24", "learn31", "learn36", "learn38", "learn44"]
BAD = ["empty", "encoding", "field-layout", "unorganized", "no-colour", "no-finite-points"]
TOPIC = "/camera/depth_registered/points"


def missing(what, variable="OE3D_REQUIRE_ROS"):
    if os.environ.get(variable) == "1":
        print(f"FAILED: {variable}=1 but {what}")
        sys.exit(1)
    print(f"SKIPPED: {what}")
    sys.exit(77)


def check(condition, message):
    if not condition:
        FAILURES.append(message)
        print("FAIL:", message, flush=True)
    return condition


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def f32(value):
    return struct.unpack("f", struct.pack("f", value))[0]


class Rig:
    """roscore, the node and a rospy client, in one temporary folder."""

    def __init__(self, args, data):
        self.args = args
        self.data = data
        self.tmp = tempfile.mkdtemp(prefix="oe3d_ros_test_")
        self.memory = os.path.join(self.tmp, "scene.oe3d")
        self.processes = []
        self.answers = {}  # stamp (ns) -> Objects
        self.markers = {}  # stamp (ns) -> MarkerArray
        self.lock = threading.Lock()
        self.started = time.monotonic()
        self.next_stamp = 1000.0
        self.clouds = {}  # (scene, bad) -> PointCloud2

    def scene(self, name):
        return os.path.join(self.data, name + ".pcd")

    def start(self, command, log):
        out = open(os.path.join(self.tmp, log), "w")
        process = subprocess.Popen(command, stdout=out, stderr=subprocess.STDOUT,
                                   env=os.environ, start_new_session=True)
        self.processes.append(process)
        return process

    def stop(self):
        for process in reversed(self.processes):
            if process.poll() is None:
                process.send_signal(signal.SIGINT)
                try:
                    process.wait(timeout=15)
                except subprocess.TimeoutExpired:
                    process.kill()
                    process.wait()

    def oe3d(self, *arguments):
        return subprocess.run([self.args.oe3d, *arguments], capture_output=True, text=True,
                              timeout=120)

    def recognize(self, scene):
        result = self.oe3d("scene", "recognize", self.memory, self.scene(scene), "--json")
        if result.returncode != 0:
            raise RuntimeError(f"oe3d scene recognize {scene}: {result.stderr.strip()}")
        return json.loads(result.stdout)

    def categories(self):
        result = self.oe3d("categories", self.memory)
        return result.stdout

    def log(self, name):
        with open(os.path.join(self.tmp, name)) as f:
            return f.read()

    # Bags.
    def cloud(self, scene, stamp, bad=None):
        """The PointCloud2 of oe3d_ros_cloud for the scene (or its bad cloud), stamped."""
        import rospy
        from sensor_msgs.msg import PointCloud2
        key = (scene, bad)
        if key not in self.clouds:
            out = os.path.join(self.tmp, "cloud.bin")
            command = [self.args.cloud_tool, self.scene(scene), "--out", out]
            if bad:
                command += ["--bad", bad]
            subprocess.run(command, check=True, timeout=60)
            message = PointCloud2()
            with open(out, "rb") as f:
                message.deserialize(f.read())
            self.clouds[key] = message
        message = self.clouds[key]
        message.header.stamp = rospy.Time.from_sec(stamp)
        return message

    def play(self, entries, name, expect=None):
        """Writes (scene, seconds after the first, bad) entries to a bag and plays it with
        `rosbag play`, until the node answered the clouds of the entries numbered `expect` (by
        default the good ones) or 30 s after the bag's end. Returns the stamps (ns) in order."""
        import rosbag
        path = os.path.join(self.tmp, name + ".bag")
        stamps = []
        start = self.next_stamp
        with rosbag.Bag(path, "w") as bag:
            for scene, offset, bad in entries:
                message = self.cloud(scene, start + offset, bad)
                bag.write(TOPIC, message, t=message.header.stamp)
                stamps.append(message.header.stamp.to_nsec())
        print(f"{time.monotonic() - self.started:6.1f} s: playing {name} ({len(entries)} clouds)",
              flush=True)
        self.next_stamp = start + entries[-1][1] + 10.0
        if expect is None:
            expect = [i for i, entry in enumerate(entries) if entry[2] is None]
        # --keep-alive: rosbag play would otherwise exit as soon as it has published the last
        # cloud, dropping what its connection has not sent yet.
        player = subprocess.Popen(["rosbag", "play", "-q", "--keep-alive",
                                   "--wait-for-subscribers", path],
                                  stdout=subprocess.DEVNULL, env=os.environ,
                                  start_new_session=True)
        self.wait([stamps[i] for i in expect], entries[-1][1] + 30.0)
        player.send_signal(signal.SIGINT)
        try:
            player.wait(timeout=15)
        except subprocess.TimeoutExpired:
            player.kill()
            player.wait()
        return stamps

    def wait(self, stamps, timeout=60.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self.lock:
                if all(s in self.answers for s in stamps):
                    return True
            time.sleep(0.05)
        return False

    def answers_for(self, stamps):
        with self.lock:
            return [self.answers.get(s) for s in stamps]


def compare(rig, scene, answer, context):
    """The node's answer for a scene against `oe3d scene recognize --json`."""
    expected = rig.recognize(scene)
    objects = expected["objects"]
    if not check(answer is not None, f"{context}: {scene} not answered"):
        return
    check(answer.status == "", f"{context}: {scene}: status '{answer.status}'")
    if not check(len(answer.objects) == len(objects),
                 f"{context}: {scene}: {len(answer.objects)} objects, oe3d scene recognize "
                 f"{len(objects)}"):
        return
    check((answer.width, answer.height) == (expected["width"], expected["height"]),
          f"{context}: {scene}: size {answer.width}x{answer.height}")
    for got, want in zip(answer.objects, objects):
        where = f"{context}: {scene} object {want['index']}"
        check(got.index == want["index"], f"{where}: index {got.index}")
        check(got.category == want["category"],
              f"{where}: category {got.category}, oe3d scene recognize {want['category']}")
        if want["distance"] is None:
            check(not got.answered, f"{where}: answered, oe3d scene recognize did not")
        else:
            check(got.answered and got.distance == want["distance"],
                  f"{where}: distance {got.distance!r}, oe3d scene recognize "
                  f"{want['distance']!r}")
        check(got.unknown == (want["category"] == "unknown"), f"{where}: unknown flag")
        check(got.nearest == want.get("nearest", ""),
              f"{where}: nearest {got.nearest}, oe3d scene recognize {want.get('nearest')}")
        check(got.points == want["points"] and len(got.indices) == want["points"],
              f"{where}: {got.points} points ({len(got.indices)} indices), "
              f"oe3d scene recognize {want['points']}")
        centroid = [got.centroid.x, got.centroid.y, got.centroid.z]
        check([f32(v) for v in centroid] == [f32(v) for v in want["centroid"]],
              f"{where}: centroid {centroid} vs {want['centroid']}")
        size = [f32(got.max.x - got.min.x), f32(got.max.y - got.min.y), f32(got.max.z - got.min.z)]
        check(all(abs(a - b) < 1e-6 for a, b in zip(size, want["size"])),
              f"{where}: size {size} vs {want['size']}")
        check(f32(got.height) == f32(want["height"]), f"{where}: height")
        check([got.col_min, got.row_min, got.col_max, got.row_max] == want["box"],
              f"{where}: box")
        width = answer.width
        check(all(got.col_min <= i % width <= got.col_max and got.row_min <= i // width <= got.row_max
                  for i in got.indices[:: max(1, len(got.indices) // 50)]),
              f"{where}: indices outside the image box")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--oe3d", required=True)
    parser.add_argument("--node", required=True)
    parser.add_argument("--cloud-tool", required=True)
    parser.add_argument("--python-path", required=True)
    args = parser.parse_args()

    for tool in ("roscore", "rosbag"):
        if not shutil.which(tool):
            missing(f"{tool} not found (scripts/setup --ros installs ROS 1)")
    source = os.environ.get("OE3D_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
    data_root = os.environ.get("OE3D_DATA_DIR", os.path.join(source, "..", "shared", "data"))
    data = os.path.join(data_root, "mosd_learn")
    if not os.path.exists(os.path.join(data, "learn33.pcd")):
        missing(f"data not found: {data} (set OE3D_DATA_DIR)", "OE3D_REQUIRE_DATA")

    rig = Rig(args, data)
    port = free_port()
    os.environ.update({
        "ROS_MASTER_URI": f"http://127.0.0.1:{port}",
        "ROS_IP": "127.0.0.1",
        "ROS_HOME": os.path.join(rig.tmp, "ros_home"),
        "ROS_LOG_DIR": os.path.join(rig.tmp, "ros_log"),
        "PYTHONPATH": args.python_path + os.pathsep + os.environ.get("PYTHONPATH", ""),
    })
    os.environ.pop("ROS_HOSTNAME", None)
    sys.path.insert(0, args.python_path)
    started = time.monotonic()
    try:
        run(rig, port)
    finally:
        rig.stop()
    print(f"oe3d_ros_node: {time.monotonic() - started:.1f} s, folder {rig.tmp}")
    if FAILURES:
        print(f"{len(FAILURES)} checks failed")
        return 1
    shutil.rmtree(rig.tmp, ignore_errors=True)
    print("all checks passed")
    return 0


def run(rig, port):
    import rosgraph
    rig.start(["roscore", "-p", str(port)], "roscore.log")
    deadline = time.monotonic() + 30
    while not rosgraph.is_master_online():
        if time.monotonic() > deadline:
            raise RuntimeError("roscore did not start within 30 s: " + rig.log("roscore.log"))
        time.sleep(0.2)

    made = rig.oe3d("scene", "teach", rig.memory, rig.scene("learn33"), "--create", "--method",
                    "race", "--labels",
                    "0=cookie-tin,1=pot,2=bowl,130x270=bowl,3=mug,7=mug,4=mug,6=mug")
    if made.returncode != 0:
        raise RuntimeError("oe3d scene teach --create: " + made.stderr)

    # Start-up checks: one line, non-zero exit, for bad parameters and a missing memory.
    for name, params, words, code in [
            ("oe3d_ros_bad_distance", ["_memory:=" + rig.memory, "_plane_distance:=-0.01"],
             "plane_distance must be positive", 2),
            ("oe3d_ros_bad_type", ["_memory:=" + rig.memory, "_segmenter:=3"],
             "~segmenter: expected a string", 2),
            ("oe3d_ros_typo", ["_memory:=" + rig.memory, "_plane_distanse:=0.02"],
             "~plane_distanse: unknown", 2),
            ("oe3d_ros_no_memory", ["_memory:=" + os.path.join(rig.tmp, "none.oe3d")],
             "none.oe3d", 1)]:
        result = subprocess.run([rig.args.node, "__name:=" + name, *params], capture_output=True,
                                text=True, timeout=60, env=os.environ)
        output = result.stdout + result.stderr
        check(result.returncode == code and words in output,
              f"start-up {name}: exit {result.returncode}, expected {code} with '{words}': "
              f"{output.strip()}")

    import rospy
    from oe3d_ros.msg import Objects
    from oe3d_ros import srv
    from visualization_msgs.msg import MarkerArray

    node = rig.start([rig.args.node, "_memory:=" + rig.memory, "_history:=40"], "node.log")
    rospy.init_node("oe3d_ros_test", anonymous=True, disable_signals=True)

    def on_objects(message):
        with rig.lock:
            rig.answers[message.header.stamp.to_nsec()] = message

    def on_markers(message):
        if message.markers:
            with rig.lock:
                rig.markers[message.markers[0].header.stamp.to_nsec()] = message

    objects_subscriber = rospy.Subscriber("/oe3d_ros/objects", Objects, on_objects,
                                          queue_size=100)
    markers_subscriber = rospy.Subscriber("/oe3d_ros/markers", MarkerArray, on_markers,
                                          queue_size=100)
    for name in ("teach", "correct", "forget", "rename", "list_categories", "get_object_clouds"):
        rospy.wait_for_service("/oe3d_ros/" + name, timeout=60)
    teach = rospy.ServiceProxy("/oe3d_ros/teach", srv.LabelObject)
    correct = rospy.ServiceProxy("/oe3d_ros/correct", srv.LabelObject)
    forget = rospy.ServiceProxy("/oe3d_ros/forget", srv.Forget)
    rename = rospy.ServiceProxy("/oe3d_ros/rename", srv.Rename)
    list_categories = rospy.ServiceProxy("/oe3d_ros/list_categories", srv.ListCategories)
    get_object_clouds = rospy.ServiceProxy("/oe3d_ros/get_object_clouds", srv.GetObjectClouds)
    deadline = time.monotonic() + 30
    while (objects_subscriber.get_num_connections() == 0 or
           markers_subscriber.get_num_connections() == 0):
        if time.monotonic() > deadline:
            raise RuntimeError("not connected to the node's topics within 30 s")
        time.sleep(0.05)

    # Scenes 1.5 s apart, each followed by two copies of one kind of bad cloud.
    entries = []
    for i, scene in enumerate(SCENES):
        entries.append((scene, 1.5 * i, None))
        if i < len(BAD):
            entries.append((scene, 1.5 * i + 0.4, BAD[i]))
            entries.append((scene, 1.5 * i + 0.7, BAD[i]))
    stamps = rig.play(entries, "scenes")
    good = {e[0]: s for e, s in zip(entries, stamps) if e[2] is None}
    if not rig.wait(list(good.values()), 1.0):
        # A cloud the node had no time for was dropped (latest-only): the missing scenes are
        # played again one by one, so that every answer is compared.
        for scene, stamp in list(good.items()):
            if rig.answers_for([stamp])[0] is None:
                print(f"{scene} was dropped; played again", flush=True)
                good[scene] = rig.play([(scene, 0.0, None)], "again")[0]
    for scene in SCENES:
        compare(rig, scene, rig.answers_for([good[scene]])[0], "played")
    time.sleep(0.5)
    bad_answers = {bad: 0 for bad in BAD}
    for (scene, _, bad), stamp in zip(entries, stamps):
        answer = rig.answers_for([stamp])[0]
        if bad and answer is not None:  # a bad cloud may be dropped for the next one
            bad_answers[bad] += 1
            check(answer.status != "" and not answer.objects,
                  f"bad cloud {bad}: status '{answer.status}', {len(answer.objects)} objects")
    for bad, count in bad_answers.items():
        if count == 0:
            # Dropped both times: once more, alone, then a good cloud.
            print(f"bad cloud {bad} was dropped; played again", flush=True)
            again = rig.play([("learn36", 0.0, bad), ("learn36", 1.0, None)], "bad_again",
                             expect=[0, 1])
            answer = rig.answers_for(again[:1])[0]
            check(answer is not None and answer.status != "" and not answer.objects,
                  f"bad cloud {bad}: not answered with a status")
            check(rig.answers_for(again[1:])[0] is not None,
                  f"the cloud after the bad cloud {bad} was not answered")
    print("bad clouds answered:", bad_answers, flush=True)
    log = rig.log("node.log")
    for bad in BAD:
        kind = bad.replace("-", " ")
        count = log.count(f"not segmented: {kind}:")
        check(count == 1, f"bad cloud {bad}: logged {count} times at warning level:\n{log}")
    check(node.poll() is None, "the node stopped")
    stamp = good["learn36"]
    with rig.lock:
        markers = rig.markers.get(stamp)
    answer = rig.answers_for([stamp])[0]
    if check(markers is not None, "no markers for learn36"):
        check(markers.markers[0].action == 3 and len(markers.markers) == 1 + 2 * len(answer.objects),
              f"markers: {len(markers.markers)} for {len(answer.objects)} objects")
        texts = [m.text for m in markers.markers if m.ns == "labels"]
        check(all(t.split()[1] == o.category for t, o in zip(texts, answer.objects)),
              f"marker labels {texts}")

    # Object clouds of a stamped cloud.
    clouds = get_object_clouds(stamp=rospy.Time(nsecs=stamp), indices=[])
    check(clouds.success and [c.width for c in clouds.clouds] == [o.points for o in answer.objects],
          f"get_object_clouds: {clouds.message} {[c.width for c in clouds.clouds]}")

    # Teach through the node: learn0's largest box as tea-box (by index), its other box by pixel
    # (correct), then learn1's boxes are recognized as the command line recognizes them.
    learn0 = rospy.Time(nsecs=good["learn0"])
    result = teach(stamp=learn0, index=0, col=0, row=0, category="tea-box")
    check(result.success and result.created and result.instances == 1 and result.index == 0,
          f"teach: {result}")
    # By pixel: the centre of object 1's image box names the smallest box containing it (as
    # `oe3d scene teach --labels COLxROW=...`).
    boxes = [(o.col_min, o.row_min, o.col_max, o.row_max)
             for o in rig.answers_for([good["learn0"]])[0].objects]
    col, row = (boxes[1][0] + boxes[1][2]) // 2, (boxes[1][1] + boxes[1][3]) // 2
    containing = [((b[2] - b[0] + 1) * (b[3] - b[1] + 1), i) for i, b in enumerate(boxes)
                  if b[0] <= col <= b[2] and b[1] <= row <= b[3]]
    result = correct(stamp=learn0, index=-1, col=col, row=row, category="tea-box")
    check(result.success and not result.created and result.instances == 2 and
          result.index == min(containing)[1],
          f"correct by pixel {col}x{row}: {result} (boxes {boxes})")
    result = teach(stamp=rospy.Time(12345), index=0, col=0, row=0, category="x")
    check(not result.success and "no cloud stamped" in result.message, f"teach, bad stamp: {result}")
    result = teach(stamp=learn0, index=7, col=0, row=0, category="x")
    check(not result.success and "no object 7" in result.message, f"teach, bad index: {result}")
    check("tea-box" in rig.categories(), "oe3d categories does not show tea-box:\n" + rig.categories())
    [learn1] = rig.play([("learn1", 0.0, None)], "learn1")
    answer = rig.answers_for([learn1])[0]
    compare(rig, "learn1", answer, "after teaching")
    check(answer is not None and "tea-box" in [o.category for o in answer.objects],
          "learn1: no object recognized as tea-box")

    # Another process teaches (oe3d scene teach): the node's next cloud sees it. Meanwhile the
    # node teaches while `oe3d scene recognize` reads.
    made = rig.oe3d("scene", "teach", rig.memory, rig.scene("learn44"), "--labels", "0=can")
    check(made.returncode == 0, "oe3d scene teach: " + made.stderr)
    reader = subprocess.Popen([rig.args.oe3d, "scene", "recognize", rig.memory,
                               rig.scene("learn38")], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)
    result = teach(stamp=rospy.Time(nsecs=good["learn38"]), index=0, col=0, row=0,
                   category="pot")
    out, err = reader.communicate(timeout=120)
    check(result.success and reader.returncode == 0,
          f"teach while oe3d reads: {result.message}; oe3d exit {reader.returncode} {err}")
    [learn44] = rig.play([("learn44", 0.0, None)], "learn44")
    answer = rig.answers_for([learn44])[0]
    compare(rig, "learn44", answer, "after another process taught")
    check(answer is not None and answer.objects and answer.objects[0].category == "can",
          "learn44 object 0 is not the can another process taught")

    # Rename, forget, list.
    result = rename(old_name="tea-box", new_name="box")
    check(result.success, f"rename: {result.message}")
    listed = list_categories()
    check("box" in listed.names and "tea-box" not in listed.names and
          listed.instances[list(listed.names).index("box")] == 2, f"list_categories: {listed}")
    result = forget(category="box")
    check(result.success, f"forget: {result.message}")
    result = forget(category="box")
    check(not result.success and result.message, "forget of a missing category succeeded")
    shown = rig.categories()
    check("box" not in shown.split() and "can" in shown, "oe3d categories after forget:\n" + shown)

    # Latest-only: twelve clouds 20 ms apart; the node drops old ones and answers the newest.
    burst = rig.play([("learn36", 0.02 * i, None) for i in range(12)], "burst", expect=[11])
    time.sleep(1.0)
    answered = [a is not None for a in rig.answers_for(burst)]
    check(answered[-1] and sum(answered) < len(burst),
          f"burst: answered {answered} (expected the last, not all)")
    check(node.poll() is None, "the node stopped")


if __name__ == "__main__":
    sys.exit(main())
