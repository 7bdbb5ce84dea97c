#!/usr/bin/env bash
# settings_test.sh — panel state persists in the settings file (JSON, atomic write), flags override it,
# a corrupt file is ignored with a one-line warning, --no-settings neither reads nor writes.
source "$(dirname "$0")/lib.sh"
S="$OUT/viewer.json"
json_has() { grep -q "\"$1\": $2" "$3"; }  # KEY VALUE FILE
effective() { "$DIFFENV" --settings "$S" --print-settings "$@" 2>"$OUT/print.err"; }

# Without a display: --print-settings needs none.
effective >"$OUT/defaults.json" && json_has roughnessSource '"material"' "$OUT/defaults.json" &&
  pass "defaults print without a display" || fail "--print-settings: $(cat "$OUT/print.err")"

start_xvfb
# 1. Flags change the state; the viewer writes it on exit.
if start_viewer first --settings "$S" --size 320x240 --frames 2 --roughness 0.7 --exposure 1.5 --tonemap agx \
     --method stratified --samples 8 --no-normal-maps --tint basecolor --env-rotation 40; then
  xdotool mousemove --window "$WID" 300 200 key --window "$WID" h  # the panel's visibility is state too
  sleep 1
  # Shift + left drag 100 px to the right turns the environment by -30 degrees (0.3 per pixel): 40 -> 10.
  xdotool mousemove --window "$WID" 100 120 keydown shift mousedown 1
  sleep 0.3
  xdotool mousemove --window "$WID" 150 120
  sleep 0.3
  xdotool mousemove --window "$WID" 200 120
  sleep 0.3
  xdotool mouseup 1 keyup shift
  sleep 1
  quit_viewer first
fi
[ -f "$S" ] && python3 -c 'import json, sys; json.load(open(sys.argv[1]))' "$S" && pass "settings file is valid JSON" ||
  fail "no valid settings file"
ls "$OUT"/.viewer.json.tmp* >/dev/null 2>&1 && fail "temporary file left behind" || pass "no temporary file left"

# 2. The next run restores it.
effective >"$OUT/restored.json"
for kv in 'roughness 0.7' 'roughnessSource "uniform"' 'exposure 1.5' 'tonemap "agx"' 'method "stratified"' \
          'samples 8' 'showPanel false' 'windowWidth 320' 'windowHeight 240' 'normalMaps false' 'tint "basecolor"' \
          'envRotation 10'; do
  set -- $kv
  json_has "$1" "$2" "$OUT/restored.json" && pass "restored $1 = $2" || fail "not restored: $1 (want $2): $(grep "\"$1\"" "$OUT/restored.json")"
done

# 3. Flags override the file, for this run.
effective --roughness 0.2 --tonemap aces >"$OUT/override.json"
json_has roughness 0.2 "$OUT/override.json" && json_has tonemap '"aces"' "$OUT/override.json" && json_has exposure 1.5 "$OUT/override.json" &&
  pass "flags override, the rest stays" || fail "override: $(tr -d '\n' <"$OUT/override.json")"
effective --checker 0.1,0.9 >"$OUT/checker.json"
json_has roughnessSource '"checker"' "$OUT/checker.json" && json_has checkerB 0.9 "$OUT/checker.json" &&
  pass "--checker selects the checker source" || fail "checker: $(tr -d '\n' <"$OUT/checker.json")"

# 4. A corrupt file: one warning line, defaults, and a viewer that runs (and rewrites it).
printf '{"roughness": 0.3, broken' >"$S"
effective >"$OUT/corrupt.json"
[ $? -eq 0 ] && [ "$(grep -c '' "$OUT/print.err")" -eq 1 ] && grep -q '^diffenv: warning: .*viewer.json' "$OUT/print.err" &&
  json_has roughnessSource '"material"' "$OUT/corrupt.json" && pass "corrupt file: $(cat "$OUT/print.err")" ||
  fail "corrupt file: $(cat "$OUT/print.err")"
if start_viewer corrupt --settings "$S" --size 320x240 --frames 1; then
  quit_viewer corrupt
  python3 -c 'import json, sys; json.load(open(sys.argv[1]))' "$S" && pass "viewer rewrote a valid file" || fail "file still corrupt"
fi

# 5. Wrong types and out-of-range values: those fields are named and skipped, the rest is kept.
printf '{"roughness": "high", "samples": 0, "exposure": 2.5, "model": 7}' >"$S"
effective >"$OUT/badfields.json"
grep -q 'roughness' "$OUT/print.err" && grep -q 'samples' "$OUT/print.err" && json_has exposure 2.5 "$OUT/badfields.json" &&
  [ "$(grep -c '' "$OUT/print.err")" -eq 1 ] && pass "bad fields: $(cat "$OUT/print.err")" || fail "bad fields: $(cat "$OUT/print.err")"

# 6. A remembered model that has gone: a warning, the sphere, still running.
printf '{"model": "%s/gone.glb"}' "$OUT" >"$S"
if start_viewer gone --settings "$S" --size 320x240 --frames 1; then
  grep -q 'warning: .*gone.glb' "$OUT/gone.err" && pass "missing remembered model: warning" || fail "no warning: $(cat "$OUT/gone.err")"
  [ "$(xdotool getwindowname "$WID")" = "diffenv - sphere - builtin" ] && pass "falls back to the sphere" || fail "title $(xdotool getwindowname "$WID")"
  quit_viewer gone
fi
# ... but a missing model named on the command line is a usage error (exit 2, one line).
"$DIFFENV" --settings "$S" "$OUT/gone.glb" >"$OUT/explicit.out" 2>"$OUT/explicit.err"
rc=$?
[ $rc -eq 2 ] && [ "$(grep -c '' "$OUT/explicit.err")" -eq 1 ] && pass "explicit missing model: exit 2: $(cat "$OUT/explicit.err")" ||
  fail "explicit missing model: exit $rc: $(cat "$OUT/explicit.err")"

# 7. --no-settings: the file is neither read nor written.
rm -f "$S"
if start_viewer nosettings --settings "$S" --no-settings --size 320x240 --frames 1; then
  quit_viewer nosettings
  [ ! -e "$S" ] && pass "--no-settings writes nothing" || fail "--no-settings wrote $S"
fi
# 8. Default location: $XDG_CONFIG_HOME/diffenv/viewer.json.
if start_viewer default --size 320x240 --frames 1 --roughness 0.45; then
  quit_viewer default
  json_has roughness 0.45 "$XDG_CONFIG_HOME/diffenv/viewer.json" && pass "default path under \$XDG_CONFIG_HOME" ||
    fail "nothing at $XDG_CONFIG_HOME/diffenv/viewer.json"
fi
finish
