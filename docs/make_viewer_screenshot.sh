#!/usr/bin/env bash
# make_viewer_screenshot.sh — the README's picture of the real viewer window: the viewer under its own
# Xvfb (lavapipe), the default scene with the fig 5 checker, captured from the X server once converged.
# Usage: docs/make_viewer_screenshot.sh [OUT.png] [DIFFENV]   (defaults docs/images/viewer.png, build/diffenv)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-docs/images/viewer.png}
DIFFENV=${2:-build/diffenv}
for tool in Xvfb xdotool python3; do
  command -v $tool >/dev/null || { echo "make_viewer_screenshot.sh: $tool is not installed (Debian: xvfb xdotool)" >&2; exit 2; }
done
[ -x "$DIFFENV" ] || { echo "make_viewer_screenshot.sh: $DIFFENV not built (cmake --build build)" >&2; exit 2; }
TMP=$(mktemp -d)
cleanup() { [ -n "${VPID:-}" ] && kill "$VPID" 2>/dev/null; [ -n "${XPID:-}" ] && kill "$XPID" 2>/dev/null; rm -rf "$TMP"; }
trap cleanup EXIT

Xvfb -displayfd 3 -screen 0 1280x800x24 -nolisten tcp 3>"$TMP/display" 2>"$TMP/xvfb.log" &
XPID=$!
for _ in $(seq 1 100); do [ -s "$TMP/display" ] && break; sleep 0.1; done
export DISPLAY=":$(head -1 "$TMP/display")"

# 64 accumulated frames of 16 samples each, then the image is still: captured when two captures agree.
XDG_CONFIG_HOME="$TMP" "$DIFFENV" --no-settings --no-hot-reload --size 1200x640 --checker 0,0.5 --checker-scale 8 \
  --method stratified --samples 16 --frames 64 >"$TMP/viewer.log" 2>&1 &
VPID=$!
WID=""
for _ in $(seq 1 300); do
  WID=$(xdotool search --onlyvisible --pid "$VPID" 2>/dev/null | head -1) && [ -n "$WID" ] && break
  kill -0 "$VPID" 2>/dev/null || { echo "make_viewer_screenshot.sh: the viewer exited: $(tail -2 "$TMP/viewer.log")" >&2; exit 1; }
  sleep 0.1
done
[ -n "$WID" ] || { echo "make_viewer_screenshot.sh: no viewer window" >&2; exit 1; }
xdotool mousemove --window "$WID" 1190 630  # the pointer off the panel: no hover highlight
SHOT=(python3 tests/window/xshot.py)
prev=""
for i in $(seq 1 120); do
  sleep 1
  "${SHOT[@]}" capture "$WID" "$TMP/shot$i.png" >/dev/null || continue
  if [ -n "$prev" ] && [ "$("${SHOT[@]}" diff "$prev" "$TMP/shot$i.png" | sed -n 's/.*meandiff=\([^ ]*\).*/\1/p')" = "0.000" ]; then
    mkdir -p "$(dirname "$OUT")"
    cp "$TMP/shot$i.png" "$OUT"
    echo "wrote $OUT"
    exit 0
  fi
  prev="$TMP/shot$i.png"
done
echo "make_viewer_screenshot.sh: the image never settled" >&2
exit 1
