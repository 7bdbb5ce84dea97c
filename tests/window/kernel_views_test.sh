#!/usr/bin/env bash
# kernel_views_test.sh — split, cone and error views: the background reference gives a live PSNR (per side of
# the split), a click picks a pixel and reports its r, b, cone and the estimator of its side, a camera change
# restarts the reference, the divider drags without orbiting, the controls persist, and render --settings of a
# split-view screenshot draws it again.
source "$(dirname "$0")/lib.sh"
S="$OUT/viewer.json"
printf '{"splitView": true, "splitMethod": "paper", "splitPosition": 0.5, "coneView": true, "errorView": true,
  "errorReduction": 16, "showPanel": false}' >"$S"
start_xvfb
# 480x360, the reference at 1/16: 30x22 pixels; t = 0.1 keeps its cones (and its time) small.
if start_viewer views --settings "$S" --size 480x360 --frames 4 --roughness 0.1 --method stratified --samples 4 -v; then
  E="$OUT/views.err"
  if wait_for_line "$E" "error view: psnr=" 90; then
    line=$(grep -m1 "error view: psnr=" "$E")
    psnr=$(echo "$line" | sed 's/.*psnr=\([^ ]*\).*/\1/')
    left=$(echo "$line" | value left)
    right=$(echo "$line" | value right)
    gt "$psnr" 15 && gt "$left" 10 && gt "$right" 10 && pass "error view: $line" || fail "error view: $line"
    grep -q "error view: reference 30x22 in .* at idle priority" "$E" && pass "reference at 1/16 size" ||
      fail "reference: $(grep 'error view' "$E" | head -2)"
  else
    fail "no PSNR: $(tail -3 "$E")"
  fi
  # A click on the right half (paper) and on the left half (stratified); y = 80 keeps off the divider's grip.
  xdotool mousemove --window "$WID" 300 80 sleep 0.2 click 1
  wait_for_line "$E" "cone view: pixel (300, 80): t=0.1000 .* alpha=9.00 deg, paper" 20 &&
    pass "cone view, right: $(grep -m1 'cone view: pixel (300, 80)' "$E" | cut -c1-120)" ||
    fail "cone view right: $(grep 'cone view' "$E" | tail -2)"
  xdotool mousemove --window "$WID" 180 80 sleep 0.2 click 1
  wait_for_line "$E" "cone view: pixel (180, 80): t=0.1000 .* stratified, 4 samples" 20 &&
    pass "cone view, left: stratified" || fail "cone view left: $(grep 'cone view' "$E" | tail -2)"
  sleep 1
  shot views
  dots=$(count_of "$OUT/views.png" 255 70 200 40)
  gt "$dots" 3 && pass "sample dots drawn on the inset ($dots px)" || fail "no sample dots ($dots)"
  # Drag the divider's grip (middle of the window) to the right: the split moves, the camera does not (ImGui
  # 1.86 sees one mouse state per frame: the hover and the press must each reach a frame of their own).
  refs=$(grep -c "error view: reference" "$E")
  xdotool mousemove --window "$WID" 241 180 sleep 0.5 mousemove --window "$WID" 240 180 sleep 1 mousedown 1 sleep 0.5 mousemove --window "$WID" 270 180 sleep 0.2 \
    mousemove --window "$WID" 312 180 sleep 0.3 mouseup 1
  sleep 1
  # An orbit (a drag away from the grip) changes the view: the reference starts again.
  xdotool mousemove --window "$WID" 60 300 sleep 0.3 mousedown 1 sleep 0.3 mousemove --window "$WID" 90 300 sleep 0.3 mouseup 1
  sleep 0.5
  grep -q "cone view: pixel (90, 299)" "$E" && fail "the orbit was taken for a click" || pass "an orbit is no click"
  for _ in $(seq 1 200); do [ "$(grep -c 'error view: reference' "$E")" -gt "$refs" ] && break; sleep 0.2; done
  [ "$(grep -c 'error view: reference' "$E")" -gt "$refs" ] && pass "a camera change restarts the reference" ||
    fail "no new reference after orbiting"
  quit_viewer views
  python3 - "$S" <<'PY' && pass "split, cone and error view settings persist" || fail "settings: $(tr -d '\n' <"$S")"
import json, sys
s = json.load(open(sys.argv[1]))
assert s["splitView"] and s["coneView"] and s["errorView"] and s["splitMethod"] == "paper", s
assert s["errorReduction"] == 16, s
assert 0.6 < s["splitPosition"] < 0.7, s["splitPosition"]  # the grip moved 72 px of 480
PY
fi
# A screenshot of the split view: render --settings of its recipe draws both estimators, the same samples.
printf '{"splitView": true, "splitMethod": "paper", "splitPosition": 0.4, "showPanel": false}' >"$OUT/split.json.in"
"$DIFFENV" --settings "$OUT/split.json.in" --no-hot-reload --size 200x150 --frames 2 --roughness 0.3 --method stratified \
  --samples 4 --camera 30,15,3 --screenshot "$OUT/split.png" --quit-after-screenshot 2>"$OUT/split.err" &&
  "$DIFFENV" render --settings "$OUT/split.json" -o "$OUT/again.png" 2>>"$OUT/split.err" &&
  "$DIFFENV" compare "$OUT/split.png" "$OUT/again.png" --min-psnr 200 >"$OUT/split.cmp" 2>&1 &&
  pass "render --settings repeats the split view: $(cat "$OUT/split.cmp")" ||
  fail "split screenshot: $(cat "$OUT/split.err" "$OUT/split.cmp" 2>/dev/null | tail -2)"
finish
