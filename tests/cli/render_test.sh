#!/usr/bin/env bash
# render_test.sh — render writes PNG/EXR with the documented flags, deterministically, and `devices` lists lavapipe.
source "$(dirname "$0")/lib.sh"
TIME_LIMIT=300

expect_ok devices "$DIFFENV" devices
grep -qi 'llvmpipe\|lavapipe' "$OUT/devices.out" || fail "devices does not list lavapipe: $(cat "$OUT/devices.out")"

expect_ok default_png "$DIFFENV" render -o "$OUT/shot.png"
oiiotool --info "$OUT/shot.png" | grep -q '800 x  600' || fail "default size is not 800x600: $(oiiotool --info "$OUT/shot.png")"

expect_ok exr_half "$DIFFENV" render --size 320x240 --roughness 0.4 -o "$OUT/shot.exr"
oiiotool --info -v "$OUT/shot.exr" | grep -q 'half' || fail "EXR is not half float"
expect_ok exr_float "$DIFFENV" render --size 64x48 --exr-float -o "$OUT/float.exr"
oiiotool --info -v "$OUT/float.exr" | grep -q 'float' || fail "--exr-float EXR is not float"

expect_ok fig5_flags "$DIFFENV" render --checker 0.0,0.6 --checker-scale 8 --samples 64 --frames 4 --size 256x256 -o "$OUT/fig5.png"
expect_ok camera_flags "$DIFFENV" render --camera 45,30,3 --exposure -1 --tonemap reinhard --seed 7 --size 200x150 -o "$OUT/cam.png"
expect_ok no_background "$DIFFENV" render --no-background --size 200x150 -o "$OUT/nobg.exr"

# --time prints one line "<ms> ms".
expect_ok time "$DIFFENV" render --size 128x128 --frames 5 --time -o "$OUT/t.png"
grep -Eq '^[0-9]+\.[0-9]+ ms$' "$OUT/time.out" || fail "--time output: $(cat "$OUT/time.out")"

# Deterministic: the same command twice gives the same bytes.
for i in 1 2; do expect_ok "d$i" "$DIFFENV" render --size 160x120 --samples 8 --frames 3 --seed 3 -o "$OUT/d$i.png"; done
cmp -s "$OUT/d1.png" "$OUT/d2.png" && pass "deterministic" || fail "two identical renders differ (or one is missing)"
# ... and a different seed gives a different image: both must exist, and cmp must say "differ" (exit 1),
# not "cannot read" (exit 2).
expect_ok d3 "$DIFFENV" render --size 160x120 --samples 8 --frames 3 --seed 4 -o "$OUT/d3.png"
cmp -s "$OUT/d1.png" "$OUT/d3.png"
case $? in
  1) pass "seed changes the noise" ;;
  0) fail "seed does not change the samples" ;;
  *) fail "seed: cannot compare $OUT/d1.png and $OUT/d3.png" ;;
esac

# Background toggle: alpha 0 and colour 0 off the model.
python3 - "$OUT/nobg.exr" <<'PY' || fail "no-background corners are not transparent black"
import subprocess, sys
out = subprocess.run(["oiiotool", sys.argv[1], "--cut", "8x8+0+0", "--printstats"], capture_output=True, text=True).stdout
line = [l for l in out.splitlines() if "Stats Max" in l][0]
vals = [float(x) for x in line.split(":")[1].split()[:4]]
sys.exit(0 if max(vals) == 0.0 else 1)
PY
finish
