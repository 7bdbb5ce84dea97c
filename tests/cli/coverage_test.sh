#!/usr/bin/env bash
# coverage_test.sh — `reference` covers exactly the pixels `render` (the rasteriser) covers: the alpha masks of
# the two are identical, pixel for pixel, on every shipped sample model, the glTF test assets (tests/data/gltf)
# and on hard geometry made here (make_hard_geometry.py: slivers, shared edges, grazing silhouettes, triangles
# across the near plane, edges and vertices exactly on pixel centres), from several cameras. Mirror shading
# (t = 0) keeps the reference fast; coverage does not depend on the roughness. `compare` adds the count
# (coverage_differs=N) when N > 0; both images have alpha (checked), so no count means 0 (masks alike, or
# both covered everywhere).
source "$(dirname "$0")/lib.sh"
TIME_LIMIT=120
HARD=$OUT/hard
W=64 H=48 D=1.5   # pixel_edges.gltf is made for this view: --camera 0,0,$D at ${W}x$H
python3 "$ROOT/tests/cli/make_hard_geometry.py" "$HARD" $W $H $D || fail "make_hard_geometry.py failed"

checked=0
covered=0
# mask NAME SIZE MODEL [FLAGS...]: renders MODEL both ways without background and compares the masks.
mask() {
  local name=$1 size=$2 model=$3; shift 3
  local flags=(--size "$size" --roughness 0 --no-background "$@")
  run_capture "$name.gpu" "$DIFFENV" render "$model" "${flags[@]}" --samples 1 -o "$OUT/$name.gpu.exr"
  [ $RC -eq 0 ] || { fail "$name: render exit $RC: $(tail -2 "$OUT/$name.gpu.err")"; return; }
  run_capture "$name.ref" "$DIFFENV" reference "$model" "${flags[@]}" -o "$OUT/$name.ref.exr"
  [ $RC -eq 0 ] || { fail "$name: reference exit $RC: $(tail -2 "$OUT/$name.ref.err")"; return; }
  local line n
  line=$("$DIFFENV" compare "$OUT/$name.gpu.exr" "$OUT/$name.ref.exr" 2>&1)
  n=$(echo "$line" | sed -n 's/.*coverage_differs=\([0-9]*\).*/\1/p')
  echo "$line" | grep -q '^rmse=' && n=${n:-0}
  # One oiiotool (each costs ~0.45 s CPU to start) for both images: their channel counts (both with 4:
  # compare counts coverage only then) and the covered fraction, the reference's mean alpha ("Stats Avg: r g b a").
  local stats px alpha
  stats=$(oiiotool --stats "$OUT/$name.gpu.exr" "$OUT/$name.ref.exr")
  alpha=$(echo "$stats" | grep -c ' 4 channel')
  px=$(echo "$stats" | sed -n 's/.*Stats Avg: [^ ]* [^ ]* [^ ]* \([^ ]*\).*/\1/p' | tail -1)
  checked=$((checked + 1))
  if [ -z "$n" ]; then fail "$name: compare failed: $line"
  elif [ $alpha -ne 2 ]; then fail "$name: an image without alpha"
  elif [ "$n" -ne 0 ]; then fail "$name: $n pixels covered differently ($line)"
  else pass "$name: masks identical (covered fraction $px; $line)"; awk -v p="$px" 'BEGIN { exit !(p > 0) }' && covered=$((covered + 1)); fi
}

# Every shipped sample model and the glTF test assets (TEXCOORD_1, spec-gloss, Draco, meshopt), from the
# default camera and two others (one close, one from below).
while IFS= read -r model; do
  base=$(basename "$model")
  mask "$base" 160x120 "$model"
  mask "$base.close" 96x72 "$model" --camera 75,-35,1.2
  mask "$base.below" 120x80 "$model" --camera 200,-70,2.5
done < <(find "$ASSETS/gltf" "$DATA/gltf" -name '*.gltf' -o -name '*.glb' | sort)
mask sphere 160x120 sphere
mask sphere.edge 97x61 sphere --camera 13,89,1.1

# Hard geometry.
mask slivers 160x120 "$HARD/slivers.gltf" --camera 0,0,2
mask slivers.tilted 160x120 "$HARD/slivers.gltf" --camera 40,25,2
mask shared_edges 160x120 "$HARD/shared_edges.gltf" --camera 0,0,1.6
mask shared_edges.tilted 128x96 "$HARD/shared_edges.gltf" --camera 70,50,1.4
mask grazing 160x120 "$HARD/grazing.gltf" --camera 0,0,2
mask grazing.above 160x120 "$HARD/grazing.gltf" --camera 0,1,2
mask near_plane 160x120 "$HARD/near_plane.gltf" --camera 30,5,0.2
mask near_plane.down 120x90 "$HARD/near_plane.gltf" --camera 200,40,0.05
mask pixel_edges ${W}x$H "$HARD/pixel_edges.gltf" --camera 0,0,$D

# The control: mirroring a coarser grid than the device's (the Vulkan minimum, 4 bits) must be seen.
run_capture control.ref "$DIFFENV" reference "$HARD/slivers.gltf" --size 160x120 --camera 0,0,2 --roughness 0 \
  --no-background --subpixel-bits 4 -o "$OUT/control.ref.exr"
n=$("$DIFFENV" compare "$OUT/slivers.gpu.exr" "$OUT/control.ref.exr" | sed -n 's/.*coverage_differs=\([0-9]*\).*/\1/p')
if [ -n "$n" ] && [ "$n" -gt 0 ]; then pass "control: 4 sub-pixel bits instead of 8 cover $n pixels differently"
else fail "control: 4 sub-pixel bits gave '$n' differently covered pixels: the test cannot see a difference"; fi

[ $checked -ge 30 ] || fail "only $checked pairs compared"
[ $covered -ge 25 ] || fail "only $covered of $checked views show anything: the test would not see a difference"
finish
