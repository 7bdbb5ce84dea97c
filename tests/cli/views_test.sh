#!/usr/bin/env bash
# views_test.sh — --view roughness|cone|normal|uv shows what the kernel is handed at each pixel: t of a checker
# and of a material, the cone's colour map (with its legend), the sphere's analytic normals, the UVs; the
# display is the value itself (a PNG pixel is round(255 x value)), the background black.
source "$(dirname "$0")/lib.sh"
TIME_LIMIT=300
TOOLS=$(dirname "$0")
CAM="--camera 0,0,3"  # yaw 0, pitch 0: the eye on +Z at 3 radii, looking at the unit sphere (fov 40)

expect_ok checker "$DIFFENV" render --size 64x64 $CAM --checker 0.2,0.7 --checker-scale 4 --view roughness \
  -o "$OUT/checker.png"
expect_ok material "$DIFFENV" render --size 48x48 $CAM --view roughness -o "$OUT/material.png"
expect_ok uniform "$DIFFENV" render --size 48x48 $CAM --roughness 0.6 --view roughness --exposure 3 \
  --tonemap agx -o "$OUT/uniform.png"
expect_ok cone "$DIFFENV" render --size 200x160 $CAM --view cone -o "$OUT/cone.png"
expect_ok normal "$DIFFENV" render --size 64x48 $CAM --view normal -o "$OUT/normal.png"
expect_ok uv "$DIFFENV" render --size 64x64 $CAM --view uv -o "$OUT/uv.png"
expect_ok shaded "$DIFFENV" render --size 64x48 $CAM --view shaded -o "$OUT/shaded.png"
expect_ok default "$DIFFENV" render --size 64x48 $CAM -o "$OUT/default.png"
cmp -s "$OUT/shaded.png" "$OUT/default.png" && pass "--view shaded is the default" || fail "--view shaded differs"

python3 - "$TOOLS" "$OUT" <<'PY' && pass "view pixels hold t, the cone map, the analytic normals, the UVs" || fail "view pixels"
import math, sys
sys.path.insert(0, sys.argv[1])
from png_tool import read_png
out = sys.argv[2]
bad = []

def pixels(name):
    w, h, ch, rows = read_png("%s/%s.png" % (out, name))
    return w, h, [[tuple(r[x * ch:(x + 1) * ch]) for x in range(w)] for r in rows]

# Roughness: every model pixel is one of the checker's t (round(255 t)), both shown; off the model, alpha 0.
w, h, p = pixels("checker")
seen = {}
for row in p:
    for c in row:
        if c[3] == 0:
            if c[:3] != (0, 0, 0): bad.append("background not black: %s" % (c,))
            continue
        v = c[0]
        if not (c[0] == c[1] == c[2]): bad.append("roughness not grey: %s" % (c,))
        k = min((abs(v - 51), 0.2), (abs(v - 178.5), 0.7))
        if k[0] > 1: bad.append("roughness %d is neither 0.2 nor 0.7" % v)
        seen[k[1]] = seen.get(k[1], 0) + 1
if len(seen) != 2 or min(seen.values()) < 100: bad.append("checker values seen: %s" % seen)
for name, t in (("material", 0.25), ("uniform", 0.6)):  # the sphere's roughnessFactor; --roughness (no tone curve)
    w, h, p = pixels(name)
    vals = {c[0] for row in p for c in row if c[3] > 0}
    if not vals or max(abs(v - 255 * t) for v in vals) > 1: bad.append("%s: %s, want %.1f" % (name, sorted(vals), 255 * t))

# Cone: t = 0.25 is a half-angle of 22.5 degrees: turbo(0.25) on the model; the legend's bar runs 0 .. 90.
def turbo(x):
    r = 0.13572138 + x * (4.61539260 + x * (-42.66032258 + x * (132.13108234 + x * (-152.94239396 + x * 59.28637943))))
    g = 0.09140261 + x * (2.19418839 + x * (4.84296658 + x * (-14.18503333 + x * (4.27729857 + x * 2.82956604))))
    b = 0.10667330 + x * (12.64194608 + x * (-60.58204836 + x * (110.36276771 + x * (-89.90310912 + x * 27.34824973))))
    return [round(255 * min(1, max(0, v))) for v in (r, g, b)]
w, h, p = pixels("cone")
want = turbo(0.25)
c = p[h // 2][w // 2]
if max(abs(c[i] - want[i]) for i in range(3)) > 1: bad.append("cone centre %s, want %s" % (c, want))
for x in (4, w // 2, w - 5):  # the bar, 4 px in from the sides, rows 4 .. 11 of the 33-pixel strip
    got, t = p[h - 27][x][:3], (x - 4) / (w - 9)
    if max(abs(got[i] - turbo(t)[i]) for i in range(3)) > 1: bad.append("legend at %.2f: %s, want %s" % (t, got, turbo(t)))

# Normal: the ray of each pixel meets the unit sphere at n; the view shows 0.5 n + 0.5 (interior pixels: the
# mesh's facets are within 1 texel of the sphere there).
w, h, p = pixels("normal")
ty, worst, n = math.tan(math.radians(20)), 0, 0
for y in range(h):
    for x in range(w):
        dx = ((x + 0.5) / w * 2 - 1) * ty * w / h
        dy = -((y + 0.5) / h * 2 - 1) * ty
        d = (dx, dy, -1.0)
        l = math.sqrt(sum(v * v for v in d))
        d = [v / l for v in d]
        o = (0.0, 0.0, 3.0)
        b = sum(o[i] * d[i] for i in range(3))
        disc = b * b - (9.0 - 1.0)
        if disc <= 0.3:  # misses, or near the silhouette
            continue
        s = -b - math.sqrt(disc)
        nn = [o[i] + s * d[i] for i in range(3)]
        c = p[y][x]
        err = max(abs(c[i] - 255 * (0.5 * nn[i] + 0.5)) for i in range(3))
        worst, n = max(worst, err), n + 1
if n < 300 or worst > 3: bad.append("normal view: %d pixels, worst %.2f levels from the analytic normal" % (n, worst))

# UV: v runs down the sphere from its top (green grows downwards), u around +Y (red varies across).
w, h, p = pixels("uv")
col = [p[y][w // 2] for y in range(h) if p[y][w // 2][3] > 0]
if len(col) < 20 or not col[-3][1] > col[2][1] + 100: bad.append("uv: v does not grow down the centre column")
row = [p[h // 2][x][0] for x in range(w) if p[h // 2][x][3] > 0]
if len(row) < 20 or max(row) - min(row) < 50: bad.append("uv: u does not vary across the centre row")
print("\n".join(bad))
sys.exit(1 if bad else 0)
PY

# A bad name: one line, exit 2.
expect_input_error bad_view "$DIFFENV" render --size 8x8 --view depth -o "$OUT/x.png"
finish
