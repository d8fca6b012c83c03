#!/usr/bin/env bash
# The paper's scene demonstration (Kasaei IROS 2019, section V-C) on real Kinect scenes:
# the system starts knowing nothing (every object is unknown); a person teaches categories
# with the objects segmented in one scene (mOSD learn33); the objects of scenes seen from
# other viewpoints and arrangements are then recognized, printed and drawn.
#
#   experiments/scene_demo.sh [--out DIR] [--oe3d PATH] [--data DIR]
#
# Outputs (memory, segmented objects, PNGs, JSON) go to DIR, by default
# ${XDG_CACHE_HOME:-~/.cache}/oe3d/scene-demo.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
out="${XDG_CACHE_HOME:-$HOME/.cache}/oe3d/scene-demo"
oe3d="${OE3D:-}"
data="${OE3D_DATA_DIR:-$here/../../shared/data}"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --oe3d) oe3d="$2"; shift 2 ;;
    --data) data="$2"; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    *) echo "scene_demo.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
if [[ -z "$oe3d" ]]; then
  for candidate in "$here"/../build/apps/oe3d/oe3d "$(command -v oe3d || true)"; do
    if [[ -x "$candidate" ]]; then oe3d="$candidate"; break; fi
  done
fi
[[ -x "$oe3d" ]] || { echo "scene_demo.sh: no oe3d program (use --oe3d PATH)" >&2; exit 1; }
scenes="$data/mosd_learn"
[[ -d "$scenes" ]] || { echo "scene_demo.sh: no data in $scenes (use --data DIR)" >&2; exit 1; }

mkdir -p "$out"
memory="$out/demo.oe3d"
rm -f "$memory"
echo "== outputs in $out"

echo "== 1. the teaching scene, segmented (learn33)"
# The teaching indices below are those of the default (convex) segmenter on learn33: 0 the
# cookie tin, 1 the pot, 2 and 5 the bowl's inside and outside, 3 and 7 the right mug's outside
# and inside, 4 and 6 the front mug's; 8 (379 points under the pot's rim) is not taught.
"$oe3d" scene segment "$scenes/learn33.pcd" --out "$out/learn33-objects" \
  --image "$out/learn33-segmented.png"

echo "== 2. teaching: a new, empty memory (the race method: no shared dictionary to learn),"
echo "      taught from the objects of learn33, by index and by image position (130x270: 5)"
"$oe3d" scene teach "$memory" "$scenes/learn33.pcd" --create --method race \
  --labels "0=cookie-tin,1=pot,2=bowl,130x270=bowl,3=mug,7=mug,4=mug,6=mug" \
  --image "$out/learn33-taught.png"

echo "== 3. recognition in other scenes"
for name in learn38 learn44 learn31 learn0; do
  [[ -f "$scenes/$name.pcd" ]] || continue
  echo "-- $name"
  "$oe3d" scene recognize "$memory" "$scenes/$name.pcd" --unknown-threshold 3 \
    --image "$out/$name-recognized.png"
  "$oe3d" scene recognize "$memory" "$scenes/$name.pcd" --unknown-threshold 3 --json \
    > "$out/$name-recognized.json"
done
for fixture in "$data/fixtures/scenes/mosd_test43.pcd" \
               "$data/fixtures/scenes/milk_cartoon_all_small_clorox.pcd"; do
  [[ -f "$fixture" ]] || continue
  name="$(basename "$fixture" .pcd)"
  echo "-- $name"
  "$oe3d" scene recognize "$memory" "$fixture" --unknown-threshold 3 \
    --image "$out/$name-recognized.png"
done
echo "== pictures: $out/*.png"
