#!/usr/bin/env python3
"""What could tell one category's held-out objects from another's: per physical object, its
size (the farthest point from the centroid, the largest bounding-box side) and its dominant
colours (HSV 8x4x4 bins, the recommended preset's histogram), averaged over its views.

    experiments/object_cues.py [DATASET] [CATEGORY ...]

DATASET defaults to $OE3D_DATA_DIR/restaurant20 (OE3D_DATA_DIR defaults to ../shared/data);
the categories default to the four cans. Reads binary PCD files with fields x y z rgb (the
restaurant20 layout) without NumPy. docs/results.md section 8 quotes its output.
"""
import collections
import colorsys
import math
import os
import struct
import sys

HUE_NAMES = ["red", "orange/yellow", "yellow/green", "green", "cyan", "blue", "violet", "magenta"]


def load_xyzrgb(path):
    data = open(path, "rb").read()
    marker = b"DATA binary\n"
    start = data.index(marker) + len(marker)
    header = data[:start].decode("ascii", "replace").splitlines()
    fields = next(line.split()[1:] for line in header if line.startswith("FIELDS"))
    if fields != ["x", "y", "z", "rgb"]:
        raise SystemExit(f"{path}: fields {fields}, expected x y z rgb")
    count = int(next(line.split()[1] for line in header if line.startswith("POINTS")))
    return [struct.unpack_from("<fffI", data, start + 16 * k) for k in range(count)]


def cues(points):
    n = len(points)
    centroid = [sum(p[k] for p in points) / n for k in range(3)]
    radius = max(math.dist(p[:3], centroid) for p in points)
    side = max(max(p[k] for p in points) - min(p[k] for p in points) for k in range(3))
    bins = collections.Counter()
    for p in points:
        rgb = p[3]
        h, s, v = colorsys.rgb_to_hsv(((rgb >> 16) & 255) / 255, ((rgb >> 8) & 255) / 255,
                                      (rgb & 255) / 255)
        # Grey-ish and dark points carry no hue: name them by brightness.
        if s < 0.25 or v < 0.25:
            bins["dark" if v < 0.25 else "grey/white"] += 1
        else:
            bins[HUE_NAMES[min(int(h * 8), 7)]] += 1
    return radius, side, {name: c / n for name, c in bins.items()}


def main():
    args = sys.argv[1:]
    data_dir = os.environ.get("OE3D_DATA_DIR", os.path.join("..", "shared", "data"))
    root = args.pop(0) if args and os.path.isdir(args[0]) else os.path.join(data_dir, "restaurant20")
    categories = args or ["cocacola", "fanta", "pepsi", "sprite"]
    instance_of = {}
    with open(os.path.join(root, "instances.tsv")) as listing:
        next(listing)
        for line in listing:
            view, instance = line.rstrip("\n").split("\t")
            instance_of[view] = instance
    print("category  object        views  radius cm  side cm  colours (share of points)")
    for category in categories:
        per_object = collections.defaultdict(list)
        for name in sorted(os.listdir(os.path.join(root, category))):
            view = f"{category}/{name}"
            per_object[instance_of[view]].append(cues(load_xyzrgb(os.path.join(root, view))))
        for instance, views in sorted(per_object.items()):
            radius = sum(v[0] for v in views) / len(views) * 100
            side = sum(v[1] for v in views) / len(views) * 100
            colours = collections.Counter()
            for v in views:
                for name, share in v[2].items():
                    colours[name] += share / len(views)
            top = ", ".join(f"{name} {share:.2f}" for name, share in colours.most_common(3))
            print(f"{category:9} {instance:13} {len(views):5}  {radius:9.1f}  {side:7.1f}  {top}")


if __name__ == "__main__":
    main()
