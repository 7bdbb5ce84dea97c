#!/usr/bin/env bash
# reload_test.sh — shader hot reload from a copy of shaders/: a broken shade.frag is reported (stderr
# and panel) while the old pipeline keeps drawing; a working edit swaps the pipeline; restoring the
# file restores the image. $4: the source shaders folder.
source "$(dirname "$0")/lib.sh"
SRC=${4:?shaders folder}
start_xvfb
cp -r "$SRC" "$OUT/shaders"
FRAG="$OUT/shaders/shade.frag"
cp "$FRAG" "$OUT/shade.frag.orig"
RED_TEXT="255 115 102"  # the panel's error colour (1.0, 0.45, 0.4)

if start_viewer reload --no-settings --size 800x600 --frames 4 --shader-dir "$OUT/shaders"; then
  stable good
  centre=(430 200 100 200)  # on the sphere, right of the panel

  # 1. A compile error: reported, the viewer keeps running and keeps the old image.
  printf '\nthis is not glsl;\n' >>"$FRAG"
  if wait_for_line "$OUT/reload.err" "shader reload failed: .*shade.frag" 10; then pass "compile error reported: $(grep -m1 'reload failed' "$OUT/reload.err" | cut -c1-120)"
  else fail "no compile error reported: $(tail -3 "$OUT/reload.err")"; fi
  sleep 1
  alive && pass "still running after the broken shader" || fail "died on a broken shader"
  xdotool mousemove --window "$WID" 700 500
  stable broken
  red=$(count_of "$OUT/broken.png" $RED_TEXT 10 0 0 420 600)
  gt "$red" 30 && pass "panel shows the error ($red red text pixels)" || fail "no error in the panel ($red red pixels)"
  d=$(diff_of "$OUT/good.png" "$OUT/broken.png" "${centre[@]}")
  [ "$d" = "0.000" ] && pass "old pipeline keeps drawing the same image" || fail "image changed with a broken shader ($d)"

  # 2. A working edit: the sphere turns red (the new pipeline is in use).
  sed 's/outColor = vec4(c, 1.0);/outColor = vec4(4.0, 0.0, 0.0, 1.0);/' "$OUT/shade.frag.orig" >"$FRAG.tmp" && mv "$FRAG.tmp" "$FRAG"
  grep -q 'vec4(4.0, 0.0, 0.0, 1.0)' "$FRAG" || fail "test setup: the edit did not apply"
  wait_for_line "$OUT/reload.err" "shaders reloaded" 10 && pass "reloaded after the fix" || fail "no reload line: $(tail -3 "$OUT/reload.err")"
  stable red
  read -r r g b <<<"$("${XSHOT[@]}" pixel "$OUT/red.png" 480 300)"
  [ "$r" -gt 200 ] && [ "$g" -lt 60 ] && [ "$b" -lt 60 ] && pass "new pipeline draws (centre $r $g $b)" ||
    fail "edit not visible: centre pixel $r $g $b"
  red=$(count_of "$OUT/red.png" $RED_TEXT 10 0 0 420 600)
  [ "$red" -lt 30 ] && pass "error cleared from the panel" || fail "error still shown ($red red pixels)"

  # 3. Back to the original: the original image, exactly.
  lines=$(grep -c "shaders reloaded" "$OUT/reload.err")
  cp "$OUT/shade.frag.orig" "$FRAG"
  for _ in $(seq 1 100); do [ "$(grep -c "shaders reloaded" "$OUT/reload.err")" -gt "$lines" ] && break; sleep 0.1; done
  stable restored
  d=$(diff_of "$OUT/good.png" "$OUT/restored.png" "${centre[@]}")
  [ "$d" = "0.000" ] && pass "restored shader gives the original image" || fail "restored image differs ($d)"

  # 4. A shared include change recompiles everything; a broken include is an error too.
  printf '\n#error deliberately broken include\n' >>"$OUT/shaders/shared/kernel.glsl"
  wait_for_line "$OUT/reload.err" "deliberately broken include" 10 && pass "broken include reported" || fail "broken include not reported"
  alive && pass "still running" || fail "died on a broken include"
  quit_viewer reload
fi
finish
