#!/usr/bin/env bash
# geometry_test.sh — degenerate geometry (docs/numerics.md, "Degenerate geometry"): zero-area triangles,
# zero-length / NaN / Inf normals, missing normals or UVs, huge, overflowing and NaN node transforms.
# Each loads (skipped or repaired, with a warning naming it), renders finite and non-negative on the GPU
# and the CPU, within tolerance of each other. GPU: stratified 64 x 4; reference at the default density;
# courtyard at 256x128; the scenes come from make_hard_gltf.py.
source "$(dirname "$0")/stability_lib.sh"
small_env court "$ASSETS/hdri/courtyard.exr" 256x128
python3 "$STAB_DIR/make_hard_gltf.py" "$OUT/gltf" || fail "make_hard_gltf.py"
E=(--env "$OUT/court.exr" --size 64x64 --camera 20,35,0)

# name | scene | warning (empty: none expected) | min PSNR | max rel.rms
while IFS='|' read -r name scene warning minp maxrel; do
  [ -z "$name" ] && continue
  case $scene in data/*) scene="$DATA/${scene#data/}" ;; *) scene="$OUT/gltf/$scene" ;; esac
  gpu "gpu_$name" "$scene" "${E[@]}" --method stratified --samples 64 --frames 4
  cpu "cpu_$name" "$scene" "${E[@]}"
  if [ -n "$warning" ]; then warned "$name" "$OUT/gpu_$name.err" "$warning"
  elif [ -s "$OUT/gpu_$name.err" ]; then fail "$name: unexpected stderr: $(head -2 "$OUT/gpu_$name.err")"
  else pass "$name: no warning"; fi
  within "$name" "$OUT/gpu_$name.exr" "$OUT/cpu_$name.exr" "$minp" "$maxrel"
done <<'EOT'
plane|plane.gltf||45|2e-2
zero_area|zero_area.gltf|64 zero-area triangle(s) skipped|45|2e-2
bad_normals|bad_normals.gltf|zero-length or non-finite normal(s) replaced|45|2e-2
no_normals|no_normals.gltf|without NORMAL: smooth normals generated|45|2e-2
no_uvs|no_uvs.gltf||45|2e-2
huge_transform|huge_transform.gltf||45|2e-2
overflow_transform|overflow_transform.gltf|vertices overflow float|45|2e-2
nan_transform|nan_transform.gltf|non-finite node transform|45|2e-2
shared_nan_transform|data/hard/nan-transform.gltf|skipped|90|1e-4
EOT
# Expected: a repaired mesh renders as the intact one (zero-area triangles cover no pixel; the bad
# normals of a flat plane are regenerated as its face normal; the skipped instances leave the plane).
for name in zero_area bad_normals no_normals overflow_transform nan_transform; do
  within "$name = plane (reference)" "$OUT/cpu_$name.exr" "$OUT/cpu_plane.exr" 120 1e-6
done
finish
