#!/usr/bin/env python3
"""Pools open-ended result files (oe3d evaluate open-ended --out) run by run: for each LABEL and
glob of files (one file per seed), the mean QCI / ALC / AIC / GCA / APA over every run of every
file, the GCA of each seed, and how many runs stopped before learning every category.

    experiments/summarise_open_ended.py LABEL 'GLOB' [LABEL 'GLOB']...
"""
import glob
import json
import statistics
import sys


def main(argv):
    if len(argv) < 2 or len(argv) % 2:
        sys.exit(__doc__)
    for label, pattern in zip(argv[0::2], argv[1::2]):
        files = sorted(glob.glob(pattern))
        if not files:
            sys.exit(f"summarise_open_ended.py: no file matches {pattern}")
        runs, per_seed, categories = [], {}, set()
        for path in files:
            result = json.load(open(path))["results"][0]
            seed = int(result["protocol"]["seed"])
            categories.add(len(result["categories"]))
            per_seed[seed] = statistics.mean(run["gca"] for run in result["runs"])
            runs += result["runs"]
        mean = lambda key: statistics.mean(run[key] for run in runs)
        short = sum(1 for run in runs if run["alc"] < max(categories))
        seeds = " ".join(f"{seed}: {gca:.3f}" for seed, gca in sorted(per_seed.items()))
        print(f"{label}: {len(runs)} runs (seeds {sorted(per_seed)}): QCI {mean('qci'):.1f} "
              f"ALC {mean('alc'):.2f} AIC {mean('aic'):.2f} GCA {mean('gca'):.4f} "
              f"APA {mean('apa'):.4f}; GCA per seed {seeds}; runs stopped before every "
              f"category {short}")


if __name__ == "__main__":
    main(sys.argv[1:])
