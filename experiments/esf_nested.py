#!/usr/bin/env python3
"""Summarises experiments/esf_nested.sh: for each outer fold, the grid point with the best inner
(training-part) mean accuracy (ties: the smaller weights), the outer accuracy of that fold with
it, and the nested estimate (the mean over the outer folds); then every grid point's outer
5-fold mean, which is chosen on the test folds (optimistic), for comparison.

    experiments/esf_nested.py OUT_DIR SEED
"""
import glob
import json
import os
import re
import sys


def load(path):
    return json.load(open(path))["results"][0]


def main(out, seed):
    outer = {}
    for path in glob.glob(os.path.join(out, f"outer_seed{seed}_esf*_colour*.json")):
        e, c, s = re.search(r"_esf([^_]+)_colour([^_]+?)(?:_size([^_]+))?\.json$", path).groups()
        outer[(e, c) if s is None else (e, c, s)] = load(path)
    grid = sorted(outer, key=lambda g: tuple(float(x) for x in g))
    if not grid:
        sys.exit(f"no outer results in {out} for seed {seed}")
    folds = outer[grid[0]]["protocol"]["folds"]
    nested = []
    print(f"seed {seed}, grid (ESF weight / colour weight [/ size weight]): "
          + ", ".join("/".join(g) for g in grid))
    for f in range(folds):
        inner = {}
        for g in grid:
            name = f"esf{g[0]}_colour{g[1]}" + (f"_size{g[2]}" if len(g) > 2 else "")
            path = os.path.join(out, f"inner_seed{seed}_fold{f}_{name}.json")
            if os.path.exists(path):
                inner[g] = load(path)["accuracy"]["mean"]
        if len(inner) < len(grid):
            print(f"  outer fold {f}: {len(inner)} of {len(grid)} inner runs, not summarised")
            continue
        best = max(grid, key=lambda g: (inner[g],) + tuple(-float(x) for x in g))
        accuracy = outer[best]["folds"][f]["accuracy"]
        nested.append(accuracy)
        scores = ", ".join(f"{'/'.join(g)} {inner[g]:.4f}" for g in grid)
        print(f"  outer fold {f}: chose {'/'.join(best)} -> outer accuracy {accuracy:.4f}"
              f"   (inner means: {scores})")
    if nested:
        print(f"nested estimate over {len(nested)} of {folds} outer folds: "
              f"{sum(nested) / len(nested):.4f}")
    print("outer 5-fold mean of each grid point (chosen on the test folds, optimistic):")
    for g in grid:
        print(f"  {'/'.join(g)}: {outer[g]['accuracy']['mean']:.4f}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
