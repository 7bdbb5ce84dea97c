#!/usr/bin/env bash
# figures_test.sh — the paper's figures as named scenes: `render --scene figure5|figure6` render (small sizes),
# in fig 6 the blur grows strictly from left to right (high-frequency energy inside each sphere falls), the
# t labels are in the PNG, a named scene's defaults give way to explicit flags, and bad uses exit 2.
source "$(dirname "$0")/lib.sh"
PNG=(python3 "$(dirname "$0")/png_tool.py")
TIME_LIMIT=${TIME_LIMIT:-300}

# fig 5: a checker sphere in the shipped courtyard HDRI (found in the repository itself, nothing beside it).
expect_ok fig5 env -u DIFFENV_HDRI_DIR "$DIFFENV" render --scene figure5 --size 200x150 --samples 16 -o "$OUT/fig5.png"
[ "$("${PNG[@]}" size "$OUT/fig5.png")" = "200x150" ] && pass "fig5 is 200x150" || fail "fig5 size: $("${PNG[@]}" size "$OUT/fig5.png")"
expect_ok fig5_explicit "$DIFFENV" render sphere --env courtyard --checker 0,0.55 --checker-scale 8 --camera 30,18,3.55 \
  --size 200x150 --samples 16 -o "$OUT/fig5-explicit.png"
r=$(rmse "$OUT/fig5.png" "$OUT/fig5-explicit.png")
[ "$r" = "0" ] && pass "figure5 = sphere, courtyard, checker 0/0.55 x 8, camera 30,18,3.55" || fail "figure5 vs its spelled-out flags: rmse $r"
expect_ok fig5_builtin "$DIFFENV" render --scene figure5 --env builtin --size 200x150 --samples 16 -o "$OUT/fig5-builtin.png"
r=$(rmse "$OUT/fig5.png" "$OUT/fig5-builtin.png")
at_least "$r" 0.01 && pass "--env overrides figure5's environment (rmse $r)" || fail "--env builtin did not change figure5 (rmse $r)"
expect_ok fig5_exr "$DIFFENV" render --scene figure5 --size 64x48 --samples 4 -o "$OUT/fig5.exr"
expect_ok courtyard_by_name env -u DIFFENV_HDRI_DIR "$DIFFENV" render --env courtyard --size 32x24 --samples 1 -o "$OUT/courtyard.png"

# fig 6: a wide row of five spheres by default.
expect_ok fig6_default "$DIFFENV" render --scene figure6 --samples 2 -o "$OUT/fig6-default.png"
[ "$("${PNG[@]}" size "$OUT/fig6-default.png")" = "1000x260" ] && pass "fig6 default size 1000x260" ||
  fail "fig6 default size: $("${PNG[@]}" size "$OUT/fig6-default.png")"
expect_ok fig6_size "$DIFFENV" render --scene figure6 --size 300x100 --samples 2 -o "$OUT/fig6-size.png"
[ "$("${PNG[@]}" size "$OUT/fig6-size.png")" = "300x100" ] && pass "--size overrides fig6's" || fail "fig6 --size 300x100 gave $("${PNG[@]}" size "$OUT/fig6-size.png")"

# The blur: 400x104, 64 spp x 8 frames, spheres on a transparent background (their discs from alpha).
expect_ok fig6 "$DIFFENV" render --scene figure6 --size 400x104 --samples 64 --frames 8 --no-background -o "$OUT/fig6.png"
m=$("${PNG[@]}" blur "$OUT/fig6.png")
echo "fig6: $m"
n=$(echo "$m" | sed -n 's/.*spheres=\([0-9]*\).*/\1/p')
e=$(echo "$m" | sed -n 's/.*energy=\([^ ]*\).*/\1/p')
[ "$n" = "5" ] && pass "fig6: five spheres" || fail "fig6: $n spheres found"
if awk -v list="$e" 'BEGIN { n = split(list, v, ","); if (n != 5) exit 1; for (i = 2; i <= n; i++) if (!(v[i] + 0 < v[i-1] + 0)) exit 1;
                             exit !(v[1] > 3 * v[n]) }'; then
  pass "fig6: high-frequency energy falls strictly left to right, t = 0 .. 0.8 ($e)"
else
  fail "fig6: energy not strictly falling left to right, or t = 0 not 3x t = 0.8 ($e)"
fi
# The labels: white text below the spheres, only when the spheres show their own t; none in EXR output.
# Antialiased 13 px glyphs: count near-white pixels (each channel >= 175; the spheres end above the band).
w=$("${PNG[@]}" white "$OUT/fig6.png" 0 80 400 24 80 | sed 's/white=//')
gt() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a + 0 > b + 0) }'; }
gt "$w" 100 && pass "fig6: t labels under the spheres ($w white pixels)" || fail "fig6: no labels ($w white pixels)"
expect_ok fig6_uniform "$DIFFENV" render --scene figure6 --size 400x104 --samples 2 --seed 1 --roughness 0.3 --no-background -o "$OUT/fig6-uniform.png"
w=$("${PNG[@]}" white "$OUT/fig6-uniform.png" 0 80 400 24 80 | sed 's/white=//')
[ "$w" -eq 0 ] && pass "fig6 --roughness 0.3: no t labels" || fail "fig6 --roughness 0.3: $w label pixels"
expect_ok fig6_exr "$DIFFENV" render --scene figure6 --size 400x104 --samples 2 --no-background -o "$OUT/fig6-2.exr"
expect_ok fig6_png "$DIFFENV" render --scene figure6 --size 400x104 --samples 2 --no-background -o "$OUT/fig6-2.png"
expect_ok fig6_uniform_exr "$DIFFENV" render --scene figure6 --size 400x104 --samples 2 --roughness 0.3 --no-background -o "$OUT/fig6-uniform.exr"
labelled=$(psnr "$OUT/fig6-2.exr" "$OUT/fig6-2.png")
plain=$(psnr "$OUT/fig6-uniform.exr" "$OUT/fig6-uniform.png")
at_least "$plain" 50 && below "$labelled" 35 && pass "labels in the PNG only: EXR vs PNG $labelled dB (without labels: $plain dB)" ||
  fail "EXR vs PNG: $labelled dB with labels, $plain dB without (want < 35 and >= 50)"
# The CPU reference takes the named scene too.
expect_ok fig6_reference "$DIFFENV" reference --scene figure6 --size 40x10 --density 0.5 -o "$OUT/fig6-ref.exr"

expect_input_error unknown_named "$DIFFENV" render --scene figure7 -o "$OUT/x.png"
expect_input_error scene_twice "$DIFFENV" render sphere --scene figure5 -o "$OUT/x.png"
expect_input_error fig5_roughness_and_checker "$DIFFENV" render --scene figure5 --roughness 0.2 --checker 0,1 -o "$OUT/x.png"
[ -e "$OUT/x.png" ] && fail "a refused command wrote its output"
finish
