#!/usr/bin/env python3
"""Prints, for each cross-validation result JSON (oe3d evaluate crossval --out, either file shape), the accuracy
overall and on the 16 restaurant20 categories other than the four cans (which differ only in
their print, so every shape-only method is at chance among them).

The 16-category figure counts the views of the 16 categories and how many were answered
correctly (an answer may be any of the 20 categories), from the confusion matrix.

    experiments/summarise_crossval.py RESULT.json...
"""
import json
import sys

CANS = {"cocacola", "pepsi", "fanta", "sprite"}


def main(paths):
    print(f"{'file':52s} {'method':10s} {'split':8s} {'folds':>5s} {'mean':>7s} {'std':>7s} {'no-cans':>8s}")
    for path in paths:
        with open(path) as f:
            document = json.load(f)
        for result in document.get("results", [document]):
            categories = result["categories"]
            confusion = result["confusion"]
            keep = [i for i, c in enumerate(categories) if c not in CANS]
            total = sum(sum(confusion[i]) for i in keep)
            correct = sum(confusion[i][i] for i in keep)
            accuracy = result["accuracy"]
            mean = accuracy["mean"] if isinstance(accuracy, dict) else accuracy
            std = accuracy.get("std", 0.0) if isinstance(accuracy, dict) else 0.0
            split = result.get("protocol", {}).get("split", "?") if isinstance(result.get("protocol"), dict) else "?"
            folds = result.get("protocol", {}).get("folds", "?") if isinstance(result.get("protocol"), dict) else "?"
            print(f"{path.split('/')[-1][:52]:52s} {result['method']:10s} {split:8s} {folds!s:>5s} "
                  f"{mean:7.4f} {std:7.4f} {correct / total:8.4f}")


if __name__ == "__main__":
    main(sys.argv[1:])
