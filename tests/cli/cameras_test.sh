#!/usr/bin/env bash
# cameras_test.sh — glTF cameras in render: --camera-index 1 of tests/data/gltf/cameras.glb differs from camera 0
# and equals the orbit camera at that camera's pose (--camera 60,30,3.2); a settings file's cameraIndex does the same;
# a recipe's exact camera wins unless --camera-index is given; an orthographic camera is drawn with a note; an index
# the model does not have, --camera with --camera-index, and a node naming a missing camera are one line, exit 2.
source "$(dirname "$0")/lib.sh"
TIME_LIMIT=120
M="$DATA/gltf/cameras.glb"
S=(--size 64x48 --roughness 0 --env "$DATA/hdri/studio.hdr")  # a mirror: one lookup per pixel, every detail shows

expect_ok cam0 "$DIFFENV" render "$M" "${S[@]}" --camera-index 0 -o "$OUT/cam0.png"
expect_ok cam1 "$DIFFENV" render "$M" "${S[@]}" --camera-index 1 -o "$OUT/cam1.png"
expect_ok pose1 "$DIFFENV" render "$M" "${S[@]}" --camera 60,30,3.2 -o "$OUT/pose1.png"
expect_ok orbit "$DIFFENV" render "$M" "${S[@]}" --camera-index none -o "$OUT/orbit.png"
p=$(psnr "$OUT/cam0.png" "$OUT/cam1.png")
below "$p" 25 && pass "camera 1 differs from camera 0 ($p dB)" || fail "camera 1 looks like camera 0 ($p dB)"
p=$(psnr "$OUT/cam1.png" "$OUT/pose1.png")
at_least "$p" 50 && pass "camera 1 = --camera 60,30,3.2 ($p dB)" || fail "camera 1 vs its pose: $p dB < 50"
p=$(psnr "$OUT/orbit.png" "$OUT/cam1.png")
below "$p" 25 && pass "none: the orbit camera ($p dB from camera 1)" || fail "--camera-index none drew camera 1 ($p dB)"
grep -q . "$OUT/cam1.err" && fail "camera 1: unexpected output: $(head -2 "$OUT/cam1.err")"

# The orthographic camera: drawn, with a one-line note.
expect_ok cam2 "$DIFFENV" render "$M" "${S[@]}" --camera-index 2 -o "$OUT/cam2.png"
grep -q "^diffenv: warning: cameras.glb: camera 2 (top): orthographic" "$OUT/cam2.err" &&
  pass "orthographic: $(cat "$OUT/cam2.err")" || fail "orthographic: no note: $(cat "$OUT/cam2.err")"
p=$(psnr "$OUT/cam2.png" "$OUT/cam0.png")
below "$p" 25 && pass "camera 2 is its own view ($p dB from camera 0)" || fail "camera 2 looks like camera 0 ($p dB)"

# The settings file and the recipe: cameraIndex is a setting; a recipe's exact camera wins unless a flag says.
printf '{"model": "%s", "cameraIndex": 1}\n' "$M" >"$OUT/viewer.json"
expect_ok settings "$DIFFENV" render --settings "$OUT/viewer.json" "${S[@]}" -o "$OUT/settings.png"
p=$(psnr "$OUT/settings.png" "$OUT/cam1.png")
at_least "$p" 99 && pass "settings file's cameraIndex 1 = --camera-index 1 ($p dB)" || fail "settings file: $p dB"
python3 - "$M" "$OUT/recipe.json" <<'PY'
import json, sys
json.dump({"settings": {"model": sys.argv[1], "cameraIndex": 1},
           "camera": {"yawDeg": 60, "pitchDeg": 30, "distance": 3.2, "target": [0, 0, 0], "radius": 1, "fovYDeg": 40},
           "width": 64, "height": 48}, open(sys.argv[2], "w"))
PY
sed -i 's/"yawDeg": 60/"yawDeg": 0/' "$OUT/recipe.json"  # the exact camera is not camera 1's
expect_ok recipe "$DIFFENV" render --settings "$OUT/recipe.json" "${S[@]}" -o "$OUT/recipe.png"
expect_ok recipe_index "$DIFFENV" render --settings "$OUT/recipe.json" "${S[@]}" --camera-index 1 -o "$OUT/recipe-index.png"
p=$(psnr "$OUT/recipe.png" "$OUT/cam1.png")
below "$p" 25 && pass "a recipe's exact camera wins over its cameraIndex ($p dB from camera 1)" || fail "recipe: $p dB"
p=$(psnr "$OUT/recipe-index.png" "$OUT/cam1.png")
at_least "$p" 99 && pass "--camera-index over a recipe ($p dB)" || fail "--camera-index over a recipe: $p dB"

# Bad indices: one line naming the count, exit 2, before any image is written.
expect_input_error too_big "$DIFFENV" render "$M" "${S[@]}" --camera-index 3 -o "$OUT/bad.png"
grep -q "cameras.glb: camera index 3: the model has 3 cameras (0 .. 2)" "$OUT/too_big.err" && pass "names the count" ||
  fail "message: $(cat "$OUT/too_big.err")"
expect_input_error sphere_none "$DIFFENV" render sphere "${S[@]}" --camera-index 0 -o "$OUT/bad.png"
grep -q "the model has no cameras" "$OUT/sphere_none.err" || fail "sphere: $(cat "$OUT/sphere_none.err")"
expect_input_error negative "$DIFFENV" render "$M" "${S[@]}" --camera-index -1 -o "$OUT/bad.png"
expect_input_error both "$DIFFENV" render "$M" "${S[@]}" --camera-index 1 --camera 0,0,3 -o "$OUT/bad.png"
expect_input_error bad_node "$DIFFENV" render "$DATA/bad/gltf/camera-index.glb" "${S[@]}" -o "$OUT/bad.png"
grep -q "node 2 refers to camera 3 (there are 3)" "$OUT/bad_node.err" || fail "bad node: $(cat "$OUT/bad_node.err")"
[ -e "$OUT/bad.png" ] && fail "an image was written for a bad index"
finish
