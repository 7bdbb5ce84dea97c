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
# --env-rotation: a whole turn is no turn (bit for bit), a quarter turn another image; bad angles exit 2.
# (That 90 degrees is the map with its columns shifted: GpuMirror.RotationEqualsTheMapTurned.)
for deg in 0 360 90; do
  expect_ok "rot$deg" "$DIFFENV" render --size 64x48 --samples 4 --env-rotation $deg -o "$OUT/rot$deg.exr"
done
r=$("$DIFFENV" compare "$OUT/rot0.exr" "$OUT/rot360.exr")
[ "$r" = "rmse=0 psnr=inf" ] && pass "--env-rotation 360 = 0" || fail "--env-rotation 360 vs 0: $r"
p=$(psnr "$OUT/rot0.exr" "$OUT/rot90.exr")
below "$p" 30 && pass "--env-rotation 90 turns the image: $p dB" || fail "--env-rotation 90 vs 0: $p dB"
expect_input_error rot_nan "$DIFFENV" render --size 8x8 --env-rotation nan -o "$OUT/x.png"
expect_input_error rot_text "$DIFFENV" render --size 8x8 --env-rotation east -o "$OUT/x.png"

# The two newer tone curves by name (any case), each its own image from the same HDR target.
for tm in aces neutral AgX; do
  expect_ok "tm_$tm" "$DIFFENV" render --size 48x36 --samples 2 --exposure 1 --tonemap $tm -o "$OUT/tm_$tm.png"
done
for tm in neutral AgX; do
  p=$(psnr "$OUT/tm_aces.png" "$OUT/tm_$tm.png")
  below "$p" 40 && pass "--tonemap $tm differs from aces: $p dB" || fail "--tonemap $tm vs aces: $p dB"
done
expect_input_error tm_bad "$DIFFENV" render --size 8x8 --tonemap filmic -o "$OUT/x.png"
# --turntable N: N frames of one orbit into a folder created for them; frame k is the camera at yaw + 360 k / N.
TT="$OUT/tt/new"
expect_ok turntable "$DIFFENV" render --size 40x30 --samples 2 --camera 30,20,0 --turntable 4 -o "$TT/frame_{:03d}.png"
n=$(ls "$TT" 2>/dev/null | grep -c '^frame_00[0-3]\.png$')
[ "$n" -eq 4 ] && [ "$(ls "$TT" | wc -l)" -eq 4 ] && pass "turntable: 4 frames in a new folder" || fail "turntable: $(ls "$TT" 2>&1)"
expect_ok tt_still0 "$DIFFENV" render --size 40x30 --samples 2 --camera 30,20,0 -o "$OUT/tt0.png"
expect_ok tt_still2 "$DIFFENV" render --size 40x30 --samples 2 --camera 210,20,0 -o "$OUT/tt2.png"
r=$("$DIFFENV" compare "$TT/frame_000.png" "$OUT/tt0.png")
[ "$r" = "rmse=0 psnr=inf" ] && pass "turntable frame 0 = the starting camera" || fail "turntable frame 0: $r"
p=$(psnr "$TT/frame_002.png" "$OUT/tt2.png")
at_least "$p" 50 && pass "turntable frame 2 of 4 = yaw + 180: $p dB" || fail "turntable frame 2 vs yaw + 180: $p dB"
p=$(psnr "$TT/frame_001.png" "$OUT/tt0.png")
below "$p" 40 && pass "turntable frame 1 is another view: $p dB" || fail "turntable frame 1 vs frame 0: $p dB"
touch "$OUT/plain-file"
expect_input_error tt_no_placeholder "$DIFFENV" render --size 8x8 --turntable 2 -o "$OUT/tt/x.png"
expect_input_error tt_two_placeholders "$DIFFENV" render --size 8x8 --turntable 2 -o "$OUT/tt/x_{}_{:02d}.png"
expect_input_error tt_bad_spec "$DIFFENV" render --size 8x8 --turntable 2 -o "$OUT/tt/x_{:x}.png"
expect_input_error tt_zero "$DIFFENV" render --size 8x8 --turntable 0 -o "$OUT/tt/x_{}.png"
expect_input_error tt_unwritable "$DIFFENV" render --size 8x8 --turntable 2 -o "$OUT/plain-file/x_{}.png"
expect_input_error tt_video_alone "$DIFFENV" render --size 8x8 --video "$OUT/x.mp4" -o "$OUT/x.png"
if command -v ffmpeg >/dev/null; then
  expect_ok tt_video "$DIFFENV" render --size 40x30 --samples 2 --turntable 3 --video "$OUT/tt.mp4" -o "$OUT/ttv/f_{}.png"
  [ -s "$OUT/tt.mp4" ] && pass "turntable video written" || fail "turntable: no $OUT/tt.mp4"
else
  expect_input_error tt_video_no_ffmpeg "$DIFFENV" render --size 8x8 --turntable 2 --video "$OUT/x.mp4" -o "$OUT/ttv/f_{}.png"
fi
finish
