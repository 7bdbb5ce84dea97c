#!/usr/bin/env bash
# axes_poles_test.sh — the cone axis b along the coordinate axes, the lat-long poles and the u wrap
# (docs/numerics.md, "Frame", "Poles and the u wrap"). Odd image sizes put a pixel centre exactly on the
# view axis, so b is (to rounding) +-X, +-Y (the poles) or +-Z (the u seam is +Z). GPU (stratified and
# filtered, 64 x 8 samples) against the CPU reference at the default density; courtyard at 256x128.
# Tolerances: mirror cases are one lookup (float vs double, and a few edge pixels the rasteriser covers
# differently); rough ones carry the noise of 512 samples; filtered ones also its bias at 8 frames, which
# is largest at the poles (the solid-angle LOD over-blurs along the meridian there, docs/numerics.md).
source "$(dirname "$0")/stability_lib.sh"
small_env court "$ASSETS/hdri/courtyard.exr" 256x128
python3 "$STAB_DIR/make_hard_gltf.py" "$OUT/gltf" || fail "make_hard_gltf.py"
E=(--env "$OUT/court.exr")

# The plane faces +Y; the camera looks straight down (pitch 90) or along the horizon at it from the
# sphere's side: yaw 0 looks at -Z, so its mirror ray at the centre of the sphere is +Z (the seam).
while IFS='|' read -r name scene cam t method minp maxrel; do
  [ -z "$name" ] && continue
  case $scene in gltf/*) scene="$OUT/$scene" ;; esac
  args=("$scene" --size 63x63 "${E[@]}" --camera "$cam" --roughness "$t")
  gpu "gpu_$name" "${args[@]}" --method "$method" --samples 64 --frames 8
  cpu "cpu_$name" "${args[@]}"
  within "$name" "$OUT/gpu_$name.exr" "$OUT/cpu_$name.exr" "$minp" "$maxrel"
done <<'EOF'
north_pole_mirror|gltf/plane.gltf|0,90,0|0|stratified|65|3e-3
north_pole_rough|gltf/plane.gltf|0,90,0|0.5|stratified|37|0.1
north_pole_filtered|gltf/plane.gltf|0,90,0|0.5|filtered|28|0.2
seam_mirror|sphere|0,0,0|0|stratified|90|1e-4
seam_rough|sphere|0,0,0|0.3|stratified|44|1.5e-2
seam_filtered|sphere|0,0,0|0.3|filtered|39|1.5e-2
south_pole_mirror|sphere|0,-90,0|0|stratified|65|1e-3
south_pole_filtered|sphere|90,-90,0|0.3|filtered|42|5e-2
x_axis_rough|sphere|90,0,0|0.3|stratified|45|1.5e-2
EOF

# The background across the seam (yaw 180 looks at +Z) and at both poles: one lookup per pixel, so
# float vs double only. A seam or a wrong mip would be a whole column or ring of wrong pixels: the
# largest single-pixel difference must stay small too.
# The sphere, 1e6 radii away, is far below a pixel; the even size keeps pixel centres off it.
for cam in 180,0,1e6 180,90,1e6 180,-90,1e6 0,0,1e6; do
  name=bg_${cam//,/_}
  gpu "gpu_$name" sphere --size 64x64 "${E[@]}" --camera "$cam" --samples 1
  cpu "cpu_$name" sphere --size 64x64 "${E[@]}" --camera "$cam"
  within "background $cam" "$OUT/gpu_$name.exr" "$OUT/cpu_$name.exr" 90 1e-4
  m=$(maxerr "$OUT/gpu_$name.exr" "$OUT/cpu_$name.exr")
  peak=$(oiiotool --stats "$OUT/cpu_$name.exr" | awk '/Stats Max/ { print ($3 > $4 ? ($3 > $5 ? $3 : $5) : ($4 > $5 ? $4 : $5)) }')
  rel=$(awk -v m="$m" -v p="$peak" 'BEGIN { printf "%.1e", m / p }')
  note "background $cam: largest pixel difference $m of peak $peak ($rel)"
  awk -v r="$rel" 'BEGIN { exit !(r < 1e-3) }' && pass "background $cam: no seam" || fail "background $cam: a pixel off by $rel of the peak"
done

# The built-in sphere is watertight: rays through x = 0 (the mesh's seam) hit it on the CPU as the
# rasteriser's pixels do (before the fix a column of the reference showed the background: 30 dB).
within "sphere seam column (yaw 0, odd width)" "$OUT/gpu_seam_mirror.exr" "$OUT/cpu_seam_mirror.exr" 80 1e-3
finish
