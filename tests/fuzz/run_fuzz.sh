#!/usr/bin/env bash
# run_fuzz.sh — runs one libFuzzer target for a bounded time on its seed corpus; fails on any crash, hang
# (> 10 s on one input), leak, sanitizer report, broken invariant or RSS above 2 GB.
# $1 fuzzer binary, $2 kind (gltf|image|draco|meshopt), $3 the source tree, $4 output folder, $5 seconds (default 60).
# Seeds: tests/fuzz/corpus_KIND (committed, small, where there is one), what make_corpus.py --fuzz-seeds makes
# from its own generators and tests/data/bad + hard, and the compressed streams codec_seeds.py cuts from
# tests/data/gltf. KIND.dict is the dictionary where there is one. New inputs go to OUT/corpus (kept between runs in the build
# folder); a failing input is saved as OUT/crash-*, OUT/timeout-*, OUT/leak-* or OUT/oom-*.
set -uo pipefail
FUZZER=$1 KIND=$2 ROOT=$3 OUT=$4 SECONDS_=${5:-60}
HERE=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$OUT/corpus" "$OUT/tmp"
rm -f "$OUT"/crash-* "$OUT"/timeout-* "$OUT"/leak-* "$OUT"/oom-* "$OUT"/slow-unit-*
python3 "$HERE/../robustness/make_corpus.py" --fuzz-seeds --root "$ROOT" "$OUT/generated" >/dev/null || exit 1
python3 "$HERE/codec_seeds.py" "$ROOT" "$OUT/generated" || exit 1
mkdir -p "$OUT/generated/$KIND"
seed_dirs=("$OUT/generated/$KIND") dict=()
[ -d "$HERE/corpus_$KIND" ] && seed_dirs+=("$HERE/corpus_$KIND")
[ -f "$HERE/$KIND.dict" ] && dict=(-dict="$HERE/$KIND.dict")
export TMPDIR="$OUT/tmp"
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=0:allocator_may_return_null=0${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export LSAN_OPTIONS="suppressions=$HERE/../asan/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
start=$(date +%s)
"$FUZZER" -max_total_time="$SECONDS_" -timeout=10 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
  "${dict[@]}" -artifact_prefix="$OUT/" "$OUT/corpus" "${seed_dirs[@]}" \
  >"$OUT/fuzz.log" 2>&1
rc=$?
secs=$(( $(date +%s) - start ))
stats=$(grep -E '^stat::(number_of_executed_units|peak_rss_mb|new_units_added)' "$OUT/fuzz.log" | sed 's/stat:://' | tr '\n' ' ')
cov=$(grep -oE 'cov: [0-9]+ ft: [0-9]+' "$OUT/fuzz.log" | tail -1)
seeds=$(find "${seed_dirs[@]}" -type f | wc -l)
echo "fuzz_$KIND: ${secs} s, $seeds seeds, $cov, $stats" | tee "$OUT/summary.txt"
artifacts=$(ls "$OUT" | grep -E '^(crash|timeout|leak|oom|slow-unit)-' || true)
if [ $rc -ne 0 ] || [ -n "$artifacts" ]; then
  echo "FAIL: fuzz_$KIND exit $rc; artifacts: ${artifacts:-none}" >&2
  grep -m1 -B2 -A30 -E '^==[0-9]+==ERROR|runtime error|invariant broken|ERROR: libFuzzer' "$OUT/fuzz.log" >&2
  exit 1
fi
echo "all passed"
