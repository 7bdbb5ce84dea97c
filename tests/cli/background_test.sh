#!/usr/bin/env bash
# background_test.sh — --background-roughness T: the background is the paper's kernel at T about the view ray,
# through the model's estimator, and equals the CPU reference's background at T; 0 is the sharp background.
source "$(dirname "$0")/lib.sh"
TIME_LIMIT=300
S=64x48
T=0.4

# The built-in environment is smooth; the sphere is far (small), so most pixels are the background.
CAM="--camera 30,10,6"
expect_ok ref_blur "$DIFFENV" reference --size $S $CAM --background-roughness $T --threads 2 -o "$OUT/ref.exr"
expect_ok ref_sharp "$DIFFENV" reference --size $S $CAM -o "$OUT/ref0.exr"
expect_ok pre_blur "$DIFFENV" render --size $S $CAM --background-roughness $T --method prefiltered -o "$OUT/pre.exr"
expect_ok sharp "$DIFFENV" render --size $S $CAM --method prefiltered -o "$OUT/sharp.exr"
expect_ok zero "$DIFFENV" render --size $S $CAM --background-roughness 0 --method prefiltered -o "$OUT/zero.exr"

# Blurred differs from sharp, on the GPU and in the reference alike.
p=$(psnr "$OUT/pre.exr" "$OUT/sharp.exr")
below "$p" 35 && pass "blurred background differs from the sharp one: $p dB" || fail "blurred vs sharp: $p dB (want < 35)"
p=$(psnr "$OUT/ref.exr" "$OUT/ref0.exr")
below "$p" 35 && pass "reference: blurred differs from sharp: $p dB" || fail "reference blurred vs sharp: $p dB"
# 0 is the sharp background, bit for bit.
r=$("$DIFFENV" compare "$OUT/zero.exr" "$OUT/sharp.exr")
[ "$r" = "rmse=0 psnr=inf" ] && pass "--background-roughness 0 is the sharp background" || fail "T = 0 vs sharp: $r"
# Prefiltered: one lookup pair per pixel in the pyramid, which holds T's level: >= 45 dB against the reference.
p=$(psnr "$OUT/pre.exr" "$OUT/ref.exr")
at_least "$p" 45 && pass "prefiltered blurred background = reference: $p dB >= 45" || fail "prefiltered vs reference: $p dB < 45"
# The sharp GPU image against the blurred reference is far off: the comparison can tell them apart.
p0=$(psnr "$OUT/sharp.exr" "$OUT/ref.exr")
below "$p0" 35 && pass "sharp vs blurred reference: $p0 dB" || fail "sharp vs blurred reference: $p0 dB (want < 35)"
# The Monte Carlo estimators converge to it too (the same kernel, the same samples as the model's pixels).
for m in stratified prefiltered; do
  expect_ok "mc_$m" "$DIFFENV" render --size $S $CAM --background-roughness $T --method $m --samples 64 --frames 16 \
    -o "$OUT/$m.exr"
  p=$(psnr "$OUT/$m.exr" "$OUT/ref.exr")
  at_least "$p" 45 && pass "$m, 1024 samples/pixel: $p dB >= 45" || fail "$m vs reference: $p dB < 45"
done

# Bad values: one line, exit 2.
for v in -0.1 1.5 nan soft; do
  expect_input_error "bad_$v" "$DIFFENV" render --size 8x8 --background-roughness "$v" -o "$OUT/x.png"
done
finish
