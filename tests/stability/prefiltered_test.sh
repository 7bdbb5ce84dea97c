#!/usr/bin/env bash
# prefiltered_test.sh — the prefiltered estimator against the CPU reference (docs/numerics.md, "The roughness
# pyramid"): its first frame within its stated error at the u seam, at a pole, under a 1.1e4 sun, for a
# uniform t, the checker and a roughness texture; its running mean (the pyramid plus an unbiased estimate of
# its error) never worse than the first frame after 64 frames; and the levels it logs.
# The same-sample, seam and moment cases against closed forms are stability_gpu_mirror (GpuMirror.Prefiltered*).
source "$(dirname "$0")/stability_lib.sh"
small_env court "$ASSETS/hdri/courtyard.exr" 256x128
python3 "$STAB_DIR/make_hard_gltf.py" "$OUT/gltf" || fail "make_hard_gltf.py"
small_env city "$ASSETS/hdri/city.exr" 512x256  # its sun box-filtered to 1.1e4 (3.4e4 at 1024x512)
MODEL="$ASSETS/gltf/Suzanne/glTF/Suzanne.gltf"

# References at --density 1 (4x fewer nodes than the default, still far below these tolerances): the t = 1
# reference is the dearest part of the test. The seam at other t is GpuMirror.PrefilteredSeam*'s.
while IFS='|' read -r name scene env size args minp maxrel; do
  [ -z "$name" ] && continue
  case $scene in gltf/*) scene="$OUT/$scene" ;; esac
  case $env in court) env="$OUT/court.exr" ;; city) env="$OUT/city.exr" ;; esac
  # shellcheck disable=SC2086
  gpu "gpu_$name" "$scene" --env "$env" --size "$size" --no-background $args --method prefiltered --time
  # shellcheck disable=SC2086
  cpu "cpu_$name" "$scene" --env "$env" --size "$size" --no-background $args --density 1
  within "$name" "$OUT/gpu_$name.exr" "$OUT/cpu_$name.exr" "$minp" "$maxrel"
done <<LIST
seam_t1|sphere|court|48x48|--camera 0,0,0 --roughness 1|45|2e-2
north_pole|gltf/plane.gltf|court|48x48|--camera 0,90,0 --roughness 0.5|45|2e-2
checker|sphere|court|48x48|--checker 0,0.5|45|2e-2
city_sun_t0.05|sphere|city|48x48|--roughness 0.05|40|0.1
city_sun_t0.5|sphere|city|48x48|--roughness 0.5|45|5e-2
textured|$MODEL|court|48x48||40|5e-2
LIST
# The log names every level: its t, grid, texels and build time, the line the issue asks to keep.
warned "log: pyramid line" "$OUT/gpu_checker.err" "^pyramid: 1 levels, .* built in [0-9.]* ms"
warned "log: the level" "$OUT/gpu_checker.err" "^pyramid levels: t=0.5 [0-9]*x[0-9]* nodes"
warned "log: a texture's levels" "$OUT/gpu_textured.err" "^pyramid: [2-9] levels"

# Accumulation: the checker's running mean after 64 frames of 4 samples is never worse than its first frame.
first=$(relrms "$OUT/gpu_checker.exr" "$OUT/cpu_checker.exr")
gpu acc_64 sphere --env "$OUT/court.exr" --size 48x48 --no-background --checker 0,0.5 --method prefiltered \
  --samples 4 --frames 64
e=$(relrms "$OUT/acc_64.exr" "$OUT/cpu_checker.exr")
note "prefiltered courtyard checker 0/0.5: rel.rms $first (1 frame), $e (64 frames) vs the reference"
awk -v e="$e" -v f="$first" 'BEGIN { exit !(e <= f * 1.01) }' && pass "64 frames: $e <= first frame $first" ||
  fail "64 frames: $e worse than the first frame $first"
finish
