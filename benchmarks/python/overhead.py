#!/usr/bin/env python3
"""What Python adds to the library: teaching and recognizing one restaurant20 view from NumPy
arrays through `import oe3d`, against the same calls in C++ (overhead_reference.cpp).

    PYTHONPATH=build/python python3 benchmarks/python/overhead.py \
        --reference build/python/oe3d_python_overhead_reference [--iterations 200 --rounds 3]

Setup, the same on both sides: a hybrid agent with the default parameters (one thread) over
the spin images of the first 10 views of each of the 20 categories, each category taught
those 10 views; the target is the first view of category 5 after them. Timed per call, in CPU
time of the calling thread (the agent runs on it alone; a shared machine's load inflates wall
times far more): recognize = features + recognition (all the recognitions first), teach =
features + teach as a new category + forget it.
The Python side starts from the target's points and colours as NumPy arrays (float32 (N, 3),
uint8 (N, 3)) and builds the oe3d.Cloud inside the timed call. The sides alternate, round by
round (a fresh agent each round), so that a change of load on a shared machine hits both.

Prints the median per call of each side and the difference, which the target allows to be
10% of the C++ time or 0.2 ms, whichever is larger; exits 1 when a difference is over it.
"""

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import oe3d


def natural(name):
    """io::NaturalLess's order: digit runs by value, the rest bytewise."""
    return [(0, int(p), "") if p.isdigit() else (1, 0, p) for p in re.split(r"(\d+)", name) if p]


def setup(root):
    categories = sorted((p.name for p in root.iterdir() if p.is_dir()), key=natural)
    taught, target = {}, None
    for c, category in enumerate(categories):
        files = sorted((p for p in (root / category).iterdir() if p.suffix == ".pcd"),
                       key=lambda p: natural(p.name))
        taught[category] = [oe3d.extract_features(f) for f in files[:10]]
        if c == 5:
            target = files[10]
    return categories, taught, target


def python_round(categories, taught, xyz, rgb, iterations):
    pool = [view for category in categories for view in taught[category]]
    agent = oe3d.Agent("hybrid", pool=pool)
    for category in categories:
        agent.teach(category, taught[category])
    agent.recognize(oe3d.Cloud(xyz, rgb))  # brings the stored representations up to date
    recognize_ms, teach_ms = [], []
    for _ in range(iterations):  # recognitions first, as the C++ side
        start = time.thread_time()
        answer = agent.recognize(oe3d.Cloud(xyz, rgb))
        recognize_ms.append((time.thread_time() - start) * 1e3)
    for _ in range(iterations):
        start = time.thread_time()
        agent.teach("probe", oe3d.Cloud(xyz, rgb))
        agent.forget("probe")
        teach_ms.append((time.thread_time() - start) * 1e3)
    return {"category": answer.category, "distance": answer.distance,
            "recognize_ms": recognize_ms, "teach_ms": teach_ms}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    default_data = Path(os.environ.get("OE3D_DATA_DIR", "../shared/data")) / "restaurant20"
    parser.add_argument("--data", type=Path, default=default_data)
    parser.add_argument("--reference", type=Path,
                        default=Path("build/python/oe3d_python_overhead_reference"))
    parser.add_argument("--iterations", type=int, default=200)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    if not args.data.is_dir():
        sys.exit(f"overhead.py: no restaurant20 at {args.data} (set OE3D_DATA_DIR or --data)")

    categories, taught, target = setup(args.data)
    cloud = oe3d.load_cloud(target)
    xyz, rgb = np.array(cloud.points), np.array(cloud.colours)
    print(f"target {target.relative_to(args.data)}: {len(xyz)} points; "
          f"{args.rounds} rounds of {args.iterations} calls per side; "
          f"load average {os.getloadavg()[0]:.1f}")
    sides = {"python": {"recognize_ms": [], "teach_ms": []},
             "c++": {"recognize_ms": [], "teach_ms": []}}
    answers = set()
    for _ in range(args.rounds):
        ours = python_round(categories, taught, xyz, rgb, args.iterations)
        out = subprocess.run([str(args.reference), str(args.data), str(args.iterations)],
                             check=True, capture_output=True, text=True).stdout
        theirs = json.loads(out)
        for side, result in (("python", ours), ("c++", theirs)):
            answers.add((side, result["category"], result["distance"]))
            for key in ("recognize_ms", "teach_ms"):
                sides[side][key].append(statistics.median(result[key]))
    if len({(category, distance) for _, category, distance in answers}) != 1:
        sys.exit(f"overhead.py: the two sides answered differently: {sorted(answers)}")

    failed = False
    print(f"{'call':<10} {'C++ ms':>8} {'Python ms':>10} {'diff ms':>8} {'diff %':>7} "
          f"{'allowed ms':>10}   (medians of per-round medians)")
    for key, name in (("recognize_ms", "recognize"), ("teach_ms", "teach")):
        cpp = statistics.median(sides["c++"][key])
        py = statistics.median(sides["python"][key])
        allowed = max(0.10 * cpp, 0.2)
        failed |= py - cpp > allowed
        print(f"{name:<10} {cpp:8.3f} {py:10.3f} {py - cpp:8.3f} {100 * (py - cpp) / cpp:6.1f}% "
              f"{allowed:10.3f}   per round: C++ "
              + " ".join(f"{v:.3f}" for v in sides["c++"][key]) + ", Python "
              + " ".join(f"{v:.3f}" for v in sides["python"][key]))
    print(f"load average {os.getloadavg()[0]:.1f}; {'over' if failed else 'within'} the target")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
