#!/usr/bin/env bash
# bad_inputs_test.sh — every crafted bad file is refused: exit 2, one line naming the file, no crash, no hang.
source "$(dirname "$0")/lib.sh"
TIME_LIMIT=30

for f in "$DATA"/bad/gltf/*.gltf "$DATA"/bad/gltf/*.glb; do
  name=$(basename "$f")
  expect_input_error "gltf_$name" "$DIFFENV" render "$f" --size 32x32 -o "$OUT/x.png"
  grep -qF "$name" "$OUT/gltf_$name.err" || fail "gltf_$name: message does not name the file"
  expect_input_error "ref_gltf_$name" "$DIFFENV" reference "$f" --size 8x8 -o "$OUT/x.exr"
done
for f in "$DATA"/bad/hdr/*.hdr; do
  name=$(basename "$f")
  expect_input_error "hdr_$name" "$DIFFENV" render --env "$f" --size 32x32 -o "$OUT/x.png"
  grep -qF "$name" "$OUT/hdr_$name.err" || fail "hdr_$name: message does not name the file"
  expect_input_error "cmp_$name" "$DIFFENV" compare "$f" "$f"
done
[ -e "$OUT/x.png" ] || [ -e "$OUT/x.exr" ] && fail "a refused input still wrote an output file"
finish
