#!/usr/bin/env bash
# compat_test.sh — files written by diffenv 0.1.0 (tests/data/compat) still work end to end: `render --settings`
# of a screenshot recipe and of a viewer settings file draws the image it drew then (each 8x8 block's mean
# within 1 of tests/data/compat/images.json), the viewer reads its settings file to the same values
# (--print-settings against expected.json), and the timeline with every field plays headless.
source "$(dirname "$0")/lib.sh"
PNG=(python3 "$(dirname "$0")/png_tool.py")
COMPAT=$DATA/compat
cd "$OUT" || exit 1  # the recipes name no folder: they must render from anywhere

for f in recipe viewer; do
  expect_ok "render_$f" "$DIFFENV" render --settings "$COMPAT/$f.json" -o "$OUT/$f.png"
  "${PNG[@]}" blocks "$OUT/$f.png" 8 >"$OUT/$f.blocks" 2>&1 || fail "$f: png_tool: $(cat "$OUT/$f.blocks")"
  python3 - "$COMPAT/images.json" "$f.json" "$OUT/$f.blocks" <<'PY' && pass "render --settings $f.json: the 0.1.0 image" || fail "render --settings $f.json differs"
import json, sys
want = json.load(open(sys.argv[1]))[sys.argv[2]]
got = json.load(open(sys.argv[3]))
worst = max(abs(a - b) for w, g in zip(want, got) for a, b in zip(w, g)) if len(want) == len(got) else float("inf")
print("%s: %d blocks, largest difference %.2f" % (sys.argv[2], len(got), worst))
sys.exit(0 if worst <= 1.0 else 1)
PY
done

cp "$COMPAT/viewer.json" "$OUT/viewer.json"  # a copy: the viewer may write its settings file
expect_ok print_settings "$DIFFENV" --settings "$OUT/viewer.json" --print-settings
python3 - "$COMPAT/expected.json" "$OUT/print_settings.out" <<'PY' && pass "viewer.json: the 0.1.0 values" || fail "viewer.json reads differently"
import json, sys
want = json.load(open(sys.argv[1]))["viewer"]
got = json.load(open(sys.argv[2]))
bad = [k for k in want if got.get(k) != want[k]]
print("differ:", ", ".join("%s (%r, want %r)" % (k, got.get(k), want[k]) for k in bad) or "none")
sys.exit(1 if bad else 0)
PY
[ -s "$OUT/print_settings.err" ] && fail "warnings reading viewer.json: $(cat "$OUT/print_settings.err")"

expect_ok timeline "$DIFFENV" --demo --headless --timeline "$COMPAT/timeline.json" --fps 1 --frames 3 --size 32x18 -o "$OUT/frames"
finish
