#!/usr/bin/env bash
# files_test.sh — opening a model and an environment by path in the panel: a bad file shows its
# one-line error and the previous scene stays; a good one replaces it (title, image, settings file).
# Drag and drop goes through the same loader (not scripted here: Xvfb has no XDND source).
source "$(dirname "$0")/lib.sh"
start_xvfb

MODEL_FIELD=(150 85)  # the panel's text fields at its default place and font (see the screenshots)
ENV_FIELD=(150 125)
RED_TEXT="255 115 102"
GOOD_MODEL="$ASSETS/gltf/Box/glTF-Binary/Box.glb"
GOOD_ENV="$DATA/hdri/courtyard.hdr"
for f in "$GOOD_MODEL" "$GOOD_ENV"; do [ -f "$f" ] || { fail "$f missing from the source tree"; finish; }; done
printf 'glTF\002\000\000\000garbage' >"$OUT/garbage.glb"
printf '#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 4 +X 4\nshort' >"$OUT/truncated.hdr"

open_path() {  # FIELD_X FIELD_Y PATH: click the field, replace its text, Enter
  xdotool mousemove --window "$WID" "$1" "$2" sleep 0.3 click 1 sleep 0.3 key --delay 150 ctrl+a BackSpace
  xdotool type --delay 5 "$3"
  xdotool key Return
  xdotool mousemove --window "$WID" 700 550  # off the panel, so tooltips stay away
}
title() { xdotool getwindowname "$WID"; }

if start_viewer files --settings "$OUT/settings.json" --size 800x600 --frames 4 sphere; then
  stable start
  [ "$(title)" = "diffenv - sphere - builtin" ] && pass "title names the scene" || fail "title: $(title)"

  # Environment first: the model error line would move the environment field down.
  open_path "${ENV_FIELD[@]}" "$OUT/truncated.hdr"
  wait_for_line "$OUT/files.err" "error: .*truncated.hdr" 20 && pass "bad environment: $(grep -m1 'truncated.hdr' "$OUT/files.err")" ||
    fail "bad environment: no error line"
  alive || fail "died on a bad environment"

  open_path "${ENV_FIELD[@]}" "$GOOD_ENV"
  env=$(basename "$GOOD_ENV")
  for _ in $(seq 1 150); do title | grep -q -- "- $env\$" && break; sleep 0.1; done
  title | grep -q -- "- $env\$" && pass "opened environment $env" || fail "environment not opened: $(title)"
  stable good-env
  red=$(count_of "$OUT/good-env.png" $RED_TEXT 10 0 0 420 600)
  [ "$red" -lt 30 ] && pass "environment error cleared" || fail "environment error still shown"
  open_path "${MODEL_FIELD[@]}" "$OUT/garbage.glb"
  wait_for_line "$OUT/files.err" "error: .*garbage.glb" 20 && pass "bad model: $(grep -m1 'garbage.glb' "$OUT/files.err")" ||
    fail "bad model: no error line: $(tail -2 "$OUT/files.err")"
  stable bad-model
  red=$(count_of "$OUT/bad-model.png" $RED_TEXT 10 0 0 420 600)
  gt "$red" 30 && pass "panel shows the model error" || fail "no model error in the panel ($red)"
  d=$(diff_of "$OUT/good-env.png" "$OUT/bad-model.png" 420 0 380 600)
  [ "$d" = "0.000" ] && [ "$(title)" = "diffenv - sphere - $env" ] && pass "previous model stays" ||
    fail "view changed after a bad model ($d, $(title))"

  open_path "${MODEL_FIELD[@]}" "$GOOD_MODEL"
  name=$(basename "$GOOD_MODEL")
  for _ in $(seq 1 100); do [ "$(title)" = "diffenv - $name - $env" ] && break; sleep 0.1; done
  [ "$(title)" = "diffenv - $name - $env" ] && pass "opened $name" || fail "model not opened: $(title)"
  stable good-model
  red=$(count_of "$OUT/good-model.png" $RED_TEXT 10 0 0 420 600)
  [ "$red" -lt 30 ] && pass "model error cleared" || fail "model error still shown"
  if [ "$GOOD_MODEL" != sphere ]; then
    d=$(diff_of "$OUT/start.png" "$OUT/good-model.png" 420 0 380 600)
    gt "$d" 2 && pass "new model drawn (diff $d)" || fail "view unchanged after opening $name"
  fi

  quit_viewer files

  "$DIFFENV" --settings "$OUT/settings.json" --print-settings >"$OUT/effective.json" 2>"$OUT/effective.err"
  if [ "$GOOD_MODEL" != sphere ]; then
    grep -q -e "\"model\": \"$(realpath "$GOOD_MODEL")\"" -e "\"model\": \"$(realpath -s "$GOOD_MODEL")\"" "$OUT/effective.json" && pass "settings remember the model" ||
      fail "settings: $(grep model "$OUT/effective.json")"
  fi
  if [ "$GOOD_ENV" != builtin ]; then
    grep -q -e "\"environment\": \"$(realpath "$GOOD_ENV")\"" -e "\"environment\": \"$(realpath -s "$GOOD_ENV")\"" "$OUT/effective.json" && pass "settings remember the environment" ||
      fail "settings: $(grep environment "$OUT/effective.json")"
    # Next start without a scene argument opens the remembered files.
    if start_viewer files2 --settings "$OUT/settings.json" --size 800x600 --frames 2; then
      [ "$(title)" = "diffenv - $(basename "$GOOD_MODEL") - $env" ] && pass "restart opens the remembered files" ||
        fail "restart title: $(title)"
      quit_viewer files2
    fi
  fi
fi
finish
