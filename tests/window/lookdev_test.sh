#!/usr/bin/env bash
# lookdev_test.sh — the viewer's look-dev settings end to end: the blurred background (--background-roughness)
# equals the CPU reference's background at T; a debug view's screenshot records the view in its recipe and
# renders again from it; --screenshot-scale K writes the same framing at K times the window's size.
source "$(dirname "$0")/lib.sh"
start_xvfb
S=64x48
CAM="--camera 30,10,40"  # the sphere a few pixels: the image is the background

viewer_shot() {  # NAME ARGS...: the viewer until its --screenshot, headless-style
  local name=$1; shift
  timeout 180 "$DIFFENV" --no-hot-reload --no-settings "$@" --quit-after-screenshot >"$OUT/$name.out" 2>"$OUT/$name.err" ||
    fail "$name: exit $?: $(tail -2 "$OUT/$name.err")"
}

# The blurred background against the reference at T: stratified, 1024 samples per pixel; prefiltered (its
# pyramid's lookup, then the corrected estimate on the frames the viewer goes on accumulating while it builds).
is_number() { [[ $1 =~ ^-?[0-9]+(\.[0-9]*)?$ || $1 == inf ]]; }
viewer_shot blur --size $S $CAM --background-roughness 0.4 --method stratified --samples 256 --frames 4 \
  --screenshot "$OUT/blur.exr"
viewer_shot blurpre --size $S $CAM --background-roughness 0.4 --method prefiltered --frames 1 --screenshot "$OUT/blurpre.exr"
viewer_shot sharp --size $S $CAM --method prefiltered --frames 1 --screenshot "$OUT/sharp.exr"
timeout 300 "$DIFFENV" reference --size $S $CAM --background-roughness 0.4 --threads 2 -o "$OUT/ref.exr" \
  2>"$OUT/ref.err" || fail "reference: $(tail -2 "$OUT/ref.err")"
p=$("$DIFFENV" compare "$OUT/blur.exr" "$OUT/ref.exr" | value psnr)
is_number "$p" && { [ "$p" = inf ] || gt "$p" 45; } && pass "viewer's blurred background (stratified) = reference: $p dB > 45" ||
  fail "viewer's blurred background (stratified) vs reference: '$p' dB"
p=$("$DIFFENV" compare "$OUT/blurpre.exr" "$OUT/ref.exr" | value psnr)
is_number "$p" && { [ "$p" = inf ] || gt "$p" 40; } && pass "viewer's blurred background (prefiltered) = reference: $p dB > 40" ||
  fail "viewer's blurred background (prefiltered) vs reference: '$p' dB"
p0=$("$DIFFENV" compare "$OUT/sharp.exr" "$OUT/ref.exr" | value psnr)
is_number "$p0" && ! gt "$p0" 35 && pass "the sharp background is far from it: $p0 dB" || fail "sharp vs blurred reference: '$p0'"
python3 -c "import json,sys; sys.exit(0 if json.load(open(sys.argv[1]))['settings']['backgroundRoughness'] == 0.4 else 1)" \
  "$OUT/blur.json" && pass "the recipe holds backgroundRoughness" || fail "recipe: $(head -c 300 "$OUT/blur.json")"

# A debug view's screenshot: the recipe says the view, and render --settings draws it again.
viewer_shot normal --size 96x64 --view normal --frames 1 --screenshot "$OUT/normal.png"
python3 -c "import json,sys; sys.exit(0 if json.load(open(sys.argv[1]))['settings']['view'] == 'normal' else 1)" \
  "$OUT/normal.json" && pass "the recipe says view normal" || fail "recipe view: $(head -c 300 "$OUT/normal.json")"
"$DIFFENV" render --settings "$OUT/normal.json" -o "$OUT/normal-again.png" 2>"$OUT/again.err" || fail "render: $(cat "$OUT/again.err")"
r=$("$DIFFENV" compare "$OUT/normal.png" "$OUT/normal-again.png")
p=$(echo "$r" | value psnr)
{ [ "$p" = inf ] || gt "$p" 40; } && pass "render --settings draws the normal view again ($r)" || fail "normal view again: $r"

# --screenshot-scale 2: 2x the window, the same framing, the recipe says the larger size.
viewer_shot scaled --size 96x64 --screenshot-scale 2 --method prefiltered --frames 1 --screenshot "$OUT/scaled.png"
oiiotool --info "$OUT/scaled.png" | grep -q '192 x  128' && pass "--screenshot-scale 2: 192x128" ||
  fail "scaled size: $(oiiotool --info "$OUT/scaled.png" 2>&1)"
"$DIFFENV" render --settings "$OUT/scaled.json" -o "$OUT/scaled-again.png" 2>"$OUT/sagain.err" || fail "render: $(cat "$OUT/sagain.err")"
r=$("$DIFFENV" compare "$OUT/scaled.png" "$OUT/scaled-again.png")
p=$(echo "$r" | value psnr)
{ [ "$p" = inf ] || gt "$p" 40; } && pass "render --settings of the scaled screenshot draws it again ($r)" || fail "scaled again: $r"
viewer_shot unscaled --size 96x64 --method prefiltered --frames 1 --screenshot "$OUT/unscaled.png"
oiiotool "$OUT/scaled.png" --resize 96x64 -o "$OUT/scaled-down.png"
p=$("$DIFFENV" compare "$OUT/scaled-down.png" "$OUT/unscaled.png" | value psnr)
is_number "$p" && gt "$p" 27 && pass "same framing as the window ($p dB)" || fail "scaled framing: '$p' dB"
finish
