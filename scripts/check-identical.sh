#!/usr/bin/env bash
# Proves a refactoring kept behaviour: runs `rasor-cli segment -a ALG` with every algorithm's
# defaults on every mOSD learn scan and compares the md5 sums of the outputs (and the
# `rasor-cli algorithms` listing) with a reference folder made by the unchanged code.
#
#   scripts/check-identical.sh --write REF_DIR   # with the old build: write the reference
#   scripts/check-identical.sh REF_DIR           # with the new build: compare (exit 1 on a difference)
#
# Environment: BUILD_DIR (default build), RASOR_DATA (default ../shared/data),
# ALGS (default: the algorithms the reference lists, else euclidean cbs lccp sci spc),
# SCANS (default 0..44), JOBS (parallel runs, default 2).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
write=0
if [[ ${1:-} == --write ]]; then write=1; shift; fi
ref=${1:?usage: check-identical.sh [--write] REF_DIR}
cli=${BUILD_DIR:-$here/build}/app/rasor-cli
data=${RASOR_DATA:-$here/../shared/data}
scans=${SCANS:-$(seq 0 44)}
if [[ -z ${ALGS:-} && -f $ref/algorithms.txt && $write == 0 ]]; then ALGS=$(cat "$ref/algorithms.txt"); fi
algs=${ALGS:-euclidean cbs lccp sci spc}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
run_one() { "$cli" segment -a "$1" -i "$data/mosd/learn/learn$2.pcd" -o "$out/$1-learn$2.pcd" >/dev/null; }
export -f run_one
export cli data out
for a in $algs; do
  for s in $scans; do echo "$a $s"; done
done | xargs -P "${JOBS:-2}" -n 2 bash -c 'run_one "$@"' _
(cd "$out" && md5sum -- *.pcd | sort -k2) >"$out/md5.txt"
"$cli" algorithms >"$out/algorithms.json"
if [[ $write == 1 ]]; then
  mkdir -p "$ref"
  cp "$out/md5.txt" "$out/algorithms.json" "$ref/"
  echo "$algs" >"$ref/algorithms.txt"
  echo "wrote $(wc -l <"$ref/md5.txt") reference sums to $ref"
  exit 0
fi
compared=$(wc -l <"$out/md5.txt")
if diff -u "$ref/md5.txt" "$out/md5.txt"; then
  echo "identical: $compared segment outputs ($algs x $(echo $scans | wc -w) scans)"
else
  echo "DIFFERENT segment outputs (see above)"
  exit 1
fi
if ! diff -u "$ref/algorithms.json" "$out/algorithms.json" >"$out/algorithms.diff"; then
  echo "algorithms listing differs:"
  cat "$out/algorithms.diff"
fi
