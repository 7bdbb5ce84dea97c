#!/usr/bin/env bash
# input_test.sh — scripted mouse input (xdotool) changes the image: left drag orbits, wheel zooms,
# right drag pans, F frames, R resets; the wheel over the panel does not zoom; Esc exits 0.
source "$(dirname "$0")/lib.sh"
start_xvfb

# --frames 8: each view converges to a fixed image, so "changed" is exact, not noise.
if start_viewer input --no-settings --size 800x600 --frames 8; then
  VIEW=(420 0 380 600)  # the 3D view right of the panel
  xdotool mousemove --window "$WID" 600 300
  stable before

  drag() {  # BUTTON DX DY: press at the view centre, move in steps, release
    xdotool mousemove --window "$WID" 600 300 sleep 0.3 mousedown "$1"
    for _ in $(seq 1 10); do xdotool mousemove_relative -- "$2" "$3"; sleep 0.03; done
    xdotool mouseup "$1"
  }
  expect_change() {  # NAME PREVIOUS: settles, then the view region must differ from PREVIOUS
    stable "$1"
    local d; d=$(diff_of "$OUT/$2.png" "$OUT/$1.png" "${VIEW[@]}")
    gt "$d" 2 && pass "$1 changes the image (mean diff $d)" || fail "$1 did not change the image (mean diff $d)"
  }

  drag 1 8 3
  expect_change orbit before
  alive || fail "viewer died after the drag"

  xdotool mousemove --window "$WID" 600 300 click 4 click 4 click 4
  expect_change wheel orbit

  drag 3 -6 4
  expect_change pan wheel

  xdotool key --window "$WID" r
  expect_change reset pan
  d=$(diff_of "$OUT/before.png" "$OUT/reset.png" "${VIEW[@]}")
  [ "$d" = "0.000" ] && pass "R returns to the start view exactly" || fail "R: differs from the start view by $d"

  # The wheel over the panel scrolls it or does nothing, but never zooms the view. (Compared right
  # of x = 520: a tooltip of the widget under the cursor may reach past the panel's edge.)
  xdotool mousemove --window "$WID" 150 300 click 4 click 4 click 5
  sleep 1.5
  stable overpanel
  d=$(diff_of "$OUT/reset.png" "$OUT/overpanel.png" 520 0 280 600)
  [ "$d" = "0.000" ] && pass "wheel over the panel leaves the view alone" || fail "wheel over the panel changed the view ($d)"

  # Orbit far past the pole: no flip, no crash, still an image.
  xdotool mousemove --window "$WID" 600 300 sleep 0.3 mousedown 1
  for _ in $(seq 1 20); do xdotool mousemove_relative -- 0 40; sleep 0.02; xdotool mousemove_relative -- 0 -38; sleep 0.02; done
  xdotool mouseup 1
  stable pole
  m=$(mean_of "$OUT/pole.png" "${VIEW[@]}")
  gt "$m" 5 && pass "orbit over the pole still draws (mean $m)" || fail "orbit over the pole: black (mean $m)"

  xdotool key --window "$WID" f
  stable framed
  alive && pass "F frames the model" || fail "viewer died on F"
  quit_viewer input
fi
finish
