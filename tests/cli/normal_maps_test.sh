#!/usr/bin/env bash
# normal_maps_test.sh — the glTF material flags end to end: --no-normal-maps and --tint none|basecolor in render,
# reference, the viewer's settings and the headless demo; bad values exit 2 with one line; the normal map and the
# base colour are opened only when used (a missing or broken one fails only the run that needs it).
source "$(dirname "$0")/lib.sh"
TIME_LIMIT=120
TWO_DIR="$ASSETS/gltf/TwoSidedPlane/glTF"
TWO="$TWO_DIR/TwoSidedPlane.gltf"
S=(--size 96x72 --camera 20,40,0 --roughness 0.1 --samples 8)

expect_input_error tint_name "$DIFFENV" render --tint sepia -o "$OUT/x.png"
expect_input_error tint_reference "$DIFFENV" reference --tint basecolour -o "$OUT/x.exr"
expect_input_error tint_viewer "$DIFFENV" --tint red --print-settings --no-settings
expect_input_error no_normal_maps_value "$DIFFENV" render --no-normal-maps=maybe -o "$OUT/x.png"

expect_ok render_help "$DIFFENV" render --help
for f in --no-normal-maps --tint; do grep -q -- "$f" "$OUT/render_help.out" || fail "render --help does not list $f"; done

# The same model with and without its normal map, and tinted: three different images, each deterministic.
expect_ok with_map "$DIFFENV" render "$TWO" "${S[@]}" -o "$OUT/with.png"
expect_ok without_map "$DIFFENV" render "$TWO" "${S[@]}" --no-normal-maps -o "$OUT/without.png"
expect_ok tinted "$DIFFENV" render "$TWO" "${S[@]}" --tint basecolor -o "$OUT/tinted.png"
expect_ok untinted "$DIFFENV" render "$TWO" "${S[@]}" --tint none -o "$OUT/untinted.png"
cmp -s "$OUT/with.png" "$OUT/untinted.png" && pass "--tint none is the default" || fail "--tint none differs from the default"
cmp -s "$OUT/with.png" "$OUT/without.png" && fail "--no-normal-maps changes nothing" || pass "--no-normal-maps changes the image"
p=$(psnr "$OUT/with.png" "$OUT/tinted.png")
at_least "$p" 30 && fail "--tint basecolor changes too little ($p dB)" || pass "--tint basecolor changes the image ($p dB)"
"$DIFFENV" render "$TWO" "${S[@]}" --tint basecolor -o "$OUT/tinted2.png" 2>/dev/null
cmp -s "$OUT/tinted.png" "$OUT/tinted2.png" && pass "tinted render is deterministic" || fail "two tinted renders differ"
# The tint is the base colour: the wood's red dominates where the untinted plane mirrors the blue sky.
python3 - "$OUT/tinted.png" "$OUT/with.png" <<'PY' && pass "the tint turns the sky's blue to the wood's red" || fail "the tinted plane is not red-brown"
import subprocess, sys
def mean(f):
    out = subprocess.run(["oiiotool", f, "--cut", "24x16+36+30", "--printstats"], capture_output=True, text=True).stdout
    line = [l for l in out.splitlines() if "Stats Avg" in l][0]
    return [float(x) for x in line.split(":")[1].split()[:3]]
t, w = mean(sys.argv[1]), mean(sys.argv[2])
sys.exit(0 if t[0] > 1.5 * t[2] and w[2] > 1.5 * w[0] else 1)
PY
expect_ok reference_flags "$DIFFENV" reference "$TWO" --size 32x24 --camera 20,40,0 --roughness 0 --tint basecolor \
  --no-normal-maps -o "$OUT/ref.exr"

# The viewer's settings take both flags (and print them without opening a window).
expect_ok viewer_settings "$DIFFENV" --no-settings --print-settings --no-normal-maps --tint basecolor
grep -q '"normalMaps": false' "$OUT/viewer_settings.out" || fail "viewer settings: normalMaps not false: $(cat "$OUT/viewer_settings.out")"
grep -q '"tint": "basecolor"' "$OUT/viewer_settings.out" || fail "viewer settings: tint not basecolor"
expect_ok viewer_defaults "$DIFFENV" --no-settings --print-settings
grep -q '"normalMaps": true' "$OUT/viewer_defaults.out" && grep -q '"tint": "none"' "$OUT/viewer_defaults.out" \
  && pass "viewer defaults: normal maps on, no tint" || fail "viewer defaults: $(cat "$OUT/viewer_defaults.out")"

# Load only what is used: a copy of the model without its normal map renders with --no-normal-maps and
# fails (one line, naming the image) without; a broken base colour fails only with --tint basecolor.
mkdir -p "$OUT/model"
cp "$TWO_DIR"/TwoSidedPlane.gltf "$TWO_DIR"/TwoSidedPlane.bin "$TWO_DIR"/TwoSidedPlane_MetallicRoughness.png "$OUT/model/"
echo "not a png" >"$OUT/model/TwoSidedPlane_BaseColor.png"
M="$OUT/model/TwoSidedPlane.gltf"
expect_input_error missing_normal_map "$DIFFENV" render "$M" "${S[@]}" -o "$OUT/m.png"
grep -q "TwoSidedPlane_Normal.png" "$OUT/missing_normal_map.err" || fail "the error does not name the normal map"
expect_ok missing_normal_map_off "$DIFFENV" render "$M" "${S[@]}" --no-normal-maps -o "$OUT/m.png"
expect_input_error broken_base_colour "$DIFFENV" render "$M" "${S[@]}" --no-normal-maps --tint basecolor -o "$OUT/m.png"
grep -q "not a PNG or JPEG" "$OUT/broken_base_colour.err" || fail "the error does not say why: $(cat "$OUT/broken_base_colour.err")"

# The headless demo takes them too.
expect_ok demo_flags "$DIFFENV" --demo --headless --frames 1 --size 64x36 --tint basecolor --no-normal-maps "$TWO" \
  -o "$OUT/demo"
[ -f "$OUT/demo/frame_00000.png" ] && pass "demo frame written" || fail "no demo frame"
finish
