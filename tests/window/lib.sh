# lib.sh — helpers for the window tests: $1 diffenv binary, $2 the source tree, $3 output folder.
# Each test starts its own Xvfb (a free display number from -displayfd) and its own viewers.
set -uo pipefail
DIFFENV=$1
ROOT=$2
ASSETS=$ROOT/assets
DATA=$ROOT/tests/data
OUT=$3
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
XSHOT=(python3 "$HERE/xshot.py")
rm -rf "$OUT" && mkdir -p "$OUT"
DIFFENV=$(realpath "$DIFFENV")
cd "$OUT" || exit 1  # screenshots (P) land in the working directory
export XDG_CONFIG_HOME="$OUT/config"  # never read or write the user's settings file
export LP_NUM_THREADS=${LP_NUM_THREADS:-2}
export DIFFENV_VALIDATION=${DIFFENV_VALIDATION:-1}  # any validation message: exit 1
FAILED=0
XVFB_PID=""
VIEWER_PID=""
WID=""

fail() { echo "FAIL: $*" >&2; FAILED=1; }
pass() { echo "ok: $*"; }
finish() { [ $FAILED -eq 0 ] && echo "all passed" || echo "some checks FAILED"; exit $FAILED; }

cleanup() {
  if [ -n "$VIEWER_PID" ] && kill -0 "$VIEWER_PID" 2>/dev/null; then kill "$VIEWER_PID" 2>/dev/null; wait "$VIEWER_PID" 2>/dev/null; fi
  if [ -n "$XVFB_PID" ]; then kill "$XVFB_PID" 2>/dev/null; wait "$XVFB_PID" 2>/dev/null; fi
}
trap cleanup EXIT

# start_xvfb: a 1280x800x24 screen on a display number the server picks itself; -noreset, because a server
# that resets when its last client leaves refuses the next viewer for a moment (a flaky "no display").
# Exit 77 (CTest: skipped) without Xvfb, xdotool or python3.
start_xvfb() {
  for tool in Xvfb xdotool python3; do
    command -v $tool >/dev/null || { echo "SKIP: $tool not installed (Debian: xvfb xdotool python3)"; exit 77; }
  done
  Xvfb -displayfd 3 -screen 0 1280x800x24 -nolisten tcp -noreset 3>"$OUT/display" 2>"$OUT/xvfb.log" &
  XVFB_PID=$!
  for _ in $(seq 1 100); do [ -s "$OUT/display" ] && break; sleep 0.1; done
  [ -s "$OUT/display" ] || { echo "FAIL: Xvfb did not start: $(tail -3 "$OUT/xvfb.log")" >&2; exit 1; }
  export DISPLAY=":$(head -1 "$OUT/display")"
}

# start_viewer NAME ARGS...: runs the viewer in the background (stdout/stderr to $OUT/NAME.{out,err}),
# waits for its window (sets WID) and for a first non-black frame. Returns 1 if either never comes.
start_viewer() {
  local name=$1; shift
  # Hot reload only where a test asks for it (--shader-dir): nobody's edit of shaders/ during a run
  # should change what a test sees.
  local reload=(--no-hot-reload)
  case " $* " in *" --shader-dir "*) reload=() ;; esac
  "$DIFFENV" "$@" "${reload[@]}" >"$OUT/$name.out" 2>"$OUT/$name.err" &
  VIEWER_PID=$!
  WID=""
  for _ in $(seq 1 300); do
    WID=$(xdotool search --onlyvisible --pid "$VIEWER_PID" 2>/dev/null | head -1)
    [ -n "$WID" ] && break
    kill -0 "$VIEWER_PID" 2>/dev/null || break
    sleep 0.1
  done
  [ -n "$WID" ] || { fail "$name: no window: $(tail -3 "$OUT/$name.err")"; return 1; }
  for _ in $(seq 1 150); do
    if "${XSHOT[@]}" capture "$WID" "$OUT/$name-first.png" >/dev/null 2>&1; then
      local mean; mean=$("${XSHOT[@]}" stats "$OUT/$name-first.png" | sed 's/mean=\([^ ]*\).*/\1/')
      awk -v m="$mean" 'BEGIN { exit !(m > 5) }' && return 0
    fi
    kill -0 "$VIEWER_PID" 2>/dev/null || break
    sleep 0.2
  done
  fail "$name: no non-black frame: $(tail -3 "$OUT/$name.err")"
  return 1
}

alive() { kill -0 "$VIEWER_PID" 2>/dev/null; }

# wait_exit SECONDS: waits for the viewer to exit; sets RC (124 and kills it if it does not).
wait_exit() {
  local limit=$1
  for _ in $(seq 1 $((limit * 10))); do alive || break; sleep 0.1; done
  if alive; then kill "$VIEWER_PID"; wait "$VIEWER_PID" 2>/dev/null; RC=124; else wait "$VIEWER_PID"; RC=$?; fi
  VIEWER_PID=""
}

# quit_viewer NAME: Esc with the pointer over the window, then expect exit code 0 and no validation message.
quit_viewer() {
  local name=$1
  xdotool mousemove --window "$WID" 5 5 2>/dev/null
  xdotool key --window "$WID" Escape 2>/dev/null || xdotool key Escape
  wait_exit 30
  if [ $RC -ne 0 ]; then fail "$name: exit $RC after Esc: $(grep -m3 -E 'validation|error' "$OUT/$name.err")"
  elif grep -q "validation" "$OUT/$name.err"; then fail "$name: validation messages: $(grep -m2 validation "$OUT/$name.err")"
  else pass "$name: Esc exits 0, no validation message"; fi
}

# shot NAME: the viewer window's pixels now, as $OUT/NAME.png.
shot() { "${XSHOT[@]}" capture "$WID" "$OUT/$1.png" >/dev/null; }
# settle SECONDS NAME: waits, then captures; with --frames the image stops changing once accumulated.
settle() { sleep "$1"; shot "$2"; }
# value KEY OUTPUT-OF-XSHOT: the number after KEY=.
value() { sed -n "s/.*$1=\([^ ]*\).*/\1/p"; }
diff_of() { "${XSHOT[@]}" diff "$@" | sed -n "s/.*meandiff=\([^ ]*\).*/\1/p"; }
mean_of() { "${XSHOT[@]}" stats "$@" | value mean; }
count_of() { "${XSHOT[@]}" count "$@" | value count; }
gt() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a + 0 > b + 0) }'; }
# wait_for_line FILE PATTERN SECONDS: until grep finds PATTERN in FILE.
wait_for_line() {
  for _ in $(seq 1 $(($3 * 10))); do grep -q "$2" "$1" && return 0; sleep 0.1; done
  return 1
}
# stable NAME: captures until the image has stopped changing (accumulation finished): unchanged for 1.5 s and
# for twice the longest time seen between two changes, so that slow frames on a loaded machine (each
# presented when it is complete) are not taken for the end.
stable() {
  local name=$1 last now gap longest=0
  shot "$name"
  last=$(date +%s.%N)
  for _ in $(seq 1 240); do
    sleep 0.25
    shot "$name-next"
    now=$(date +%s.%N)
    if [ "$(diff_of "$OUT/$name.png" "$OUT/$name-next.png")" = "0.000" ]; then
      awk -v n="$now" -v l="$last" -v g="$longest" 'BEGIN { exit !(n - l >= 1.5 && n - l >= 2 * g) }' && return 0
    else
      gap=$(awk -v n="$now" -v l="$last" 'BEGIN { print n - l }')
      longest=$(awk -v a="$gap" -v b="$longest" 'BEGIN { print (a > b ? a : b) }')
      last=$now
      mv "$OUT/$name-next.png" "$OUT/$name.png"
    fi
  done
  fail "$name: the image never settled"
  return 1
}
