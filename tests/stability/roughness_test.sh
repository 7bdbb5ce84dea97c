#!/usr/bin/env bash
# roughness_test.sh — t = 0, 1e-7, 1e-4, just below 1 and 1 on the GPU against the CPU reference
# (docs/numerics.md, "Roughness 0, tiny, 1"). 64x64 sphere, courtyard box-filtered to 256x128 (cheap
# references at the default density 2), stratified, 64 samples x 16 frames.
source "$(dirname "$0")/stability_lib.sh"
small_env court "$ASSETS/hdri/courtyard.exr" 256x128
E="$OUT/court.exr"
COMMON=(--size 64x64 --env "$E" --no-background)
G=(--method stratified --samples 64 --frames 16)

for t in 0 1e-7 1e-4 0.25 0.999 1; do
  gpu "gpu_t$t" "${COMMON[@]}" "${G[@]}" --roughness "$t"
  # Density 1 for the widest cones (4x fewer nodes; still ~1e-4, far below the GPU's noise there).
  cpu "cpu_t$t" "${COMMON[@]}" --roughness "$t" $(awk -v t="$t" 'BEGIN { if (t > 0.5) print "--density 1" }')
done
# GPU within the stated tolerance of the CPU. t <= 1e-4: one lookup per sample, so only float vs double
# and a few silhouette pixels the rasteriser covers differently; t >= 0.25 carry the estimator's noise
# at 1024 samples per pixel (the same-sample comparison, stability_gpu_mirror, is the tight one).
within "t=0 (mirror)" "$OUT/gpu_t0.exr" "$OUT/cpu_t0.exr" 90 1e-3
within "t=1e-7" "$OUT/gpu_t1e-7.exr" "$OUT/cpu_t1e-7.exr" 90 1e-3
within "t=1e-4" "$OUT/gpu_t1e-4.exr" "$OUT/cpu_t1e-4.exr" 85 2e-3
within "t=0.25" "$OUT/gpu_t0.25.exr" "$OUT/cpu_t0.25.exr" 50 3e-2
within "t=0.999" "$OUT/gpu_t0.999.exr" "$OUT/cpu_t0.999.exr" 42 8e-2
within "t=1" "$OUT/gpu_t1.exr" "$OUT/cpu_t1.exr" 42 8e-2

# Expected: t -> 0 converges to the mirror image continuously (the difference shrinks with t), on the
# GPU itself and in the reference; t just below 1 is continuous with t = 1.
within "gpu t=1e-7 vs gpu t=0" "$OUT/gpu_t1e-7.exr" "$OUT/gpu_t0.exr" 110 3e-5
within "gpu t=1e-4 vs gpu t=0" "$OUT/gpu_t1e-4.exr" "$OUT/gpu_t0.exr" 65 1.5e-2
within "cpu t=1e-7 vs cpu t=0" "$OUT/cpu_t1e-7.exr" "$OUT/cpu_t0.exr" 110 3e-5
within "cpu t=1e-4 vs cpu t=0" "$OUT/cpu_t1e-4.exr" "$OUT/cpu_t0.exr" 65 1.5e-2
within "cpu t=0.999 vs cpu t=1" "$OUT/cpu_t0.999.exr" "$OUT/cpu_t1.exr" 70 3e-3

# Expected at t = 1: the full hemisphere about n, whatever the view: a flat plane is one flat colour.
python3 "$STAB_DIR/make_hard_gltf.py" "$OUT/gltf" || fail "make_hard_gltf.py"
P=(--size 64x64 --env "$E" --no-background --roughness 1 --camera 20,35,0)
cpu plane_t1_cpu "$OUT/gltf/plane.gltf" "${P[@]}" --density 1
gpu plane_t1_gpu "$OUT/gltf/plane.gltf" "${P[@]}" --method stratified --samples 64 --frames 16
for f in plane_t1_cpu plane_t1_gpu; do
  # Over the plane's pixels (alpha 1): standard deviation / mean of the red channel.
  oiiotool "$OUT/$f.exr" --ch R,A -o "$OUT/$f.ra.exr"
  spread=$(oiiotool --dumpdata "$OUT/$f.ra.exr" | awk '/Pixel/ { if ($5 > 0.5) { v = $4 + 0; s += v; q += v * v; n++ } }
    END { if (n < 100) print "none"; else { m = s / n; d = q / n - m * m; printf "%.2e", (d > 0 ? sqrt(d) : 0) / m } }')
  note "$f: t = 1 plane, std / mean over the plane = $spread"
  lim=$([ "$f" = plane_t1_cpu ] && echo 1e-6 || echo 0.06)
  if [ "$spread" != none ] && awk -v a="$spread" -v b="$lim" 'BEGIN { exit !(a <= b) }'; then pass "$f: flat ($spread <= $lim)"
  else fail "$f: not flat: $spread > $lim"; fi
done
finish
