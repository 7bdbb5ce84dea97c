#!/usr/bin/env bash
# resize_test.sh — a burst of resizes (down to 1x1), minimise/restore and unmap/map: the viewer keeps
# drawing at the new size and exits 0 without a validation message (swapchain OUT_OF_DATE/SUBOPTIMAL
# paths, zero-size handling, target reallocation).
source "$(dirname "$0")/lib.sh"
start_xvfb

if start_viewer resize --no-settings --size 640x480 --samples 4; then
  for s in "500 400" "800 600" "320 200" "1 1" "1000 700" "64 48" "900 300" "300 900" "2 500" "700 500"; do
    # shellcheck disable=SC2086
    xdotool windowsize "$WID" $s
    sleep 0.15
  done
  # the same again without pauses: several configure events per frame
  for s in "600 400" "610 410" "620 420" "630 430" "640 440" "650 450" "660 460" "670 470" "680 480" "640 480"; do
    # shellcheck disable=SC2086
    xdotool windowsize "$WID" $s
  done
  sleep 2
  alive && pass "survives 20 resizes" || fail "died during resizes: $(tail -3 "$OUT/resize.err")"
  size=$("${XSHOT[@]}" capture "$WID" "$OUT/after-resize.png")
  m=$(mean_of "$OUT/after-resize.png")
  [ "$size" = "640x480" ] && gt "$m" 20 && pass "draws at 640x480 after the burst (mean $m)" ||
    fail "after resizes: $size, mean $m"

  # Minimise and restore (a no-op without a window manager, so also unmap/map: the window is not
  # viewable, then is again).
  xdotool windowminimize "$WID" 2>/dev/null
  sleep 1
  xdotool windowmap "$WID" 2>/dev/null; xdotool windowactivate "$WID" 2>/dev/null
  sleep 1
  xdotool windowunmap "$WID"
  sleep 1.5
  alive && pass "survives minimise/unmap" || fail "died when unmapped: $(tail -3 "$OUT/resize.err")"
  xdotool windowmap "$WID"
  sleep 2
  shot restored
  m=$(mean_of "$OUT/restored.png")
  gt "$m" 20 && pass "draws again after restore (mean $m)" || fail "black after restore (mean $m)"
  xdotool windowsize "$WID" 720 540
  sleep 2
  size=$("${XSHOT[@]}" capture "$WID" "$OUT/final.png")
  [ "$size" = "720x540" ] && gt "$(mean_of "$OUT/final.png")" 20 && pass "resize after restore" || fail "resize after restore: $size"
  # F11: fullscreen on the (only) monitor, and back.
  xdotool mousemove --window "$WID" 300 300 key --window "$WID" F11
  sleep 2
  size=$("${XSHOT[@]}" capture "$WID" "$OUT/fullscreen.png")
  [ "$size" = "1280x800" ] && gt "$(mean_of "$OUT/fullscreen.png")" 20 && pass "F11: fullscreen 1280x800" || fail "F11: $size"
  xdotool key --window "$WID" F11
  sleep 2
  size=$("${XSHOT[@]}" capture "$WID" "$OUT/windowed.png")
  [ "$size" = "720x540" ] && pass "F11 again: back to 720x540" || fail "F11 again: $size"
  quit_viewer resize
fi
finish
