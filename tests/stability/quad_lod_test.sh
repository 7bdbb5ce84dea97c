#!/usr/bin/env bash
# quad_lod_test.sh — does lavapipe's per-2x2-quad LOD corrupt the filtered estimator's per-sample explicit
# LODs where the roughness jumps (the paper's checker, t = 0 | 0.6)? (docs/numerics.md, "2x2-quad LOD".)
# diffenv sets GALLIVM_PERF=no_quad_lod when the user has not set GALLIVM_PERF (renderer/vk/driver_quirks.cpp);
# GALLIVM_PERF=none (no flag: gallivm's default, quad LOD on) shows what happens without it. The result
# must be right either way: the same-sample test (stability_gpu_mirror_quad_lod) checks it per pixel,
# this one end to end against the CPU reference (courtyard at 256x128, default density).
source "$(dirname "$0")/stability_lib.sh"
small_env court "$ASSETS/hdri/courtyard.exr" 256x128
S=(--size 128x128 --env "$OUT/court.exr" --checker 0,0.6 --checker-scale 8 --no-background)
unset GALLIVM_PERF

cpu cpu_checker "${S[@]}"
for method in filtered stratified; do
  gpu "gpu_${method}_default" "${S[@]}" --method "$method" --samples 16 --frames 8
  GALLIVM_PERF=none gpu "gpu_${method}_quad" "${S[@]}" --method "$method" --samples 16 --frames 8
  GALLIVM_PERF=no_quad_lod gpu "gpu_${method}_pixel" "${S[@]}" --method "$method" --samples 16 --frames 8
  # diffenv's default is the per-pixel setting, bit for bit.
  identical "$method: default = GALLIVM_PERF=no_quad_lod" "$OUT/gpu_${method}_default.exr" "$OUT/gpu_${method}_pixel.exr"
  if oiiotool "$OUT/gpu_${method}_quad.exr" "$OUT/gpu_${method}_pixel.exr" --diff --fail 0 --warn 0 >/dev/null 2>&1; then
    note "$method: GALLIVM_PERF=none (quad LOD allowed) gives the same bits as no_quad_lod on this driver"
  else
    note "$method: GALLIVM_PERF=none differs from no_quad_lod: $(oiiotool "$OUT/gpu_${method}_quad.exr" "$OUT/gpu_${method}_pixel.exr" --diff 2>&1 | grep 'Max error')"
  fi
done
# Against the ground truth: the noise of 128 samples per pixel (and the filtered estimator's bias at 8
# frames). A per-quad LOD would add whole quads at the coarsest level along every checker edge.
within "filtered, checker edges, default" "$OUT/gpu_filtered_default.exr" "$OUT/cpu_checker.exr" 30 0.12
within "stratified, checker edges, default" "$OUT/gpu_stratified_default.exr" "$OUT/cpu_checker.exr" 30 0.12
within "filtered, checker edges, GALLIVM_PERF=none" "$OUT/gpu_filtered_quad.exr" "$OUT/cpu_checker.exr" 30 0.12

# The prefilter compute shader: its LODs are the same in every invocation (they depend only on the
# level's t, the ring index and the environment's height), and compute shaders get per-element LODs
# anyway: GALLIVM_PERF cannot change the pyramid.
GALLIVM_PERF=none gpu pre_quad "${S[@]}" --method prefiltered
GALLIVM_PERF=no_quad_lod gpu pre_pixel "${S[@]}" --method prefiltered
identical "prefiltered: GALLIVM_PERF=none = no_quad_lod" "$OUT/pre_quad.exr" "$OUT/pre_pixel.exr"

# What per-pixel LODs cost on lavapipe (median frame time, 16 samples, 128x128; informative only, the
# machine may be busy).
for mode in none no_quad_lod; do
  ms=$(GALLIVM_PERF=$mode "$DIFFENV" render "${S[@]}" --method filtered --samples 16 --frames 20 --time -o "$OUT/t.exr" 2>/dev/null | tail -1)
  note "filtered frame time with GALLIVM_PERF=$mode: $ms"
done
finish
