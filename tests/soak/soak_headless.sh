#!/usr/bin/env bash
# soak_headless.sh — 10 000 frames in one process (`render --frames 10000`, 96x96, 4 samples per pixel, the
# Cube model with its roughness texture, validation layer on): resident memory sampled about 50 times a second must
# be flat after warm-up (growth <= SOAK_RSS_BOUND_MB, default 4 MB, from the end of warm-up, the first 25% of
# the run and at least 1 s of start-up, to the end), the
# run must end with exit 0 and no validation message (any leaked Vulkan object is one, reported when the
# device and instance are destroyed), and the running mean must stay sane: finite, and close to a
# 1000-frame mean of the same view (the precise drift analysis is the numerics tests' job).
# $1 diffenv, $2 the source tree, $3 output folder.
source "$(dirname "$0")/../cli/lib.sh"
source "$(dirname "$0")/rss.sh"
HERE=$(cd "$(dirname "$0")" && pwd)
export DIFFENV_VALIDATION=1
FRAMES=${SOAK_FRAMES:-10000}
BOUND=${SOAK_RSS_BOUND_MB:-4}
MODEL="$ASSETS/gltf/Cube/glTF/Cube.gltf"
[ -f "$MODEL" ] || { fail "$MODEL missing from the source tree"; finish; }
ARGS=("$MODEL" --size 96x96 --samples 4 --seed 7)

start=$(date +%s)
"$DIFFENV" render "${ARGS[@]}" --frames "$FRAMES" -o "$OUT/soak.exr" >"$OUT/soak.out" 2>"$OUT/soak.err" &
pid=$!
sample_rss $pid "$OUT/rss.txt" 0.02
wait $pid
rc=$?
secs=$(( $(date +%s) - start ))
read -r growth peak base samples < <(rss_growth "$OUT/rss.txt" 0.25 1000)
echo "soak_headless: $FRAMES frames in $secs s, exit $rc; RSS after warm-up $base MB, growth $growth MB (bound $BOUND MB), peak $peak MB, $samples samples"
echo "frames=$FRAMES secs=$secs rc=$rc base_mb=$base growth_mb=$growth peak_mb=$peak bound_mb=$BOUND samples=$samples" >"$OUT/summary.txt"
[ $rc -eq 0 ] && pass "$FRAMES frames: exit 0" || fail "$FRAMES frames: exit $rc: $(tail -3 "$OUT/soak.err")"
grep -qi "validation" "$OUT/soak.err" "$OUT/soak.out" && fail "validation messages: $(grep -m2 -i validation "$OUT/soak.err" "$OUT/soak.out")" ||
  pass "no validation message (no leaked Vulkan object at exit)"
[ "$samples" -ge 10 ] 2>/dev/null && pass "$samples RSS samples after warm-up" || fail "too few RSS samples ($samples): the run was too short to judge"
awk -v g="$growth" -v b="$BOUND" 'BEGIN { exit !(g != "nan" && g <= b) }' && pass "RSS flat after warm-up: +$growth MB <= $BOUND MB" ||
  fail "RSS grew $growth MB after warm-up (bound $BOUND MB); samples in $OUT/rss.txt"

# Accumulation sanity: the 10 000-frame mean is finite and agrees with a 1000-frame mean of the same view.
expect_ok thousand "$DIFFENV" render "${ARGS[@]}" --frames 1000 -o "$OUT/thousand.exr"
if [ -s "$OUT/soak.exr" ] && [ -s "$OUT/thousand.exr" ]; then
  python3 -c "
import sys; sys.path.insert(0, '$HERE/../robustness'); import run_corpus as r
ok, why = r.exr_finite('$OUT/soak.exr'); print(why); sys.exit(0 if ok else 1)" >"$OUT/finite.txt" 2>&1 &&
    pass "10 000-frame mean is finite" || fail "10 000-frame mean: $(cat "$OUT/finite.txt")"
  cmp=$("$DIFFENV" compare "$OUT/soak.exr" "$OUT/thousand.exr")
  p=$(echo "$cmp" | sed -n 's/.*psnr=\([^ ]*\).*/\1/p')
  echo "10000 vs 1000 frames: $cmp" >>"$OUT/summary.txt"
  at_least "$p" 35 && pass "10 000 vs 1000 frames: $cmp (psnr >= 35 dB)" || fail "10 000 vs 1000 frames drifted apart: $cmp"
fi
finish
