#!/usr/bin/env bash
# smoke_test.sh — one short viewer session through every threaded path, for the sanitizer stages (tests/run: asan,
# tsan): open with the error view on (its background reference on parallelFor's workers), orbit, open an
# environment and a model by path while it draws (the loader threads), the error view's reference of the new
# scene, a screenshot (P), Esc. Passes when every step happened and the viewer exited 0: a sanitizer report
# makes it exit non-zero (ASan, UBSan: 1; TSan: 66, tests/tsan/tsan.cmake) and is shown here.
source "$(dirname "$0")/lib.sh"
S="$OUT/viewer.json"
printf '{"errorView": true, "errorReduction": 16}' >"$S"
MODEL_FIELD=(150 85)  # the panel's path fields at its default place and font (files_test.sh)
ENV_FIELD=(150 125)
MODEL="$ASSETS/gltf/Box/glTF-Binary/Box.glb"
ENV="$DATA/hdri/courtyard.hdr"
start_xvfb

# The stock GLFW backend of ImGui 1.86 keeps a click shorter than a frame, but not a key: a key pressed and
# released between two frames is lost. Sanitized builds draw slowly, so the editing keys are held across
# frames (the typed characters are queued and never lost).
hold() { xdotool keydown "$1" sleep 1.5 keyup "$1"; }
open_path() {  # FIELD_X FIELD_Y PATH: click the field, replace its text, Enter
  xdotool mousemove --window "$WID" "$1" "$2" sleep 0.5 click 1 sleep 1
  xdotool keydown ctrl keydown a sleep 1.5 keyup a keyup ctrl
  hold BackSpace
  xdotool type --delay 20 "$3"
  sleep 0.5
  hold Return
  xdotool mousemove --window "$WID" 700 550  # off the panel, so tooltips stay away
}
open() {  # FIELD_X FIELD_Y PATH TITLE-PATTERN: up to 3 tries (under load a key can still be lost), 60 s each
  for _ in 1 2 3; do
    open_path "$1" "$2" "$3"
    for _ in $(seq 1 600); do title | grep -q -- "$4" && return 0; alive || return 1; sleep 0.1; done
  done
  return 1
}
title() { xdotool getwindowname "$WID"; }
reports() { grep -E -m3 "ERROR: (Address|Leak)Sanitizer|runtime error:|WARNING: ThreadSanitizer|SUMMARY: .*Sanitizer" "$E"; }

if start_viewer smoke --settings "$S" --size 800x600 --frames 4 --roughness 0.1 --method stratified --samples 4 -v; then
  E="$OUT/smoke.err"
  wait_for_line "$E" "error view: psnr=" 120 && pass "error view: $(grep -m1 'error view: psnr=' "$E")" ||
    fail "error view: no PSNR: $(tail -3 "$E")"
  # Orbit: a drag over the view (right of the panel).
  xdotool mousemove --window "$WID" 600 300 sleep 0.3 mousedown 1 sleep 0.2 mousemove --window "$WID" 650 320 sleep 0.2 \
    mousemove --window "$WID" 700 330 sleep 0.2 mouseup 1
  refs=$(grep -c "error view: reference" "$E")
  open "${ENV_FIELD[@]}" "$ENV" "- courtyard.hdr\$" && pass "opened the environment while drawing" ||
    fail "environment: $(title)"
  open "${MODEL_FIELD[@]}" "$MODEL" "- Box.glb - " && pass "opened the model while drawing" || fail "model: $(title)"
  # The new scene's reference, once the view is still.
  for _ in $(seq 1 600); do [ "$(grep -c 'error view: psnr=' "$E")" -gt "$refs" ] && break; alive || break; sleep 0.2; done
  [ "$(grep -c 'error view: psnr=' "$E")" -gt "$refs" ] && pass "error view of the new scene" ||
    fail "no error view after the loads: $(grep 'error view' "$E" | tail -2)"
  xdotool mousemove --window "$WID" 600 300 key --window "$WID" p
  for _ in $(seq 1 200); do ls "$OUT"/diffenv-*.png >/dev/null 2>&1 && break; alive || break; sleep 0.1; done
  ls "$OUT"/diffenv-*.png >/dev/null 2>&1 && pass "screenshot $(basename "$(ls "$OUT"/diffenv-*.png | head -1)")" ||
    fail "no screenshot"
  alive || fail "the viewer exited early: $(reports || tail -2 "$E")"
  quit_viewer smoke
  r=$(reports)
  [ -z "$r" ] && pass "no sanitizer report" || fail "sanitizer report: $r"
fi
finish
