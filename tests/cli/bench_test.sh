#!/usr/bin/env bash
# bench_test.sh — `bench --quick` finishes, fills every CSV column of every row, plots a real PNG and writes the report;
# and its numbers obey what holds on any machine: every error finite, frame times positive and ordered, and
# for the unbiased estimators (paper, stratified) more samples per pixel give less error on the same scene.
source "$(dirname "$0")/lib.sh"
TIME_LIMIT=600
HDRI="$DATA/hdri"  # small real-world .hdr copies
MODEL="$ASSETS/gltf/Suzanne/glTF/Suzanne.gltf"

# Bad flags: exit 2 with one line, before any work.
expect_input_error bad_spp "$DIFFENV" bench -o "$OUT/bad" --spp 0
expect_input_error bad_method "$DIFFENV" bench -o "$OUT/bad" --methods paper,fastest
expect_input_error bad_env "$DIFFENV" bench -o "$OUT/bad" --env "$OUT/missing.hdr"
expect_input_error bad_model "$DIFFENV" bench -o "$OUT/bad" --model "$OUT/missing.gltf"
expect_input_error textured_without_model "$DIFFENV" bench -o "$OUT/bad" --scenes textured
expect_input_error bad_tonemap "$DIFFENV" bench -o "$OUT/bad" --tonemap filmic
expect_input_error bad_rotation "$DIFFENV" bench -o "$OUT/bad" --env-rotation nan
run_capture unknown_flag "$DIFFENV" bench -o "$OUT/bad" --no-such-flag
[ $RC -eq 2 ] && pass "unknown flag: exit 2" || fail "unknown flag: exit $RC (want 2)"
[ ! -e "$OUT/bad/results.csv" ] && pass "bad flags write nothing" || fail "bad flags wrote $OUT/bad/results.csv"

start=$(date +%s)
# The built-in sky and one real one (a sun): two environments keep CI under its time limit. Two timed frames
# (quick: 3) and an 80x45 reference (quick: 160x90) take a third off its CPU (87 -> 56 s, measured under load):
# the frame times are checked for their order only, and the error falling with the samples shows at 80x45 as
# well (16 vs 1 spp, paper and stratified: at least 5.85 dB at 80x45, 6.17 at 160x90; asked: 1 dB).
expect_ok quick "$DIFFENV" bench --quick --frames 2 --ref-size 80x45 -o "$OUT/bench" --env "$HDRI/courtyard.hdr" --model "$MODEL"
secs=$(( $(date +%s) - start ))
# Its time is reported, not asserted (timing belongs to the bench itself, not to a test on a shared machine).
echo "bench --quick took $secs s (validation layer on)"

CSV="$OUT/bench/results.csv"
[ -s "$CSV" ] || fail "no $CSV"
/usr/bin/python3 - "$CSV" <<'PY' && pass "results.csv: every column filled in every row" || fail "results.csv incomplete"
import csv, math, sys
rows = list(csv.reader(open(sys.argv[1], newline="")))
header, body = rows[0], rows[1:]
need = ["timestamp", "machine", "device", "driver", "threads", "scene", "env", "method", "spp", "width", "height",
        "frames_timed", "median_ms", "p10_ms", "p90_ms", "fps", "memory_mb", "build_ms", "ref_width", "ref_height",
        "rmse", "psnr", "psnr_1s", "psnr_2s"]
missing = [c for c in need if c not in header]
if missing: sys.exit("missing columns: %s" % missing)
if not body: sys.exit("no rows")
for i, r in enumerate(body):
    if len(r) != len(header): sys.exit("row %d has %d fields, header %d" % (i + 1, len(r), len(header)))
    empty = [header[k] for k, v in enumerate(r) if v.strip() == "" or v.strip().lower() == "nan"]
    if empty: sys.exit("row %d: empty %s" % (i + 1, empty))
    d = dict(zip(header, r))
    for c in ["median_ms", "fps", "memory_mb", "rmse", "psnr", "psnr_1s", "psnr_2s"]:
        if not float(d[c]) > 0: sys.exit("row %d: %s = %s" % (i + 1, c, d[c]))
scenes = {r[header.index("scene")] for r in body}
envs = {r[header.index("env")] for r in body}
methods = {r[header.index("method")] for r in body}
sizes = {(r[header.index("width")], r[header.index("height")]) for r in body}
if scenes != {"sphere-checker", "fig6", "textured"}: sys.exit("scenes %s" % scenes)
if envs != {"builtin", "courtyard"}: sys.exit("envs %s" % envs)
if methods != {"paper", "stratified", "filtered", "prefiltered"}: sys.exit("methods %s" % methods)
if ("1280", "720") not in sizes or len(sizes) < 2: sys.exit("sizes %s" % sizes)
PY

/usr/bin/python3 - "$CSV" <<'PY' && pass "results.csv: errors finite, frame times positive, more spp less error (paper, stratified)" || fail "results.csv numbers"
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1], newline="")))
if not rows: sys.exit("no rows")
def num(r, c):
    try: return float(r[c])
    except ValueError: sys.exit("%s %s %s %s: %s = %r is not a number" % (r["scene"], r["env"], r["method"], r["spp"], c, r[c]))
errors, checked = [], 0
for r in rows:
    what = "%s/%s/%s/%s spp at %sx%s" % (r["scene"], r["env"], r["method"], r["spp"], r["width"], r["height"])
    for c in ["rmse", "psnr", "psnr_1s", "psnr_2s", "psnr_4s", "psnr_8s"]:
        if not math.isfinite(num(r, c)): errors.append("%s: %s = %s" % (what, c, r[c]))
    for c in ["median_ms", "p10_ms", "p90_ms", "wall_ms"]:
        if not num(r, c) > 0: errors.append("%s: %s = %s (not positive)" % (what, c, r[c]))
    if not num(r, "cpu_ms") >= 0: errors.append("%s: cpu_ms = %s" % (what, r["cpu_ms"]))
    if not num(r, "p10_ms") <= num(r, "median_ms") <= num(r, "p90_ms"): errors.append("%s: p10 <= median <= p90 broken" % what)
    frames = [num(r, "frames_%ds" % s) for s in (1, 2, 4, 8)]
    if frames != sorted(frames): errors.append("%s: frames at 1, 2, 4, 8 s not increasing: %s" % (what, frames))
# Unbiased estimators: the error of one frame falls with the samples per pixel. Tone-mapped PSNR, not the
# linear RMSE: under a sun the linear error is heavy-tailed, and one frame's RMSE can grow with the samples
# (more pixels catch the sun) while its expectation falls. 16 vs 1 spp would be 12 dB if the noise fell as
# 1/n; tone mapping saturates what a small bright light adds, so less is measured: 6-16 dB on the builtin,
# courtyard and city skies (docs/bench), 2-3 dB on tests/data's studio light. Asked: 1 dB.
by = {}
for r in rows:
    if r["method"] in ("paper", "stratified"):
        by.setdefault((r["scene"], r["env"], r["method"], r["width"], r["height"]), {})[int(r["spp"])] = r
        if num(r, "psnr_8s") < num(r, "psnr") - 0.01:
            errors.append("%s/%s/%s/%s spp: 8 s of frames (%s dB) worse than one (%s dB)" %
                          (r["scene"], r["env"], r["method"], r["spp"], r["psnr_8s"], r["psnr"]))
for key, runs in sorted(by.items()):
    spps = sorted(runs)
    for lo, hi in zip(spps, spps[1:]):
        a, b = runs[lo], runs[hi]
        checked += 1
        need = min(1.0, 2.5 * math.log10(hi / lo))  # dB; 1/n noise variance would give 10 log10(hi/lo)
        if not num(b, "psnr") > num(a, "psnr") + need:
            errors.append("%s: %d spp (%s dB) not clearly better than %d spp (%s dB)" %
                          ("/".join(key), hi, b["psnr"], lo, a["psnr"]))
if checked == 0: errors.append("no paper/stratified rows with two spp values to compare")
if errors: sys.exit("\n".join(errors[:10]))
print("%d rows; %d spp pairs of unbiased estimators compared" % (len(rows), checked))
PY

PNG="$OUT/bench/pareto.png"
if [ -s "$PNG" ] && [ "$(head -c 8 "$PNG" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] &&
   oiiotool --info "$PNG" >/dev/null 2>&1; then pass "pareto.png is a PNG"; else fail "pareto.png missing or not a PNG"; fi
[ -s "$OUT/bench/report.md" ] && grep -q '^## Targets' "$OUT/bench/report.md" && pass "report.md has the targets" ||
  fail "report.md missing or without targets"
grep -q 'prefiltered' "$OUT/quick.out" && pass "summary printed" || fail "no summary on stdout: $(head -3 "$OUT/quick.out")"
grep -q '^\[1/' "$OUT/quick.err" && pass "progress shown" || fail "no progress lines on stderr"

# An existing results.csv is kept unless --force.
run_capture again "$DIFFENV" bench --quick -o "$OUT/bench"
[ $RC -eq 2 ] && pass "existing results.csv refused without --force" || fail "rerun without --force: exit $RC (want 2)"
finish
