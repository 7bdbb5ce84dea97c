#!/usr/bin/env bash
# cameras_test.sh — bookmarks and glTF cameras in the viewer: Ctrl+1 stores the view, a drag moves it, 1 returns
# to it exactly (the screenshots' recipes hold the exact camera); after a restart (at another --camera) 1 still
# returns to it; C looks through the model's camera 0; --camera-index 1 starts at camera 1 and R returns there;
# --camera-index out of range is one line, exit 2.
source "$(dirname "$0")/lib.sh"
start_xvfb

M="$DATA/gltf/cameras.glb"
S="$OUT/viewer.json"
count() { grep -c -- "$2" "$OUT/$1.err"; }
wait_count() {
  for _ in $(seq 1 $(($4 * 10))); do [ "$(count "$1" "$2")" -ge "$3" ] && return 0; sleep 0.1; done
  return 1
}
press() { xdotool mousemove --window "$WID" 300 200 key --window "$WID" "$2"; }
# drag: a left drag in the view (an orbit), in steps as a hand moves.
drag() {
  xdotool mousemove --window "$WID" 200 150 sleep 0.3 mousedown 1
  for _ in $(seq 1 8); do xdotool mousemove_relative -- 9 4; sleep 0.03; done
  xdotool mouseup 1
  sleep 0.5
}
# camera NAME: P, then the recipe's exact camera as one line of JSON.
camera() {
  local n; n=$(count "$1" "screenshot: ")
  press "$1" p
  wait_count "$1" "screenshot: " $((n + 1)) 30 || { echo "none"; return 1; }
  local png; png=$(sed -n 's/^diffenv: screenshot: //p' "$OUT/$1.err" | tail -1)
  python3 -c 'import json, sys; print(json.dumps(json.load(open(sys.argv[1]))["camera"], sort_keys=True))' "${png%.png}.json"
}

if start_viewer first --settings "$S" --size 400x300 --frames 1 --hide-panel "$M"; then
  home=$(camera first)
  press first ctrl+1
  wait_count first "bookmark 1 stored" 1 10 && pass "Ctrl+1: $(grep -m1 'bookmark 1 stored' "$OUT/first.err")" ||
    fail "Ctrl+1: no bookmark line"
  drag
  moved=$(camera first)
  [ "$moved" != "$home" ] && pass "the drag moved the camera" || fail "the drag did not move the camera: $moved"
  press first 1
  wait_count first "diffenv: bookmark 1$" 1 10 || fail "1: no line"
  back=$(camera first)
  [ "$back" = "$home" ] && pass "1 returns to the stored view exactly" || fail "1: '$back' != '$home'"
  press first 5
  wait_count first "no bookmark 5 for this model" 1 10 && pass "5: nothing stored, says so" || fail "5: no message"
  press first c
  wait_count first "camera 0: front" 1 10 && pass "C: $(grep -m1 'camera 0: front' "$OUT/first.err")" || fail "C: no line"
  cam0=$(camera first)
  python3 -c '
import json, math, sys
c = json.loads(sys.argv[1])
ok = abs(c["yawDeg"]) < 1e-6 and abs(c["pitchDeg"]) < 1e-6 and abs(c["distance"] * c["radius"] - 3.5) < 1e-3 and \
     abs(c["fovYDeg"] - math.degrees(0.6)) < 1e-6
sys.exit(0 if ok else 1)' "$cam0" && pass "C looks through the model's camera 0: $cam0" || fail "C: camera $cam0"
  quit_viewer first
fi
python3 -c 'import json, sys; b = json.load(open(sys.argv[1]))["bookmarks"]; sys.exit(0 if any(k.endswith("cameras.glb") and "1" in v for k, v in b.items()) else 1)' "$S" &&
  pass "the settings file keeps the bookmark per model" || fail "no bookmark in $S"

if start_viewer second --settings "$S" --size 400x300 --frames 1 --hide-panel --camera 120,10,3 "$M"; then
  start=$(camera second)
  [ "$start" != "$home" ] && pass "restarted at another camera" || fail "restart: already at the bookmark"
  press second 1
  wait_count second "diffenv: bookmark 1$" 1 10 || fail "1 after restart: no line"
  again=$(camera second)
  [ "$again" = "$home" ] && pass "after a restart 1 returns to the stored view" || fail "after restart: '$again' != '$home'"
  quit_viewer second
fi

# --camera-index in the viewer: it starts there (camera 1: the orbit camera yaw 60, pitch 30 at 3.2), R returns there.
if start_viewer third --no-settings --size 400x300 --frames 1 --hide-panel --camera-index 1 "$M"; then
  check1() {
    python3 -c '
import json, sys
c = json.loads(sys.argv[1])
sys.exit(0 if abs(c["yawDeg"] - 60) < 1e-6 and abs(c["pitchDeg"] - 30) < 1e-6 and abs(c["distance"] * c["radius"] - 3.2) < 1e-4 else 1)' "$1"
  }
  c=$(camera third)
  check1 "$c" && pass "--camera-index 1 starts at camera 1: $c" || fail "--camera-index 1: $c"
  drag
  press third r
  sleep 0.5
  c=$(camera third)
  check1 "$c" && pass "R returns to camera 1" || fail "R: $c"
  quit_viewer third
fi

"$DIFFENV" --no-settings "$M" --camera-index 7 >"$OUT/bad.out" 2>"$OUT/bad.err"
rc=$?
[ $rc -eq 2 ] && [ "$(grep -c '' "$OUT/bad.err")" -eq 1 ] && grep -q "has 3 cameras" "$OUT/bad.err" &&
  pass "--camera-index 7: exit 2: $(cat "$OUT/bad.err")" || fail "--camera-index 7: exit $rc: $(cat "$OUT/bad.err")"
finish
