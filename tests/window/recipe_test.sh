#!/usr/bin/env bash
# recipe_test.sh — a viewer screenshot writes its recipe beside it (x.png -> x.json: model, environment,
# exact camera, every shading and display parameter, size, frames, version), and `diffenv render --settings
# x.json` renders the same image (README, "The viewer"); flags given after it override; a bad field is one
# line naming the file and the field, exit 2. The viewer's own settings file is accepted too.
source "$(dirname "$0")/lib.sh"
start_xvfb

# A non-default view: orbited and zoomed by the mouse (so the camera is not what any flag says), a
# checker, the stratified estimator, Reinhard at +0.5 EV; the panel hidden so P reaches the view.
if start_viewer shot --no-settings --size 320x240 --frames 8 --hide-panel --checker 0.1,0.6 --checker-scale 4 \
     --method stratified --samples 8 --seed 3 --exposure 0.5 --tonemap reinhard; then
  xdotool mousemove --window "$WID" 160 120 sleep 0.3 mousedown 1
  for _ in $(seq 1 8); do xdotool mousemove_relative -- 9 4; sleep 0.03; done
  xdotool mouseup 1
  xdotool mousemove --window "$WID" 160 120 click 4 click 4
  sleep 3  # still: the 8 frames accumulate
  xdotool key --window "$WID" p
  wait_for_line "$OUT/shot.err" "screenshot: " 30 || fail "no screenshot line: $(tail -2 "$OUT/shot.err")"
  png=$(sed -n 's/^diffenv: screenshot: //p' "$OUT/shot.err" | head -1)
  json=${png%.png}.json
  quit_viewer shot
  if [ -s "$png" ] && [ -s "$json" ]; then
    pass "P wrote $(basename "$png") and $(basename "$json")"
    python3 - "$json" <<'PY' && pass "recipe has every part" || fail "recipe incomplete: $(head -c 300 "$json")"
import json, sys
r = json.load(open(sys.argv[1]))
need = ["diffenv", "image", "device", "width", "height", "accumulatedFrames", "samplesPerPixel", "settings", "camera"]
missing = [k for k in need if k not in r]
s, c = r["settings"], r["camera"]
missing += ["settings." + k for k in ["model", "environment", "roughnessSource", "checkerA", "checkerB", "method",
                                      "samples", "seed", "exposure", "tonemap", "background"] if k not in s]
missing += ["camera." + k for k in ["yawDeg", "pitchDeg", "distance", "target", "radius", "fovYDeg"] if k not in c]
ok = not missing and r["width"] == 320 and r["height"] == 240 and s["method"] == "stratified" and \
     s["roughnessSource"] == "checker" and s["tonemap"] == "reinhard" and abs(c["yawDeg"] - 30.0) > 1.0
print("missing:", missing, "yaw", c.get("yawDeg"))
sys.exit(0 if ok else 1)
PY
    # The same image again, headless, from the recipe alone (run elsewhere: the recipe names no folder).
    (cd "$OUT" && "$DIFFENV" render --settings "$json" -o "$OUT/again.png" 2>"$OUT/again.err") ||
      fail "render --settings: $(tail -2 "$OUT/again.err")"
    r=$("$DIFFENV" compare "$png" "$OUT/again.png" 2>&1)
    p=$(echo "$r" | value psnr)
    if [ "$p" = "inf" ] || gt "$p" 40; then pass "render --settings reproduces the screenshot ($r)"; else fail "render --settings: $r"; fi
    # Flags given after it override the file.
    "$DIFFENV" render --settings "$json" --roughness 0.9 -o "$OUT/override.png" 2>"$OUT/override.err" ||
      fail "render --settings --roughness: $(tail -2 "$OUT/override.err")"
    p=$("$DIFFENV" compare "$png" "$OUT/override.png" | value psnr)
    [ "$p" != "inf" ] && ! gt "$p" 40 && pass "--roughness 0.9 after --settings overrides it ($p dB)" ||
      fail "--roughness after --settings had no effect ($p dB)"
    # A bad field: one line naming the file and the field, exit 2.
    python3 -c "import json,sys; r=json.load(open(sys.argv[1])); r['settings']['samples']=0; r['lens']=1; json.dump(r, open(sys.argv[2],'w'))" \
      "$json" "$OUT/bad.json"
    "$DIFFENV" render --settings "$OUT/bad.json" -o "$OUT/bad.png" >/dev/null 2>"$OUT/bad.err"
    rc=$?
    if [ $rc -eq 2 ] && [ "$(grep -c '' "$OUT/bad.err")" -eq 1 ] && grep -q "bad.json: lens: unknown field\|bad.json: settings.samples" "$OUT/bad.err" &&
       [ ! -e "$OUT/bad.png" ]; then pass "bad recipe: exit 2: $(cat "$OUT/bad.err")"
    else fail "bad recipe: exit $rc: $(head -3 "$OUT/bad.err")"; fi
  else
    fail "screenshot or recipe missing: '$png' '$json'"
  fi
fi

# --screenshot writes its recipe too, and the viewer's settings file is a valid --settings.
timeout 120 "$DIFFENV" --no-hot-reload --settings "$OUT/viewer.json" --size 200x150 --roughness 0.3 --frames 2 \
  --screenshot "$OUT/flag.png" --quit-after-screenshot >"$OUT/flag.out" 2>"$OUT/flag.err" || fail "viewer --screenshot: $(tail -2 "$OUT/flag.err")"
[ -s "$OUT/flag.json" ] && pass "--screenshot flag.png wrote flag.json" || fail "no flag.json"
# The viewer's own framing (no --camera: distance "frame the model") is written as the distance it framed
# at, so the recipe renders again (it once said 0 and was refused).
if [ -s "$OUT/flag.json" ]; then
  "$DIFFENV" render --settings "$OUT/flag.json" -o "$OUT/flag-again.png" 2>"$OUT/flag-again.err" ||
    fail "render --settings flag.json: $(tail -2 "$OUT/flag-again.err")"
  r=$("$DIFFENV" compare "$OUT/flag.png" "$OUT/flag-again.png" 2>&1)
  p=$(echo "$r" | value psnr)
  if [ "$p" = "inf" ] || gt "$p" 40; then pass "a default-framed --screenshot renders again ($r)"; else fail "default framing: $r"; fi
fi
if [ -s "$OUT/viewer.json" ]; then
  "$DIFFENV" render --settings "$OUT/viewer.json" -o "$OUT/from-settings.png" 2>"$OUT/from-settings.err" &&
    [ "$(oiiotool --info "$OUT/from-settings.png" | grep -o '200 x *150')" != "" ] &&
    pass "the viewer's settings file renders at its window size" || fail "render --settings viewer.json: $(tail -2 "$OUT/from-settings.err")"
else
  fail "the viewer wrote no settings file"
fi
finish
