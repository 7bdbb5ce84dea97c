#!/usr/bin/env bash
# compare_test.sh — `diffenv compare` as a golden-image test: figures, --min-psnr / --max-rmse verdicts and exit
# codes (0 ok, 1 FAIL, 2 bad input), the --diff heat map (README, "Golden images in CI").
source "$(dirname "$0")/lib.sh"
R=(--size 96x64)
expect_ok noisy "$DIFFENV" render "${R[@]}" --roughness 0.4 --samples 2 -o "$OUT/noisy.png"
expect_ok clean "$DIFFENV" render "${R[@]}" --roughness 0.4 --samples 64 --frames 4 -o "$OUT/clean.png"
p=$(psnr "$OUT/noisy.png" "$OUT/clean.png")
[ -n "$p" ] && pass "psnr $p dB" || fail "no psnr printed"

verdict() {  # NAME WANT_RC WANT_PREFIX ARGS...
  local name=$1 want=$2 prefix=$3; shift 3
  run_capture "$name" "$DIFFENV" compare "$OUT/noisy.png" "$OUT/clean.png" "$@"
  local lines; lines=$(grep -c '' "$OUT/$name.out")
  if [ $RC -ne "$want" ]; then fail "$name: exit $RC (want $want): $(cat "$OUT/$name.out" "$OUT/$name.err" | head -3)"
  elif [ "$lines" -ne 1 ] || ! grep -q "^$prefix" "$OUT/$name.out"; then fail "$name: want one line starting '$prefix': $(head -3 "$OUT/$name.out")"
  else pass "$name: exit $RC: $(cat "$OUT/$name.out")"; fi
}
low=$(awk -v p="$p" 'BEGIN { printf "%.2f", p - 3 }') high=$(awk -v p="$p" 'BEGIN { printf "%.2f", p + 3 }')
verdict min_psnr_met 0 "ok: " --min-psnr "$low"
verdict min_psnr_missed 1 "FAIL: .*psnr=.* is below --min-psnr $high" --min-psnr "$high"
verdict max_rmse_missed 1 "FAIL: .*rmse=.* is above --max-rmse 1e-06" --max-rmse 1e-6
verdict both_met 0 "ok: .*(>= 1).*(<= 10)" --min-psnr 1 --max-rmse 10
grep -q 'FAIL: .*noisy.png vs .*clean.png' "$OUT/min_psnr_missed.out" && pass "FAIL line names both files" || fail "FAIL line lacks the files"

expect_ok diff "$DIFFENV" compare "$OUT/noisy.png" "$OUT/clean.png" --diff "$OUT/diff.png"
size=$(oiiotool --info "$OUT/diff.png" 2>/dev/null | grep -o '[0-9]* x *[0-9]*' | head -1 | tr -d ' ')
w=${size%x*} h=${size#*x}
[ -n "$w" ] && [ "$w" -ge 96 ] && [ "$h" -gt 64 ] && pass "diff map ${size}: the image plus its colour bar" || fail "diff map size '$size'"
expect_ok diff_scaled "$DIFFENV" compare "$OUT/noisy.png" "$OUT/clean.png" --diff "$OUT/diff2.png" --diff-scale 1
cmp -s "$OUT/diff.png" "$OUT/diff2.png" && fail "--diff-scale changed nothing" || pass "--diff-scale changes the map"

expect_input_error bad_threshold "$DIFFENV" compare "$OUT/noisy.png" "$OUT/clean.png" --min-psnr -1
expect_input_error bad_rmse "$DIFFENV" compare "$OUT/noisy.png" "$OUT/clean.png" --max-rmse abc
expect_input_error bad_diff_folder "$DIFFENV" compare "$OUT/noisy.png" "$OUT/clean.png" --diff "$OUT/none/d.png"
expect_ok small "$DIFFENV" render --size 48x64 -o "$OUT/small.png"
expect_input_error size_mismatch "$DIFFENV" compare "$OUT/noisy.png" "$OUT/small.png" --min-psnr 10
expect_input_error missing "$DIFFENV" compare "$OUT/noisy.png" "$OUT/missing.png" --min-psnr 10
finish
