#!/usr/bin/env bash
# Runs every libFuzzer harness of a `make fuzz` build for FUZZ_SECONDS each and prints one
# summary line per harness (executions, coverage, findings). Usage:
#   tests/fuzz/run.sh BUILD_DIR SECONDS NAME...
# Working corpora live in BUILD_DIR/fuzz/<name>, seeded from tests/fuzz/corpus/<name> (kept
# inputs), the malformed-file corpus of tests/robustness/make_corpus.py and the repository's
# real files. Crash inputs land in BUILD_DIR/fuzz/<name>/artifacts; copy each one you fixed into
# tests/fuzz/corpus/<name>/ so the ctest replay keeps it fixed.
set -uo pipefail
build=$1; seconds=$2; shift 2
src=$(cd "$(dirname "$0")/../.." && pwd)
work=$(cd "$build" && pwd)/fuzz
mkdir -p "$work"
if [ ! -f "$work/seeds/cases.json" ]; then
  python3 "$src/tests/robustness/make_corpus.py" "$work/seeds" --cli "$src/build/app/rasor-cli" >/dev/null 2>&1 || \
    echo "fuzz: no malformed-file corpus (needs build/app/rasor-cli); seeding from the repository only"
fi
seeds_for() {
  case $1 in
    pcd) echo "$work/seeds/pcd" ;;
    ply) echo "$work/seeds/ply" ;;
    params) echo "$work/seeds/params $src/resources/parameter-sets" ;;
    sweep) echo "$work/seeds/sweep $src/resources/sweeps" ;;
    scene_description) echo "$work/seeds/description $(ls -d "$src"/scenes/* | tr '\n' ' ') $src/resources/objects" ;;
    annotation) find "$work/seeds/scenejson" -name scene.json 2>/dev/null | head -40 | xargs -r -n1 dirname | tr '\n' ' ' ;;
    model) echo "$work/seeds/model" ;;
    selector) echo "$work/seeds/selector" ;;
  esac
}
summary="$work/summary.txt"
: > "$summary"
status=0
for name in "$@"; do
  bin="$build/tests/fuzz_$name"
  [ -x "$bin" ] || { echo "fuzz: $bin missing"; status=1; continue; }
  corpus="$work/$name/corpus"; art="$work/$name/artifacts/"
  mkdir -p "$corpus" "$art"
  # Only small regular files seed a run (the annotation harness reads scene.json files).
  dirs="$corpus $src/tests/fuzz/corpus/$name"
  for d in $(seeds_for "$name"); do
    [ -d "$d" ] || continue
    tmp="$work/$name/seed-$(basename "$d")-$RANDOM"
    mkdir -p "$tmp"
    find "$d" -maxdepth 1 -type f -size -256k -exec cp {} "$tmp/" \; 2>/dev/null
    dirs="$dirs $tmp"
  done
  log="$work/$name/log.txt"
  TMPDIR="$work/$name" ASAN_OPTIONS=detect_leaks=0:allocator_may_return_null=1 UBSAN_OPTIONS=print_stacktrace=1 \
    "$bin" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -max_len=65536 -print_final_stats=1 \
    -artifact_prefix="$art" $dirs >"$log" 2>&1
  rc=$?
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*')
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*')
  finds=$(find "$art" -type f | wc -l)
  line="$name: ${execs:-0} executions in ${seconds} s, cov ${cov:-?}, ft ${ft:-?}, corpus $(ls "$corpus" | wc -l), findings $finds (exit $rc)"
  echo "$line" | tee -a "$summary"
  [ "$rc" -eq 0 ] && [ "$finds" -eq 0 ] || status=1
done
echo "fuzz: summary in $summary"
exit $status
