#!/usr/bin/env bash
# grazing_test.sh — grazing views and shading normals that face away from the viewer (docs/numerics.md,
# "Grazing views and back-facing normals"): sphere silhouettes, inverted normals, flipped winding,
# double-sided planes from behind and edge-on. GPU (stratified, 64 x 16 samples) against the CPU reference
# at the default density; the environment is courtyard box-filtered to 256x128.
source "$(dirname "$0")/stability_lib.sh"
small_env court "$ASSETS/hdri/courtyard.exr" 256x128
python3 "$STAB_DIR/make_hard_gltf.py" "$OUT/gltf" || fail "make_hard_gltf.py"
E=(--env "$OUT/court.exr")
G=(--method stratified --samples 64 --frames 16)
TWO="$ASSETS/gltf/TwoSidedPlane/glTF/TwoSidedPlane.gltf"

# name | scene | camera | roughness | min PSNR | max rmse/mean
while IFS='|' read -r name scene cam t minp maxrel; do
  [ -z "$name" ] && continue
  case $scene in gltf/*) scene="$OUT/$scene" ;; two) scene=$TWO ;; esac
  args=("$scene" --size 96x64 "${E[@]}" --camera "$cam" --roughness "$t")
  gpu "gpu_$name" "${args[@]}" "${G[@]}"
  cpu "cpu_$name" "${args[@]}"
  within "$name" "$OUT/gpu_$name.exr" "$OUT/cpu_$name.exr" "$minp" "$maxrel"
done <<'EOF'
sphere_rim_mirror|sphere|30,15,1.02|0|60|1e-2
sphere_rim_rough|sphere|30,15,1.02|0.5|50|2e-2
inverted_mirror|gltf/inverted.gltf|20,35,0|0|70|1e-3
inverted_rough|gltf/inverted.gltf|20,35,0|0.5|50|2e-2
flipped_culled|gltf/flipped.gltf|20,35,0|0.3|90|1e-4
twosided_back|gltf/twosided_flipped.gltf|20,35,0|0.3|50|2e-2
twosided_from_below|two|0,-40,0|0.2|50|2e-2
twosided_edge_on|two|0,0.5,0|0.2|50|2e-2
plane_grazing_1deg|gltf/plane.gltf|10,1,0|0.25|50|2e-2
EOF

# Expected: a plane whose normals all face away (inverted) has its shading normal bent to n.v = -1e-3:
# r ~ v, so at t = 0 it is a window onto the environment behind it, as if it were not there.
gpu bg_only "$OUT/gltf/flipped.gltf" --size 96x64 "${E[@]}" --camera 20,35,0 --roughness 0 --samples 1
within "inverted normals look through (t=0)" "$OUT/gpu_inverted_mirror.exr" "$OUT/bg_only.exr" 40 5e-2
# A single-sided plane seen from behind is culled on both sides: the background (the 16-frame running
# mean of a constant differs from one frame by float rounding only).
within "flipped winding is culled" "$OUT/gpu_flipped_culled.exr" "$OUT/bg_only.exr" 120 1e-6
# A double-sided face seen from its back takes n = -normal: with a winding that disagrees with its
# normals that is exactly the inverted-normal plane, on both sides.
cpu cpu_inverted_03 "$OUT/gltf/inverted.gltf" --size 96x64 "${E[@]}" --camera 20,35,0 --roughness 0.3
within "double-sided back face = inverted normals" "$OUT/cpu_twosided_back.exr" "$OUT/cpu_inverted_03.exr" 200 1e-9
finish
