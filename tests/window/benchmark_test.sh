#!/usr/bin/env bash
# benchmark_test.sh — `diffenv --benchmark-interaction -o DIR --quick` plays its script in a real window
# under Xvfb and exits 0 with frames.csv, summary.json and moving/ in their schema; bad usage exits 2 in one
# line. A smoke test: the figures themselves are never checked (docs/performance.md has them), only what
# the window does: it drew the moving view smaller, the still view at full size, and once converged it
# stopped drawing; a moving frame's recipe renders that state.
source "$(dirname "$0")/lib.sh"

usage() {  # usage NAME ARGS...: exit 2 and one "diffenv: error:" line, before any window opens
  local name=$1; shift
  env -u DISPLAY "$DIFFENV" "$@" >"$OUT/$name.out" 2>"$OUT/$name.err"
  local rc=$?
  if [ $rc -eq 2 ] && [ "$(grep -c '' "$OUT/$name.err")" -eq 1 ] && grep -q '^diffenv: error: ' "$OUT/$name.err"; then
    pass "$name: exit 2, one line"
  else
    fail "$name: exit $rc: $(head -2 "$OUT/$name.err")"
  fi
}
usage no-dir --benchmark-interaction
touch "$OUT/a-file"
usage dir-is-file --benchmark-interaction -o "$OUT/a-file"
usage quick-alone --quick
usage bad-target --frame-target 0.5
usage mirror-alone --frame-target mirror
usage budget-both --no-frame-budget --frame-target 20

start_xvfb
timeout 120 "$DIFFENV" --benchmark-interaction -o "$OUT/bench" --quick --size 320x180 --no-hot-reload \
  >"$OUT/bench.out" 2>"$OUT/bench.err"
rc=$?
[ $rc -eq 0 ] && pass "benchmark exits 0" || fail "benchmark exit $rc: $(tail -3 "$OUT/bench.err")"
python3 - "$OUT/bench" <<'PY' && pass "frames.csv and summary.json in their schema" || fail "results: see above"
import csv, glob, json, os, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/frames.csv")))
need = ["time_ms", "phase", "interval_ms", "gpu_ms", "cpu_ms", "width", "height", "method", "spp", "accumulated"]
missing = [k for k in need if k not in (rows[0] if rows else {})]
assert not missing, "frames.csv lacks %s" % missing
phases = {r["phase"] for r in rows}
allp = ("orbit", "slider", "still", "checker", "grab", "rest")
assert phases == set(allp), "phases %s" % sorted(phases)
times = [float(r["time_ms"]) for r in rows]
assert times == sorted(times), "time_ms not increasing"
for r in rows:
    assert float(r["interval_ms"]) >= 0 and float(r["gpu_ms"]) >= 0, r
    assert 0 < int(r["width"]) <= 320 and 0 < int(r["height"]) <= 180, r
# The frame budget drew the moving view, the still view the user's settings at full size.
orbit = [r for r in rows if r["phase"] == "orbit"]
assert all(r["interactive"] == "1" for r in orbit), "orbit frames not the budget's"
last = rows[-1]
assert (last["width"], last["height"], last["method"], last["interactive"]) == ("320", "180", "prefiltered", "0"), last
s = json.load(open(d + "/summary.json"))
assert s["size"] == "320x180", s["size"]
assert s["device"], "no device"
assert s["mirror_ms"] > 0, "no mirror frame time"
for p in allp:
    ph = s["phases"][p]
    # The rest phase's frames are those drawn in its measurement after converging: 0 is the goal.
    assert (ph["frames"] > 0 or p == "rest") and 0 < ph["p50_ms"] <= ph["p95_ms"], (p, ph)
    assert 0 < ph["scale_p50"] <= 1, (p, ph)
for p in ("orbit", "slider"):
    ph = s["phases"][p]
    assert ph["psnr_frames"] > 0 and ph["psnr_p5"] <= ph["psnr_p50"], (p, ph)
g = s["phases"]["grab"]
assert g["grabs"] == 2 and 0 < g["latency_p50_ms"] <= g["latency_max_ms"], g
rest = s["phases"]["rest"]
assert rest["converged"] is True, rest
assert rest["converged_s"] >= 0 and rest["converged_spp"] > 0 and rest["cpu_percent"] >= 0, rest
# Converged: the window stopped drawing (the panel's line saying so is the one frame it may still draw).
assert rest["frames"] <= 1, rest
# Every moving frame compared has its image and a recipe at the window's size.
moving = sorted(glob.glob(d + "/moving/*.png"))
assert len(moving) == s["phases"]["orbit"]["psnr_frames"] + s["phases"]["slider"]["psnr_frames"], moving
for png in moving:
    r = json.load(open(png[:-4] + ".json"))
    assert (r["width"], r["height"]) == (320, 180) and r["image"] == os.path.basename(png), r
PY
# A moving frame's recipe renders that state whole.
first=$(ls "$OUT/bench/moving/"*.json 2>/dev/null | head -1)
if [ -n "$first" ] && "$DIFFENV" render --settings "$first" -o "$OUT/again.png" >"$OUT/again.out" 2>&1 &&
   python3 "$ROOT/tests/cli/png_tool.py" size "$OUT/again.png" 2>/dev/null | grep -q "320x180"; then
  pass "render --settings of a moving frame's recipe"
else
  fail "render --settings $first: $(tail -2 "$OUT/again.out")"
fi
finish
