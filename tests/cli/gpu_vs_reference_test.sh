#!/usr/bin/env bash
# gpu_vs_reference_test.sh — the GPU estimate converges to the CPU ground truth; t = 0 is the mirror lookup.
# Every command must succeed and every PSNR must be a number (lib.sh: at_least / below are false otherwise).
# 128x128 (was 256x256 until 2026-12-23: a quarter of the CPU): the error is per pixel, so the PSNRs do not
# depend on the size: 56.46 -> 56.58 dB (default, 16384 spp), 26.69 -> 26.61 (16 spp), 90.32 -> 90.51 (mirror).
source "$(dirname "$0")/lib.sh"
TIME_LIMIT=600
S=128x128

# Default scene (sphere, built-in environment, its material's roughness 0.25).
expect_ok ref_default "$DIFFENV" reference --size $S -o "$OUT/ref.exr"
expect_ok gpu_default "$DIFFENV" render --size $S --samples 256 --frames 64 -o "$OUT/gpu.exr"
p=$(psnr "$OUT/gpu.exr" "$OUT/ref.exr")
at_least "$p" 40 && pass "default scene, 16384 samples/pixel: PSNR $p dB >= 40" || fail "default scene PSNR $p dB < 40"
# One frame of 16 samples is much worse: the comparison can tell estimates apart.
expect_ok gpu16 "$DIFFENV" render --size $S --samples 16 -o "$OUT/gpu16.exr"
p16=$(psnr "$OUT/gpu16.exr" "$OUT/ref.exr")
below "$p16" "$p" && pass "16 samples/pixel: $p16 dB < $p dB" || fail "16 samples ($p16 dB) not worse than 16384 ($p dB)"

# t = 0: one lookup along r, on GPU and CPU alike.
expect_ok ref_mirror "$DIFFENV" reference --size $S --roughness 0 -o "$OUT/ref0.exr"
expect_ok gpu_mirror "$DIFFENV" render --size $S --roughness 0 --samples 64 -o "$OUT/gpu0.exr"
p0=$(psnr "$OUT/gpu0.exr" "$OUT/ref0.exr")
at_least "$p0" 50 && pass "mirror: PSNR $p0 dB >= 50" || fail "mirror PSNR $p0 dB < 50"

# A real HDRI with a sun, checker roughness (the paper's fig 5), fewer pixels.
HDRI="$DATA/hdri/courtyard.hdr"
expect_ok ref_checker "$DIFFENV" reference --size 128x128 --env "$HDRI" --checker 0,0.5 --checker-scale 4 -o "$OUT/refc.exr"
expect_ok gpu_checker "$DIFFENV" render --size 128x128 --env "$HDRI" --checker 0,0.5 --checker-scale 4 --samples 256 --frames 64 -o "$OUT/gpuc.exr"
pc=$(psnr "$OUT/gpuc.exr" "$OUT/refc.exr")
at_least "$pc" 38 && pass "checker in courtyard: PSNR $pc dB >= 38" || fail "checker in courtyard PSNR $pc dB < 38"
finish
