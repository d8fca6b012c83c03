#!/usr/bin/env python3
"""A server that keeps serving: `oe3d serve` on 127.0.0.1 under many clients for a bounded time.

Starts `oe3d serve --create` on a fresh memory (in a temporary folder) with a folder of scenes
and drives it, on the loopback address only, with:

- N regular clients (default 8), each a thread with its own seeded random choices, mixing
  page loads (the page, its script and style, three.js, status, scene list, categories, a scene,
  its picture and points, on one kept-alive connection), scene uploads (valid, truncated,
  garbage, oversized, a name in use), and teach / correct / rename / forget, valid and invalid.
  Each client changes only categories of its own (c<client>_<n>), so it knows what every valid
  change must answer: the category and its instance count in the answer, gone after a forget.
- slow clients: one sends a whole request byte by byte (it must be answered), and one (or
  --never-finishing N) sends part of a request and never finishes it: the server must answer
  400 once its read timeout (30 s) has passed and close the connection after its keep-alive
  wait (5 s), each counted from when a worker takes the connection (QUEUE_ALLOWANCE_S allowed
  for the wait for one of the 8 workers).

Every valid request must get its answer (503 busy is counted, and the request retried), every
invalid one its 4xx; no regular request may take longer than the server's read timeout (a
request held up by a slow client); and the server's resident memory (VmRSS of
/proc/PID/status, sampled every few seconds) must not grow after the warm-up beyond a margin.

Writes summary.json (requests by kind and status, latency percentiles, RSS samples, failures)
and rss.csv into --out; exits 1 when a check failed, 77 when the data is missing.

  nice -n 10 python3 experiments/soak/soak.py --oe3d build/apps/oe3d/oe3d \\
      --duration 600 --out experiments/results/soak

(ctest runs it for 30 s: oe3d_serve_soak, with a looser RSS margin.)
"""

import argparse
import http.client
import json
import os
import random
import shutil
import socket
import subprocess
import sys
import tempfile
import threading
import time

READ_TIMEOUT_S = 30  # src/server/http.cpp: set_read_timeout(30, 0)
# A connection waits for one of the server's 8 workers before its read timeout starts: the
# never-finished request may be held this much longer than READ_TIMEOUT_S.
QUEUE_ALLOWANCE_S = 15
KEEP_ALIVE_S = 5  # cpp-httplib's keep-alive wait for the next request (its default)
MAX_OWN = 6  # instances a client keeps in the memory at most
SCENES = ["learn36.pcd", "learn0.pcd", "learn42.pcd", "learn14.pcd"]


class Soak:
    def __init__(self, args, port, pid):
        self.args = args
        self.port = port
        self.pid = pid
        self.lock = threading.Lock()
        self.stop_at = time.monotonic() + args.duration
        self.records = []  # (kind, status, seconds)
        self.failures = []
        self.busy = 0
        self.uploads_accepted = 0
        self.uploads_in_flight = 0
        self.slow_drops = []  # seconds until the server dropped a never-finished request
        self.slow_answers = 0
        self.requests_left = args.max_requests
        with open(args.upload, "rb") as f:
            self.upload_bytes = f.read()

    # ---- bookkeeping ----

    def done(self):
        with self.lock:
            if self.requests_left is not None and self.requests_left <= 0:
                return True
        return time.monotonic() >= self.stop_at

    def record(self, kind, status, seconds):
        with self.lock:
            self.records.append((kind, status, seconds))
            if self.requests_left is not None:
                self.requests_left -= 1
            if seconds > READ_TIMEOUT_S:
                self.failures.append(f"{kind}: took {seconds:.1f} s, more than the read timeout")

    def fail(self, text):
        with self.lock:
            if len(self.failures) < 200:
                self.failures.append(text)

    # ---- HTTP ----

    def connection(self):
        return http.client.HTTPConnection("127.0.0.1", self.port, timeout=READ_TIMEOUT_S + 60)

    def request(self, kind, method, path, body=None, content_type=None, conn=None,
                expect=None, retry_busy=True):
        """One request; returns (status, body bytes). Retries 503 (busy) answers."""
        while True:
            own = conn is None
            c = self.connection() if own else conn
            headers = {"Host": "127.0.0.1"}
            if content_type:
                headers["Content-Type"] = content_type
            start = time.monotonic()
            try:
                c.request(method, path, body=body, headers=headers)
                response = c.getresponse()
                data = response.read()
                status = response.status
            except (OSError, http.client.HTTPException) as error:
                self.record(kind, -1, time.monotonic() - start)
                self.fail(f"{kind} {method} {path}: no answer: {error!r}")
                if own:
                    c.close()
                return -1, b""
            finally:
                if own:
                    c.close()
            self.record(kind, status, time.monotonic() - start)
            if status == 503 and retry_busy:
                with self.lock:
                    self.busy += 1
                time.sleep(0.2)
                continue
            if expect is not None and status not in (expect if isinstance(expect, tuple)
                                                     else (expect,)):
                self.fail(f"{kind} {method} {path}: HTTP {status} (expected {expect}): "
                          f"{data[:300]!r}")
            if status >= 400 and status != 503:
                self.check_error_body(kind, status, data)
            return status, data

    def check_error_body(self, kind, status, data):
        try:
            error = json.loads(data)["error"]
            if not isinstance(error, str) or "\n" in error or not error:
                raise ValueError
        except (ValueError, KeyError, TypeError):
            self.fail(f"{kind}: HTTP {status} without a one-line JSON error: {data[:200]!r}")

    def json_of(self, kind, data):
        try:
            return json.loads(data)
        except ValueError:
            self.fail(f"{kind}: not JSON: {data[:200]!r}")
            return None

    # ---- the clients ----

    def regular_client(self, index):
        rng = random.Random(self.args.seed * 1000 + index)
        state = {"taught": {}, "next": 0}  # category -> instances, of this client's own
        actions = [(self.page_load, 30), (self.upload, 6), (self.teach, 18),
                   (self.correct, 8), (self.rename, 6), (self.forget, 8), (self.invalid, 24)]
        total = sum(w for _, w in actions)
        while not self.done():
            pick = rng.uniform(0, total)
            for action, weight in actions:
                if pick < weight:
                    action(rng, index, state)
                    break
                pick -= weight
        # Leave the memory as it found it: forget what this client taught.
        for category in list(state["taught"]):
            self.forget_category(index, state, category)

    def scene_objects(self, rng):
        """A scene and its teachable object indices (the scene is cached by the server)."""
        name = rng.choice(SCENES)
        status, data = self.request("scene", "GET", f"/api/scenes/{name}", expect=200)
        scene = self.json_of("scene", data) if status == 200 else None
        if not scene:
            return name, []
        return name, [o["index"] for o in scene["objects"] if o["teachable"]]

    def page_load(self, rng, index, state):
        conn = self.connection()
        try:
            for path, kind, type_prefix in [("/", "page", "text/html"),
                                            ("/app.js", "page", "text/javascript"),
                                            ("/style.css", "page", "text/css"),
                                            ("/three/three.min.js", "page", "text/javascript")]:
                status, data = self.request(kind, "GET", path, conn=conn, expect=200)
                if status == 200 and not data:
                    self.fail(f"GET {path}: empty")
            status, data = self.request("status", "GET", "/api/status", conn=conn, expect=200)
            body = self.json_of("status", data) if status == 200 else None
            if body is not None and body.get("memory") != self.args.memory_path:
                self.fail(f"status: memory {body.get('memory')!r}")
            status, data = self.request("list", "GET", "/api/scenes", conn=conn, expect=200)
            body = self.json_of("list", data) if status == 200 else None
            if body is not None:
                names = [s["name"] for s in body["scenes"] if s["source"] == "folder"]
                if names != self.args.scene_names:
                    self.fail(f"scene list: {names}")
            self.request("categories", "GET", "/api/categories", conn=conn, expect=200)
            name = rng.choice(SCENES)
            status, data = self.request("scene", "GET", f"/api/scenes/{name}", conn=conn,
                                        expect=200)
            scene = self.json_of("scene", data) if status == 200 else None
            if scene is not None and (scene["name"] != name or not scene["objects"]):
                self.fail(f"scene {name}: {str(scene)[:200]}")
            status, data = self.request("image", "GET", f"/api/scenes/{name}/image.png",
                                        conn=conn, expect=200)
            if status == 200 and not data.startswith(b"\x89PNG\r\n\x1a\n"):
                self.fail(f"{name}/image.png: not a PNG")
            status, data = self.request("points", "GET", f"/api/scenes/{name}/points",
                                        conn=conn, expect=200)
            if status == 200:
                n = int.from_bytes(data[:4], "little")
                if len(data) != 4 + 12 * n + 3 * n + (n % 2) + 2 * n:
                    self.fail(f"{name}/points: {len(data)} bytes for {n} points")
        finally:
            conn.close()

    def upload(self, rng, index, state):
        kind = rng.choice(["valid", "truncated", "garbage", "oversized", "taken"])
        name = f"up_{index}_{rng.randrange(1 << 30)}.pcd"
        path = f"/api/scenes?name={name}"
        octet = "application/octet-stream"
        if kind == "valid":
            with self.lock:
                may_be_full = (self.uploads_accepted + self.uploads_in_flight
                               >= self.args.max_uploads)
                self.uploads_in_flight += 1
            status, data = self.request("upload", "POST", path, body=self.upload_bytes,
                                        content_type=octet,
                                        expect=(201, 400) if may_be_full else 201)
            with self.lock:
                self.uploads_in_flight -= 1
                if status == 201:
                    self.uploads_accepted += 1
                    if self.uploads_accepted > self.args.max_uploads:
                        self.fail(f"upload: {self.uploads_accepted} kept, more than the limit")
            if status == 400 and b"at most" not in data:
                self.fail(f"upload refused: {data[:200]!r}")
        elif kind == "truncated":
            cut = rng.randrange(1, len(self.upload_bytes) // 2)
            self.request("upload-bad", "POST", path, body=self.upload_bytes[:cut],
                         content_type=octet, expect=400)
        elif kind == "garbage":
            body = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 20000)))
            self.request("upload-bad", "POST", path, body=body, content_type=octet, expect=400)
        elif kind == "oversized":
            self.oversized(path)
        else:
            # A folder scene's name: 409, or 400 once the uploads are full (checked first).
            with self.lock:
                full = self.uploads_accepted >= self.args.max_uploads
            status, data = self.request("upload-bad", "POST", f"/api/scenes?name={SCENES[0]}",
                                        body=self.upload_bytes[:100], content_type=octet,
                                        expect=(409, 400) if full else 409)
            if status == 400 and b"at most" not in data:
                self.fail(f"upload of a taken name: {data[:200]!r}")

    def oversized(self, path):
        """A Content-Length over the limit, the body never sent: 413 from the header alone."""
        limit = int(self.args.max_upload_mb * 1048576)
        start = time.monotonic()
        try:
            with socket.create_connection(("127.0.0.1", self.port), timeout=READ_TIMEOUT_S) as s:
                s.sendall((f"POST {path} HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                           f"Content-Type: application/octet-stream\r\n"
                           f"Content-Length: {limit + 1}\r\n\r\n").encode())
                reply = b""
                while b"\r\n\r\n" not in reply:
                    chunk = s.recv(4096)
                    if not chunk:
                        break
                    reply += chunk
        except OSError as error:
            self.record("upload-bad", -1, time.monotonic() - start)
            self.fail(f"oversized upload: {error!r}")
            return
        status = int(reply[9:12]) if reply.startswith(b"HTTP/1.") else -1
        self.record("upload-bad", status, time.monotonic() - start)
        if status != 413:
            self.fail(f"oversized upload: {reply[:200]!r}")

    def new_category(self, index, state):
        state["next"] += 1
        return f"c{index}_{state['next']}"

    def post(self, kind, path, payload, expect):
        return self.request(kind, "POST", path, body=json.dumps(payload).encode(),
                            content_type="application/json", expect=expect)

    def check_categories(self, kind, body, index, state):
        """This client's categories in an answer's list are exactly what it taught."""
        listed = {c["name"]: c["instances"] for c in body.get("categories", [])
                  if c["name"].startswith(f"c{index}_")}
        if listed != state["taught"]:
            self.fail(f"{kind}: client {index}'s categories {listed}, expected {state['taught']}")

    def teach(self, rng, index, state, correct=False):
        # The memory stays small: a client holding MAX_OWN instances forgets a category first
        # (so that what the server holds does not grow with the run's length).
        if sum(state["taught"].values()) >= MAX_OWN:
            self.forget_category(index, state, rng.choice(list(state["taught"])))
        name, objects = self.scene_objects(rng)
        if not objects:
            return
        mine = list(state["taught"])
        if mine and (correct or rng.random() < 0.5):
            category = rng.choice(mine)
        else:
            category = self.new_category(index, state)
        kind = "correct" if correct else "teach"
        status, data = self.post(kind, f"/api/{kind}",
                                 {"scene": name, "object": rng.choice(objects),
                                  "category": category}, 200)
        if status != 200:
            return
        state["taught"][category] = state["taught"].get(category, 0) + 1
        body = self.json_of(kind, data)
        if body is None:
            return
        change = body["corrected" if correct else "taught"]
        if change["category"] != category or change["instances"] != state["taught"][category]:
            self.fail(f"{kind}: answered {change}, expected {category} "
                      f"x{state['taught'][category]}")
        self.check_categories(kind, body, index, state)
        if len(body["scene"]["objects"]) == 0:
            self.fail(f"{kind}: no answers for the scene")

    def correct(self, rng, index, state):
        self.teach(rng, index, state, correct=True)

    def rename(self, rng, index, state):
        if not state["taught"]:
            return
        old = rng.choice(list(state["taught"]))
        new = self.new_category(index, state)
        status, data = self.post("rename", "/api/rename", {"from": old, "to": new}, 200)
        if status != 200:
            return
        state["taught"][new] = state["taught"].pop(old)
        body = self.json_of("rename", data)
        if body is not None:
            self.check_categories("rename", body, index, state)

    def forget(self, rng, index, state):
        if state["taught"]:
            self.forget_category(index, state, rng.choice(list(state["taught"])))

    def forget_category(self, index, state, category):
        status, data = self.post("forget", "/api/forget", {"category": category}, 200)
        if status != 200:
            return
        del state["taught"][category]
        body = self.json_of("forget", data)
        if body is not None:
            self.check_categories("forget", body, index, state)

    def invalid(self, rng, index, state):
        name = rng.choice(SCENES)
        mine = list(state["taught"])
        choices = [
            ("teach", {"scene": name, "object": 100000, "category": f"c{index}_x"}, 404),
            ("teach", {"scene": name, "object": 0, "category": "unknown"}, 400),
            ("teach", {"scene": name, "object": 0, "category": " space"}, 400),
            ("teach", {"scene": name, "object": -1, "category": f"c{index}_x"}, 400),
            ("teach", {"scene": "../secret.pcd", "object": 0, "category": f"c{index}_x"}, 400),
            ("teach", {"scene": "nothere.pcd", "object": 0, "category": f"c{index}_x"}, 404),
            ("teach", {"scene": name, "object": 0}, 400),
            ("correct", {"scene": name, "object": 0, "category": f"c{index}_x", "x": 1}, 400),
            ("forget", {"category": f"c{index}_never"}, 404),
            ("rename", {"from": f"c{index}_never", "to": f"c{index}_other"}, 404),
        ]
        if len(mine) >= 2:
            choices.append(("rename", {"from": mine[0], "to": mine[1]}, 409))
        if mine:
            choices.append(("rename", {"from": mine[0], "to": mine[0]}, 400))
        pick = rng.randrange(len(choices) + 5)
        if pick < len(choices):
            endpoint, payload, status = choices[pick]
            self.post("invalid", f"/api/{endpoint}", payload, status)
        elif pick == len(choices):
            self.request("invalid", "POST", "/api/teach", body=b"{not json",
                         content_type="application/json", expect=400)
        elif pick == len(choices) + 1:
            self.request("invalid", "POST", "/api/teach", body=b"{}", content_type="text/plain",
                         expect=415)
        elif pick == len(choices) + 2:
            self.request("invalid", "GET", "/api/teach", expect=405)
        elif pick == len(choices) + 3:
            self.request("invalid", "GET", "/api/nothing", expect=404)
        else:
            self.request("invalid", "POST", "/api/forget", body=b"x" * (64 * 1024 + 1),
                         content_type="application/json", expect=413)

    def byte_by_byte(self):
        """A whole request sent one byte at a time: it must be answered."""
        request = b"GET /api/status HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n"
        while not self.done():
            start = time.monotonic()
            try:
                with socket.create_connection(("127.0.0.1", self.port),
                                              timeout=READ_TIMEOUT_S + 60) as s:
                    for i in range(len(request)):
                        s.sendall(request[i:i + 1])
                        time.sleep(0.03)
                    reply = b""
                    while True:
                        chunk = s.recv(65536)
                        if not chunk:
                            break
                        reply += chunk
            except OSError as error:
                self.fail(f"byte by byte: {error!r}")
                continue
            status = int(reply[9:12]) if reply.startswith(b"HTTP/1.") else -1
            self.record("slow", status, time.monotonic() - start)
            if status != 200 or b'"memory"' not in reply:
                self.fail(f"byte by byte: {reply[:200]!r}")
            else:
                with self.lock:
                    self.slow_answers += 1

    def never_finishes(self):
        """Part of a request, then nothing: the server must answer 400 when its read timeout
        has passed and then close the connection (after its keep-alive wait)."""
        first = True  # one at least, however short the run (it then lasts ~35 s)
        while first or time.monotonic() + READ_TIMEOUT_S + KEEP_ALIVE_S + 10 < self.stop_at:
            first = False
            start = time.monotonic()
            answered = None
            reply = b""
            try:
                with socket.create_connection(("127.0.0.1", self.port),
                                              timeout=READ_TIMEOUT_S + 60) as s:
                    s.sendall(b"POST /api/teach HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Ty")
                    while True:
                        chunk = s.recv(65536)
                        if not chunk:
                            break
                        if answered is None:
                            answered = time.monotonic() - start
                        reply += chunk
            except socket.timeout:
                self.fail(f"never finished: still held after {time.monotonic() - start:.1f} s")
            except OSError:
                pass  # reset by the server: dropped too
            closed = time.monotonic() - start
            with self.lock:
                self.slow_drops.append((answered, closed))
            if answered is None or not reply.startswith(b"HTTP/1.1 400"):
                self.fail(f"never finished: no 400 answer ({reply[:100]!r}) in {closed:.1f} s")
            elif answered > READ_TIMEOUT_S + QUEUE_ALLOWANCE_S:
                self.fail(f"never finished: answered after {answered:.1f} s, the read timeout "
                          f"is {READ_TIMEOUT_S} s")
            if closed > READ_TIMEOUT_S + KEEP_ALIVE_S + QUEUE_ALLOWANCE_S:
                self.fail(f"never finished: held {closed:.1f} s")

    def rss_sampler(self, samples):
        """(seconds, VmRSS, RssAnon, RssFile in kB, the memory file's bytes): RssFile counts the
        pages of the memory file the server maps (SQLite's mmap), which grows with the file."""
        start = time.monotonic()
        while not self.done():
            try:
                fields = {}
                with open(f"/proc/{self.pid}/status") as f:
                    for line in f:
                        key, _, value = line.partition(":")
                        if key in ("VmRSS", "RssAnon", "RssFile"):
                            fields[key] = int(value.split()[0])
            except OSError:
                self.fail("the server is gone")
                return
            try:
                size = os.path.getsize(self.args.memory_path)
            except OSError:
                size = 0  # not created yet (the first teach creates it)
            samples.append((round(time.monotonic() - start, 1), fields.get("VmRSS", 0),
                            fields.get("RssAnon", 0), fields.get("RssFile", 0), size))
            time.sleep(self.args.rss_every)


def percentile(values, p):
    if not values:
        return None
    values = sorted(values)
    return values[min(len(values) - 1, int(round(p / 100 * (len(values) - 1))))]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--oe3d", required=True, help="the oe3d program (serve runs oe3d-full)")
    parser.add_argument("--scenes", default=None,
                        help="mOSD learn scenes (learn36.pcd, ...); default "
                             "$OE3D_DATA_DIR/mosd_learn, else ../shared/data/mosd_learn beside "
                             "the repository")
    parser.add_argument("--duration", type=float, default=600.0, help="seconds (bounded)")
    parser.add_argument("--max-requests", type=int, default=None, help="stop after this many")
    parser.add_argument("--clients", type=int, default=8)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--warmup", type=float, default=60.0,
                        help="seconds after which RSS must not grow")
    parser.add_argument("--rss-margin", type=float, default=0.10,
                        help="allowed RSS above the warm-up's highest, as a fraction")
    parser.add_argument("--rss-every", type=float, default=2.0, help="RSS sample period (s)")
    parser.add_argument("--max-uploads", type=int, default=4, help="oe3d serve --max-uploads")
    parser.add_argument("--max-upload-mb", type=float, default=8.0)
    parser.add_argument("--never-finishing", type=int, default=1,
                        help="clients that send part of a request and wait (the server has 8 "
                             "workers: 8 of them hold every worker for the read timeout)")
    parser.add_argument("--out", default=None, help="folder for summary.json and rss.csv")
    args = parser.parse_args()
    if args.duration <= 0 or args.duration > 7200 or args.clients < 1 or args.clients > 64:
        parser.error("--duration must be in (0, 7200] s and --clients in 1..64")

    if args.scenes is None:
        repository = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
        data = os.environ.get("OE3D_DATA_DIR") or os.path.join(repository, "..", "shared", "data")
        args.scenes = os.path.join(data, "mosd_learn")
    missing = [n for n in SCENES if not os.path.isfile(os.path.join(args.scenes, n))]
    if missing:
        print(f"soak: {'FAILED' if os.environ.get('OE3D_REQUIRE_DATA') == '1' else 'SKIPPED'}: "
              f"{missing} not in {args.scenes}", file=sys.stderr)
        return 1 if os.environ.get("OE3D_REQUIRE_DATA") == "1" else 77
    work = tempfile.mkdtemp(prefix="oe3d-soak-")
    try:
        scenes = os.path.join(work, "scenes")
        os.mkdir(scenes)
        for name in SCENES:
            os.symlink(os.path.abspath(os.path.join(args.scenes, name)),
                       os.path.join(scenes, name))
        args.scene_names = sorted(SCENES, key=lambda n: int(n[5:-4]))
        args.upload = os.path.join(scenes, SCENES[0])
        args.memory_path = os.path.join(work, "soak.oe3d")
        server = subprocess.Popen(
            [args.oe3d, "serve", args.memory_path, "--scenes", scenes, "--create",
             "--host", "127.0.0.1", "--port", "0", "--timeout", "30",
             "--max-uploads", str(args.max_uploads), "--max-upload-mb", str(args.max_upload_mb)],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = server.stdout.readline()
        if "http://127.0.0.1:" not in line:
            print(f"soak: the server did not start: {line}{server.stderr.read()}",
                  file=sys.stderr)
            return 1
        port = int(line.split("http://127.0.0.1:")[1].split("/")[0])
        # The scenes segmented once before the clocks start (as the page's first showing).
        soak = Soak(args, port, server.pid)
        for name in SCENES:
            soak.request("scene", "GET", f"/api/scenes/{name}", expect=200)
        soak.records.clear()
        soak.stop_at = time.monotonic() + args.duration
        started = time.time()
        samples = []
        threads = [threading.Thread(target=soak.regular_client, args=(i,))
                   for i in range(args.clients)]
        threads += [threading.Thread(target=soak.byte_by_byte),
                    threading.Thread(target=soak.rss_sampler, args=(samples,))]
        threads += [threading.Thread(target=soak.never_finishes)
                    for _ in range(args.never_finishing)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        elapsed = time.time() - started
        # Every client forgot what it taught: the memory holds nothing of theirs.
        status, data = soak.request("categories", "GET", "/api/categories", expect=200)
        left = [c for c in json.loads(data)["categories"]] if status == 200 else None
        if left:
            soak.fail(f"categories left after every client forgot its own: {left}")
        server.terminate()
        try:
            code = server.wait(timeout=30)
        except subprocess.TimeoutExpired:
            server.kill()
            code = server.wait()
            soak.fail("the server did not stop on SIGTERM within 30 s")
        if code != 0:
            soak.fail(f"the server exited {code}: {server.stderr.read()[-500:]}")
    finally:
        shutil.rmtree(work, ignore_errors=True)

    warm = [kb for t, kb, *_ in samples if t <= args.warmup]
    after = [kb for t, kb, *_ in samples if t > args.warmup]
    if warm and after and max(after) > max(warm) * (1 + args.rss_margin):
        soak.fail(f"RSS grew after the warm-up: {max(warm)} kB -> {max(after)} kB")
    if soak.slow_answers == 0:
        soak.fail("no byte-by-byte request was answered")
    by_kind = {}
    for kind, status, seconds in soak.records:
        entry = by_kind.setdefault(kind, {"statuses": {}, "seconds": []})
        entry["statuses"][str(status)] = entry["statuses"].get(str(status), 0) + 1
        entry["seconds"].append(seconds)
    regular = [s for k, _, s in soak.records if k != "slow"]
    summary = {
        "duration_s": round(elapsed, 1),
        "clients": args.clients,
        "seed": args.seed,
        "requests": len(soak.records),
        "requests_per_s": round(len(soak.records) / elapsed, 1),
        "busy_retried": soak.busy,
        "uploads_kept": soak.uploads_accepted,
        "latency_ms": {p: round(1000 * percentile(regular, float(p[1:])), 1)
                       for p in ("p50", "p90", "p99", "p100")} if regular else {},
        "by_kind": {k: {"statuses": v["statuses"], "count": len(v["seconds"]),
                        "p50_ms": round(1000 * percentile(v["seconds"], 50), 1),
                        "p99_ms": round(1000 * percentile(v["seconds"], 99), 1),
                        "max_ms": round(1000 * max(v["seconds"]), 1)}
                    for k, v in sorted(by_kind.items())},
        "never_finishing_clients": args.never_finishing,
        "byte_by_byte_answered": soak.slow_answers,
        "never_finished_answered_closed_s": [
            [None if a is None else round(a, 1), round(c, 1)] for a, c in soak.slow_drops],
        # Per minute: the highest VmRSS, RssAnon, RssFile (kB) and memory file size (bytes).
        "rss_kb_by_minute": [[max(x[i] for x in samples if int(x[0] // 60) == m)
                              for i in (1, 2, 3, 4)]
                             for m in sorted({int(x[0] // 60) for x in samples})],
        "rss_kb": {"first": samples[0][1] if samples else None,
                   "warmup_max": max(warm) if warm else None,
                   "after_warmup_max": max(after) if after else None,
                   "last": samples[-1][1] if samples else None},
        "load_average": os.getloadavg(),
        "failures": soak.failures,
    }
    text = json.dumps(summary, indent=1)
    print(text)
    if args.out:
        os.makedirs(args.out, exist_ok=True)
        with open(os.path.join(args.out, "summary.json"), "w") as f:
            f.write(text + "\n")
        with open(os.path.join(args.out, "rss.csv"), "w") as f:
            f.write("seconds,vmrss_kb,rss_anon_kb,rss_file_kb,memory_file_bytes\n")
            for sample in samples:
                f.write(",".join(str(x) for x in sample) + "\n")
    return 1 if soak.failures else 0


if __name__ == "__main__":
    sys.exit(main())
