#!/usr/bin/env bash
# environment_test.sh — environments with NaN, +-Inf, negative texels and suns of 3e4 .. 6e4 (docs/numerics.md,
# "Bad texels and suns"): sanitised at load with a warning, finite non-negative renders within tolerance of
# the CPU reference (default density), and the optional luminance clamp bounding fireflies at a bias
# that is measured here. GPU: stratified, 64 samples x 16 frames, 64x64.
source "$(dirname "$0")/stability_lib.sh"
HARD="$DATA/hard/nan-inf-negative.exr"
CITY="$ASSETS/hdri/city.exr"
G=(--method stratified --samples 64 --frames 16)

# The hard map: 64x32 mid-grey with one NaN, one +Inf, one negative and one 6e4 texel.
for t in 0 0.3 1; do
  gpu "hard_gpu_t$t" --env "$HARD" --size 64x64 --roughness "$t" "${G[@]}"
  cpu "hard_cpu_t$t" --env "$HARD" --size 64x64 --roughness "$t"
done
warned "hard map: sanitised at load" "$OUT/hard_gpu_t0.err" "sanitised 1 NaN, 1 Inf, 1 negative"
warned "hard map: the reference sanitises the same" "$OUT/hard_cpu_t0.err" "sanitised 1 NaN, 1 Inf, 1 negative"
within "hard map t=0" "$OUT/hard_gpu_t0.exr" "$OUT/hard_cpu_t0.exr" 90 1e-4
within "hard map t=0.3" "$OUT/hard_gpu_t0.3.exr" "$OUT/hard_cpu_t0.3.exr" 35 0.1
within "hard map t=1" "$OUT/hard_gpu_t1.exr" "$OUT/hard_cpu_t1.exr" 35 0.1

# A real HDRI with a 3.4e4 sun and a few negative texels, near-mirror and rough.
for t in 0.05 0.3; do
  gpu "city_gpu_t$t" --env "$CITY" --size 64x64 --roughness "$t" --no-background "${G[@]}"
  cpu "city_cpu_t$t" --env "$CITY" --size 64x64 --roughness "$t" --no-background
  gpu "cityc_gpu_t$t" --env "$CITY" --size 64x64 --roughness "$t" --no-background --luminance-clamp 10 "${G[@]}"
  cpu "cityc_cpu_t$t" --env "$CITY" --size 64x64 --roughness "$t" --no-background --luminance-clamp 10
done
within "city t=0.05" "$OUT/city_gpu_t0.05.exr" "$OUT/city_cpu_t0.05.exr" 45 0.1
within "city t=0.3" "$OUT/city_gpu_t0.3.exr" "$OUT/city_cpu_t0.3.exr" 30 0.3
within "city t=0.05, clamp 10" "$OUT/cityc_gpu_t0.05.exr" "$OUT/cityc_cpu_t0.05.exr" 50 5e-2
within "city t=0.3, clamp 10" "$OUT/cityc_gpu_t0.3.exr" "$OUT/cityc_cpu_t0.3.exr" 45 5e-2
# The clamp bounds every pixel of the model: the mean of samples of luminance <= 10 is <= 10.
for f in cityc_gpu_t0.05 cityc_gpu_t0.3 city_gpu_t0.3; do
  oiiotool "$OUT/$f.exr" --chsum:weight=0.2126,0.7152,0.0722,0 -o "$OUT/$f.lum.exr"
  lmax=$(oiiotool --stats "$OUT/$f.lum.exr" | awk '/Stats Max/ { print $3 }')
  note "$f: largest pixel luminance $lmax"
  case $f in cityc_*) awk -v l="$lmax" 'BEGIN { exit !(l <= 10.0001) }' && pass "$f: clamped ($lmax <= 10)" || fail "$f: luminance $lmax > 10" ;; esac
done
# Its price: the bias (clamped vs unclamped ground truth) against the noise it removes.
for t in 0.05 0.3; do
  note "clamp 10 at t=$t: bias $(rmse "$OUT/cityc_cpu_t$t.exr" "$OUT/city_cpu_t$t.exr") (rmse, clamped vs true expectation);" \
       "GPU error without $(rmse "$OUT/city_gpu_t$t.exr" "$OUT/city_cpu_t$t.exr"), with $(rmse "$OUT/cityc_gpu_t$t.exr" "$OUT/city_cpu_t$t.exr") (vs the true expectation)"
done

# Every shared HDRI (interior and forest have suns and negative texels too) at t = 0.1: clean.
for env in "$ASSETS"/hdri/*.exr; do
  n=$(basename "$env" .exr)
  gpu "all_$n" --env "$env" --size 48x48 --roughness 0.1 --samples 16
done
finish
