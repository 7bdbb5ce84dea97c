#!/usr/bin/env bash
# real_assets_test.sh — every shipped glTF model and HDRI (assets/) and the .hdr copies in tests/data renders without error.
source "$(dirname "$0")/lib.sh"
TIME_LIMIT=120

n=0
while IFS= read -r model; do
  name=$(basename "$model")
  expect_ok "model_$name" "$DIFFENV" render "$model" --size 160x120 --samples 4 -o "$OUT/$name.png"
  n=$((n + 1))
done < <(find "$ASSETS/gltf" -name '*.gltf' -o -name '*.glb' | sort)
[ $n -ge 8 ] || fail "found only $n models"

n=0
for env in "$ASSETS"/hdri/*.exr "$DATA"/hdri/*.hdr; do
  name=$(basename "$env")
  expect_ok "env_$name" "$DIFFENV" render --env "$env" --size 160x120 --samples 4 -o "$OUT/$name.png"
  n=$((n + 1))
done
[ $n -ge 8 ] || fail "found only $n environments"

# Numerically hard but valid inputs load and render finite, non-negative pixels.
expect_ok hard_env "$DIFFENV" render --env "$DATA/hard/nan-inf-negative.exr" --size 64x48 -o "$OUT/hard_env.exr"
expect_ok hard_model "$DIFFENV" render "$DATA/hard/nan-transform.gltf" --size 64x48 -o "$OUT/hard_model.exr"
for f in hard_env hard_model; do
  stats=$(oiiotool --stats "$OUT/$f.exr")
  echo "$stats" | grep 'NanCount' | grep -qv ' 0 0 0 0' && fail "$f has NaN pixels"
  echo "$stats" | grep 'InfCount' | grep -qv ' 0 0 0 0' && fail "$f has Inf pixels"
  echo "$stats" | grep 'Stats Min' | grep -q -- ' -' && fail "$f has negative pixels"
done
finish
