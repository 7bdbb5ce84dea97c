#!/usr/bin/env bash
# identity_test.sh — the viewer and `diffenv render` give the same image for the same flags: its HDR
# target bit for bit (EXR, rmse 0), its PNG screenshot byte for byte in value (psnr inf), and the
# window itself (tone-mapped on the GPU in float vs on the CPU in double: within one 8-bit step).
source "$(dirname "$0")/lib.sh"
start_xvfb

check_same() {  # NAME A B: rmse must be 0
  local r; r=$("$DIFFENV" compare "$2" "$3" 2>&1)
  case "$r" in
    "rmse=0 psnr=inf") pass "$1: identical ($r)" ;;
    *) fail "$1: $r" ;;
  esac
}

run_pair() {  # NAME FLAGS...: render and the viewer with the same flags, EXR and PNG
  local name=$1; shift
  "$DIFFENV" render "$@" --frames 4 -o "$OUT/$name-render.exr" 2>"$OUT/$name-render.err" &&
    "$DIFFENV" render "$@" --frames 4 -o "$OUT/$name-render.png" 2>>"$OUT/$name-render.err" ||
    { fail "$name: render failed: $(tail -2 "$OUT/$name-render.err")"; return; }
  for ext in exr png; do
    timeout 120 "$DIFFENV" --no-settings --no-hot-reload "$@" --frames 4 --screenshot "$OUT/$name-viewer.$ext" --quit-after-screenshot \
      >"$OUT/$name-viewer-$ext.out" 2>"$OUT/$name-viewer-$ext.err"
    local rc=$?
    [ $rc -eq 0 ] || { fail "$name: viewer exit $rc: $(tail -2 "$OUT/$name-viewer-$ext.err")"; continue; }
    check_same "$name $ext" "$OUT/$name-render.$ext" "$OUT/$name-viewer.$ext"
  done
}

run_pair default --size 320x240
run_pair flags --size 320x240 --roughness 0.4 --method stratified --samples 8 --seed 7 --camera 60,25,0 \
  --exposure 1 --tonemap reinhard
run_pair checker --size 256x192 --checker 0.05,0.7 --checker-scale 4 --no-background
# A glTF whose roughness and normal map read TEXCOORD_1 (the pipelines with a second UV stream), tinted.
run_pair texcoord1 "$DATA/gltf/texcoord1.glb" --size 160x120 --samples 8 --tint basecolor

# The real window, panel hidden, once the 4 frames are in (the --screenshot line says so), against
# render's PNG: the same displayColor, evaluated in float on the GPU, in double on the CPU.
if start_viewer window --no-settings --size 320x240 --frames 4 --hide-panel --screenshot "$OUT/window-viewer.exr"; then
  wait_for_line "$OUT/window.err" "screenshot:" 60 || fail "window: no screenshot line"
  sleep 0.5
  shot window
  "$DIFFENV" compare "$OUT/default-render.png" "$OUT/window.png" >"$OUT/window-compare.txt" 2>&1
  psnr=$(value psnr <"$OUT/window-compare.txt")
  if [ "$psnr" = "inf" ] || gt "$psnr" 45; then pass "window capture vs render PNG: psnr $psnr dB"
  else fail "window capture vs render PNG: $(cat "$OUT/window-compare.txt")"; fi
  maxdiff=$("${XSHOT[@]}" diff "$OUT/default-render.png" "$OUT/window.png" | value maxdiff)
  [ "${maxdiff:-99}" -le 1 ] && pass "window capture within $maxdiff/255 of render PNG" || fail "window capture differs by up to $maxdiff/255"
  quit_viewer window
fi
# The two newer curves in the window (each its own specialised present pipeline) against render's PNG.
for tm in neutral agx; do
  "$DIFFENV" render --size 160x120 --frames 2 --exposure 1 --tonemap $tm -o "$OUT/$tm-render.png" 2>"$OUT/$tm-render.err" ||
    { fail "$tm: render failed: $(tail -2 "$OUT/$tm-render.err")"; continue; }
  if start_viewer "win-$tm" --no-settings --size 160x120 --frames 2 --exposure 1 --tonemap $tm --hide-panel \
    --screenshot "$OUT/win-$tm-viewer.exr"; then
    wait_for_line "$OUT/win-$tm.err" "screenshot:" 60 || fail "$tm window: no screenshot line"
    sleep 0.5
    shot "win-$tm"
    maxdiff=$("${XSHOT[@]}" diff "$OUT/$tm-render.png" "$OUT/win-$tm.png" | value maxdiff)
    [ "${maxdiff:-99}" -le 1 ] && pass "$tm: window within $maxdiff/255 of render PNG" ||
      fail "$tm: window differs from render PNG by up to $maxdiff/255"
    quit_viewer "win-$tm"
  fi
done
finish
