#!/usr/bin/env bash
# The random-clutter domain (scenes/make_clutter.py): writes N scene descriptions, renders one
# virtual-Kinect scan of each, segments every scan with each algorithm's defaults and prints
# UOIS overlap F / %75 / precision / recall per algorithm (rasor-cli evaluate). Nothing in RASOR
# is fitted on these scenes; a third domain beside mOSD learn and the scene library.
# usage: scripts/clutter-eval.sh CLI OUT [N=60] [ALGORITHMS="grouping auto lccp cbs sci spc"]
set -euo pipefail
cli=$1 out=$2 n=${3:-60}
algorithms=${4:-"grouping auto lccp cbs sci spc"}
here=$(cd "$(dirname "$0")/.." && pwd)
rm -rf "$out"
mkdir -p "$out/desc" "$out/scans"
python3 "$here/scenes/make_clutter.py" "$out/desc" "$n"
for d in "$out"/desc/*.json; do
  name=$(basename "$d" .json)
  "$cli" synth "$d" -o "$out/render/$name" -n 1 >/dev/null
  mv "$out/render/$name/scan_000.pcd" "$out/scans/$name.pcd"
done
rm -rf "$out/render"
jobs=$(nproc)
for a in $algorithms; do
  mkdir -p "$out/pred/$a"
  ls "$out"/scans/*.pcd | xargs -P "$jobs" -I{} sh -c '"$0" segment -a "$1" -i "$2" -o "$3/$(basename "$2")" >/dev/null' \
    "$cli" "$a" {} "$out/pred/$a"
  "$cli" evaluate --gt "$out/scans" --pred "$out/pred/$a" --json > "$out/$a.json"
  python3 -c 'import json,sys; m=json.load(open(sys.argv[1]))["mean"]; print("%-10s F %.3f  %%75 %.3f  precision %.3f  recall %.3f" % (sys.argv[2], m["overlap_f"], m["percent75"], m["overlap_precision"], m["overlap_recall"]))' "$out/$a.json" "$a"
done
