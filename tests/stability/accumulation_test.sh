#!/usr/bin/env bash
# accumulation_test.sh — the running mean in the RGBA32F target over many frames (docs/numerics.md,
# "Float32 accumulation"): no drift on a constant environment, and an error against the CPU reference
# that keeps shrinking up to 2000 frames. The 10 000-frame, same-sample check is stability_gpu_mirror
# (GpuMirror.AccumulationDoesNotDrift); the blend's rounding itself is Numerics.RunningMeanDoesNotDrift.
source "$(dirname "$0")/stability_lib.sh"
oiiotool --pattern constant:color=0.5,0.25,0.125 64x32 3 -d float -o "$OUT/const.exr" || fail "constant map"
small_env court "$ASSETS/hdri/courtyard.exr" 256x128

# A constant environment: every sample is the constant, so every frame of the mean must stay on it.
for k in 1 1000; do
  gpu "const_$k" --env "$OUT/const.exr" --size 32x32 --roughness 0.3 --method stratified --samples 1 --frames "$k"
done
for k in 1 1000; do
  dev=$(oiiotool "$OUT/const_$k.exr" --ch R,G,B --subc 0.5,0.25,0.125 --abs --divc 0.5,0.25,0.125 -d float -o "$OUT/dev.exr" &&
        oiiotool --stats "$OUT/dev.exr" | awk '/Stats Max/ { m = $3; if ($4 > m) m = $4; if ($5 > m) m = $5; printf "%.1e", m }')
  note "constant map, $k frames: largest relative deviation from the constant $dev"
  awk -v d="$dev" 'BEGIN { exit !(d <= 1e-5) }' && pass "constant map, $k frames: no drift ($dev)" || fail "constant map, $k frames: drift $dev"
done

# A real map: the error against the ground truth keeps falling with the frames (stratified, 4 per frame).
cpu ref --env "$OUT/court.exr" --size 48x48 --roughness 0.3 --no-background
prev=1
for k in 1 16 256 2000; do
  gpu "acc_$k" --env "$OUT/court.exr" --size 48x48 --roughness 0.3 --no-background --method stratified --samples 4 --frames "$k"
  e=$(relrms "$OUT/acc_$k.exr" "$OUT/ref.exr")
  note "courtyard t=0.3, $k frames of 4 samples: rel.rms $e vs the reference"
  awk -v e="$e" -v p="$prev" 'BEGIN { exit !(e < p) }' && pass "$k frames: $e < $prev" || fail "$k frames: error $e did not fall below $prev"
  prev=$e
done
awk -v e="$prev" 'BEGIN { exit !(e < 2e-3) }' && pass "2000 frames: within 2e-3 ($prev)" || fail "2000 frames: $prev >= 2e-3"
finish
