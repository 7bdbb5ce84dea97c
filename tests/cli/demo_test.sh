#!/usr/bin/env bash
# demo_test.sh — `diffenv --demo --headless`: a 24-frame run writes exactly frame_00000.png .. frame_00023.png,
# two runs give byte-identical frames (captions included), a used folder needs --force, a timeline through
# every estimator, checker and environment switch is deterministic too, and bad timelines / flags exit 2
# with one line naming the file and the field.
source "$(dirname "$0")/lib.sh"
PNG=(python3 "$(dirname "$0")/png_tool.py")
TIME_LIMIT=${TIME_LIMIT:-300}

frames_in() { ls "$1" | grep -c '^frame_[0-9]\{5\}\.png$'; }
same_frames() {  # DIR_A DIR_B: same file names, byte-identical
  [ "$(ls "$1")" = "$(ls "$2")" ] || return 1
  for f in "$1"/*; do cmp -s "$f" "$2/$(basename "$f")" || return 1; done
}

expect_ok run1 "$DIFFENV" --demo --headless --frames 24 --fps 30 --size 160x90 -o "$OUT/run1"
n=$(ls "$OUT/run1" | wc -l)
[ "$n" -eq 24 ] && [ "$(frames_in "$OUT/run1")" -eq 24 ] && [ -e "$OUT/run1/frame_00000.png" ] && [ -e "$OUT/run1/frame_00023.png" ] &&
  pass "24 frames: frame_00000.png .. frame_00023.png, nothing else" || fail "run1: $n files: $(ls "$OUT/run1" | head -3) ..."
[ "$("${PNG[@]}" size "$OUT/run1/frame_00000.png")" = "160x90" ] && pass "frames are 160x90" || fail "frame size $("${PNG[@]}" size "$OUT/run1/frame_00000.png")"
expect_ok run2 "$DIFFENV" --demo --headless --frames 24 --fps 30 --size 160x90 -o "$OUT/run2"
same_frames "$OUT/run1" "$OUT/run2" && pass "two runs: byte-identical frames" || fail "two runs differ"
cmp -s "$OUT/run1/frame_00000.png" "$OUT/run1/frame_00023.png" && fail "the first and last frames are the same (no orbit?)" ||
  pass "the frames change over time"
w=$("${PNG[@]}" white "$OUT/run1/frame_00000.png" 0 70 160 20 | sed 's/white=//')
[ "$w" -gt 30 ] && pass "caption in the frames ($w white pixels at the bottom)" || fail "no caption at the bottom ($w white pixels)"

# A used folder: refused without --force (nothing written), replaced with it.
touch "$OUT/run1/notes.txt"
expect_input_error used_folder "$DIFFENV" --demo --headless --frames 2 --size 160x90 -o "$OUT/run1"
expect_ok force "$DIFFENV" --demo --headless --frames 24 --fps 30 --size 160x90 -o "$OUT/run1" --force
[ -e "$OUT/run1/notes.txt" ] && [ "$(frames_in "$OUT/run1")" -eq 24 ] && pass "--force replaces the frames, keeps other files" ||
  fail "--force: $(ls "$OUT/run1" | wc -l) files"
rm -f "$OUT/run1/notes.txt"
same_frames "$OUT/run1" "$OUT/run2" && pass "--force run identical too" || fail "--force run differs"
expect_ok fewer "$DIFFENV" --demo --headless --frames 3 --fps 30 --size 160x90 -o "$OUT/run1" --force
[ "$(frames_in "$OUT/run1")" -eq 3 ] && pass "--force with fewer frames leaves no stale ones" || fail "stale frames: $(frames_in "$OUT/run1")"

# Every code path of the timeline: each estimator, checker fade, environments by name, next, main.
cat >"$OUT/tour.json" <<'EOF'
{"version": 1, "seed": 7, "checker_scale": 4,
 "segments": [
  {"duration_s": 1, "caption": "builtin {t}", "env": "builtin", "method": "paper", "samples": 4, "roughness": 0, "orbit_deg_per_s": 30},
  {"duration_s": 1, "caption": "checker {t}", "env": "courtyard", "checker": [0, 0.8], "checker_mix": [0, 1], "roughness": 0.4},
  {"duration_s": 1, "caption": "stratified", "method": "stratified", "roughness": [0.2, 0.5], "ease": "linear"},
  {"duration_s": 1, "caption": "filtered", "method": "filtered", "roughness": 0.7},
  {"duration_s": 1, "caption": "prefiltered {samples}", "method": "prefiltered", "roughness": 1},
  {"duration_s": 1, "caption": "next: {env}", "env": "next", "method": "paper", "roughness": 0.3},
  {"duration_s": 1, "caption": "next: {env}", "env": "next"},
  {"duration_s": 1, "caption": "main {method}", "env": "main", "orbit_deg_per_s": -20}
 ]}
EOF
expect_ok tour1 "$DIFFENV" --demo --headless --timeline "$OUT/tour.json" --fps 1 --size 96x64 --accumulate 2 -o "$OUT/tour1"
expect_ok tour2 "$DIFFENV" --demo --headless --timeline "$OUT/tour.json" --fps 1 --size 96x64 --accumulate 2 -o "$OUT/tour2"
[ "$(frames_in "$OUT/tour1")" -eq 8 ] && pass "no --frames: one loop, 8 frames at 1 fps" || fail "tour: $(frames_in "$OUT/tour1") frames"
same_frames "$OUT/tour1" "$OUT/tour2" && pass "tour: two runs byte-identical" || fail "tour: runs differ"
distinct=$(md5sum "$OUT"/tour1/*.png | cut -d' ' -f1 | sort -u | wc -l)
[ "$distinct" -eq 8 ] && pass "tour: 8 different frames" || fail "tour: only $distinct different frames"

# Video: without ffmpeg on PATH a clear one-line error, before any frame.
mkdir -p "$OUT/nobin"
expect_input_error video_no_ffmpeg env PATH="$OUT/nobin" "$DIFFENV" --demo --headless --frames 2 --size 64x36 --video "$OUT/demo.mp4"
grep -q ffmpeg "$OUT/video_no_ffmpeg.err" || fail "the --video error does not name ffmpeg"
# The pipe itself, with a stand-in ffmpeg that stores what it reads: raw RGB, 6 frames of 64x36, moved into place.
mkdir -p "$OUT/fakebin"
printf '#!/bin/sh\nfor last; do :; done\ncat > "$last"\n' >"$OUT/fakebin/ffmpeg"
chmod +x "$OUT/fakebin/ffmpeg"
expect_ok video_pipe env PATH="$OUT/fakebin:$PATH" "$DIFFENV" --demo --headless --frames 6 --size 64x36 --video "$OUT/fake.mp4"
size=$(stat -c %s "$OUT/fake.mp4" 2>/dev/null || echo 0)
[ "$size" -eq $((64 * 36 * 3 * 6)) ] && pass "--video: 6 raw 64x36 RGB frames through the pipe" || fail "--video pipe: $size bytes, want $((64 * 36 * 3 * 6))"
ls -a "$OUT" | grep -q '\.tmp' && fail "--video left a temporary file: $(ls -a "$OUT" | grep '\.tmp')"
if command -v ffmpeg >/dev/null; then
  expect_ok video "$DIFFENV" --demo --headless --frames 6 --size 64x36 --video "$OUT/demo.mp4"
  [ -s "$OUT/demo.mp4" ] && pass "video written ($(stat -c %s "$OUT/demo.mp4") bytes)" || fail "no video file"
else
  echo "skip: ffmpeg not installed, no video encode"
fi

# Bad timelines: exit 2, one line naming the file and the field.
bad_timeline() {  # NAME JSON EXPECTED-IN-MESSAGE
  printf '%s' "$2" >"$OUT/$1.json"
  expect_input_error "$1" "$DIFFENV" --demo --headless --frames 1 --size 32x18 --timeline "$OUT/$1.json" -o "$OUT/$1-frames"
  grep -qF -- "$OUT/$1.json: $3" "$OUT/$1.err" || fail "$1: message does not name '$OUT/$1.json: $3': $(cat "$OUT/$1.err")"
  [ -e "$OUT/$1-frames" ] && fail "$1: the output folder was created"
}
bad_timeline not_json '{"segments": [' "not valid JSON"
bad_timeline no_segments '{"version": 1}' "segments: missing"
bad_timeline no_duration '{"segments": [{"caption": "x"}]}' "segments[0].duration_s: missing"
bad_timeline bad_duration '{"segments": [{"duration_s": -1}]}' "segments[0].duration_s: "
bad_timeline bad_roughness '{"segments": [{"duration_s": 1}, {"duration_s": 1, "roughness": [0, 2]}]}' "segments[1].roughness: "
bad_timeline bad_method '{"segments": [{"duration_s": 1, "method": "magic"}]}' "segments[0].method: 'magic'"
bad_timeline bad_env '{"segments": [{"duration_s": 1, "env": "no-such-studio"}]}' "segments[0].env: 'no-such-studio'"
bad_timeline bad_checker '{"segments": [{"duration_s": 1, "checker": [0]}]}' "segments[0].checker: "
bad_timeline unknown_field '{"segments": [{"duration_s": 1, "durations": 2}]}' "segments[0].durations: unknown field"
expect_input_error missing_timeline "$DIFFENV" --demo --headless --frames 1 --timeline "$OUT/none.json" -o "$OUT/none"

# Flags: demo-only flags need --demo; headless needs somewhere to write.
expect_input_error headless_without_demo "$DIFFENV" --headless -o "$OUT/x"
expect_input_error no_output "$DIFFENV" --demo --headless --frames 1
expect_input_error bad_fps "$DIFFENV" --demo --headless --fps 0 --frames 1 --size 32x18 -o "$OUT/x"
expect_input_error output_without_headless "$DIFFENV" --demo --frames 1 -o "$OUT/x"
[ -e "$OUT/x" ] && fail "a refused command created $OUT/x"
finish
