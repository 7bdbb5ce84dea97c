#!/usr/bin/env bash
# watch_test.sh — files that reload when they change on disk (README, "The viewer"): a model replaced by rename
# and a touched environment reload (each within a generous limit; the latency the viewer reports is printed),
# the camera and the settings stay; a broken replacement shows its error in the panel and the previous scene
# stays, and fixing the file reloads it; with --no-watch nothing reloads.
source "$(dirname "$0")/lib.sh"
start_xvfb

RED_TEXT="255 115 102"
cp "$DATA/gltf/sphere.glb" "$OUT/model.glb"
cp "$DATA/hdri/studio.hdr" "$OUT/env.hdr"
BOX="$ASSETS/gltf/Box/glTF-Binary/Box.glb"
VIEW=(420 0 380 600)  # right of the panel
count() { grep -c -- "$2" "$OUT/$1.err"; }
# wait_count NAME PATTERN N SECONDS: until PATTERN has N lines in NAME.err.
wait_count() {
  for _ in $(seq 1 $(($4 * 10))); do [ "$(count "$1" "$2")" -ge "$3" ] && return 0; sleep 0.1; done
  return 1
}
replace() { cp "$1" "$OUT/incoming.tmp" && mv "$OUT/incoming.tmp" "$OUT/model.glb"; }  # as exporters save
# recipe NAME: P, then the recipe's camera and roughness as one line.
recipe() {
  local n; n=$(count "$1" "screenshot: ")
  xdotool mousemove --window "$WID" 700 500 key --window "$WID" p
  wait_count "$1" "screenshot: " $((n + 1)) 30 || { fail "$1: no screenshot"; return 1; }
  local png; png=$(sed -n 's/^diffenv: screenshot: //p' "$OUT/$1.err" | tail -1)
  python3 -c 'import json, sys; r = json.load(open(sys.argv[1])); print(json.dumps(r["camera"], sort_keys=True), r["settings"]["roughness"])' "${png%.png}.json"
}
latency() { sed -n "s/.*reloaded $2 .*(\([0-9.]*\) s after it changed on disk\(.*\)).*/\1 s\2/p" "$OUT/$1.err" | tail -1; }

if start_viewer watch --settings "$OUT/viewer.json" --size 800x600 --frames 2 --roughness 0.3 "$OUT/model.glb" \
     --env "$OUT/env.hdr"; then
  xdotool mousemove --window "$WID" 600 300 sleep 0.3 mousedown 1  # an orbit: the camera is no default
  for _ in $(seq 1 8); do xdotool mousemove_relative -- 9 4; sleep 0.03; done
  xdotool mouseup 1
  stable start
  before=$(recipe watch)

  replace "$BOX"
  if wait_count watch "reloaded model" 1 20; then
    pass "model replaced by rename: reloaded $(latency watch model) (reported by the viewer)"
  else fail "model not reloaded: $(tail -2 "$OUT/watch.err")"; fi
  stable box
  d=$(diff_of "$OUT/start.png" "$OUT/box.png" "${VIEW[@]}")
  gt "$d" 2 && pass "the new model is drawn (diff $d)" || fail "view unchanged after the reload ($d)"
  after=$(recipe watch)
  case "$before" in *'"yawDeg": 30.0'*) fail "the drag did not orbit: $before" ;; esac
  [ -n "$before" ] && [ "$before" = "$after" ] && pass "camera and roughness stay: $after" ||
    fail "camera or settings changed: '$before' -> '$after'"
  [ "$(xdotool getwindowname "$WID")" = "diffenv - model.glb - env.hdr" ] || fail "title: $(xdotool getwindowname "$WID")"

  touch "$OUT/env.hdr"
  if wait_count watch "reloaded environment" 1 20; then
    pass "touched environment: reloaded $(latency watch environment)"
  else fail "environment not reloaded: $(tail -2 "$OUT/watch.err")"; fi
  # The view after the environment's reload: its running mean restarted and rested again (where the still view
  # rests depends on its convergence test, so the image to keep is this one, not the one before the reload).
  stable envback

  printf 'glTF\002\000\000\000half-written' >"$OUT/broken.glb"
  replace "$OUT/broken.glb"
  wait_count watch "error: .*model.glb" 1 20 && pass "broken model: $(grep -m1 'error: .*model.glb' "$OUT/watch.err")" ||
    fail "broken model: no error line: $(tail -2 "$OUT/watch.err")"
  stable broken
  red=$(count_of "$OUT/broken.png" $RED_TEXT 10 0 0 420 600)
  gt "$red" 30 && pass "the panel shows the error" || fail "no error in the panel ($red)"
  d=$(diff_of "$OUT/envback.png" "$OUT/broken.png" "${VIEW[@]}")
  [ "$d" = "0.000" ] && pass "the previous model stays" || fail "view changed after a broken file ($d)"
  alive || fail "died on a broken file"

  replace "$DATA/gltf/sphere.glb"  # fixed: reloads, the error goes
  wait_count watch "reloaded model" 2 20 && pass "fixed model reloaded $(latency watch model)" ||
    fail "fixed model not reloaded"
  stable fixed
  red=$(count_of "$OUT/fixed.png" $RED_TEXT 10 0 0 420 600)
  [ "$red" -lt 30 ] && pass "error cleared" || fail "error still shown ($red)"
  quit_viewer watch
fi

# --no-watch: a replaced model stays as it was.
cp "$DATA/gltf/sphere.glb" "$OUT/model.glb"
if start_viewer nowatch --no-settings --no-watch --size 800x600 --frames 2 "$OUT/model.glb"; then
  stable nowatch-start
  replace "$BOX"
  sleep 3  # three times the 1 s a reload takes at most: nothing may happen in it
  stable nowatch-after
  d=$(diff_of "$OUT/nowatch-start.png" "$OUT/nowatch-after.png" "${VIEW[@]}")
  [ "$d" = "0.000" ] && [ "$(count nowatch 'changed on disk')" -eq 0 ] && pass "--no-watch: no reload" ||
    fail "--no-watch reloaded (diff $d): $(grep -m1 'changed on disk' "$OUT/nowatch.err")"
  quit_viewer nowatch
fi
finish
