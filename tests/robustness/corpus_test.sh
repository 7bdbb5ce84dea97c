#!/usr/bin/env bash
# corpus_test.sh — generates the malformed-input corpus (make_corpus.py) and runs every case through the
# CLI under a time limit and strace (run_corpus.py). $1 diffenv, $2 the source tree, $3 output folder; extra
# arguments go to run_corpus.py (e.g. --only 'uri|cycle').
set -uo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
DIFFENV=$1 ROOT=$2 OUT=$3
shift 3
rm -rf "$OUT" && mkdir -p "$OUT"
python3 "$HERE/make_corpus.py" --root "$ROOT" "$OUT/corpus" || exit 1
python3 "$HERE/run_corpus.py" --diffenv "$DIFFENV" --corpus "$OUT/corpus" --out "$OUT/results" "$@"
