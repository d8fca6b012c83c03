#!/usr/bin/env python3
"""Prints the three-seed table of docs/results.md section 8 from the result files of
experiments/esf_study.sh (and, for seed 1, the files of earlier runs of the same commands):
per configuration and method, the object-held-out 5-fold accuracy at seeds 1, 2, 3, their
mean, and the mean accuracy on the 16 categories other than the four cans.

    experiments/esf_summary.py [RESULTS_DIR]      (default experiments/results)
"""
import glob
import json
import os
import sys

CANS = {"cocacola", "pepsi", "fanta", "sprite"}

# (row label, method, esf_weight, colour_weight[, esf_samples[, size_weight[, esfseed]]]) ->
# found in any file whose result matches (ESF 20,000 triplets, size channel off and ESF seed 1
# unless given; esfseed True: ESF's seed is the study's seed, so seed 1 is the same run either way).
METHOD_NAMES = [("race", "RACE"), ("bow", "BoW"), ("lda", "open-ended LDA"),
                ("local-lda", "Local-LDA"), ("generic", "Generic"),
                ("hybrid", "Hybrid (paper settings)")]
# Every spin-image method alone, + ESF, + colour, + both (ESF 20,000 triplets, ESF seed 1), then
# ESF alone and with colour, then the rows of the 5,000-triplet preset and the size channel.
ROWS = [(f"{label}{suffix}", method, esf, colour)
        for esf, colour, suffix in (("0", "0", ""), ("1", "0", " + ESF"), ("0", "0.2", " + colour"),
                                    ("1", "0.2", " + ESF + colour"))
        for method, label in METHOD_NAMES] + [
    ("ESF", "esf", "0", "0"),
    ("ESF + colour", "esf", "0", "0.2"),
    ("BoW + ESF, 5,000 triplets", "bow", "1", "0", "5000"),
    ("BoW + ESF (5,000) + colour, the preset before the size channel", "bow", "1", "0.2", "5000"),
    ("ESF, ESF seed = the seed (`esf-esfseed`)", "esf", "0", "0", "20000", "0", True),
    ("BoW + ESF (5,000), ESF seed = the seed (`esf1-esfsamples5000-esfseed`)", "bow", "1", "0",
     "5000", "0", True),
    ("BoW + ESF (5,000) + colour, ESF seed = the seed (`recommended-esfseed`)", "bow", "1", "0.2",
     "5000", "0", True),
    ("ESF + size 0.25, ESF seed = the seed", "esf", "0", "0", "20000", "0.25", True),
    ("BoW + ESF (5,000) + size 0.1, ESF seed = the seed", "bow", "1", "0", "5000", "0.1", True),
    ("**BoW + ESF (5,000) + size 0.25**, ESF seed = the seed (shape only)", "bow", "1", "0",
     "5000", "0.25", True),
    ("BoW + ESF (5,000) + size 0.5, ESF seed = the seed", "bow", "1", "0", "5000", "0.5", True),
    ("BoW + ESF (5,000) + colour + size 0.1, ESF seed = the seed", "bow", "1", "0.2", "5000",
     "0.1", True),
    ("**recommended**: BoW + ESF (5,000) + colour + size 0.25, ESF seed = the seed", "bow", "1",
     "0.2", "5000", "0.25", True),
    ("BoW + ESF (5,000) + colour + size 0.5, ESF seed = the seed", "bow", "1", "0.2", "5000",
     "0.5", True),
]


def no_cans(result):
    categories, confusion = result["categories"], result["confusion"]
    keep = [i for i, c in enumerate(categories) if c not in CANS]
    return sum(confusion[i][i] for i in keep) / sum(sum(confusion[i]) for i in keep)


def main(folder):
    found = {}  # (method, esf, colour, seed) -> (accuracy, no-cans, file)
    files = sorted(glob.glob(os.path.join(folder, "crossval_instance_*.json")))
    for path in files:
        document = json.load(open(path))
        for r in document.get("results", [document]):
            p, protocol = r.get("params", {}), r.get("protocol", {})
            if protocol.get("split") != "instance" or protocol.get("folds") != 5:
                continue
            colour = p.get("colour_weight", "0")
            if colour != "0" and (p.get("colour_space", "hsv"), p.get("colour_bins")) != ("hsv", "8x4x4"):
                continue
            if p.get("k", "1") != "1":
                continue
            if r["method"] == "hybrid" and p.get("specific_neighbours", "1") != "1":
                continue
            if r["method"] == "local-lda" and p.get("specific_neighbours", "1") != "1":
                continue
            samples = p.get("esf_samples", "20000") if p.get("esf") == "true" or r["method"] == "esf" or p.get("esf_weight", "0") != "0" else "20000"
            seed = protocol["seed"]
            esf_seed = int(p.get("esf_seed", "1"))
            for follows in (False, True):  # ESF seed 1, or ESF seed = the seed
                if esf_seed != (seed if follows else 1):
                    continue
                key = (r["method"], p.get("esf_weight", "0"), colour, samples,
                       p.get("size_weight", "0"), follows, seed)
                # The study's files first (sorted names put esfstudy after older files: keep
                # the first found, which is the older run at seed 1 only when no study file
                # exists).
                if key not in found or "esfstudy" in os.path.basename(path):
                    found[key] = (r["accuracy"]["mean"], no_cans(r), os.path.basename(path))
    print("| configuration | seed 1 | seed 2 | seed 3 | mean | 16 w/o cans, mean |")
    print("|---|---|---|---|---|---|")
    def cell_key(row, seed):
        method, esf, colour, samples, size, follows = (list(row) + ["20000", "0", False][len(row) - 3:])
        return (method, esf, colour, samples, size, follows, seed)

    for label, *row in ROWS:
        cells = [found.get(cell_key(row, s)) for s in (1, 2, 3)]
        have = [c for c in cells if c]
        if not have:
            continue
        mean = sum(c[0] for c in have) / len(have)
        mean16 = sum(c[1] for c in have) / len(have)
        text = [f"{c[0]:.3f}" if c else "-" for c in cells]
        n = "" if len(have) == 3 else f" ({len(have)} seed{'s' if len(have) > 1 else ''})"
        print(f"| {label} | {' | '.join(text)} | {mean:.3f}{n} | {mean16:.3f} |")
    print()
    for label, *row in ROWS:
        for s in (1, 2, 3):
            if cell_key(row, s) in found:
                print(f"{label}, seed {s}: {found[cell_key(row, s)][2]}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "experiments/results")
