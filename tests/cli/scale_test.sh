#!/usr/bin/env bash
# scale_test.sh — render --settings shot.json --scale K renders the recipe's framing at K times its size: the
# same image as a render at that size from the same camera (not an upscale); too large or a bad K exits 2.
source "$(dirname "$0")/lib.sh"
TIME_LIMIT=300
RECIPE=$DATA/compat/recipe.json  # 96x64, a camera of its own, 3 frames (diffenv 0.1.0)
cd "$OUT" || exit 1

expect_ok one "$DIFFENV" render --settings "$RECIPE" -o "$OUT/one.png"
expect_ok scale2 "$DIFFENV" render --settings "$RECIPE" --scale 2 -o "$OUT/scale2.png"
expect_ok size2 "$DIFFENV" render --settings "$RECIPE" --size 192x128 -o "$OUT/size2.png"
oiiotool --info "$OUT/scale2.png" | grep -q '192 x  128' && pass "--scale 2 of 96x64 is 192x128" ||
  fail "--scale 2 size: $(oiiotool --info "$OUT/scale2.png")"
cmp -s "$OUT/scale2.png" "$OUT/size2.png" && pass "--scale 2 = the render at 192x128 from the same camera" ||
  fail "--scale 2 differs from --size 192x128: $("$DIFFENV" compare "$OUT/scale2.png" "$OUT/size2.png")"
# Not an upscale: the 1x image enlarged is another (blurrier) image.
oiiotool "$OUT/one.png" --resize 192x128 -o "$OUT/up.png"
pu=$(psnr "$OUT/up.png" "$OUT/scale2.png")
[ "$pu" != "inf" ] && is_number "$pu" && pass "not an upscale of the 1x image ($pu dB)" || fail "--scale 2 vs upscale: $pu"
# The same framing: the 2x image shrunk is the 1x one (the prefiltered estimator's first frame, which has no
# noise to tell them apart); the 2x render of another camera, shrunk, is not.
NOISELESS=(--method prefiltered --frames 1)
expect_ok one_pre "$DIFFENV" render --settings "$RECIPE" "${NOISELESS[@]}" -o "$OUT/one_pre.png"
expect_ok scale2_pre "$DIFFENV" render --settings "$RECIPE" "${NOISELESS[@]}" --scale 2 -o "$OUT/scale2_pre.png"
expect_ok other "$DIFFENV" render --settings "$RECIPE" "${NOISELESS[@]}" --scale 2 --camera 80,10,3 -o "$OUT/other.png"
oiiotool "$OUT/scale2_pre.png" --resize 96x64 -o "$OUT/down.png"
oiiotool "$OUT/other.png" --resize 96x64 -o "$OUT/otherdown.png"
pd=$(psnr "$OUT/down.png" "$OUT/one_pre.png")
at_least "$pd" 27 && pass "same framing: the 2x image shrunk is the 1x one ($pd dB)" || fail "framing: $pd dB < 27"
po=$(psnr "$OUT/otherdown.png" "$OUT/one_pre.png")
below "$po" "$pd" && pass "another camera is another image ($po dB < $pd dB)" || fail "another camera: $po dB"

# Bad K, and a K that makes the image larger than 16384 per side: one line, exit 2, no file.
for k in 0 17 -1 two; do
  expect_input_error "bad_$k" "$DIFFENV" render --settings "$RECIPE" --scale "$k" -o "$OUT/bad.png"
done
expect_input_error too_large "$DIFFENV" render --size 9000x10 --scale 2 -o "$OUT/bad.png"
[ ! -e "$OUT/bad.png" ] && pass "no image written for a bad --scale" || fail "bad --scale wrote an image"
finish
