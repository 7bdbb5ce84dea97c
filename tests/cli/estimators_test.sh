#!/usr/bin/env bash
# estimators_test.sh — every estimator converges to the CPU ground truth as samples grow; the unbiased
# ones (and the progressive filtered one) reach 40 dB; the prefiltered pyramid stays within its stated error.
source "$(dirname "$0")/lib.sh"
TIME_LIMIT=600
S=128x128
declare -A P64  # each method's PSNR at 64 spp, for the stratified/paper comparison (no second compare)

expect_ok reference "$DIFFENV" reference --size $S -o "$OUT/ref.exr"

for m in paper stratified filtered; do
  prev=0
  for spp in 1 4 16 64; do
    "$DIFFENV" render --size $S --method $m --samples $spp -o "$OUT/$m$spp.exr" 2>>"$OUT/$m.err" || fail "$m $spp spp: render failed"
    p=$(psnr "$OUT/$m$spp.exr" "$OUT/ref.exr")
    echo "$m $spp spp: $p dB"
    at_least "$p" "$prev" || fail "$m: $spp spp ($p dB) is not better than fewer samples ($prev dB)"
    prev=$p
    P64[$m]=$p
  done
  # Accumulation: 64 spp x 32 frames.
  "$DIFFENV" render --size $S --method $m --samples 64 --frames 32 -o "$OUT/${m}_acc.exr" 2>>"$OUT/$m.err"
  p=$(psnr "$OUT/${m}_acc.exr" "$OUT/ref.exr")
  at_least "$p" 40 && pass "$m accumulated 2048 spp: $p dB >= 40" || fail "$m accumulated 2048 spp: $p dB < 40"
done

# Stratified beats independent sampling at equal samples (error falls faster than 1/sqrt(N)).
ps=${P64[stratified]}; pp=${P64[paper]}
at_least "$ps" "$pp" && pass "stratified ($ps dB) >= paper ($pp dB) at 64 spp" || fail "stratified ($ps dB) < paper ($pp dB) at 64 spp"

# Prefiltered: one frame, stated error 45 dB on the default scene (docs/performance.md); the running mean
# that follows (the pyramid plus an unbiased estimate of its error) is never worse than that frame.
expect_ok prefiltered "$DIFFENV" render --size $S --method prefiltered -o "$OUT/prefiltered.exr"
p=$(psnr "$OUT/prefiltered.exr" "$OUT/ref.exr")
at_least "$p" 45 && pass "prefiltered: $p dB >= 45" || fail "prefiltered: $p dB < 45"
for k in 4 32; do
  expect_ok "prefiltered_$k" "$DIFFENV" render --size $S --method prefiltered --frames $k -o "$OUT/prefiltered$k.exr"
  pk=$(psnr "$OUT/prefiltered$k.exr" "$OUT/ref.exr")
  at_least "$pk" "$(awk -v p="$p" 'BEGIN { print p - 0.05 }')" && pass "prefiltered, $k frames: $pk dB, not worse than 1 frame ($p dB)" ||
    fail "prefiltered, $k frames: $pk dB, worse than 1 frame ($p dB)"
done
finish
