#!/usr/bin/env bash
# start_test.sh — the viewer opens, draws a lit model with the panel, H hides and shows the panel,
# Esc exits 0; without a display it says so in one line and exits 1.
source "$(dirname "$0")/lib.sh"

# No display: one line, exit 1, no window system needed.
env -u DISPLAY -u WAYLAND_DISPLAY "$DIFFENV" --no-settings >"$OUT/nodisplay.out" 2>"$OUT/nodisplay.err"
rc=$?
if [ $rc -eq 1 ] && [ "$(grep -c '' "$OUT/nodisplay.err")" -eq 1 ] &&
   grep -q '^diffenv: error: no display for the viewer (run `diffenv render -o shot.png` for headless output)$' "$OUT/nodisplay.err"; then
  pass "no display: exit 1, one line"
else
  fail "no display: exit $rc: $(head -3 "$OUT/nodisplay.err")"
fi

start_xvfb
SLIDER_GRAB="61 133 224"  # ImGui's dark style: SliderGrab = (0.24, 0.52, 0.88)
if start_viewer start --no-settings --size 800x600 --frames 8; then
  stable shown
  size=$("${XSHOT[@]}" capture "$WID" "$OUT/size.png")
  [ "$size" = "800x600" ] && pass "window is 800x600" || fail "window is $size, want 800x600"
  # The model at the centre-right of the view (the panel covers the left): lit, not black.
  m=$(mean_of "$OUT/shown.png" 420 200 200 200)
  gt "$m" 40 && pass "model region lit (mean $m)" || fail "model region dark (mean $m)"
  grabs=$(count_of "$OUT/shown.png" $SLIDER_GRAB 8 0 0 420 600)
  gt "$grabs" 200 && pass "panel visible ($grabs slider-grab pixels)" || fail "panel not visible ($grabs slider-grab pixels)"
  white=$(count_of "$OUT/shown.png" 255 255 255 0 0 0 420 600)
  gt "$white" 300 && pass "panel text drawn ($white white pixels)" || fail "no panel text ($white white pixels)"

  xdotool mousemove --window "$WID" 700 500 key --window "$WID" h
  sleep 1.5
  shot hidden
  hidden=$(count_of "$OUT/hidden.png" $SLIDER_GRAB 8 0 0 420 600)
  [ "$hidden" -lt 20 ] && pass "H hides the panel" || fail "H: still $hidden panel pixels"
  xdotool key --window "$WID" h
  sleep 1.5
  shot shown-again
  again=$(count_of "$OUT/shown-again.png" $SLIDER_GRAB 8 0 0 420 600)
  gt "$again" 200 && pass "H shows it again" || fail "H again: $again panel pixels"
  # P: a PNG in the working directory ($OUT), named so it never replaces an earlier one; Shift+P: EXR.
  xdotool key --window "$WID" p
  sleep 1
  xdotool key --window "$WID" p
  sleep 1
  xdotool key --window "$WID" shift+p
  sleep 1.5
  pngs=$(ls "$OUT"/diffenv-*.png 2>/dev/null | wc -l)
  exrs=$(ls "$OUT"/diffenv-*.exr 2>/dev/null | wc -l)
  [ "$pngs" -eq 2 ] && [ "$exrs" -eq 1 ] && pass "P twice, Shift+P once: $(cd "$OUT" && ls diffenv-*.png diffenv-*.exr | tr '\n' ' ')" ||
    fail "screenshots: $pngs PNG, $exrs EXR: $(ls "$OUT")"
  [ "$(grep -c "screenshot: $OUT/diffenv-[0-9]\{8\}-[0-9]\{6\}-[0-9]*\.png" "$OUT/start.err")" -eq 2 ] &&
    pass "screenshot paths reported" || fail "screenshot lines: $(grep screenshot "$OUT/start.err")"
  first=$(ls "$OUT"/diffenv-*.exr | head -1)
  "$DIFFENV" render --size 800x600 --frames 8 -o "$OUT/render.exr" 2>/dev/null
  r=$("$DIFFENV" compare "$OUT/render.exr" "$first" 2>&1)
  [ "$r" = "rmse=0 psnr=inf" ] && pass "Shift+P EXR = render --frames 8 ($r)" || fail "Shift+P EXR vs render: $r"
  shot saved
  green=$(count_of "$OUT/saved.png" 128 230 128 10 0 0 420 600)
  gt "$green" 30 && pass "panel says where it went" || fail "no saved message in the panel ($green)"
  quit_viewer start
fi
finish
