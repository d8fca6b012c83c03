#!/usr/bin/env python3
"""Teach and ask oe3d with Open3D point clouds, and keep what was taught in a memory file.

    PYTHONPATH=build/python python3 examples/python/open3d_teach.py ../shared/data/restaurant20

Reads views with Open3D (open3d.io.read_point_cloud), as a program that already holds its
clouds as open3d.geometry.PointCloud would, teaches three categories to a memory, asks it about
views it has not seen, corrects a wrong answer, and reads the memory's answers back through a
second, read-only connection (as a recognizer process would). Writes only to a temporary folder.
"""

import sys
import tempfile
from pathlib import Path

import open3d as o3d

import oe3d


def main(root):
    root = Path(root)
    categories = ["bowl", "fork", "mug"]

    def view(category, i):
        return o3d.io.read_point_cloud(str(root / category / f"{category}_{i}.pcd"))

    with tempfile.TemporaryDirectory() as tmp:
        memory_path = Path(tmp) / "kitchen.oe3d"
        # The shared dictionary is learned from a pool of views: here, 10 of each category.
        pool = [view(c, i) for c in categories for i in range(10)]
        with oe3d.Memory.create(memory_path, "hybrid", pool=pool) as memory:
            for category in categories:
                result = memory.teach(category, [view(category, i) for i in range(3)])
                print(f"taught {category}: {result['category_instances']} instances")
            for category in categories:
                for i in (20, 21):
                    answer = memory.recognize(view(category, i))
                    print(f"{category}_{i}: {answer.category} (distance {answer.distance:.4f})")
                    if answer.category != category:
                        memory.correct(view(category, i), category)
                        print(f"  corrected to {category}")

        with oe3d.Memory(memory_path, "r") as reader:
            print("memory:", reader.info()["instances"], "instances of", reader.categories())
            answer = reader.recognize(view("mug", 30))
            print("mug_30:", answer.category, [(c, round(d, 4)) for c, d in answer.ranking])


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: open3d_teach.py RESTAURANT20_FOLDER")
    main(sys.argv[1])
