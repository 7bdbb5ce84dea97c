#!/usr/bin/env bash
# gltf_extensions_test.sh — TEXCOORD_1, KHR_materials_pbrSpecularGlossiness, KHR_draco_mesh_compression and
# EXT_meshopt_compression end to end (tests/data/gltf, made by build/make_test_gltf): each loads and renders,
# `render` agrees with `reference`, each feature changes the image it should, the compressed spheres equal the
# plain one, and each broken twin (tests/data/bad/gltf) is refused with one line naming the file and the cause.
source "$(dirname "$0")/lib.sh"
TIME_LIMIT=300
G="$DATA/gltf"
BAD="$DATA/bad/gltf"
S=(--size 40x30 --camera 30,20,0)  # small: the references of rough surfaces cost seconds per 100 pixels

# A copy of a .glb with its JSON changed by a Python expression on `j` (the BIN chunk kept).
edit_glb() {  # IN OUT PYTHON
  python3 - "$1" "$2" "$3" <<'PY'
import json, struct, sys
data = open(sys.argv[1], "rb").read()
n = struct.unpack_from("<I", data, 12)[0]
j = json.loads(data[20:20 + n])
exec(sys.argv[3])
text = json.dumps(j).encode()
text += b" " * (-len(text) % 4)
rest = data[20 + n:]
open(sys.argv[2], "wb").write(b"glTF" + struct.pack("<II", 2, 20 + len(text) + len(rest)) +
                              struct.pack("<II", len(text), 0x4E4F534A) + text + rest)
PY
}

# GPU (1024 samples per pixel) against the CPU ground truth, material roughness, base colour tint.
for name in texcoord1 specgloss draco meshopt; do
  f="$G/$name.glb"
  expect_ok "render_$name" "$DIFFENV" render "$f" "${S[@]}" --tint basecolor --samples 128 --frames 8 -o "$OUT/$name.exr"
  expect_ok "reference_$name" "$DIFFENV" reference "$f" "${S[@]}" --tint basecolor -o "$OUT/$name-ref.exr"
  p=$(psnr "$OUT/$name.exr" "$OUT/$name-ref.exr")
  at_least "$p" 35 && pass "$name: render vs reference $p dB >= 35" || fail "$name: render vs reference $p dB < 35"
  grep -q . "$OUT/render_$name.err" && grep -v -e '^diffenv: warning' "$OUT/render_$name.err" | grep -q . &&
    fail "$name: unexpected output: $(head -2 "$OUT/render_$name.err")"
done

# TEXCOORD_1 matters: the same file with every texture on TEXCOORD_0 renders differently (the reference reads
# the same sets, or it would not agree above).
edit_glb "$G/texcoord1.glb" "$OUT/set0.glb" '
for m in j["materials"]:
    for slot in [m["pbrMetallicRoughness"]["metallicRoughnessTexture"], m["normalTexture"]]:
        slot["texCoord"] = 0
        slot.get("extensions", {}).get("KHR_texture_transform", {}).pop("texCoord", None)'
expect_ok render_set0 "$DIFFENV" render "$OUT/set0.glb" "${S[@]}" --tint basecolor --samples 128 --frames 8 -o "$OUT/set0.exr"
p=$(psnr "$OUT/set0.exr" "$OUT/texcoord1.exr")
below "$p" 30 && pass "TEXCOORD_1 changes the image ($p dB from the TEXCOORD_0 copy)" ||
  fail "TEXCOORD_1 changes too little ($p dB from the TEXCOORD_0 copy)"

# Spec-gloss matters: without the extension the file's pbrMetallicRoughness (a mirror) is drawn.
edit_glb "$G/specgloss.glb" "$OUT/metal.glb" 'del j["materials"][0]["extensions"]; j.pop("extensionsUsed")'
expect_ok render_metal "$DIFFENV" render "$OUT/metal.glb" "${S[@]}" --tint basecolor --samples 128 --frames 8 -o "$OUT/metal.exr"
p=$(psnr "$OUT/metal.exr" "$OUT/specgloss.exr")
below "$p" 30 && pass "spec-gloss changes the image ($p dB from the metal-rough reading)" ||
  fail "spec-gloss changes too little ($p dB)"

# The compressed spheres are the plain one, within their quantisation (same samples).
expect_ok render_plain "$DIFFENV" render "$G/sphere.glb" "${S[@]}" --tint basecolor --samples 128 --frames 8 -o "$OUT/sphere.exr"
for name in draco meshopt; do
  p=$(psnr "$OUT/$name.exr" "$OUT/sphere.exr")
  at_least "$p" 40 && pass "$name = plain sphere ($p dB)" || fail "$name differs from the plain sphere ($p dB)"
done

# The broken twins: one line naming the file and the cause, exit 2, in render and reference.
check_refused() {  # FILE CAUSE
  local name; name=$(basename "$1" .glb)
  expect_input_error "bad_$name" "$DIFFENV" render "$1" --size 32x24 -o "$OUT/bad.png"
  grep -qF "$(basename "$1"): " "$OUT/bad_$name.err" && grep -qF "$2" "$OUT/bad_$name.err" &&
    pass "bad_$name names the file and says '$2'" || fail "bad_$name: $(cat "$OUT/bad_$name.err")"
  expect_input_error "bad_ref_$name" "$DIFFENV" reference "$1" --size 8x6 -o "$OUT/bad.exr"
}
check_refused "$BAD/draco-truncated.glb" "cannot be decoded"
check_refused "$BAD/draco-lying-count.glb" "points but the POSITION accessor has"
check_refused "$BAD/meshopt-truncated.glb" "EXT_meshopt_compression data cannot be decoded"
check_refused "$BAD/meshopt-lying-count.glb" "EXT_meshopt_compression data cannot be decoded"
check_refused "$BAD/texcoord1-count.glb" "TEXCOORD_1 has"
check_refused "$BAD/specgloss-texture.glb" "specularGlossinessTexture refers to texture 5"
[ -e "$OUT/bad.png" ] || [ -e "$OUT/bad.exr" ] && fail "a refused input still wrote an output file"
finish
