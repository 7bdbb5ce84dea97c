# lib.sh — helpers for the command-line tests: $1 diffenv binary, $2 the source tree, $3 output folder.
set -uo pipefail
DIFFENV=$1
ROOT=$2
ASSETS=$ROOT/assets      # what ships: models, HDRIs, the demo timeline
DATA=$ROOT/tests/data    # test-only inputs: bad and hard files, small .hdr copies
OUT=$3
rm -rf "$OUT" && mkdir -p "$OUT"
FAILED=0

fail() { echo "FAIL: $*" >&2; FAILED=1; }
pass() { echo "ok: $*"; }
finish() { [ $FAILED -eq 0 ] && echo "all passed" || echo "some checks FAILED"; exit $FAILED; }

# run_capture NAME CMD...: runs with a time limit, stdout/stderr to $OUT/NAME.{out,err}, sets RC.
run_capture() {
  local name=$1; shift
  timeout --kill-after=5 "${TIME_LIMIT:-300}" "$@" >"$OUT/$name.out" 2>"$OUT/$name.err"
  RC=$?
}

# expect_ok NAME CMD...: exit 0.
expect_ok() {
  local name=$1; shift
  run_capture "$name" "$@"
  if [ $RC -eq 0 ]; then pass "$name"; else fail "$name: exit $RC: $(tail -3 "$OUT/$name.err")"; fi
}

# expect_input_error NAME CMD...: exit 2 and exactly one line on stderr that starts with "diffenv: error:".
expect_input_error() {
  local name=$1; shift
  run_capture "$name" "$@"
  local lines; lines=$(grep -c '' "$OUT/$name.err")
  if [ $RC -ne 2 ]; then fail "$name: exit $RC (want 2): $(head -3 "$OUT/$name.err")"
  elif [ "$lines" -ne 1 ]; then fail "$name: $lines lines on stderr (want one): $(head -5 "$OUT/$name.err")"
  elif ! grep -q '^diffenv: error: ' "$OUT/$name.err"; then fail "$name: message does not start with 'diffenv: error:'"
  else pass "$name: $(cat "$OUT/$name.err")"; fi
}

# psnr A B / rmse A B: prints the number diffenv compare reports, or nothing when compare fails (its
# message then goes to stderr). A missing number is no number: at_least and below are false for it.
psnr() { "$DIFFENV" compare "$1" "$2" | sed -n 's/.*psnr=\([^ ]*\).*/\1/p'; }
rmse() { "$DIFFENV" compare "$1" "$2" | sed -n 's/.*rmse=\([^ ]*\).*/\1/p'; }

# is_number X: a decimal number (sign, exponent allowed) or "inf"; not empty, not nan.
is_number() { [[ $1 =~ ^-?[0-9]+(\.[0-9]*)?([eE][-+]?[0-9]+)?$ || $1 == inf ]]; }
# at_least X Y: X >= Y (floats; "inf" counts as large). below X Y: X < Y. Both false unless X and Y are numbers.
at_least() { is_number "$1" && is_number "$2" && awk -v a="$1" -v b="$2" 'BEGIN { if (a == "inf") exit 0; if (b == "inf") exit 1; exit !(a + 0 >= b + 0) }'; }
below() { is_number "$1" && is_number "$2" && ! at_least "$1" "$2"; }
