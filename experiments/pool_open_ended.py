#!/usr/bin/env python3
"""Pools the result files of experiments/open_ended_table.sh into one result per configuration
and Table III.

    experiments/pool_open_ended.py OUT [--runs N]

For every folder OUT/<name>/ it reads the runs of every runs<a>-<b>.json (oe3d evaluate
open-ended --out), checks that they are runs 0 .. N-1 once each, of one data set, method,
parameters and seed, and writes OUT/<name>.json: the first file's result with every run in run
order and the summary recomputed as oe3d computes it (mean, and the sample standard deviation
over runs). `oe3d report OUT/*.json` draws the curves from those files. It then writes
OUT/table3.md and OUT/table3.json: QCI, ALC, AIC, GCA, APA (mean and std over runs), the end
reason of every run, and the categories of the data set. Exit 1 naming the file on a missing,
repeated or inconsistent run; with --partial, a configuration whose runs are not all there yet
is left out of the table (and named on standard error) instead.
"""
import argparse
import glob
import json
import math
import os
import sys

METRICS = ("qci", "alc", "aic", "gca", "apa")


def mean_std(values):
    mean = sum(values) / len(values)
    if len(values) < 2:
        return {"mean": mean, "std": 0.0}
    squares = sum((v - mean) * (v - mean) for v in values)
    return {"mean": mean, "std": math.sqrt(squares / (len(values) - 1))}


class Incomplete(Exception):
    pass


def fail(message):
    sys.exit(f"pool_open_ended.py: {message}")


def pool(folder, expected_runs):
    files = sorted(glob.glob(os.path.join(folder, "runs*.json")))
    if not files:
        raise Incomplete(f"{folder}: no runs*.json")
    pooled, runs, same, document = None, {}, None, None
    for path in files:
        with open(path) as f:
            document = json.load(f)
        results = document["results"]
        if len(results) != 1:
            fail(f"{path}: {len(results)} results, expected one configuration per file")
        result = results[0]
        key = (result["method"], json.dumps(result["params"], sort_keys=True),
               result["protocol"]["seed"], tuple(result["categories"]),
               result.get("dataset"), result.get("preset"))
        if same is None:
            same, pooled = key, result
        elif key != same:
            fail(f"{path}: another data set, method, parameter set or seed than {files[0]}")
        for run in result["runs"]:
            if run["run"] in runs:
                fail(f"{path}: run {run['run']} is also in another file")
            runs[run["run"]] = run
    missing = [r for r in range(expected_runs) if r not in runs]
    if missing:
        raise Incomplete(f"{folder}: runs {missing} missing (of 0..{expected_runs - 1})")
    extra = sorted(r for r in runs if r >= expected_runs)
    if extra:
        fail(f"{folder}: runs {extra} beyond 0..{expected_runs - 1}")
    ordered = [runs[r] for r in range(expected_runs)]
    pooled = dict(pooled)
    pooled["runs"] = ordered
    pooled["protocol"] = dict(pooled["protocol"], runs=expected_runs, first_run=0)
    pooled["summary"] = {m: mean_std([run[m] for run in ordered]) for m in METRICS}
    pooled["seconds"] = sum(run["seconds"] for run in ordered)
    pooled["pooled_from"] = [os.path.basename(p) for p in files]
    # The last file's document around the pooled result (its format version and totals).
    return dict(document, results=[pooled])


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out")
    parser.add_argument("--runs", type=int, default=10)
    parser.add_argument("--partial", action="store_true",
                        help="leave out configurations whose runs are not all there")
    args = parser.parse_args()
    table, rows = [], []
    names = sorted(d for d in os.listdir(args.out) if os.path.isdir(os.path.join(args.out, d)))
    if not names:
        fail(f"{args.out}: no configuration folders")
    for name in names:
        try:
            document = pool(os.path.join(args.out, name), args.runs)
        except Incomplete as missing:
            if not args.partial:
                fail(str(missing))
            print(f"pool_open_ended.py: left out: {missing}", file=sys.stderr)
            continue
        result = document["results"][0]
        with open(os.path.join(args.out, name + ".json"), "w") as f:
            json.dump(document, f, indent=1)
            f.write("\n")
        ends = {}
        for run in result["runs"]:
            ends[run["end"]] = ends.get(run["end"], 0) + 1
        s = result["summary"]
        entry = {"configuration": name, "method": result["method"], "runs": args.runs,
                 "categories": len(result["categories"]), "ends": ends,
                 "alc_per_run": [run["alc"] for run in result["runs"]],
                 "end_per_run": [run["end"] for run in result["runs"]],
                 **{m: s[m] for m in METRICS}, "cpu_seconds": result["seconds"]}
        table.append(entry)
        ends_text = ", ".join(f"{k} {v}" for k, v in sorted(ends.items()))
        rows.append(f"| {name} | {s['qci']['mean']:.1f} ± {s['qci']['std']:.1f} "
                    f"| {s['alc']['mean']:.1f} ± {s['alc']['std']:.1f} "
                    f"| {s['aic']['mean']:.2f} ± {s['aic']['std']:.2f} "
                    f"| {s['gca']['mean']:.3f} ± {s['gca']['std']:.3f} "
                    f"| {s['apa']['mean']:.3f} ± {s['apa']['std']:.3f} | {ends_text} |")
    with open(os.path.join(args.out, "table3.json"), "w") as f:
        json.dump(table, f, indent=1)
        f.write("\n")
    header = ("| configuration | QCI | ALC | AIC | GCA | APA | ends (of "
              f"{args.runs} runs) |\n|---|---|---|---|---|---|---|")
    text = header + "\n" + "\n".join(rows) + "\n"
    with open(os.path.join(args.out, "table3.md"), "w") as f:
        f.write(text)
    print(text, end="")


if __name__ == "__main__":
    main()
