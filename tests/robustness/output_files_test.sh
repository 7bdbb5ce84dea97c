#!/usr/bin/env bash
# output_files_test.sh — outputs are written atomically (a temporary file in the same folder, then rename)
# and never replace a file nobody asked to replace:
#   render/reference -o PATH   an explicit request for PATH: an existing file there is replaced, atomically
#                              (a reader sees the old or the new file, never a partial one; the old inode is
#                              left intact, so a hard link keeps the old content); a symlink at PATH is
#                              replaced, its target never written; nothing is written when the run fails.
#   viewer --screenshot PATH   the same rule (an explicit path).
#   viewer P / Shift+P         fresh names only (O_EXCL reservation; unit test Screenshot.*).
#   bench -o DIR               refuses when DIR/results.csv exists, unless --force.
source "$(dirname "$0")/../cli/lib.sh"
TIME_LIMIT=120
export DIFFENV_VALIDATION=1
R=(--size 24x16 --samples 1)

inode() { stat -c %i "$1"; }
no_temps() {  # no leftover temporary files (".NAME.tmpPID-N.ext") in a folder
  local left; left=$(find "$1" -maxdepth 1 -name '.*.tmp*' | head -3)
  [ -z "$left" ] && pass "$2: no temporary files left" || fail "$2: temporary files left: $left"
}

# 1. A second render to the same path replaces it by rename: new inode, the old one (hard link) intact.
expect_ok first "$DIFFENV" render "${R[@]}" --roughness 0.2 -o "$OUT/shot.png"
ln "$OUT/shot.png" "$OUT/keep.png"
old=$(inode "$OUT/shot.png"); sum=$(md5sum <"$OUT/keep.png")
expect_ok second "$DIFFENV" render "${R[@]}" --roughness 0.9 -o "$OUT/shot.png"
[ "$(inode "$OUT/shot.png")" != "$old" ] && pass "replaced by a new file (rename), not rewritten in place" ||
  fail "the output was rewritten in place (same inode)"
[ "$(md5sum <"$OUT/keep.png")" = "$sum" ] && pass "a hard link to the old output keeps the old content" ||
  fail "the old file's content changed"
cmp -s "$OUT/shot.png" "$OUT/keep.png" && fail "the new render is identical to the old one (test is void)"
no_temps "$OUT" "render"

# 2. The protocol itself, as system calls: create a temporary in the output folder, then rename onto PATH.
if command -v strace >/dev/null; then
  (cd "$OUT" && strace -f -qq -e trace=openat,rename,renameat,renameat2,link,unlink -o "$OUT/write.strace" \
     "$DIFFENV" render "${R[@]}" -o "$OUT/traced.exr" >"$OUT/traced.out" 2>"$OUT/traced.err")
  tmp=$(grep -o 'openat([^"]*"[^"]*\.traced\.tmp[0-9-]*\.exr", O_WRONLY|O_CREAT' "$OUT/write.strace" | head -1)
  ren=$(grep -E 'rename(at2?)?\(.*\.traced\.tmp[0-9-]*\.exr".*traced\.exr"' "$OUT/write.strace" | head -1)
  direct=$(grep -E "openat\\([^\"]*\"$OUT/traced\\.exr\", [^)]*O_(WRONLY|RDWR)" "$OUT/write.strace" | head -1)
  [ -n "$tmp" ] && [ -n "$ren" ] && [ -z "$direct" ] && pass "written as a temporary, then renamed (strace)" ||
    fail "write protocol: temp='$tmp' rename='$ren' direct-open='$direct'"
else
  fail "strace is not installed (Debian: strace); the write protocol is not checked"
fi

# 3. -o names an existing file of another kind: asked, so it is replaced (documented), atomically.
printf 'not an image, but the user named it\n' >"$OUT/notes.png"
expect_ok replace_other "$DIFFENV" render "${R[@]}" -o "$OUT/notes.png"
head -c 8 "$OUT/notes.png" | od -An -tx1 | tr -d ' \n' | grep -q '^89504e470d0a1a0a' && pass "an explicit -o replaces any file there" ||
  fail "-o did not replace the file it names"

# 4. A run that fails writes nothing and leaves the existing file alone.
cp "$OUT/keep.png" "$OUT/stay.png"; sum=$(md5sum <"$OUT/stay.png")
expect_input_error failed_run "$DIFFENV" render "$DATA/bad/gltf/node-cycle.gltf" "${R[@]}" -o "$OUT/stay.png"
[ "$(md5sum <"$OUT/stay.png")" = "$sum" ] && pass "a refused input leaves the existing output untouched" ||
  fail "a refused input changed the existing output"
expect_input_error failed_ref "$DIFFENV" reference "$DATA/bad/gltf/node-cycle.gltf" --size 8x8 -o "$OUT/stay.png"
[ "$(md5sum <"$OUT/stay.png")" = "$sum" ] && pass "reference: a refused input leaves the output untouched" ||
  fail "reference: a refused input changed the output"

# 5. A symlink at the output path is replaced itself; its target is never written.
printf 'target\n' >"$OUT/target.txt"
ln -sf target.txt "$OUT/link.png"
expect_ok symlink "$DIFFENV" render "${R[@]}" -o "$OUT/link.png"
[ "$(cat "$OUT/target.txt")" = target ] && [ ! -L "$OUT/link.png" ] && pass "symlink replaced, its target untouched" ||
  fail "symlink output: target $(head -c 20 "$OUT/target.txt" | od -c | head -1), link still a link: $([ -L "$OUT/link.png" ] && echo yes)"

# 6. Bad destinations: a folder, a missing folder, an unknown extension; nothing written.
mkdir -p "$OUT/adir.png"
expect_input_error dest_folder "$DIFFENV" render "${R[@]}" -o "$OUT/adir.png"
expect_input_error dest_missing "$DIFFENV" render "${R[@]}" -o "$OUT/missing/x.png"
expect_input_error dest_ext "$DIFFENV" render "${R[@]}" -o "$OUT/x.tiff"
if [ "$(id -u)" -ne 0 ]; then
  mkdir -p "$OUT/ro" && chmod 555 "$OUT/ro"
  expect_input_error dest_readonly "$DIFFENV" render "${R[@]}" -o "$OUT/ro/x.png"
  chmod 755 "$OUT/ro"
fi
no_temps "$OUT" "failed runs"

# 7. bench: an existing results.csv is never replaced without --force (checked before any work).
mkdir -p "$OUT/bench"
printf 'precious,results\n' >"$OUT/bench/results.csv"
expect_input_error bench_existing "$DIFFENV" bench --quick -o "$OUT/bench"
grep -q 'use --force' "$OUT/bench_existing.err" || fail "bench: the message does not mention --force"
[ "$(cat "$OUT/bench/results.csv")" = "precious,results" ] && pass "bench leaves an existing results.csv alone" ||
  fail "bench replaced results.csv without --force"

# 8. The viewer's --screenshot PATH: same rule as -o (needs Xvfb; skipped without it).
if command -v Xvfb >/dev/null; then
  Xvfb -displayfd 3 -screen 0 640x480x24 -nolisten tcp -noreset 3>"$OUT/display" 2>"$OUT/xvfb.log" &
  XVFB=$!
  for _ in $(seq 1 100); do [ -s "$OUT/display" ] && break; sleep 0.1; done
  cp "$OUT/keep.png" "$OUT/viewer.png"; ln "$OUT/viewer.png" "$OUT/viewer-keep.png"; old=$(inode "$OUT/viewer.png")
  run_capture viewer env DISPLAY=":$(head -1 "$OUT/display")" XDG_CONFIG_HOME="$OUT/config" \
    "$DIFFENV" --no-settings --no-hot-reload --size 160x120 --frames 2 --screenshot "$OUT/viewer.png" --quit-after-screenshot
  kill $XVFB 2>/dev/null; wait $XVFB 2>/dev/null
  if [ $RC -eq 0 ] && [ "$(inode "$OUT/viewer.png")" != "$old" ] && cmp -s "$OUT/viewer-keep.png" "$OUT/keep.png"; then
    pass "viewer --screenshot replaces by rename, old inode intact"
  else
    fail "viewer --screenshot: exit $RC: $(tail -2 "$OUT/viewer.err")"
  fi
  no_temps "$OUT" "viewer"
fi
finish
