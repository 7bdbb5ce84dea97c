#!/usr/bin/env bash
# normal_maps_test.sh — normal-mapped glTF planes end to end (docs/numerics.md, "Normal maps"): TANGENT from the
# file, generated, repaired, quantized (KHR_mesh_quantization), under KHR_texture_transform, a mirrored UV
# seam, degenerate UVs, a steep map whose normals face away, a map that filters to zero; and the base colour
# tint on TwoSidedPlane. Each loads with the warning that names its repair, renders finite and non-negative on
# the GPU and the CPU, within tolerance of each other; repairs that should change nothing are checked against
# the intact file. GPU: stratified 64 x 4 at 48x48; reference at the default density; courtyard at 256x128; scenes from
# make_hard_gltf.py.
source "$(dirname "$0")/stability_lib.sh"
small_env court "$ASSETS/hdri/courtyard.exr" 256x128
python3 "$STAB_DIR/make_hard_gltf.py" "$OUT/gltf" || fail "make_hard_gltf.py"
E=(--env "$OUT/court.exr" --size 48x48 --camera 20,35,0)
TWO="$ASSETS/gltf/TwoSidedPlane/glTF/TwoSidedPlane.gltf"

# name | scene | extra flags | warning (empty: none expected) | min PSNR | max rel.rms
while IFS='|' read -r name scene extra warning minp maxrel; do
  [ -z "$name" ] && continue
  case $scene in two) scene=$TWO ;; *) scene="$OUT/gltf/$scene" ;; esac
  read -r -a flags <<<"$extra"
  gpu "gpu_$name" "$scene" "${E[@]}" "${flags[@]}" --method stratified --samples 64 --frames 4
  cpu "cpu_$name" "$scene" "${E[@]}" "${flags[@]}"
  if [ -n "$warning" ]; then warned "$name" "$OUT/gpu_$name.err" "$warning"
  elif [ -s "$OUT/gpu_$name.err" ]; then fail "$name: unexpected stderr: $(head -2 "$OUT/gpu_$name.err")"
  else pass "$name: no warning"; fi
  within "$name" "$OUT/gpu_$name.exr" "$OUT/cpu_$name.exr" "$minp" "$maxrel"
done <<'EOT'
plane|plane.gltf|--roughness 0||90|1e-3
file_mirror|nm_file.gltf|--roughness 0||85|2e-3
generated|nm_generated.gltf|--roughness 0|without TANGENT: tangents generated|85|2e-3
bad_tangents|nm_bad_tangents.gltf|--roughness 0|73 zero-length, non-finite or normal-parallel TANGENT(s) replaced|85|2e-3
quantized|nm_quantized.gltf|--roughness 0||85|2e-3
transform|nm_transform.gltf|||40|3e-2
transform_mirror|nm_transform.gltf|--roughness 0||85|2e-3
mirrored_seam|nm_mirrored.gltf|--roughness 0|vertex(es) split at mirrored normal-map UV seams|85|2e-3
degenerate_uv|nm_degenerate_uv.gltf|--roughness 0|tangent frame made up|85|2e-3
steep|nm_steep.gltf|--roughness 0.2||42|3e-2
flat_grey|nm_flat_grey.gltf|--roughness 0||85|2e-3
off|nm_file.gltf|--roughness 0 --no-normal-maps||90|1e-3
tint|two|--roughness 0.2 --tint basecolor||42|3e-2
tint_mirror|two|--roughness 0 --tint basecolor --no-normal-maps||90|1e-3
EOT
# Expected: repairs and other encodings of the same frame render the intact file (the reference: no noise);
# --no-normal-maps is the plain plane; the tint on a base-colour-less plane changes nothing.
for name in generated bad_tangents; do identical "$name = file (reference)" "$OUT/cpu_$name.exr" "$OUT/cpu_file_mirror.exr"; done
within "quantized = file (reference)" "$OUT/cpu_quantized.exr" "$OUT/cpu_file_mirror.exr" 60 2e-2
identical "--no-normal-maps = plane (reference)" "$OUT/cpu_off.exr" "$OUT/cpu_plane.exr"
cpu cpu_plane_tint "$OUT/gltf/plane.gltf" "${E[@]}" --roughness 0 --tint basecolor
identical "tint without base colour = plane (reference)" "$OUT/cpu_plane_tint.exr" "$OUT/cpu_plane.exr"
# The normal maps change the image (the test could fail): far from the plane's, and the made-up frame's too.
p=$(psnr "$OUT/cpu_file_mirror.exr" "$OUT/cpu_plane.exr")
if at_least 40 "$p"; then pass "normal map changes the mirror image (${p} dB from the plane)"
else fail "normal map changes too little: ${p} dB from the plane"; fi
p=$(psnr "$OUT/cpu_degenerate_uv.exr" "$OUT/cpu_plane.exr")
if at_least 40 "$p"; then pass "the map read at one point tilts the plane (${p} dB from the plane)"
else fail "degenerate UVs: the map does not tilt the plane: ${p} dB from the plane"; fi
finish
