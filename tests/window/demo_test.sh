#!/usr/bin/env bash
# demo_test.sh — `diffenv --demo` in a window: it plays (the image keeps changing, a caption at the bottom,
# no panel); a key pauses it (the image settles, the panel comes back, "Paused" caption);
# Space resumes; Esc exits 0 with no validation message. A bad timeline is refused before any window.
source "$(dirname "$0")/lib.sh"

printf '{"segments": [{"duration_s": 2, "samples": 0}]}' >"$OUT/bad-timeline.json"
"$DIFFENV" --demo --timeline "$OUT/bad-timeline.json" >"$OUT/bad.out" 2>"$OUT/bad.err"
rc=$?
if [ $rc -eq 2 ] && [ "$(grep -c '' "$OUT/bad.err")" -eq 1 ] && grep -q "bad-timeline.json: segments\[0\].samples: " "$OUT/bad.err"; then
  pass "bad timeline: exit 2, one line: $(cat "$OUT/bad.err")"
else
  fail "bad timeline: exit $rc: $(head -3 "$OUT/bad.err")"
fi

start_xvfb
SLIDER_GRAB="61 133 224"  # the panel's slider grabs (ImGui dark style)
# --frames 8: paused, the view converges to a fixed image.
if start_viewer demo --demo --size 640x360 --frames 8; then
  shot play-a
  sleep 2
  shot play-b
  d=$(diff_of "$OUT/play-a.png" "$OUT/play-b.png")
  gt "$d" 1 && pass "playing: the image changes by itself (mean diff $d)" || fail "playing: the image did not change (mean diff $d)"
  # The caption: white text on a dark box at the bottom centre (the floor there is dark brick).
  bottom=$(count_of "$OUT/play-b.png" 255 255 255 8 0 300 640 60)
  gt "$bottom" 150 && pass "caption drawn ($bottom white pixels)" || fail "caption missing ($bottom white pixels)"
  panel=$(count_of "$OUT/play-b.png" $SLIDER_GRAB 8 0 0 640 360)
  [ "$panel" -lt 20 ] && pass "no panel while playing" || fail "panel shown while playing ($panel pixels)"

  xdotool mousemove --window "$WID" 600 20 key --window "$WID" x
  stable paused
  panel=$(count_of "$OUT/paused.png" $SLIDER_GRAB 8 0 0 640 360)
  gt "$panel" 100 && pass "paused: the image settles, the panel is back ($panel pixels)" || fail "paused: no panel ($panel pixels)"
  sleep 1
  shot paused-later
  d=$(diff_of "$OUT/paused.png" "$OUT/paused-later.png")
  [ "$d" = "0.000" ] && pass "paused: the demo stays still" || fail "paused: the image still changes ($d)"

  xdotool key --window "$WID" space
  sleep 1
  shot resumed-a
  sleep 2
  shot resumed-b
  d=$(diff_of "$OUT/resumed-a.png" "$OUT/resumed-b.png")
  gt "$d" 1 && pass "Space resumes (mean diff $d)" || fail "Space did not resume (mean diff $d)"
  panel=$(count_of "$OUT/resumed-b.png" $SLIDER_GRAB 8 0 0 640 360)
  [ "$panel" -lt 20 ] && pass "panel hidden again" || fail "panel still shown after resuming ($panel pixels)"
  quit_viewer demo
fi
[ ! -e "$OUT/config/diffenv/viewer.json" ] && pass "the demo leaves no settings file" || fail "the demo wrote $OUT/config/diffenv/viewer.json"
finish
