#!/usr/bin/env bash
# camera_test.sh — camera distance -> 0 and huge, pitch +-90, tiny and zero-size images (docs/numerics.md,
# "Camera"): finite matrices, finite non-negative images within tolerance of the CPU reference, and clean
# refusals of what cannot be rendered. GPU: stratified 64 x 8 samples; built-in sphere, t = 0.25;
# courtyard at 256x128; reference at the default density.
source "$(dirname "$0")/stability_lib.sh"
small_env court "$ASSETS/hdri/courtyard.exr" 256x128
E=(--env "$OUT/court.exr" --roughness 0.25)

# name | camera | size | min PSNR | max rel.rms
while IFS='|' read -r name cam size minp maxrel; do
  [ -z "$name" ] && continue
  gpu "gpu_$name" sphere "${E[@]}" --camera "$cam" --size "$size" --method stratified --samples 64 --frames 8
  cpu "cpu_$name" sphere "${E[@]}" --camera "$cam" --size "$size"
  within "$name" "$OUT/gpu_$name.exr" "$OUT/cpu_$name.exr" "$minp" "$maxrel"
done <<'EOT'
inside_1e-9|30,15,1e-9|64x48|90|1e-4
far_1e6|30,15,1e6|64x48|90|1e-4
pitch_90|30,90,0|64x48|40|5e-2
pitch_-90|30,-90,0|64x48|40|5e-2
pitch_89.9999|30,89.9999,0|64x48|40|5e-2
one_pixel|0,0,0|1x1|40|5e-2
one_row|10,5,0|160x1|40|5e-2
EOT
# Expected: 1e-9 radii is clamped to 1e-3 (inside the sphere, whose inside faces are culled): only the
# background, exactly what the camera at 1e-3 sees; pitch 89.9999 is pitch 90 without a flip.
gpu gpu_inside_1e-3 sphere "${E[@]}" --camera 30,15,1e-3 --size 64x48 --samples 1
within "distance 1e-9 = 1e-3 (clamped)" "$OUT/gpu_inside_1e-9.exr" "$OUT/gpu_inside_1e-3.exr" 120 1e-6
within "pitch 89.9999 ~ 90" "$OUT/cpu_pitch_89.9999.exr" "$OUT/cpu_pitch_90.exr" 60 1e-2
# What cannot be rendered is refused with one line, not a NaN matrix.
expect_input_error size_0x0 "$DIFFENV" render --size 0x0 -o "$OUT/x.exr"
expect_input_error size_0x100 "$DIFFENV" reference --size 0x100 -o "$OUT/x.exr"
expect_input_error pitch_91 "$DIFFENV" render --camera 0,91,0 -o "$OUT/x.exr"
expect_input_error distance_nan "$DIFFENV" render --camera 0,0,nan -o "$OUT/x.exr"
finish
