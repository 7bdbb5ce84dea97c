#!/usr/bin/env bash
# soak_window.sh — the viewer under its own Xvfb for SOAK_CYCLES cycles (default 6), each: open an
# environment (.hdr), a truncated .hdr (refused: the old one stays), another environment (.exr), a model
# (.glb), a garbage .glb (refused: the old one stays), another model (.gltf with a roughness texture), then
# resize the window — all typed into the panel's path fields as a user would, files loaded off-thread.
# Checks: every open lands (window title) or is refused with its one-line error while the title keeps the
# old scene; resident memory at the end of each cycle is flat after SOAK_WARMUP cycles (default 3):
# growth <= SOAK_WINDOW_RSS_BOUND_MB (default 16 MB); Esc then exits 0 with no validation message (leaked
# Vulkan objects are reported when the device and the instance are destroyed, and fail the run).
# $1 diffenv, $2 the source tree, $3 output folder.
source "$(dirname "$0")/../window/lib.sh"
source "$(dirname "$0")/rss.sh"
start_xvfb
CYCLES=${SOAK_CYCLES:-6}
WARMUP=${SOAK_WARMUP:-3}
BOUND=${SOAK_WINDOW_RSS_BOUND_MB:-16}
MODEL_FIELD=(150 85)  # the panel's path fields at its default place and font (as in window/files_test.sh)
ENV_FIELD=(150 125)
ENV1="$DATA/hdri/courtyard.hdr" ENV2="$ASSETS/hdri/studio.exr"
MODEL1="$ASSETS/gltf/Box/glTF-Binary/Box.glb" MODEL2="$ASSETS/gltf/Cube/glTF/Cube.gltf"
for f in "$ENV1" "$ENV2" "$MODEL1" "$MODEL2"; do
  [ -f "$f" ] || { fail "$f missing from the source tree"; finish; }
done
printf 'glTF\002\000\000\000garbage' >"$OUT/garbage.glb"
printf '#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 4 +X 4\nshort' >"$OUT/truncated.hdr"
SIZES=("800 600" "700 520" "900 650" "640 480" "820 610")

open_path() {  # FIELD_X FIELD_Y PATH: click the field, replace its text, Enter (as window/files_test.sh)
  xdotool mousemove --window "$WID" "$1" "$2" sleep 0.3 click 1 sleep 0.3 key --delay 150 ctrl+a BackSpace
  xdotool type --delay 8 "$3"
  xdotool key Return
  xdotool mousemove --window "$WID" 700 450
}
title() { xdotool getwindowname "$WID" 2>/dev/null; }
wait_title() {  # SUFFIX [SECONDS]: until the title ends with SUFFIX
  for _ in $(seq 1 $(( ${2:-30} * 10 ))); do case "$(title)" in *"$1") return 0 ;; esac; sleep 0.1; done
  return 1
}
errors() { grep -c "error: $1" "$OUT/soak.err"; }
# open FIELD PATH TITLE-SUFFIX: types PATH and waits for the title; xdotool under a loaded machine may drop
# a key (a path with a typo is then refused with its error): up to 3 tries, the retries are counted.
RETRIES=0
open() {
  local x=$1 y=$2 path=$3 want=$4
  for try in 1 2 3; do
    open_path "$x" "$y" "$path"
    wait_title "$want" 30 && return 0
    RETRIES=$((RETRIES + 1))
  done
  return 1
}
# refuse FIELD PATH: types a bad file's PATH and waits for its one-line error (one more than before).
refuse() {
  local x=$1 y=$2 path=$3 before; before=$(errors "$path")
  for try in 1 2 3; do
    open_path "$x" "$y" "$path"
    for _ in $(seq 1 200); do [ "$(errors "$path")" -gt "$before" ] && return 0; sleep 0.1; done
    RETRIES=$((RETRIES + 1))
  done
  return 1
}
rss_mb() { awk '/^VmRSS:/ {printf "%.1f", $2 / 1024}' "/proc/$VIEWER_PID/status"; }

# glibc raises its mmap threshold after the first large free, so freed 8 MB environment buffers would stay
# in the heap and RSS would step up by one environment now and then without any leak. A fixed threshold
# keeps every large buffer mmapped and returned on free: RSS then tracks live memory.
export MALLOC_MMAP_THRESHOLD_=131072
if start_viewer soak --settings "$OUT/settings.json" --size 800x600 --frames 4 sphere; then
  sample_rss "$VIEWER_PID" "$OUT/rss-all.txt" 0.5 &
  SAMPLER=$!
  : >"$OUT/rss-cycles.txt"
  bad=0 start=$(date +%s)
  for c in $(seq 1 "$CYCLES"); do
    e1=$(basename "$ENV1") e2=$(basename "$ENV2") m1=$(basename "$MODEL1") m2=$(basename "$MODEL2")
    open "${ENV_FIELD[@]}" "$ENV1" "- $e1" || { fail "cycle $c: $ENV1 not opened ($(title))"; bad=1; }
    refuse "${ENV_FIELD[@]}" "$OUT/truncated.hdr" || { fail "cycle $c: no error for truncated.hdr"; bad=1; }
    case "$(title)" in *"- $e1") ;; *) fail "cycle $c: title changed after a bad environment: $(title)"; bad=1 ;; esac
    open "${ENV_FIELD[@]}" "$ENV2" "- $e2" || { fail "cycle $c: $ENV2 not opened ($(title))"; bad=1; }
    open "${MODEL_FIELD[@]}" "$MODEL1" "$m1 - $e2" || { fail "cycle $c: $MODEL1 not opened ($(title))"; bad=1; }
    refuse "${MODEL_FIELD[@]}" "$OUT/garbage.glb" || { fail "cycle $c: no error for garbage.glb"; bad=1; }
    [ "$(title)" = "diffenv - $m1 - $e2" ] || { fail "cycle $c: title changed after a bad model: $(title)"; bad=1; }
    open "${MODEL_FIELD[@]}" "$MODEL2" "$m2 - $e2" || { fail "cycle $c: $MODEL2 not opened ($(title))"; bad=1; }
    # shellcheck disable=SC2086
    xdotool windowsize "$WID" ${SIZES[$(( c % ${#SIZES[@]} ))]}
    sleep 1.5
    alive || { fail "cycle $c: the viewer died: $(tail -3 "$OUT/soak.err")"; break; }
    echo "$c $(rss_mb)" >>"$OUT/rss-cycles.txt"
    [ $bad -ne 0 ] && break
  done
  secs=$(( $(date +%s) - start ))
  alive && pass "$CYCLES cycles of 4 opens, 2 refusals and a resize in $secs s ($RETRIES retyped paths)"
  [ $bad -eq 0 ] && pass "every open landed, every refusal kept the old scene"
  read -r base last peak < <(awk -v w="$WARMUP" '$1 == w {b = $2} {l = $2; if ($2 > p) p = $2} END {print b, l, p}' "$OUT/rss-cycles.txt")
  growth=$(awk -v b="$base" -v l="$last" 'BEGIN { printf "%.1f", l - b }')
  echo "soak_window: $CYCLES cycles in $secs s; RSS after cycle $WARMUP: $base MB, after cycle $CYCLES: $last MB (growth $growth MB, bound $BOUND MB), peak $peak MB"
  echo "cycles=$CYCLES retries=$RETRIES secs=$secs base_mb=$base last_mb=$last growth_mb=$growth bound_mb=$BOUND peak_mb=$peak" >"$OUT/summary.txt"
  tr '\n' ' ' <"$OUT/rss-cycles.txt" >>"$OUT/summary.txt"
  awk -v g="$growth" -v b="$BOUND" -v base="$base" 'BEGIN { exit !(base != "" && g <= b) }' &&
    pass "RSS flat after $WARMUP warm-up cycles: +$growth MB <= $BOUND MB" ||
    fail "RSS grew $growth MB after cycle $WARMUP (bound $BOUND MB): $(tr '\n' ' ' <"$OUT/rss-cycles.txt")"
  quit_viewer soak
  kill "$SAMPLER" 2>/dev/null; wait "$SAMPLER" 2>/dev/null
  grep -q "Validation Error\|ObjectTracker" "$OUT/soak.out" && fail "validation layer output on stdout: $(grep -m1 'Validation' "$OUT/soak.out")"
fi
finish
