#!/usr/bin/env bash
# install_test.sh — `cmake --install` into a temporary prefix, the prefix moved elsewhere, and the installed
# binary run from an empty working directory as a user would (README, "Install"): `render --env courtyard`,
# `--demo --headless --frames 4 -o d/`, the viewer under Xvfb (a screenshot, then it quits). Every run is
# traced (strace -f): no file under the source tree or the build folder may be opened, so the install
# works once both are gone. Then `cpack -G DEB`: the package's Depends and its files.
# $1 diffenv (unused: the installed copy runs), $2 the source tree, $3 output folder, $4 the build folder.
SRC=$(realpath "$2") BUILD=$(realpath "$4")  # before lib.sh changes the working directory
source "$(dirname "$0")/../window/lib.sh"
command -v strace >/dev/null || { fail "strace not installed (Debian: strace)"; finish; }

# The prefix, the user's home and working folder live outside the source and build trees (the trace check).
T=$(mktemp -d) || exit 1
trap 'cleanup; rm -rf "$T"' EXIT
cmake --install "$BUILD" --prefix "$T/stage" >"$OUT/install.log" 2>&1 || { fail "cmake --install: $(tail -3 "$OUT/install.log")"; finish; }
mv "$T/stage" "$T/moved"  # relocatable: nothing may remember the prefix it was installed to
P="$T/moved"
for f in bin/diffenv share/diffenv/hdri/courtyard.exr share/diffenv/hdri/LICENSE.txt share/diffenv/demo/timeline.json \
         share/diffenv/shaders/shade.frag share/diffenv/shaders/shared/kernel.glsl share/diffenv/bench/plot.py \
         share/diffenv/gltf/LICENSE.md; do
  [ -e "$P/$f" ] && pass "installed $f" || fail "not installed: $f"
done

mkdir -p "$T/home" "$T/cwd"
cd "$T/cwd" || exit 1
# A user's machine: no DIFFENV_ASSET_DIR, nothing in $HOME. XDG_DATA_DIRS stays (the Vulkan loader finds the
# driver and the validation layer through it); the checks below name the installed copy's own paths.
export HOME="$T/home" XDG_DATA_HOME="$T/home/.local/share" XDG_CONFIG_HOME="$T/home/.config"
unset DIFFENV_ASSET_DIR DIFFENV_HDRI_DIR

# traced NAME CMD...: runs CMD under strace; fails when it exits non-zero or opens a file under $SRC or $BUILD.
traced() {
  local name=$1; shift
  timeout --kill-after=5 300 strace -f -qq -e trace=open,openat,openat2,execve -o "$OUT/$name.trace" "$@" \
    >"$OUT/$name.out" 2>"$OUT/$name.err"
  local rc=$?
  [ $rc -eq 0 ] || { fail "$name: exit $rc: $(tail -3 "$OUT/$name.err")"; return 1; }
  local leaks; leaks=$(grep -E "\"($SRC|$BUILD)(/|\")" "$OUT/$name.trace" | grep -v ENOENT | head -3)
  local tried; tried=$(grep -cE "\"($SRC|$BUILD)(/|\")" "$OUT/$name.trace")
  if [ "$tried" -gt 0 ]; then fail "$name: opened $tried paths in the source or build tree: $leaks"; return 1; fi
  pass "$name: exit 0, nothing read from the source or build tree"
}

traced render "$P/bin/diffenv" render --env courtyard --size 96x64 -o x.png && [ -s x.png ] &&
  grep -qF "\"$P/share/diffenv/hdri/courtyard.exr\"" "$OUT/render.trace" && pass "render found the installed courtyard"
traced demo "$P/bin/diffenv" --demo --headless --frames 4 --size 96x64 -o d/ &&
  [ "$(ls d | grep -c '^frame_.*\.png$')" -eq 4 ] && pass "demo wrote 4 frames into the new folder d/" ||
  fail "demo frames: $(ls d 2>/dev/null | head -5)"

start_xvfb
traced viewer "$P/bin/diffenv" --no-settings --size 320x240 --frames 2 --screenshot shot.png --quit-after-screenshot &&
  [ -s shot.png ] && pass "viewer: screenshot written, exit 0"
grep -qF "\"$P/share/diffenv/shaders" "$OUT/viewer.trace" && pass "viewer watches the installed shaders for hot reload" ||
  fail "viewer did not look at the installed shaders"

# The Debian package.
if (cd "$BUILD" && cpack -G DEB -B "$OUT/pkg" >"$OUT/cpack.log" 2>&1); then
  deb=$(ls "$OUT"/pkg/*.deb 2>/dev/null | head -1)
  if [ -n "$deb" ]; then
    depends=$(dpkg-deb -f "$deb" Depends)
    for lib in libvulkan1 libglfw3 libopenimageio2.4 libdraco7 libmeshoptimizer2d mesa-vulkan-drivers; do
      case "$depends" in *"$lib"*) pass "deb depends on $lib" ;; *) fail "deb Depends lacks $lib: $depends" ;; esac
    done
    files=$(dpkg-deb -c "$deb")
    for f in ./usr/bin/diffenv ./usr/share/diffenv/hdri/courtyard.exr ./usr/share/diffenv/demo/timeline.json; do
      echo "$files" | grep -q " $f$" && pass "deb holds $f" || fail "deb lacks $f"
    done
  else
    fail "cpack wrote no .deb: $(tail -3 "$OUT/cpack.log")"
  fi
else
  fail "cpack -G DEB: $(tail -3 "$OUT/cpack.log")"
fi
finish
