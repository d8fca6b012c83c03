#!/usr/bin/env python3
"""Every figure that docs/results.md, README.md, docs/scene.md and experiments/investigations/
(esf-channels.md, seeds.md) quote from experiments/results, computed from the stored files: checks the text (the default) or rewrites
it (--write). The ctest test `results_figures` runs the check.

    python3 experiments/check_results.py           # exit 1 and one line per figure that differs
    python3 experiments/check_results.py --write   # regenerate the marked figures in place
    python3 experiments/check_results.py --list    # every figure: name, value, files

A figure in running text carries its name right after it, `0.825<!--f:NAME-->` (`NAME.`: the same
figure without its leading zero, `.825`); a text drawn from a file sits between `<!--t:NAME-->` and
`<!--/t-->`; a table is regenerated whole between `<!-- figures:NAME -->` and `<!-- /figures -->`.
FIGURES below is the one declaration of every figure: name -> (files, expression, rounding). Each
value is rounded once, half up, from the stored value (float noise past 12 significant digits
ignored), never from another rounded figure. Figures that do not come from a stored file (the
paper's, the prototype's in REFERENCE-FIGURES.md) are plain text and not checked.
"""
import argparse
import glob
import json
import re
import statistics
import sys
from decimal import ROUND_HALF_UP, Decimal
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "experiments" / "results"
DOCS = [ROOT / "docs" / "results.md", ROOT / "README.md", ROOT / "docs" / "scene.md",
        ROOT / "experiments" / "investigations" / "esf-channels.md",
        ROOT / "experiments" / "investigations" / "seeds.md"]
CANS = {"cocacola", "pepsi", "fanta", "sprite"}

# ---------------------------------------------------------------------------------------------
# Reading the stored files.

_loaded = {}


def results_of(file):
    """The results of one stored file (either shape: {"results": [...]} or one bare result)."""
    if file not in _loaded:
        path = RESULTS / file
        if path.suffix == ".txt":
            _loaded[file] = parse_esf_pcl_table(path)
        else:
            document = json.loads(path.read_text())
            _loaded[file] = document.get("results", [document]) if "format_version" in document \
                or "kind" in document else document
    return _loaded[file]


def result(file, method=None):
    """The one result of `file` (of `method` when the file holds several)."""
    found = [r for r in results_of(file) if method is None or r["method"] == method]
    if len(found) != 1:
        raise KeyError(f"{file}: {len(found)} results for method {method}")
    return found[0]


def acc(file, method=None):
    return result(file, method)["accuracy"]["mean"]


def std(file, method=None):
    return result(file, method)["accuracy"]["std"]


def no_cans(file, method=None):
    """Accuracy over the views of the 16 categories other than the four cans (confusion rows)."""
    r = result(file, method)
    keep = [i for i, c in enumerate(r["categories"]) if c not in CANS]
    return sum(r["confusion"][i][i] for i in keep) / sum(sum(r["confusion"][i]) for i in keep)


def summary(file, key, stat="mean", method=None):
    return result(file, method)["summary"][key][stat]


def runs(files):
    return [run for f in files for run in result(f)["runs"]]


def mean(values):
    return statistics.mean(list(values))


def parse_esf_pcl_table(path):
    """The tables printed by oe3d_esf_pcl_accuracy: {(block, column): {category: accuracy}}, a
    block per `size weight` heading (0 when none). Only the per-category rows are kept (3
    decimals: each is k / 60 of a category's 60 views, so the count is exact); the summary rows
    (4 decimals) are recomputed from them."""
    tables, block, header, columns = {}, "0", None, None  # columns: "ours AxB[@S][r][s]", "pcl", ...
    for line in path.read_text().splitlines():
        heading = re.search(r"size weight ([\d.]+)", line)
        if line.startswith("5 folds"):
            block = heading.group(1) if heading else "0"
        elif line.startswith("category"):
            header, columns = line, None
        elif header and re.match(r"[a-zA-Z]+\s+\d\.\d", line) and not line.startswith("all"):
            name, *values = line.split()
            if columns is None:
                columns = re.findall(r"ours(?: \S+)?|pcl reversed|pcl\d?", header)
            for column, value in zip(columns, values):
                tables.setdefault((block, column), {})[name] = round(float(value) * 60)
    return tables


def esf_pcl(file, column, block="0", cans=True):
    counts = results_of(file)[(block, column)]
    keep = [c for c in counts if cans or c not in CANS]
    return sum(counts[c] for c in keep) / (60 * len(keep))


# ---------------------------------------------------------------------------------------------
# The declaration: name -> (files, expression, rounding).

FIGURES = {}


def figure(name, files, expression, rounding):
    """Declares one figure. `files` (a name or a list, relative to experiments/results) are the
    stored files it reads; `expression` computes it from them; `rounding` is how it is printed:
    "0.3" three decimals, ".3" the same without the leading zero, "p1" in points (x 100) with
    one decimal, "+" in front for a sign, "i" an integer with thousands separators."""
    files = [files] if isinstance(files, str) else list(files)
    if name in FIGURES:
        raise SystemExit(f"check_results.py: figure {name} declared twice")
    FIGURES[name] = (files, expression, rounding)
    return name


def fmt(value, rounding):
    sign = rounding.startswith("+")
    spec = rounding.lstrip("+")
    if spec.startswith("p"):
        value, spec = value * 100, spec[1:]
    if spec == "i":
        text = f"{int(Decimal(f'{value:.12g}').quantize(Decimal(1), ROUND_HALF_UP)):,}"
    else:
        places = int(spec.rsplit(".", 1)[-1])
        text = str(Decimal(f"{value:.12g}").quantize(Decimal(1).scaleb(-places), ROUND_HALF_UP))
        if text in ("-0", "-0." + "0" * places):
            text = text[1:]
        if spec.startswith(".") and re.match(r"-?0\.", text):
            text = text.replace("0.", ".", 1)
    if sign and not text.startswith("-"):
        text = "+" + text
    return text


def declared(name):
    """The declaration of `name`; `NAME.` (a trailing dot) is NAME printed without its leading zero."""
    if name not in FIGURES and name.endswith(".") and name[:-1] in FIGURES:
        files, expression, rounding = FIGURES[name[:-1]]
        return files, expression, rounding.replace("0.", ".", 1)
    return FIGURES[name]


def value(name):
    return declared(name)[1]()


def text(name):
    return fmt(value(name), declared(name)[2])


def f(name):
    """A figure's text inside a generated table."""
    return text(name)


# --- Section 1: cross-validation, shape only (and the README's first two rows) ---------------

SPLIT_FILE = {"view": "crossval_view_{}_seed{}.json", "instance": "crossval_instance_{}_seed{}.json"}
METHODS = [("race", "RACE"), ("bow", "BoW"), ("lda", "open-ended LDA"), ("local-lda", "Local-LDA"),
           ("generic", "Generic Rep."), ("hybrid", "Hybrid (the paper's)")]


def cv_file(split, key, seed):
    """The stored file of `key` (a method of the all-method runs, or a soft-vote run)."""
    stem = {"hybrid-soft3": "hybrid_soft3", "local-lda-soft3": "local-lda_soft3"}.get(key, "all")
    return SPLIT_FILE[split].format(stem, seed)


def cv_method(key):
    return key.replace("-soft3", "")


for split in ("view", "instance"):
    for key in [m for m, _ in METHODS] + ["hybrid-soft3", "local-lda-soft3"]:
        for seed in ((1,) if key == "local-lda-soft3" else (1, 2, 3)):
            file, method = cv_file(split, key, seed), cv_method(key)
            base = f"cv.{split}.{key}.s{seed}"
            figure(base, file, lambda file=file, method=method: acc(file, method), "0.3")
            if seed == 1:
                figure(base + ".std", file, lambda file=file, method=method: std(file, method), "0.3")
                figure(base + ".16", file, lambda file=file, method=method: no_cans(file, method), "0.3")
        if key != "local-lda-soft3":
            files = [cv_file(split, key, s) for s in (1, 2, 3)]
            figure(f"cv.{split}.{key}.mean3", files,
                   lambda files=files, m=cv_method(key): mean(acc(x, m) for x in files), "0.3")

PAPER_TABLE2 = {"race": "0.87", "bow": "0.89", "lda": "0.83", "local-lda": "0.91", "generic": "0.90",
                "hybrid": "**0.94**"}
PROTOTYPE = {"race": "0.790 / -", "bow": "0.770-0.784 / .749", "lda": "-", "local-lda": "-",
             "generic": "0.759-0.771 / .736", "hybrid": "0.748-0.769 / .728"}


def table_cv_shape():
    rows = ["| method | view-level 10-fold (the paper's protocol) | 16 w/o cans | seeds 1-3 | objects held out, 5-fold "
            "| 16 w/o cans | seeds 1-3 | paper, Table II (its Restaurant set) | prototype, view / objects |",
            "|---|---|---|---|---|---|---|---|---|"]
    order = METHODS[:4] + [("local-lda-soft3", "Local-LDA, soft votes (m = 3)")] + METHODS[4:] + [
        ("hybrid-soft3", "Hybrid, soft votes (m = 3)")]
    for key, label in order:
        cells = [label]
        for split in ("view", "instance"):
            base = f"cv.{split}.{key}.s1"
            three = f(f"cv.{split}.{key}.mean3") if key != "local-lda-soft3" else ""
            cells += [f"{f(base)} ± {f(base + '.std')}", f(base + ".16"), three]
        cells += [PAPER_TABLE2.get(key, ""), PROTOTYPE.get(key, "")]
        rows.append("| " + " | ".join(cells) + " |")
    return rows


def table_cv_seeds():
    rows = ["| method | view-level 10-fold, seeds 1 / 2 / 3 | mean | objects held out, seeds 1 / 2 / 3 | mean |",
            "|---|---|---|---|---|"]
    for key, label in METHODS + [("hybrid-soft3", "Hybrid, soft votes (m = 3)")]:
        cells = [label]
        for split in ("view", "instance"):
            cells += [" / ".join(f(f"cv.{split}.{key}.s{s}.") for s in (1, 2, 3)),
                      f(f"cv.{split}.{key}.mean3.")]
        rows.append("| " + " | ".join(cells) + " |")
    return rows


for name, file in [("proportions", "crossval_view_local-lda_proportions_seed1.json"),
                   ("proportions_alpha005", "crossval_view_local-lda_proportions_alpha005_seed1.json"),
                   ("words", "crossval_view_local-lda_words_seed1.json"),
                   ("words_alpha005", "crossval_view_local-lda_words_alpha005_seed1.json")]:
    figure(f"locallda.{name}", file, lambda file=file: acc(file), "0.3")

LOCAL_LDA_ROWS = [("`--local-space proportions` (Kasaei et al. 2016 as written)", "locallda.proportions"),
                  ("`--local-space proportions --alpha 0.05` (less prior)", "locallda.proportions_alpha005"),
                  ("`--local-space words` (theta^c phi^c, one word space for all)", "locallda.words"),
                  ("`--local-space words --alpha 0.05`", "locallda.words_alpha005"),
                  ("`--local-space topic-vectors` (the default)", "cv.view.local-lda.s1"),
                  ("`--local-space topic-vectors --specific-neighbours 3`", "cv.view.local-lda-soft3.s1")]


def table_local_lda():
    return ["| local-lda setting | view-level 10-fold, seed 1 |", "|---|---|"] + [
        f"| {label} | {f(name)} |" for label, name in LOCAL_LDA_ROWS]


figure("time.view.total", "crossval_view_all_seed1.json",
       lambda: result("crossval_view_all_seed1.json", "bow")["total_seconds"], "0.0")
figure("time.view.features", "crossval_view_all_seed1.json",
       lambda: result("crossval_view_all_seed1.json", "bow")["features"]["seconds"], "0.2")
for m, _ in METHODS:
    figure(f"time.view.{m}", "crossval_view_all_seed1.json",
           lambda m=m: result("crossval_view_all_seed1.json", m)["seconds"], "0.1")
figure("time.instance.total", "crossval_instance_all_seed1.json",
       lambda: result("crossval_instance_all_seed1.json", "bow")["total_seconds"], "0.0")

# Differences quoted in sections 1-2 (points).
V, I = "crossval_view_all_seed1.json", "crossval_instance_all_seed1.json"
figure("diff.view.bow-hybrid", V, lambda: acc(V, "bow") - acc(V, "hybrid"), "p1")
figure("diff.instance.bow-hybrid", I, lambda: acc(I, "bow") - acc(I, "hybrid"), "p1")
figure("diff.view.soft-bow", [V, "crossval_view_hybrid_soft3_seed1.json"],
       lambda: acc("crossval_view_hybrid_soft3_seed1.json") - acc(V, "bow"), "+p1")
figure("diff.instance.soft-bow", [I, "crossval_instance_hybrid_soft3_seed1.json"],
       lambda: acc("crossval_instance_hybrid_soft3_seed1.json") - acc(I, "bow"), "+p1")
figure("diff.view.generic-locallda", V, lambda: acc(V, "generic") - acc(V, "local-lda"), "p1")
figure("diff.instance.generic-locallda", I, lambda: acc(I, "generic") - acc(I, "local-lda"), "p1")
figure("specific_only", "crossval_view_hybrid_specific_only_seed1.json",
       lambda: acc("crossval_view_hybrid_specific_only_seed1.json"), "0.3")
figure("soft5_vc40", "crossval_view_hybrid_soft5_vc40_seed1.json",
       lambda: acc("crossval_view_hybrid_soft5_vc40_seed1.json"), "0.3")
VIEW3 = [f"crossval_view_all_seed{s}.json" for s in (1, 2, 3)]
SOFT3 = [f"crossval_view_hybrid_soft3_seed{s}.json" for s in (1, 2, 3)]
for s in (1, 2, 3):
    figure(f"diff.view.soft-bow.s{s}", [VIEW3[s - 1], SOFT3[s - 1]],
           lambda s=s: acc(SOFT3[s - 1]) - acc(VIEW3[s - 1], "bow"), "+p1")
figure("no_cans.gain.min", [V, I], lambda: min(
    no_cans(x, m) - acc(x, m) for x in (V, I) for m, _ in METHODS), "0.2")
figure("no_cans.gain.max", [V, I], lambda: max(
    no_cans(x, m) - acc(x, m) for x in (V, I) for m, _ in METHODS), "0.2")

# --- Section 3: colour ------------------------------------------------------------------------

COLOUR = "crossval_instance_all_colour01_seed1.json"
COLOUR_SOFT = "crossval_instance_hybrid_soft3_colour01_seed1.json"
for m, _ in METHODS:
    figure(f"colour.{m}", COLOUR, lambda m=m: acc(COLOUR, m), "0.3")
    figure(f"colour.{m}.std", COLOUR, lambda m=m: std(COLOUR, m), "0.3")
    figure(f"colour.{m}.16", COLOUR, lambda m=m: no_cans(COLOUR, m), "0.3")
figure("colour.hybrid-soft3", COLOUR_SOFT, lambda: acc(COLOUR_SOFT), "0.3")
figure("colour.hybrid-soft3.std", COLOUR_SOFT, lambda: std(COLOUR_SOFT), "0.3")
figure("colour.hybrid-soft3.16", COLOUR_SOFT, lambda: no_cans(COLOUR_SOFT), "0.3")
figure("colour.hybrid-soft3.w02", "crossval_instance_hybrid_soft3_colour02_seed1.json",
       lambda: acc("crossval_instance_hybrid_soft3_colour02_seed1.json"), "0.3")
figure("colour.hybrid-soft3.w02.loss", [COLOUR_SOFT, "crossval_instance_hybrid_soft3_colour02_seed1.json"],
       lambda: acc(COLOUR_SOFT) - acc("crossval_instance_hybrid_soft3_colour02_seed1.json"), "p1")
GAINERS = ["race", "bow", "generic", "hybrid", "local-lda"]
figure("colour.gain.min", [COLOUR, I], lambda: min(acc(COLOUR, m) - acc(I, m) for m in GAINERS), "p1")
figure("colour.gain.max", [COLOUR, I], lambda: max(acc(COLOUR, m) - acc(I, m) for m in GAINERS), "p1")
figure("colour.lda.loss", [COLOUR, I], lambda: acc(I, "lda") - acc(COLOUR, "lda"), "p1")
OLD_NN = ["old_nnscale_crossval_instance_colour_seed1.json",
          "old_nnscale_crossval_instance_hybrid_soft3_colour_seed1.json"]
# The first colour scale (median nearest-neighbour distance) against shape alone.
SOFT_SHAPE = "crossval_instance_hybrid_soft3_seed1.json"
OLD_PAIRS = [(OLD_NN[0], "bow", I, "bow"), (OLD_NN[0], "hybrid", I, "hybrid"),
             (OLD_NN[0], "generic", I, "generic"), (OLD_NN[1], "hybrid", SOFT_SHAPE, None)]
figure("colour.nnscale.loss.min", OLD_NN + [I, SOFT_SHAPE],
       lambda: min(acc(shape, sm) - acc(old, om) for old, om, shape, sm in OLD_PAIRS), "p0")
figure("colour.nnscale.loss.max", OLD_NN + [I, SOFT_SHAPE],
       lambda: max(acc(shape, sm) - acc(old, om) for old, om, shape, sm in OLD_PAIRS), "p0")
PROTOTYPE_COLOUR = {"race": "~0.800", "bow": "0.812", "hybrid": "0.802 (its best settings)"}


def table_colour():
    rows = ["| method, objects held out, 5-fold, seed 1 | shape only | with colour (w 0.1) | 16 w/o cans, "
            "with colour | prototype with colour |", "|---|---|---|---|---|"]
    for key, label in METHODS + [("hybrid-soft3", "Hybrid, soft votes (m = 3)")]:
        rows.append(f"| {label} | {f(f'cv.instance.{key}.s1')} | {f(f'colour.{key}')} ± "
                    f"{f(f'colour.{key}.std')} | {f(f'colour.{key}.16')} | {PROTOTYPE_COLOUR.get(key, '')} |")
    return rows


# --- Section 4: open-ended --------------------------------------------------------------------

OPEN_COLUMNS = [("qci", "0.1", True), ("alc", "0.2", True), ("aic", "0.2", False), ("gca", "0.3", False),
                ("apa", "0.3", False)]


def declare_open_ended(prefix, file, method=None):
    for key, rounding, _ in OPEN_COLUMNS:
        figure(f"{prefix}.{key}", file, lambda key=key: summary(file, key, method=method), rounding)
        figure(f"{prefix}.{key}.std", file, lambda key=key: summary(file, key, "std", method), rounding)
    figure(f"{prefix}.seconds", file, lambda: result(file, method)["seconds"], "0.1")
    figure(f"{prefix}.seconds.0", file, lambda: result(file, method)["seconds"], "0.0")


def open_ended_cells(prefix, seconds=".seconds"):
    cells = []
    for key, _, with_std in OPEN_COLUMNS:
        cells.append(f(f"{prefix}.{key}") + (f" ± {f(f'{prefix}.{key}.std')}" if with_std else ""))
    return cells + [f(prefix + seconds) + " s"]


for m, _ in METHODS:
    declare_open_ended(f"oe.{m}", f"open_ended_{m}_seed1.json")

OPEN_HEADER = "| QCI | ALC (of 20) | AIC | GCA | APA | wall time, 10 runs |"


def table_open_ended():
    rows = ["| method " + OPEN_HEADER, "|---|---|---|---|---|---|---|"]
    return rows + ["| " + " | ".join([label] + open_ended_cells(f"oe.{m}")) + " |" for m, label in METHODS]


# --- Section 4, at scale: Table III on 40 rendered categories ----------------------------------

TABLE3_DIR = "table3_catalogue40"
TABLE3 = [("bow", "BoW"), ("hybrid", "Hybrid (the paper's)"), ("recommended", "`recommended`"),
          ("lifetime", "`lifetime`"), ("generic", "Generic Rep."), ("local-lda", "Local-LDA"),
          ("lda", "open-ended LDA"), ("race", "RACE")]
TABLE3_DONE = [(m, label) for m, label in TABLE3 if (RESULTS / TABLE3_DIR / f"{m}.json").exists()]
for m, _ in TABLE3_DONE:
    declare_open_ended(f"t3.{m}", f"{TABLE3_DIR}/{m}.json")
    figure(f"t3.{m}.categories", f"{TABLE3_DIR}/{m}.json",
           lambda m=m: len(result(f"{TABLE3_DIR}/{m}.json")["categories"]), "i")


def table3_ends(m):
    ends = {}
    for run in result(f"{TABLE3_DIR}/{m}.json")["runs"]:
        ends[run["end"]] = ends.get(run["end"], 0) + 1
    return ", ".join(f"{name} {count}" for name, count in sorted(ends.items()))


def table_table3():
    rows = ["| method | QCI | ALC (of 40) | AIC | GCA | APA | time, the 10 runs summed | ends of the 10 runs |",
            "|---|---|---|---|---|---|---|---|"]
    return rows + ["| " + " | ".join([label] + open_ended_cells(f"t3.{m}", ".seconds.0") + [table3_ends(m)])
                   + " |" for m, label in TABLE3_DONE]


# --- Section 6: scenes ------------------------------------------------------------------------

SCENES = {"convex": "scene_mosd_learn_convex.json", "euclidean": "scene_mosd_learn_euclidean.json"}
GROUPS = [("boxes", "boxes 0-16"), ("stacked", "stacked 17-24"), ("occluded", "occluded 25-32"),
          ("cylindric", "cylindric 33-44"), ("all", "**all**")]
for segmenter, file in SCENES.items():
    for group, _ in GROUPS:
        for unit in ("part", "object"):
            for measure in ("precision", "recall"):
                figure(f"scene.{segmenter}.{group}.{unit}.{measure}", file,
                       lambda file=file, group=group, unit=unit, measure=measure:
                       (results_of(file)["total"] if group == "all" else results_of(file)["groups"][group])
                       [unit][measure], "0.2")
        figure(f"scene.{segmenter}.{group}.scenes", file,
               lambda file=file, group=group: sum(
                   1 for s in results_of(file)["scenes"] if group in ("all", s["group"])), "i")
    for unit in ("part", "object"):
        figure(f"scene.{segmenter}.labelled.{unit}", file,
               lambda file=file, unit=unit: results_of(file)["total"][unit]["labelled"], "i")


def table_scenes():
    rows = ["| group (scenes) | convex (default): per part P / R | per object P / R | Euclidean: per part P / R "
            "| per object P / R |", "|---|---|---|---|---|"]
    for group, label in GROUPS:
        if group == "all":
            label += (f" ({f('scene.convex.labelled.part')} parts, {f('scene.convex.labelled.object')} objects"
                      f", {f('scene.convex.all.scenes')} scenes)")
        else:
            label += f" ({f(f'scene.convex.{group}.scenes')})"
        cells = [label]
        for segmenter in SCENES:
            for unit in ("part", "object"):
                cells.append(" / ".join(f(f"scene.{segmenter}.{group}.{unit}.{m}") for m in ("precision", "recall")))
        rows.append("| " + " | ".join(cells) + " |")
    return rows


def table_scene_groups():
    """docs/scene.md's table: the counts beside precision and recall."""
    rows = ["| group | scenes | parts | per part: found, P / R | objects | per object: found, P / R | Euclidean per part "
            "P / R | Euclidean per object P / R |", "|---|---|---|---|---|---|---|---|"]
    convex, euclidean = (results_of(SCENES[k]) for k in ("convex", "euclidean"))
    for group, _ in GROUPS:
        c = convex["total"] if group == "all" else convex["groups"][group]
        cells = ["**all**" if group == "all" else group, f(f"scene.convex.{group}.scenes")]
        for unit in ("part", "object"):
            pr = " / ".join(f(f"scene.convex.{group}.{unit}.{m}") for m in ("precision", "recall"))
            cells += [f"{c[unit]['labelled']}", f"{c[unit]['matched']}, {pr}"]
        for unit in ("part", "object"):
            cells.append(" / ".join(f(f"scene.euclidean.{group}.{unit}.{m}") for m in ("precision", "recall")))
        rows.append("| " + " | ".join(cells) + " |")
    return rows


# --- Section 7: the Table I sweep -------------------------------------------------------------

SWEEP_SUMMARY = "sweep_paper_table1_summary.json"
SWEEP_PARAMETERS = [("voxel_size", "VS (m)"), ("image_width", "IW (bins)"), ("support_length", "SL (m)"),
                    ("shared_words", "V"), ("topics", "K"), ("specific_words", "V^c")]
PAPER_TABLE1 = {"voxel_size": {0.02: 85, 0.04: 81}, "image_width": {4: 83, 8: 83},
                "support_length": {0.07: 82, 0.08: 83, 0.09: 83},
                "shared_words": {50: 82, 60: 82, 70: 83, 80: 84, 90: 84},
                "topics": {70: 84, 80: 83, 90: 82},
                "specific_words": {50: 81, 60: 84, 70: 84, 80: 83, 90: 82}}


def sweep_value(parameter, v):
    return next(e for e in results_of(SWEEP_SUMMARY)["parameters"][parameter] if e["value"] == v)


for parameter, values in PAPER_TABLE1.items():
    for v in values:
        figure(f"sweep.{parameter}.{v}", SWEEP_SUMMARY,
               lambda parameter=parameter, v=v: sweep_value(parameter, v)["mean"], "p1")
        figure(f"sweep.{parameter}.{v}.configs", SWEEP_SUMMARY,
               lambda parameter=parameter, v=v: sweep_value(parameter, v)["configs"], "i")
    figure(f"sweep.{parameter}.range", SWEEP_SUMMARY, lambda parameter=parameter: (
        max(e["mean"] for e in results_of(SWEEP_SUMMARY)["parameters"][parameter])
        - min(e["mean"] for e in results_of(SWEEP_SUMMARY)["parameters"][parameter])), "p1")


def table_sweep_values():
    rows = ["| parameter | value: ours (configurations) / paper |", "|---|---|"]
    for parameter, label in SWEEP_PARAMETERS:
        cells = [f"{v}: {f(f'sweep.{parameter}.{v}')} ({f(f'sweep.{parameter}.{v}.configs')}) / {paper}"
                 for v, paper in PAPER_TABLE1[parameter].items()]
        rows.append(f"| {label} | " + " · ".join(cells) + " |")
    return rows


SWEEP_FILES = "sweep_paper_table1/*.json"


def sweep_runs():
    if "sweep" not in _loaded:
        _loaded["sweep"] = [json.loads(Path(p).read_text()) for p in sorted(glob.glob(str(RESULTS / SWEEP_FILES)))]
    return _loaded["sweep"]


def sweep_accuracies(**fixed):
    return [r["result"]["accuracy"]["mean"] for r in sweep_runs()
            if all(r["config"][k] == v for k, v in fixed.items())]


def fold_spreads():
    return [statistics.stdev(fold["accuracy"] for fold in r["result"]["folds"]) for r in sweep_runs()]


def quartile(q):
    return statistics.quantiles(sweep_accuracies(), n=4, method="inclusive")[q - 1]


def extreme(best):
    runs = sorted(sweep_runs(), key=lambda r: r["result"]["accuracy"]["mean"])
    return runs[-1] if best else runs[0]


figure("sweep.count", SWEEP_FILES, lambda: len(sweep_runs()), "i")
figure("sweep.best", SWEEP_FILES, lambda: extreme(True)["result"]["accuracy"]["mean"], "0.3")
figure("sweep.best.std", SWEEP_FILES, lambda: extreme(True)["result"]["accuracy"]["std"], "0.3")
figure("sweep.worst", SWEEP_FILES, lambda: extreme(False)["result"]["accuracy"]["mean"], "0.3")
figure("sweep.worst.std", SWEEP_FILES, lambda: extreme(False)["result"]["accuracy"]["std"], "0.3")
figure("sweep.mean", SWEEP_FILES, lambda: mean(sweep_accuracies()), "0.3")
for q in (1, 2, 3):
    figure(f"sweep.q{q}", SWEEP_FILES, lambda q=q: quartile(q), "0.3")
figure("sweep.std", SWEEP_FILES, lambda: statistics.stdev(sweep_accuracies()), "0.3")
figure("sweep.foldspread", SWEEP_FILES, lambda: mean(fold_spreads()), "0.3")
figure("sweep.foldspread.p", SWEEP_FILES, lambda: mean(fold_spreads()), "p1")
figure("sweep.foldspread.min", SWEEP_FILES, lambda: min(fold_spreads()), "0.3")
figure("sweep.foldspread.max", SWEEP_FILES, lambda: max(fold_spreads()), "0.3")
FEATURE_SETTINGS = [(vs, iw) for vs in (0.02, 0.04) for iw in (4, 8)]
for vs, iw in FEATURE_SETTINGS:
    for sl in (0.07, 0.08, 0.09):
        cell = dict(voxel_size=vs, image_width=iw, support_length=sl)
        name = f"sweep.setting.{vs}.{iw}.{sl}"
        figure(name, SWEEP_FILES, lambda cell=cell: mean(sweep_accuracies(**cell)), "p1")
        figure(name + ".min", SWEEP_FILES, lambda cell=cell: min(sweep_accuracies(**cell)), "p1")
        figure(name + ".max", SWEEP_FILES, lambda cell=cell: max(sweep_accuracies(**cell)), "p1")
        figure(name + ".range", SWEEP_FILES,
               lambda cell=cell: max(sweep_accuracies(**cell)) - min(sweep_accuracies(**cell)), "p1")
SETTING_RANGES = [f"sweep.setting.{vs}.{iw}.{sl}.range" for vs, iw in FEATURE_SETTINGS for sl in (0.07, 0.08, 0.09)]
figure("sweep.setting.range.min", SWEEP_FILES, lambda: min(value(n) for n in SETTING_RANGES), "p1")
figure("sweep.setting.range.max", SWEEP_FILES, lambda: max(value(n) for n in SETTING_RANGES), "p1")
figure("sweep.vs.gap", SWEEP_SUMMARY, lambda: value("sweep.voxel_size.0.02") - value("sweep.voxel_size.0.04"),
       "p1")
figure("sweep.iw.gap", SWEEP_SUMMARY, lambda: value("sweep.image_width.8") - value("sweep.image_width.4"), "p1")
figure("sweep.paper.offset", SWEEP_SUMMARY, lambda: mean(
    paper / 100 - value(f"sweep.{parameter}.{v}") for parameter, values in PAPER_TABLE1.items()
    for v, paper in values.items()), "p0")


def table_sweep_features():
    rows = ["| VS, IW | SL 0.07 | SL 0.08 | SL 0.09 |", "|---|---|---|---|"]
    for vs, iw in FEATURE_SETTINGS:
        cells = [f"{vs}, {iw}"] + [
            f"{f(n)} ({f(n + '.min')}-{f(n + '.max')})" for n in
            (f"sweep.setting.{vs}.{iw}.{sl}" for sl in (0.07, 0.08, 0.09))]
        rows.append("| " + " | ".join(cells) + " |")
    return rows


def sweep_config_text(best):
    c = extreme(best)["config"]
    return (f"VS {c['voxel_size']}, IW {c['image_width']}, SL {c['support_length']}, V {c['shared_words']}, "
            f"K {c['topics']}, V^c {c['specific_words']}")


# --- Section 8: ESF and the channels ----------------------------------------------------------

S = "crossval_instance_esfstudy_"


# (label, method, [file of seed 1, seed 2, seed 3]); esf_summary.py finds the same files by their
# parameters.
ESF_ROWS = []
for esf, colour, suffix, stems in [
        ("0", "0", "", None), ("1", "0", " + ESF", None), ("0", "0.2", " + colour", None),
        ("1", "0.2", " + ESF + colour", None)]:
    for m, label in METHODS:
        label = label.replace("Generic Rep.", "Generic").replace("the paper's", "paper settings")
        if (esf, colour) == ("0", "0"):
            files = ["crossval_instance_all_seed1.json"] + [
                S + {"race": "shape_race", "bow": "shape_bow-hybrid", "hybrid": "shape_bow-hybrid"}.get(
                    m, "shape_lda-local-lda-generic") + f"_seed{s}.json" for s in (2, 3)]
        elif (esf, colour) == ("1", "0"):
            files = {"race": [S + f"esf1_race_seed{s}.json" for s in (1, 2, 3)],
                     "bow": ["crossval_instance_bow_esf1_seed1.json"] + [S + f"esf1_bow_seed{s}.json" for s in (2, 3)],
                     "hybrid": [S + "esf1_lda-local-lda-generic-hybrid-race_seed1.json",
                                S + "esf1_hybrid-race_seed2.json", S + "esf1_hybrid_seed3.json"]}.get(
                m, [S + "esf1_lda-local-lda-generic-hybrid-race_seed1.json"]
                + [S + f"esf1_lda-local-lda-generic_seed{s}.json" for s in (2, 3)])
        elif (esf, colour) == ("0", "0.2"):
            stem = {"race": "race", "bow": "bow-esf"}.get(m, "lda-local-lda-generic-hybrid")
            files = [S + f"colour02hsv844_{stem}_seed{s}.json" for s in (1, 2, 3)]
        else:
            files = ([S + f"recommended-esfsamples20000_seed{s}.json" for s in (1, 2, 3)] if m == "bow" else
                     [S + f"esf1_colour02hsv844_{'race' if m == 'race' else 'lda-local-lda-generic-hybrid'}"
                      f"_seed{s}.json" for s in (1, 2, 3)])
        ESF_ROWS.append((f"{m}{suffix.replace(' + ', '+').replace(' ', '')}", label + suffix, m, files))
ESF_ROWS += [
    ("esf", "ESF", "esf", ["crossval_instance_esf_seed1.json", S + "esf_esf_seed2.json", S + "esf_esf_seed3.json"]),
    ("esf+colour", "ESF + colour", "esf", [S + f"colour02hsv844_bow-esf_seed{s}.json" for s in (1, 2, 3)]),
    ("bow+esf5000", "BoW + ESF, 5,000 triplets", "bow",
     [S + f"esf1_esfsamples5000_bow_seed{s}.json" for s in (1, 2, 3)]),
    ("nosize", "BoW + ESF (5,000) + colour, the preset before the size channel", "bow",
     [S + f"recommended_seed{s}.json" for s in (1, 2, 3)]),
    ("esf.esfseed", "ESF, ESF seed = the seed (`esf-esfseed`)", "esf",
     ["crossval_instance_esf_seed1.json"] + [S + f"esf-esfseed_esf_seed{s}.json" for s in (2, 3)]),
    ("bow+esf5000.esfseed", "BoW + ESF (5,000), ESF seed = the seed (`esf1-esfsamples5000-esfseed`)", "bow",
     [S + "esf1_esfsamples5000_bow_seed1.json"]
     + [S + f"esf1-esfsamples5000-esfseed_bow_seed{s}.json" for s in (2, 3)]),
    ("nosize.esfseed", "BoW + ESF (5,000) + colour, ESF seed = the seed (`recommended-esfseed`)", "bow",
     [S + "recommended_seed1.json"] + [S + f"recommended-esfseed_seed{s}.json" for s in (2, 3)]),
    ("esf+size025", "ESF + size 0.25, ESF seed = the seed", "esf",
     [S + f"esf-size025-esfseed_esf_seed{s}.json" for s in (1, 2, 3)])]
for tag, label in (("01", "BoW + ESF (5,000) + size 0.1, ESF seed = the seed"),
                   ("025", "**BoW + ESF (5,000) + size 0.25**, ESF seed = the seed (shape only)"),
                   ("05", "BoW + ESF (5,000) + size 0.5, ESF seed = the seed")):
    ESF_ROWS.append((f"shape.size{tag}", label, "bow",
                     [S + f"esf1-esfsamples5000-size{tag}-esfseed_bow_seed{s}.json" for s in (1, 2, 3)]))
for tag, label in (("01", "BoW + ESF (5,000) + colour + size 0.1, ESF seed = the seed"),
                   ("025", "**recommended**: BoW + ESF (5,000) + colour + size 0.25, ESF seed = the seed"),
                   ("05", "BoW + ESF (5,000) + colour + size 0.5, ESF seed = the seed")):
    ESF_ROWS.append((f"rec.size{tag}", label, "bow",
                     [S + f"recommended-size{tag}-esfseed_seed{s}.json" for s in (1, 2, 3)]))

for key, _, m, files in ESF_ROWS:
    for s, file in enumerate(files, 1):
        figure(f"esf.{key}.s{s}", file, lambda file=file, m=m: acc(file, m), "0.3")
        figure(f"esf.{key}.s{s}.4", file, lambda file=file, m=m: acc(file, m), "0.4")
    figure(f"esf.{key}.mean", files, lambda files=files, m=m: mean(acc(x, m) for x in files), "0.3")
    figure(f"esf.{key}.16", files, lambda files=files, m=m: mean(no_cans(x, m) for x in files), "0.3")
ESF_KEYS = {key: files for key, _, _, files in ESF_ROWS}
ESF_METHOD = {key: m for key, _, m, _ in ESF_ROWS}


def esf_gain(key, base):
    return value(f"esf.{key}.mean") - value(f"esf.{base}.mean")


SPIN = [m for m, _ in METHODS]
figure("esf.gain.min", [x for m in SPIN for x in ESF_KEYS[m] + ESF_KEYS[m + "+ESF"]],
       lambda: min(esf_gain(m + "+ESF", m) for m in SPIN), "p0")
figure("esf.gain.max", [x for m in SPIN for x in ESF_KEYS[m] + ESF_KEYS[m + "+ESF"]],
       lambda: max(esf_gain(m + "+ESF", m) for m in SPIN), "p0")
figure("esf.with.spread", [x for m in SPIN for x in ESF_KEYS[m + "+ESF"]],
       lambda: max(value(f"esf.{m}+ESF.mean") for m in SPIN) - min(value(f"esf.{m}+ESF.mean") for m in SPIN), "p1")
figure("esf.with.16.min", [x for m in SPIN for x in ESF_KEYS[m + "+ESF"]],
       lambda: min(value(f"esf.{m}+ESF.16") for m in SPIN), "0.2")
figure("esf.with.16.max", [x for m in SPIN for x in ESF_KEYS[m + "+ESF"]],
       lambda: max(value(f"esf.{m}+ESF.16") for m in SPIN), "0.2")


def can_accuracy(file, method):
    r = result(file, method)
    keep = [i for i, c in enumerate(r["categories"]) if c in CANS]
    return [r["confusion"][i][i] / sum(r["confusion"][i]) for i in keep]


figure("esf.bow.cans.min", ESF_KEYS["bow+ESF"], lambda: min(
    a for x in ESF_KEYS["bow+ESF"] for a in can_accuracy(x, "bow")), "0.2")
figure("esf.bow.cans.max", ESF_KEYS["bow+ESF"], lambda: max(
    a for x in ESF_KEYS["bow+ESF"] for a in can_accuracy(x, "bow")), "0.2")
COLOUR_GAINERS = ["race", "bow", "local-lda", "generic", "hybrid"]
figure("colour02.gain.min", [x for m in COLOUR_GAINERS for x in ESF_KEYS[m] + ESF_KEYS[m + "+colour"]],
       lambda: min(esf_gain(m + "+colour", m) for m in COLOUR_GAINERS), "p0")
figure("colour02.gain.max", [x for m in COLOUR_GAINERS for x in ESF_KEYS[m] + ESF_KEYS[m + "+colour"]],
       lambda: max(esf_gain(m + "+colour", m) for m in COLOUR_GAINERS), "p0")
figure("colour02.lda.gain", ESF_KEYS["lda"] + ESF_KEYS["lda+colour"], lambda: esf_gain("lda+colour", "lda"), "p1")
figure("both.min", [x for m in SPIN for x in ESF_KEYS[m + "+ESF+colour"]],
       lambda: min(value(f"esf.{m}+ESF+colour.mean") for m in SPIN), "0.3")
figure("both.max", [x for m in SPIN for x in ESF_KEYS[m + "+ESF+colour"]],
       lambda: max(value(f"esf.{m}+ESF+colour.mean") for m in SPIN), "0.3")


def table_esf_methods():
    rows = ["| method, mean of seeds 1-3 | alone | + ESF | + colour | + ESF + colour | + ESF + colour, 16 w/o cans |",
            "|---|---|---|---|---|---|"]
    for m, label in METHODS:
        cells = [f(f"esf.{m}{suffix}.mean") for suffix in ("", "+ESF", "+colour", "+ESF+colour")]
        rows.append(f"| {label} | " + " | ".join(cells) + f" | {f(f'esf.{m}+ESF+colour.16')} |")
    return rows


PRESET_ROWS = ["esf.esfseed", "esf+colour", "bow+esf5000.esfseed", "nosize.esfseed", "esf+size025", "shape.size01",
               "shape.size025", "shape.size05", "rec.size01", "rec.size025", "rec.size05"]


def table_esf_seeds(keys=None):
    rows = ["| configuration | seed 1 | seed 2 | seed 3 | mean | 16 w/o cans, mean |", "|---|---|---|---|---|---|"]
    for key, label, _, _ in ESF_ROWS:
        if keys is not None and key not in keys:
            continue
        rows.append(f"| {label} | " + " | ".join(f(f"esf.{key}.s{s}") for s in (1, 2, 3))
                    + f" | {f(f'esf.{key}.mean')} | {f(f'esf.{key}.16')} |")
    return rows


REC = ESF_KEYS["rec.size025"]  # the recommended preset at seeds 1-3

# Nested selections (experiments/esf_nested.py): the grid point of best inner mean per outer
# fold (ties: the smaller weights), its outer fold accuracy, their mean.
NESTED = {"weights": ("esf_nested", [("1", "0.1"), ("1", "0.2"), ("1", "0.4"), ("0.5", "0.2"), ("2", "0.2")]),
          "size": ("esf_nested_size", [("1", "0.2"), ("1", "0.2", "0.1"), ("1", "0.2", "0.25"),
                                       ("1", "0.2", "0.5")])}


def nested_name(point):
    return f"esf{point[0]}_colour{point[1]}" + (f"_size{point[2]}" if len(point) > 2 else "")


def nested_inner(study, fold, point):
    folder, _ = NESTED[study]
    return acc(f"{folder}/inner_seed1_fold{fold}_{nested_name(point)}.json")


def nested_outer_file(study, point):
    return f"{NESTED[study][0]}/outer_seed1_{nested_name(point)}.json"


def nested_choice(study, fold):
    grid = NESTED[study][1]
    return max(grid, key=lambda p: (nested_inner(study, fold, p),) + tuple(-float(x) for x in p))


def nested_files(study):
    folder, grid = NESTED[study]
    return [f"{folder}/inner_seed1_fold{k}_{nested_name(p)}.json" for k in range(5) for p in grid] + [
        nested_outer_file(study, p) for p in grid]


def nested_outer_fold(study, point, fold):
    return result(nested_outer_file(study, point))["folds"][fold]["accuracy"]


for study, (folder, grid) in NESTED.items():
    files = nested_files(study)
    for k in range(5):
        for p in grid:
            figure(f"nested.{study}.f{k}.inner.{'/'.join(p)}", files,
                   lambda study=study, k=k, p=p: nested_inner(study, k, p), "0.3")
            figure(f"nested.{study}.f{k}.outer.{'/'.join(p)}", files,
                   lambda study=study, k=k, p=p: nested_outer_fold(study, p, k), "0.3")
        figure(f"nested.{study}.f{k}.chosen", files,
               lambda study=study, k=k: nested_outer_fold(study, nested_choice(study, k), k), "0.3")
    for p in grid:
        figure(f"nested.{study}.outer.{'/'.join(p)}", files,
               lambda study=study, p=p: acc(nested_outer_file(study, p)), "0.3")
        figure(f"nested.{study}.outer.{'/'.join(p)}.4", files,
               lambda study=study, p=p: acc(nested_outer_file(study, p)), "0.4")
    figure(f"nested.{study}.estimate", files, lambda study=study: mean(
        nested_outer_fold(study, nested_choice(study, k), k) for k in range(5)), "0.3")
    figure(f"nested.{study}.best.4", files, lambda study=study: max(
        acc(nested_outer_file(study, p)) for p in NESTED[study][1]), "0.4")


def point_text(study, point):
    if study == "size":
        return "0" if len(point) == 2 else point[2]
    return f"({point[0]}, {point[1]})"


def table_nested(study):
    grid = NESTED[study][1]
    labels = " / ".join(point_text(study, p) for p in grid)
    reference = grid[1] if study == "weights" else grid[2]
    rows = [f"| outer fold | inner mean accuracy at {labels} | chosen | outer accuracy with it | outer accuracy "
            f"of {point_text(study, reference)} |", "|---|---|---|---|---|"]
    for k in range(5):
        inner = " / ".join(f(f"nested.{study}.f{k}.inner.{'/'.join(p)}") for p in grid)
        rows.append(f"| {k} | {inner} | {point_text(study, nested_choice(study, k))} | "
                    f"{f(f'nested.{study}.f{k}.chosen')} | {f(f'nested.{study}.f{k}.outer.' + '/'.join(reference))} |")
    outer = " / ".join(f(f"nested.{study}.outer.{'/'.join(p)}") for p in grid)
    rows.append(f"| outer 5-fold mean of each point (chosen on the test folds) | {outer} | | | |")
    rows.append(f"| **nested estimate** (mean of the chosen points' outer accuracies) | | | "
                f"**{f(f'nested.{study}.estimate')}** | |")
    return rows


# What stands between the recommended configuration and 0.85: its errors, seeds 1-3 pooled.


def pooled_confusion(files=tuple(REC)):
    """The confusion matrices of `files` added up (the same categories in each)."""
    key = ("pooled",) + tuple(files)
    if key not in _loaded:
        total = None
        for file in files:
            r = result(file)
            matrix = r["confusion"]
            total = matrix if total is None else [[a + b for a, b in zip(x, y)] for x, y in zip(total, matrix)]
        _loaded[key] = (r["categories"], total)
    return _loaded[key]


def pooled(kind, files=tuple(REC)):
    categories, m = pooled_confusion(files)
    n = len(categories)
    index = {c: i for i, c in enumerate(categories)}
    cans = [index[c] for c in CANS]
    views, wrong = sum(map(sum, m)), sum(map(sum, m)) - sum(m[i][i] for i in range(n))
    if kind == "views":
        return views
    if kind == "wrong":
        return wrong
    if kind == "can-can":
        return sum(m[i][j] for i in cans for j in cans if i != j)
    if kind == "milk-yogurt":
        return m[index["milk"]][index["yogurt"]] + m[index["yogurt"]][index["milk"]]
    if kind == "others":  # the errors on views of the 16 categories other than the cans
        return sum(sum(m[i]) - m[i][i] for i in range(n) if i not in cans)
    if kind == "to85":  # fewer errors needed for an accuracy of 0.85
        return wrong - round(0.15 * views)
    raise KeyError(kind)


for kind in ("views", "wrong", "can-can", "milk-yogurt", "others", "to85"):
    figure(f"errors.{kind}", REC, lambda kind=kind: pooled(kind), "i")
for kind in ("wrong", "can-can", "milk-yogurt"):
    figure(f"errors20000.{kind}", ESF_KEYS["bow+ESF+colour"],
           lambda kind=kind: pooled(kind, tuple(ESF_KEYS["bow+ESF+colour"])), "i")


def per_category(file, category):
    return result(file)["per_category_accuracy"][category]


for key, prefix in (("nosize.esfseed", "nosize"), ("rec.size025", "rec")):
    for s, file in enumerate(ESF_KEYS[key], 1):
        for category in ("juice", "knife", "milk"):
            figure(f"percat.{prefix}.{category}.s{s}", file,
                   lambda file=file, category=category: per_category(file, category), "0.2")

ERROR_ROWS = [["cocacola"], ["pepsi"], ["sprite"], ["fanta"], ["yogurt"], ["milk"], ["fork"], ["knife"],
              ["highmug", "mixmug", "spoon", "juice"],
              ["bowl", "classicBowl", "soupbowl", "cup", "mug", "fatmug", "flowermug", "plate"]]


def category_accuracy(category):
    categories, m = pooled_confusion()
    i = categories.index(category)
    return m[i][i] / sum(m[i])


for row in ERROR_ROWS:
    for category in row:
        figure(f"errors.{category}", REC, lambda category=category: category_accuracy(category), "0.2")


def confused_with(category, top):
    categories, m = pooled_confusion()
    i = categories.index(category)
    pairs = sorted(((m[i][j], categories[j]) for j in range(len(categories)) if j != i and m[i][j] >= 10),
                   key=lambda x: (-x[0], x[1]))
    return ", ".join(f"{c} {k}" for k, c in pairs[:top])


def table_errors():
    rows = ["| category | accuracy | most often taken for |", "|---|---|---|"]
    for row in ERROR_ROWS:
        if len(row) == 1:
            rows.append(f"| {row[0]} | {f('errors.' + row[0])} | {confused_with(row[0], 3)} |")
        else:
            values = sorted(f(f"errors.{c}") for c in row)
            shown = values[0] if values[0] == values[-1] else f"{values[0]}-{values[-1]}"
            rows.append(f"| {', '.join(row)} | {shown} | |")
    return rows


# Our ESF against PCL's through one classifier (esf_pcl_accuracy/*.txt).
P = "esf_pcl_accuracy/"
PCL_RUNS = [(P + "run1_20000x1_pcl.txt", "pcl"), (P + "run1_20000x1_pcl.txt", "pcl2"),
            (P + "run4_pcl_runs.txt", "pcl"), (P + "run4_pcl_runs.txt", "pcl reversed"),
            (P + "run5_esfseeds_size.txt", "pcl"), (P + "run5_esfseeds_size.txt", "pcl reversed")]
OURS = {"ours 20,000 triplets, ESF seeds 1 / 2 / 3 / a seed per view":
        [(P + "run2_seeds_averaged.txt", "ours 20000x1"), (P + "run5_esfseeds_size.txt", "ours 20000x1@2"),
         (P + "run5_esfseeds_size.txt", "ours 20000x1@3"), (P + "run5_esfseeds_size.txt", "ours 20000x1r")],
        "ours, 5,000 triplets, ESF seeds 1 / 2 / a seed per view":
        [(P + "run2_seeds_averaged.txt", "ours 5000x1"), (P + "run5_esfseeds_size.txt", "ours 5000x1@2"),
         (P + "run5_esfseeds_size.txt", "ours 5000x1r")],
        "ours, 40,000 triplets, seed 1": [(P + "run3_smoothed_40000.txt", "ours 40000x1")],
        "ours, 20,000 triplets, the mean histogram of seeds 1-2 / 1-4 / 1-8":
        [(P + "run2_seeds_averaged.txt", f"ours 20000x{n}") for n in (2, 4, 8)],
        "ours, each 64-bin histogram smoothed (1, 2, 1) / 4: 5,000 / 20,000 / 40,000":
        [(P + "run3_smoothed_40000.txt", f"ours {n}x1s") for n in (5000, 20000, 40000)]}
ESF_PCL_ROWS = [("PCL 1.13, 20,000 triplets, six runs (its clock seeds differ)", "pcl", PCL_RUNS)] + [
    (label, f"ours{k}", cells) for k, (label, cells) in enumerate(OURS.items())]
for _, key, cells in ESF_PCL_ROWS:
    for k, (file, column) in enumerate(cells):
        figure(f"esfpcl.{key}.{k}", file, lambda file=file, column=column: esf_pcl(file, column), "0.3")
        figure(f"esfpcl.{key}.{k}.16", file,
               lambda file=file, column=column: esf_pcl(file, column, cans=False), "0.3")
    files = sorted({file for file, _ in cells})
    figure(f"esfpcl.{key}.mean", files, lambda cells=cells: mean(esf_pcl(x, c) for x, c in cells), "0.3")
    figure(f"esfpcl.{key}.16.mean", files, lambda cells=cells: mean(esf_pcl(x, c, cans=False) for x, c in cells), "0.3")
    figure(f"esfpcl.{key}.16.min", files, lambda cells=cells: min(esf_pcl(x, c, cans=False) for x, c in cells), "0.3")
    figure(f"esfpcl.{key}.16.max", files, lambda cells=cells: max(esf_pcl(x, c, cans=False) for x, c in cells), "0.3")
SINGLE_SEEDS = list(OURS.values())[0] + list(OURS.values())[1]  # ours, one ESF seed, unsmoothed
figure("esfpcl.ours.min", sorted({x for x, _ in SINGLE_SEEDS}), lambda: min(esf_pcl(x, c) for x, c in SINGLE_SEEDS),
       "0.3")
figure("esfpcl.ours.max", sorted({x for x, _ in SINGLE_SEEDS}), lambda: max(esf_pcl(x, c) for x, c in SINGLE_SEEDS),
       "0.3")
figure("esfpcl.pcl.min", sorted({x for x, _ in PCL_RUNS}), lambda: min(esf_pcl(x, c) for x, c in PCL_RUNS), "0.3")
figure("esfpcl.pcl.max", sorted({x for x, _ in PCL_RUNS}), lambda: max(esf_pcl(x, c) for x, c in PCL_RUNS), "0.3")
SIZE_COLUMNS = [(P + "run5_esfseeds_size.txt", c) for c in
                ("ours 20000x1@2", "ours 20000x1@3", "ours 20000x1r", "ours 5000x1@2", "ours 5000x1r", "pcl",
                 "pcl reversed")]
for block in ("0", "0.25"):
    figure(f"esfpcl.size{block}.min", P + "run5_esfseeds_size.txt",
           lambda block=block: min(esf_pcl(x, c, block) for x, c in SIZE_COLUMNS), "0.3")
    figure(f"esfpcl.size{block}.max", P + "run5_esfseeds_size.txt",
           lambda block=block: max(esf_pcl(x, c, block) for x, c in SIZE_COLUMNS), "0.3")
figure("esfpcl.size.gain", P + "run5_esfseeds_size.txt", lambda: mean(
    esf_pcl(x, c, "0.25") - esf_pcl(x, c, "0") for x, c in SIZE_COLUMNS), "+p1")


def table_esf_pcl():
    rows = ["| ESF, nearest instance by chi-squared, objects held out, fold seed 1 | 20 categories | 16 w/o cans |",
            "|---|---|---|"]
    for label, key, cells in ESF_PCL_ROWS:
        shown = " / ".join(f(f"esfpcl.{key}.{k}") for k in range(len(cells)))
        many = len(cells) > 1
        if many and key in ("pcl", "ours0", "ours1"):
            shown += f", mean {f(f'esfpcl.{key}.mean')}"
            no16 = (f"{f(f'esfpcl.{key}.16.min')}-{f(f'esfpcl.{key}.16.max')}, "
                    f"mean {f(f'esfpcl.{key}.16.mean')}")
        else:
            no16 = " / ".join(f(f"esfpcl.{key}.{k}.16") for k in range(len(cells)))
        rows.append(f"| {label} | {shown} | {no16} |")
    return rows


# Colour spaces (seed 1, ESF alone + colour at weight 0.2).
for space in ("hsv844", "lab444", "rgb444"):
    file = f"crossval_instance_esf_colour02_{space}_seed1.json"
    figure(f"colourspace.{space}", file, lambda file=file: acc(file), "0.3")

# The two floors' training time on a fresh machine: the size study files' feature extraction.
SIZE_FILES = [S + f"esf1-esfsamples5000-size{t}-esfseed_bow_seed{s}.json" for t in ("01", "025", "05")
              for s in (1, 2, 3)] + [S + f"recommended-size{t}-esfseed_seed{s}.json" for t in ("01", "025", "05")
                                     for s in (1, 2, 3)]
figure("features.esf.seconds.min", SIZE_FILES, lambda: min(
    result(x)["features"]["seconds"] for x in SIZE_FILES if result(x)["features"]["computed"]), "0.1")
figure("features.esf.seconds.max", SIZE_FILES, lambda: max(
    result(x)["features"]["seconds"] for x in SIZE_FILES if result(x)["features"]["computed"]), "0.1")

# Per physical object: size and dominant colours (experiments/object_cues.py's output).
CUES = ["object_cues/cans.txt", "object_cues/others.txt"]


def cues():
    """{category: [(object, radius cm, side cm, dominant colour)]} of the stored outputs."""
    if "cues" not in _loaded:
        table = {}
        for file in CUES:
            for line in (RESULTS / file).read_text().splitlines()[1:]:
                category, name, _, radius, side, colours = line.split(None, 5)
                table.setdefault(category, []).append((name, float(radius), float(side), colours.split(" 0.")[0]))
        _loaded["cues"] = table
    return _loaded["cues"]


def can_radii(large):
    return [r for c in CANS for _, r, _, _ in cues()[c] if (r > 7.5) == large]


figure("cues.cans.small.min", CUES[0], lambda: min(can_radii(False)), "0.1")
figure("cues.cans.small.max", CUES[0], lambda: max(can_radii(False)), "0.1")
figure("cues.cans.large.min", CUES[0], lambda: min(can_radii(True)), "0.1")
figure("cues.cans.large.max", CUES[0], lambda: max(can_radii(True)), "0.1")
figure("cues.knife.side.min", CUES[1], lambda: min(x[2] for x in cues()["knife"]), "0.1")
figure("cues.knife.side.max", CUES[1], lambda: max(x[2] for x in cues()["knife"]), "0.1")
figure("cues.forkspoon.side.min", CUES[1], lambda: min(x[2] for c in ("fork", "spoon") for x in cues()[c]), "0.1")
figure("cues.forkspoon.side.max", CUES[1], lambda: max(x[2] for c in ("fork", "spoon") for x in cues()[c]), "0.1")
# The two small milk cartons: the larger of the two smallest radii.
figure("cues.milk.small", CUES[1], lambda: sorted(x[1] for x in cues()["milk"])[1], "0.1")
figure("cues.yogurt.min", CUES[1], lambda: min(x[1] for x in cues()["yogurt"]), "0.1")
figure("cues.yogurt.max", CUES[1], lambda: max(x[1] for x in cues()["yogurt"]), "0.1")


# --- Section 9: the open-ended protocol with ESF ----------------------------------------------

OE_ESF = [("rec", "**recommended** (BoW + ESF 5,000 + colour + size 0.25)",
           "open_ended_esfstudy_recommended_seed1.json", None, None),
          ("nosize", "the preset before the size channel (BoW + ESF 5,000 + colour)",
           "open_ended_esfstudy_recommended-nosize_seed1.json", None, None),
          ("rec20000", "BoW + ESF 20,000 + colour", "open_ended_esfstudy_recommended-esfsamples20000_seed1.json",
           None, None),
          ("esf", "ESF alone", "open_ended_esfstudy_esf_seed1.json", None, None)] + [
    (f"{m}+esf", f"{label} + ESF", "open_ended_esfstudy_esf1_seed1.json", m, m) for m, label in [
        ("bow", "BoW"), ("lda", "open-ended LDA"), ("local-lda", "Local-LDA"), ("generic", "Generic Rep."),
        ("hybrid", "Hybrid"), ("race", "RACE")]]
for key, _, file, method, _ in OE_ESF:
    declare_open_ended(f"oeesf.{key}", file, method)
figure("oeesf.gain.min", ["open_ended_esfstudy_esf1_seed1.json"] + [f"open_ended_{m}_seed1.json" for m, _ in METHODS],
       lambda: min(summary("open_ended_esfstudy_esf1_seed1.json", "gca", method=m)
                   - summary(f"open_ended_{m}_seed1.json", "gca") for m, _ in METHODS), "p0")
figure("oeesf.gain.max", ["open_ended_esfstudy_esf1_seed1.json"] + [f"open_ended_{m}_seed1.json" for m, _ in METHODS],
       lambda: max(summary("open_ended_esfstudy_esf1_seed1.json", "gca", method=m)
                   - summary(f"open_ended_{m}_seed1.json", "gca") for m, _ in METHODS), "p0")


def table_open_ended_esf():
    rows = ["| configuration " + OPEN_HEADER + " without ESF (section 4): ALC / GCA / APA |",
            "|---|---|---|---|---|---|---|---|"]
    for key, label, _, _, base in OE_ESF:
        without = " / ".join(f(f"oe.{base}.{k}") for k in ("alc", "gca", "apa")) if base else ""
        rows.append("| " + " | ".join([label] + open_ended_cells(f"oeesf.{key}", ".seconds.0") + [without]) + " |")
    return rows


# --- Section 10: the dictionary update, the bag-of-words shared half --------------------------

RULES = ["recluster", "bounded", "summary", "sequential"]
for rule in RULES:
    files = [f"open_ended_hybrid_dictupdate_{rule}_seed{s}.json" for s in range(1, 6)]
    for key in ("qci", "alc", "aic", "gca", "apa"):
        figure(f"dict.{rule}.{key}", files, lambda files=files, key=key: mean(r[key] for r in runs(files)),
               {"qci": "0.1", "alc": "0.2", "aic": "0.2"}.get(key, "0.3"))
    for s, file in enumerate(files, 1):
        figure(f"dict.{rule}.gca.s{s}", file, lambda file=file: mean(r["gca"] for r in result(file)["runs"]), "0.3")
    figure(f"dict.{rule}.short", files, lambda files=files: sum(1 for r in runs(files) if r["alc"] < 20), "i")
    figure(f"dict.{rule}.runs", files, lambda files=files: len(runs(files)), "i")
for rule in ("summary", "sequential"):
    figure(f"dict.{rule}.gca.diff", [f"open_ended_hybrid_dictupdate_{r}_seed{s}.json" for r in (rule, "recluster")
                                     for s in range(1, 6)],
           lambda rule=rule: value(f"dict.{rule}.gca") - value("dict.recluster.gca"), "+p1")
figure("dict.bounded.equal", [f"open_ended_hybrid_dictupdate_{r}_seed{s}.json" for r in ("bounded", "recluster")
                              for s in range(1, 6)],
       lambda: sum(1 for s in range(1, 6) if [x["curve_accuracy"] for x in result(
           f"open_ended_hybrid_dictupdate_bounded_seed{s}.json")["runs"]] == [x["curve_accuracy"] for x in result(
               f"open_ended_hybrid_dictupdate_recluster_seed{s}.json")["runs"]]), "i")


def table_dict_update():
    rows = ["| `dictionary_update` | QCI | ALC | AIC | GCA | APA | GCA at seeds 1 / 2 / 3 / 4 / 5 "
            "| runs stopped early |",
            "|---|---|---|---|---|---|---|---|"]
    for rule in RULES:
        label = "`bounded` (the default)" if rule == "bounded" else f"`{rule}`"
        cells = [f(f"dict.{rule}.{k}") for k in ("qci", "alc", "aic", "gca", "apa")]
        cells.append(" / ".join(f(f"dict.{rule}.gca.s{s}") for s in range(1, 6)))
        cells.append(f"{f(f'dict.{rule}.short')} of {f(f'dict.{rule}.runs')}")
        rows.append(f"| {label} | " + " | ".join(cells) + " |")
    return rows


BOWHALF = [f"crossval_instance_hybrid_bowhalf_seed{s}.json" for s in (1, 2, 3)]
for s, file in enumerate(BOWHALF, 1):
    figure(f"bowhalf.s{s}", file, lambda file=file: acc(file), "0.3")
figure("bowhalf.mean", BOWHALF, lambda: mean(acc(x) for x in BOWHALF), "0.3")

# --- Section 11: the fast preset --------------------------------------------------------------

FAST = "fast_preset/"
for preset in ("paper", "fast"):
    for split, seeds_ in (("instance", range(1, 6)), ("view", range(1, 4))):
        files = [f"{FAST}crossval_{split}_{preset}_seed{s}.json" for s in seeds_]
        for s, file in zip(seeds_, files):
            figure(f"fast.{preset}.{split}.s{s}", file, lambda file=file: acc(file), "0.4")
        figure(f"fast.{preset}.{split}.mean", files, lambda files=files: mean(acc(x) for x in files), "0.4")
        figure(f"fast.{preset}.{split}.seconds.min", files,
               lambda files=files: min(result(x)["seconds"] for x in files), "0.1")
        figure(f"fast.{preset}.{split}.seconds.max", files,
               lambda files=files: max(result(x)["seconds"] for x in files), "0.1")
    file = f"{FAST}open_ended_{preset}_seed1.json"
    declare_open_ended(f"fast.{preset}.oe", file)
for split in ("instance", "view"):
    figure(f"fast.{split}.diff", [f"{FAST}crossval_{split}_{p}_seed{s}.json" for p in ("paper", "fast")
                                  for s in range(1, 6 if split == "instance" else 4)],
           lambda split=split: value(f"fast.fast.{split}.mean") - value(f"fast.paper.{split}.mean"), "p2")
figure("fast.time.ratio", [f"{FAST}crossval_{sp}_{p}_seed{s}.json" for p in ("paper", "fast")
                           for sp, n in (("instance", 6), ("view", 4)) for s in range(1, n)],
       lambda: sum(result(f"{FAST}crossval_{sp}_fast_seed{s}.json")["seconds"]
                   for sp, n in (("instance", 6), ("view", 4)) for s in range(1, n))
       / sum(result(f"{FAST}crossval_{sp}_paper_seed{s}.json")["seconds"]
             for sp, n in (("instance", 6), ("view", 4)) for s in range(1, n)), "p0")


def table_fast():
    rows = ["| | objects held out, seeds 1-5 | mean | view level, seeds 1-3 | mean | 10 open-ended runs, seed 1: "
            "GCA / ALC / APA / QCI |", "|---|---|---|---|---|---|"]
    for preset in ("paper", "fast"):
        cells = [preset]
        for split, seeds_ in (("instance", range(1, 6)), ("view", range(1, 4))):
            cells += [" ".join(f(f"fast.{preset}.{split}.s{s}") for s in seeds_), f(f"fast.{preset}.{split}.mean")]
        cells.append(" / ".join(f(f"fast.{preset}.oe.{k}") for k in ("gca", "alc", "apa", "qci")))
        rows.append("| " + " | ".join(cells) + " |")
    cells = ["seconds (warm features), paper / fast"]
    for split in ("instance", "view"):
        cells += [" / ".join(f"{f(f'fast.{p}.{split}.seconds.min')}-{f(f'fast.{p}.{split}.seconds.max')}"
                             for p in ("paper", "fast")), ""]
    cells.append(" / ".join(f(f"fast.{p}.oe.seconds") for p in ("paper", "fast")))
    rows.append("| " + " | ".join(cells) + " |")
    return rows


# --- The README's table -----------------------------------------------------------------------

README_COLUMNS = ["race", "bow", "lda", "local-lda", "generic", "hybrid", "hybrid-soft3"]


def table_readme_glance():
    rows = ["| | RACE | BoW | LDA | Local-LDA | Generic | Hybrid (paper) | Hybrid, soft votes |",
            "|---|---|---|---|---|---|---|---|"]
    for label, prefix in [("10-fold, view-level (the paper's protocol), seed 1", "cv.view.{}.s1"),
                          ("5-fold, objects held out, seed 1", "cv.instance.{}.s1"),
                          ("5-fold, objects held out, + colour (w 0.1), seed 1", "colour.{}")]:
        cells = []
        for key in README_COLUMNS:
            name = prefix.format(key)
            cells.append(fmt(value(name), ".3"))
        rows.append(f"| {label} | " + " | ".join(cells) + " |")
    return rows


TABLES = {"cv_shape": table_cv_shape, "cv_seeds": table_cv_seeds, "local_lda": table_local_lda,
          "colour": table_colour, "open_ended": table_open_ended, "scenes": table_scenes,
          "scene_groups": table_scene_groups,
          "sweep_values": table_sweep_values, "sweep_features": table_sweep_features,
          "esf_seeds": table_esf_seeds, "esf_methods": table_esf_methods,
          "esf_preset": lambda: table_esf_seeds(keys=PRESET_ROWS), "esf_pcl": table_esf_pcl,
          "nested_weights": lambda: table_nested("weights"), "nested_size": lambda: table_nested("size"),
          "errors": table_errors, "open_ended_esf": table_open_ended_esf, "dict_update": table_dict_update,
          "fast": table_fast, "readme_glance": table_readme_glance, "table3": table_table3}

# Texts (not numbers) that sit in the prose: the sweep's best and worst configurations.
TEXTS = {"sweep.best.config": lambda: sweep_config_text(True), "sweep.worst.config": lambda: sweep_config_text(False)}
for category in sorted(CANS):
    TEXTS[f"cues.colours.{category}"] = lambda category=category: ", ".join(x[3] for x in cues()[category])

# ---------------------------------------------------------------------------------------------
# Checking and writing the documents.

# A sign belongs to the figure unless it follows a word or a marker (then it is a range's dash: 0.10-0.13).
INLINE = re.compile(r"(?P<value>(?:(?<![\w>])[-+])?(?:\d[\d,]*(?:\.\d+)?|\.\d+)|\?)<!--f:(?P<name>[^>]+?)-->")
TEXT = re.compile(r"<!--t:(?P<name>[^>]+?)-->(?P<end>[^<]*?)<!--/t-->")
BLOCK = re.compile(r"(<!-- figures:(?P<name>[\w.-]+) -->\n)(?P<body>.*?)(<!-- /figures -->)", re.S)


def process(path, write):
    """The problems of one document (one line each); with `write`, the document regenerated."""
    current = path.read_text()
    original, problems = current, []

    def where(match):
        return f"{path.name}:{current.count(chr(10), 0, match.start()) + 1}"

    def block(match):
        name = match["name"]
        if name not in TABLES:
            problems.append(f"{where(match)}: unknown table {name}")
            return match.group(0)
        expected = "\n".join(TABLES[name]()) + "\n"
        old, new = match["body"].splitlines(), expected.splitlines()
        first = current.count("\n", 0, match.start("body")) + 1
        for k in range(max(len(old), len(new))):
            a = old[k] if k < len(old) else "(no line)"
            b = new[k] if k < len(new) else "(no line)"
            if a != b:
                problems.append(f"{path.name}:{first + k}: table {name}: the text has\n    {a}\n  the files give\n"
                                f"    {b}")
        return match.group(1) + expected + match.group(4)

    def inline(match):
        name = match["name"]
        try:
            files = declared(name)[0]
        except KeyError:
            problems.append(f"{where(match)}: unknown figure {name}")
            return match.group(0)
        expected = text(name)
        if match["value"] != expected:
            shown = ", ".join(files[:2]) + (f" and {len(files) - 2} more" if len(files) > 2 else "")
            problems.append(f"{where(match)}: {name}: the text has {match['value']}, {shown} give {expected}")
        return expected + f"<!--f:{name}-->"

    def textual(match):
        name = match["name"]
        if name not in TEXTS:
            problems.append(f"{where(match)}: unknown text {name}")
            return match.group(0)
        expected = TEXTS[name]()
        if " ".join(match["end"].split()) == expected:  # the same words, wrapped
            return match.group(0)
        problems.append(f"{where(match)}: {name}: the text has {match['end']!r}, the files give {expected!r}")
        return f"<!--t:{name}-->{expected}<!--/t-->"

    for pattern, replace in ((BLOCK, block), (INLINE, inline), (TEXT, textual)):
        current = pattern.sub(replace, current)
    if write and current != original:
        path.write_text(current)
    return problems


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="regenerate the marked figures in the documents")
    parser.add_argument("--list", action="store_true", help="print every declared figure and its files")
    args = parser.parse_args()
    if args.list:
        for name, (files, _, rounding) in FIGURES.items():
            print(f"{name}\t{text(name)}\t{' '.join(files)}")
        return 0
    problems = []
    for path in DOCS:
        problems += process(path, args.write)
    if args.write:
        print(f"check_results.py: wrote {', '.join(p.name for p in DOCS)}"
              + (f"; {len(problems)} figures changed or unknown" if problems else "; nothing changed"))
        for p in problems:
            print(p)
        return 1 if any("unknown" in p for p in problems) else 0
    for p in problems:
        print(p)
    if problems:
        print(f"check_results.py: {len(problems)} figures differ from experiments/results "
              "(python3 experiments/check_results.py --write rewrites them)")
        return 1
    print(f"check_results.py: every marked figure of {', '.join(p.name for p in DOCS)} matches experiments/results")
    return 0


if __name__ == "__main__":
    sys.exit(main())
