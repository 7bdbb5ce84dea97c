# stability_lib.sh — helpers for tests/stability/*_test.sh: $1 diffenv, $2 the source tree, $3 output folder.
# Sources tests/cli/lib.sh (expect_ok, psnr, rmse, at_least, finish). Every number a check prints is also
# appended to $OUT/numbers.txt, which docs/numerics.md quotes.
source "$(dirname "${BASH_SOURCE[0]}")/../cli/lib.sh"
STAB_DIR=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
TIME_LIMIT=${TIME_LIMIT:-300}

note() { echo "$*" | tee -a "$OUT/numbers.txt"; }

# clean NAME FILE: no NaN, no Inf, no negative value in any channel (oiiotool --stats).
clean() {
  local name=$1 f=$2 s
  s=$(oiiotool --stats "$f" 2>&1) || { fail "$name: oiiotool cannot read $f"; return; }
  local nan inf min
  nan=$(echo "$s" | awk '/NanCount/ { for (i = 3; i <= NF; i++) t += $i; print t + 0 }')
  inf=$(echo "$s" | awk '/InfCount/ { for (i = 3; i <= NF; i++) t += $i; print t + 0 }')
  min=$(echo "$s" | awk '/Stats Min/ { m = 1e30; for (i = 3; i <= NF; i++) if ($i ~ /^-?[0-9.]/ && $i + 0 < m) m = $i + 0; print m }')
  if [ "$nan" != 0 ] || [ "$inf" != 0 ]; then fail "$name: $nan NaN, $inf Inf values"
  elif awk -v m="$min" 'BEGIN { exit !(m < 0) }'; then fail "$name: negative value $min"
  else pass "$name: finite, min $min"; fi
}

# Every oiiotool or diffenv process costs ~0.45 s of CPU before it reads a pixel (the dynamic linker binds
# OIIO's ~270 libraries): so the images gpu and cpu write are checked by clean in batches (clean_pending,
# one oiiotool for all), and within takes its numbers from one oiiotool besides diffenv compare.
PENDING=()

# clean_pending: clean on every image gpu/cpu wrote since the last call, with one `oiiotool --stats`.
clean_pending() {
  [ ${#PENDING[@]} -eq 0 ] && return
  local files=() e s
  for e in "${PENDING[@]}"; do files+=("${e#*|}"); done
  # One "nan inf min" line per image, in order (same sums as clean); a header line starts each image.
  s=$(oiiotool --stats "${files[@]}" 2>&1 | awk '
    /^[^ ]/ { if (n) print nan + 0, inf + 0, m; n++; nan = 0; inf = 0; m = 1e30; next }
    /NanCount/ { for (i = 3; i <= NF; i++) nan += $i }
    /InfCount/ { for (i = 3; i <= NF; i++) inf += $i }
    /Stats Min/ { for (i = 3; i <= NF; i++) if ($i ~ /^-?[0-9.]/ && $i + 0 < m) m = $i + 0 }
    END { if (n) print nan + 0, inf + 0, m }')
  local -a lines
  mapfile -t lines <<<"$s"
  if [ "${#lines[@]}" -ne "${#PENDING[@]}" ] || grep -qv '^[0-9]* [0-9]* -\?[0-9.eE+-]*$' <<<"$s"; then
    for e in "${PENDING[@]}"; do clean "${e%%|*}" "${e#*|}"; done  # unreadable somewhere: one by one, named
  else
    local k nan inf min
    for k in "${!PENDING[@]}"; do
      read -r nan inf min <<<"${lines[$k]}"
      e=${PENDING[$k]}
      if [ "$nan" != 0 ] || [ "$inf" != 0 ]; then fail "${e%%|*}: $nan NaN, $inf Inf values"
      elif awk -v m="$min" 'BEGIN { exit !(m < 0) }'; then fail "${e%%|*}: negative value $min"
      else pass "${e%%|*}: finite, min $min"; fi
    done
  fi
  PENDING=()
}
# finish: the pending cleans first.
eval "lib_$(declare -f finish)"
finish() { clean_pending; lib_finish; }

# gpu NAME ARGS...: diffenv render ARGS to $OUT/NAME.exr (float), exit 0, clean (in clean_pending).
gpu() {
  local name=$1; shift
  expect_ok "$name" "$DIFFENV" render "$@" --exr-float -o "$OUT/$name.exr"
  [ -f "$OUT/$name.exr" ] && PENDING+=("$name|$OUT/$name.exr")
}

# cpu NAME ARGS...: diffenv reference ARGS to $OUT/NAME.exr (float), exit 0, clean (in clean_pending).
cpu() {
  local name=$1; shift
  expect_ok "$name" "$DIFFENV" reference "$@" --exr-float -o "$OUT/$name.exr"
  [ -f "$OUT/$name.exr" ] && PENDING+=("$name|$OUT/$name.exr")
}

# mean FILE: mean of the R, G, B means.
mean() { oiiotool --stats "$1" | awk '/Stats Avg/ { print ($3 + $4 + $5) / 3 }'; }
# maxerr A B: largest per-channel absolute difference (oiiotool --diff).
maxerr() {
  local m
  m=$(oiiotool "$1" "$2" --diff 2>&1 | sed -n 's/.*Max error *= *\([0-9.eE+-]*\).*/\1/p' | head -1)
  echo "${m:-0}"
}

# relrms A B: RMS over pixels and channels of |A - B| / (|B| + mean(B)): relative where B is bright (a
# sun is judged against itself), absolute against the image's mean level where B is dark or black.
# One oiiotool: mean(B) is the mean of B's R+G+B (IMG[2], the image below the two on top when --addc runs);
# the squares are scaled by 1e12 before --printstats, which prints 6 decimals.
relrms_of() { awk '/Stats Avg/ { v = sprintf("%.2e", sqrt(($3 + $4 + $5) / 3e12)) } END { print (v == "" ? "nan" : v) }'; }
relrms() {
  oiiotool "$2" --ch R,G,B --chsum:weight=1,1,1 "$1" --ch R,G,B "$2" --ch R,G,B --sub --abs "$2" --ch R,G,B --abs \
    --addc "{IMG[2].AVGCOLOR/3}" --div --dup --mul --mulc 1e12 --printstats 2>/dev/null | relrms_of
}

# within NAME A B MIN_PSNR MAX_REL: PSNR (tone-mapped, diffenv compare) >= MIN_PSNR and relrms <= MAX_REL.
# Prints and records both, with the largest absolute pixel difference.
within() {
  local name=$1 a=$2 b=$3 minp=$4 maxrel=$5
  local line p rel
  clean_pending
  line=$("$DIFFENV" compare "$a" "$b") || { fail "$name: compare failed"; return; }
  p=$(echo "$line" | sed -n 's/.*psnr=\([^ ]*\).*/\1/p')
  # maxerr's --diff and relrms in one oiiotool (--diff leaves both images on the stack).
  local s m
  s=$(oiiotool "$a" "$b" --diff "$b" --ch R,G,B --chsum:weight=1,1,1 "$a" --ch R,G,B "$b" --ch R,G,B --sub --abs \
    "$b" --ch R,G,B --abs --addc "{IMG[2].AVGCOLOR/3}" --div --dup --mul --mulc 1e12 --printstats 2>&1)
  m=$(echo "$s" | sed -n 's/.*Max error *= *\([0-9.eE+-]*\).*/\1/p' | head -1)
  rel=$(echo "$s" | relrms_of)
  note "$name: psnr $p dB, rel.rms $rel (max |diff| ${m:-0})"
  if ! at_least "$p" "$minp"; then fail "$name: PSNR $p < $minp dB"
  elif ! awk -v a="$rel" -v b="$maxrel" 'BEGIN { exit !(a <= b) }'; then fail "$name: rel.rms $rel > $maxrel"
  else pass "$name: within $minp dB / $maxrel"; fi
}

# identical NAME A B: the two images are bitwise equal in their pixels.
identical() {
  if oiiotool "$2" "$3" --diff --fail 0 --warn 0 >/dev/null 2>&1; then pass "$1: identical"
  else fail "$1: differ: $(oiiotool "$2" "$3" --diff 2>&1 | grep -E 'Max error' | head -1)"; fi
}

# warned NAME ERRFILE PATTERN: stderr of an earlier run names the repair.
warned() {
  if grep -q -- "$3" "$2"; then pass "$1: warns '$(grep -m1 -- "$3" "$2")'"
  else fail "$1: no warning matching '$3' in $(basename "$2"): $(head -3 "$2")"; fi
}

# small_env NAME SRC WxH: a box-filtered copy of an HDRI (cheap references, no ringing negatives).
small_env() {
  oiiotool "$2" --resize:filter=box "$3" -d float -o "$OUT/$1.exr" || fail "small_env $1"
}
