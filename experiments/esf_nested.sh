#!/usr/bin/env bash
# Nested selection of the recommended configuration (issue 12): BoW with the ESF channel at
# weight E, the HSV 8x4x4 colour channel at weight C and the size channel at weight S, (E, C, S)
# over a grid, chosen on folds of the training part only.
#
# Outer: restaurant20, whole objects held out, 5 folds, --seed S (the folds of
# experiments/esf_study.sh). For each outer fold f the training part (the other 4 objects of
# every category, linked into a dataset folder of its own under $WORK with its instances.tsv)
# is cross-validated again with objects held out (4 folds, --seed S) at every grid point; the
# point with the best inner mean accuracy (ties: the smaller weights) is the one fold f is
# tested with. The nested estimate is the mean over f of the outer accuracy of fold f with its
# choice. experiments/esf_nested.py prints it, each fold's choice, and every point's outer mean.
#
#   experiments/esf_nested.sh [SEED]      (default 1)
# Environment: OE3D_BIN, OE3D_DATA_DIR, OUT (default experiments/results/esf_nested), WORK
# (default a temporary folder), THREADS (2), GRID (default "1:0.1 1:0.2 1:0.4 0.5:0.2 2:0.2",
# E:C pairs or E:C:S triples; a pair is S = 0 and its files have no _size part), FOLDS (the outer
# folds to run the inner selection of, default "0 1 2 3 4"), BASE (options of every run, e.g.
# "--esf-samples 5000"; use another OUT for another BASE).
set -euo pipefail
cd "$(dirname "$0")/.."
data="${OE3D_DATA_DIR:-$(cd .. && pwd)/shared/data}"
oe3d="${OE3D_BIN:-build/apps/oe3d/oe3d}"
seed="${1:-1}"
out="${OUT:-experiments/results/esf_nested}"
threads="${THREADS:-2}"
work="${WORK:-$(mktemp -d)}"
grid="${GRID:-1:0.1 1:0.2 1:0.4 0.5:0.2 2:0.2}"
r20="$data/restaurant20"
mkdir -p "$out" "$work"

run() {  # FILE ARGS...: one crossval of bow, kept when FILE exists
  local file="$1"
  shift
  if [ -e "$file" ]; then return; fi
  echo "+ oe3d evaluate crossval $* --method bow"
  local start
  start=$(date +%s)
  nice -n 10 "$oe3d" evaluate crossval "$@" --threads "$threads" --method bow --out "$file" \
    >/dev/null
  echo "  $(($(date +%s) - start)) s -> $file"
}

options() {  # E C [S] -> the options of a grid point
  echo "--esf-weight $1 --colour-weight $2 --colour-space hsv --colour-bins 8x4x4" \
    "${3:+--size-weight $3} ${BASE:-}"
}

# A grid point E:C[:S] -> "E C [S]" and its file name part.
split_point() { echo "${1//:/ }"; }
point_name() {
  local e c s
  read -r e c s <<<"$(split_point "$1")"
  echo "esf${e}_colour${c}${s:+_size$s}"
}

# Outer runs: every grid point on the outer folds.
for point in $grid; do
  # shellcheck disable=SC2046
  run "$out/outer_seed${seed}_$(point_name "$point").json" "$r20" --split instance --folds 5 \
    --seed "$seed" $(options $(split_point "$point"))
done

# The training part of each outer fold as a dataset folder of links (nothing is written beside
# the data), from the outer folds that the outer files record (fold_of_view).
first=$(find "$out" -name "outer_seed${seed}_*.json" | sort | head -1)
python3 - "$first" "$r20" "$work" "$seed" <<'PY'
import json, os, re, sys
first, r20, work, seed = sys.argv[1:]
result = json.load(open(first))["results"][0]
folds = result["fold_of_view"]
instance = dict(line.split("\t") for line in
                open(os.path.join(r20, "instances.tsv")).read().splitlines()[1:])
# The views in io::LoadDataset's order: category folders by name, views in natural order of
# their file names (bowl_2 before bowl_10).
def natural(name):
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", name)]
paths = [f"{c}/{v}" for c in sorted(d for d in os.listdir(r20) if os.path.isdir(os.path.join(r20, d)))
         for v in sorted(os.listdir(os.path.join(r20, c)), key=natural)]
assert len(paths) == len(folds), (len(paths), len(folds))
fold_of_instance = {}
for path, fold in zip(paths, folds):  # every physical object in one fold, else the order is wrong
    assert fold_of_instance.setdefault(instance[path], fold) == fold, path
for f in range(result["protocol"]["folds"]):
    root = os.path.join(work, f"seed{seed}_train{f}")
    if os.path.exists(root):
        continue
    rows = []
    for path, fold in zip(paths, folds):
        if fold != f:
            os.makedirs(os.path.join(root, os.path.dirname(path)), exist_ok=True)
            os.symlink(os.path.join(r20, path), os.path.join(root, path))
            rows.append(f"{path}\t{instance[path]}")
    with open(os.path.join(root, "instances.tsv"), "w") as tsv:
        tsv.write("view\tinstance\n" + "\n".join(rows) + "\n")
PY

# Inner runs: every grid point on 4 object-held-out folds of each training part.
for f in ${FOLDS:-0 1 2 3 4}; do
  for point in $grid; do
    # shellcheck disable=SC2046
    run "$out/inner_seed${seed}_fold${f}_$(point_name "$point").json" \
      "$work/seed${seed}_train$f" --split instance --folds 4 --seed "$seed" \
      $(options $(split_point "$point"))
  done
done
python3 experiments/esf_nested.py "$out" "$seed"
