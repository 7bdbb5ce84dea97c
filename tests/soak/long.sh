#!/usr/bin/env bash
# long.sh MINUTES [OUT] — a long soak of the viewer, outside CI: for MINUTES it cycles through an orbit, a
# roughness slider drag, an environment and a model opened by path (two of each, alternately: .hdr / .exr,
# .glb / .gltf with a texture) and a screenshot (P), as a user would (xdotool under its own Xvfb), and
# records over time the viewer's resident memory and what the renderer holds in device memory: the live
# vkAllocateMemory allocations (count, bytes) seen by tests/soak/vk_memory_shim.c (preloaded), and
# VK_EXT_memory_budget's usage where the device has it (lavapipe 22.3 does not; its device memory is host
# memory, inside the RSS too). Writes OUT/memory.tsv (one row per 10 s), OUT/summary.txt, and prints both
# summaries: start (after a 3-minute warm-up, or a tenth of the run if shorter), end, peak, growth.
# Exits 0 when every step landed, the viewer exited 0 after Esc with no validation message (leaked Vulkan
# objects are reported at exit) and both memories are flat: growth within SOAK_RSS_BOUND_MB (default 32) and
# SOAK_DEVICE_BOUND_MB (default 8). Loads the machine (lavapipe on LP_NUM_THREADS cores, default 2).
# DIFFENV=path/to/diffenv (default build/diffenv); OUT defaults to build/soak-long; SOAK_SIZE is the window
# (default 640x480: small, so the soak leaves the machine's cores to others).
set -uo pipefail
MINUTES=${1:?usage: tests/soak/long.sh MINUTES [OUT]}
ROOT_=$(cd "$(dirname "$0")/../.." && pwd)
set -- "${DIFFENV:-$ROOT_/build/diffenv}" "$ROOT_" "${2:-$ROOT_/build/soak-long}"
source "$ROOT_/tests/window/lib.sh"   # $OUT is made afresh; the working directory is $OUT
source "$ROOT_/tests/soak/rss.sh"
cc -shared -fPIC -O2 -o "$OUT/vk_memory_shim.so" "$ROOT/tests/soak/vk_memory_shim.c" -ldl -lpthread ||
  { echo "FAIL: could not build the memory shim" >&2; exit 1; }
start_xvfb
RSS_BOUND=${SOAK_RSS_BOUND_MB:-32}
DEV_BOUND=${SOAK_DEVICE_BOUND_MB:-8}
SIZE=${SOAK_SIZE:-640x480} W=${SIZE%x*} H=${SIZE#*x}
[ "$W" -ge 560 ] && [ "$H" -ge 400 ] || { echo "FAIL: SOAK_SIZE $SIZE: at least 560x400 (the panel and a free area)" >&2; exit 2; }
OX=$((W * 3 / 4 - 50)) OY=$((H / 2))       # the orbit drag and the screenshot key: right of the panel
# The panel's path fields are at y 85 and 125 and the roughness slider (x 18 .. 170) at 210 when its "files"
# header is at y 35 (window/files_test.sh); PANEL_DY is how far the header sits below that now.
PANEL_DY=0
ENVS=("$DATA/hdri/courtyard.hdr" "$ASSETS/hdri/studio.exr")
MODELS=("$ASSETS/gltf/Box/glTF-Binary/Box.glb" "$ASSETS/gltf/Cube/glTF/Cube.gltf")
for f in "${ENVS[@]}" "${MODELS[@]}"; do [ -f "$f" ] || { fail "$f missing"; finish; }; done

# ImGui 1.86's GLFW backend loses a key (or a click) pressed and released between two frames
# (window/smoke_test.sh): the editing keys and clicks are held across frames, SOAK_HOLD seconds (default 2:
# on a loaded 2-core machine a frame of the viewer took over a second; a held key may repeat, harmless here).
HOLD=${SOAK_HOLD:-2}
hold() { xdotool keydown "$1" sleep "$HOLD" keyup "$1"; }
open_path() {  # FIELD_X FIELD_Y PATH
  xdotool mousemove --window "$WID" "$1" "$2" sleep 0.3 mousedown 1 sleep "$HOLD" mouseup 1 sleep "$HOLD"
  xdotool keydown ctrl keydown a sleep "$HOLD" keyup a keyup ctrl
  hold BackSpace
  xdotool type --delay 8 "$3"
  hold Return
  xdotool mousemove --window "$WID" $((W - 20)) $((H - 20))
}
header_row() {  # PNG: the first row (20..300) of the panel's "files" header bar at x = 200, or -1 (no panel)
  python3 - "$1" "$HERE" <<'PY'
import sys
sys.path.insert(0, sys.argv[2])
import xshot
w, h, rgb = xshot.read_png(sys.argv[1])
for y in range(20, min(300, h)):
    i = (y * w + 200) * 3
    if all(abs(rgb[i + k] - c) <= 6 for k, c in enumerate((39, 65, 96))):  # the header bar (ImGui dark)
        print(y)
        break
else:
    print(-1)
PY
}
# A path typed while its field had no focus reaches the viewer's keys (H hides the panel): bring it back.
ensure_panel() {
  for _ in 1 2 3; do
    local row
    shot check && row=$(header_row "$OUT/check.png") && [ "$row" -ge 0 ] && { PANEL_DY=$((row - 35)); return 0; }
    PANEL_RESTORED=$((PANEL_RESTORED + 1))
    xdotool mousemove --window "$WID" "$OX" "$OY" keydown h sleep 0.4 keyup h sleep "$HOLD"
  done
  return 1
}
title() { xdotool getwindowname "$WID" 2>/dev/null; }
open() {  # model|env PATH: up to 3 tries (a key dropped under load gives a refused typo), 60 s each
  local want; want=$(basename "$2")
  for _ in 1 2 3; do
    ensure_panel  # the fields' rows follow the panel's header (the "saved FILE" line above it moves it)
    if [ "$1" = model ]; then open_path 150 $((85 + PANEL_DY)) "$2"; else open_path 150 $((125 + PANEL_DY)) "$2"; fi
    local until=$(($(date +%s) + 60))  # by the clock: under load one title look-up takes about a second
    while [ "$(date +%s)" -lt "$until" ]; do case "$(title)" in *"$want"*) return 0 ;; esac; sleep 0.2; done
    RETRIES=$((RETRIES + 1))
  done
  return 1
}
screenshot() {  # P, then wait for the file (60 s); removed again (the disk stays flat too; names never repeat)
  rm -f "$OUT"/diffenv-*
  xdotool mousemove --window "$WID" "$OX" "$OY" keydown p sleep 0.4 keyup p  # not held long: it repeats
  local until=$(($(date +%s) + 60))
  while [ "$(date +%s)" -lt "$until" ]; do ls "$OUT"/diffenv-*.json >/dev/null 2>&1 && break; sleep 0.2; done
  ls "$OUT"/diffenv-*.json >/dev/null 2>&1 || return 1
  SHOTS=$((SHOTS + 1))
  sleep 0.5
  rm -f "$OUT"/diffenv-*
}
drag() {  # X0 Y0 X1 Y1: a left drag in 8 steps
  xdotool mousemove --window "$WID" "$1" "$2" sleep 0.2 mousedown 1
  for k in 1 2 3 4 5 6 7 8; do
    xdotool mousemove --window "$WID" $(($1 + ($3 - $1) * k / 8)) $(($2 + ($4 - $2) * k / 8)) sleep 0.05
  done
  xdotool mouseup 1
}

export MALLOC_MMAP_THRESHOLD_=131072  # as soak_window.sh: large buffers go back on free, RSS tracks live memory
RETRIES=0 CYCLES=0 SHOTS=0 LOADS=0 PANEL_RESTORED=0 bad=0
# The shim for the viewer alone: through a wrapper that execs it (same PID), since an assignment before a
# shell function would reach every command the function starts (xdotool, the screenshot script).
REAL_DIFFENV=$DIFFENV DIFFENV=$OUT/shimmed-diffenv  # not diffenv-*: screenshot() removes those
printf '#!/bin/sh\nDIFFENV_MEMLOG="%s" LD_PRELOAD="%s" exec "%s" "$@"\n' "$OUT/device.log" "$OUT/vk_memory_shim.so" \
  "$REAL_DIFFENV" >"$DIFFENV" && chmod +x "$DIFFENV"
if start_viewer long --settings "$OUT/settings.json" --size "$SIZE" --frames 16 --roughness 0.25 sphere; then
  sample_rss "$VIEWER_PID" "$OUT/rss.txt" 2 &
  SAMPLER=$!
  screenshot  # the panel's "saved FILE" line appears above its header, for good
  ensure_panel || { fail "no panel"; bad=1; }
  echo "the panel's header is $PANEL_DY px lower after the first screenshot"
  end=$(( $(date +%s) + MINUTES * 60 ))
  while [ "$(date +%s)" -lt "$end" ] && alive; do
    i=$((CYCLES % 2))
    drag "$OX" "$OY" $((OX + 100)) $((OY + 40))            # orbit
    ensure_panel; y=$((210 + PANEL_DY)); drag 60 $y 150 $y; drag 150 $y 40 $y  # roughness up and back
    open env "${ENVS[$i]}" && LOADS=$((LOADS + 1)) || { fail "cycle $CYCLES: ${ENVS[$i]} not opened"; bad=1; }
    open model "${MODELS[$i]}" && LOADS=$((LOADS + 1)) || { fail "cycle $CYCLES: ${MODELS[$i]} not opened"; bad=1; }
    sleep 2
    screenshot || { fail "cycle $CYCLES: no screenshot"; bad=1; }
    sleep 3
    CYCLES=$((CYCLES + 1))
  done
  alive || { fail "the viewer died after $CYCLES cycles: $(tail -3 "$OUT/long.err")"; bad=1; }
  # The figures stop here: what follows is the shutdown.
  rss_rows=$(wc -l <"$OUT/rss.txt") dev_rows=$(wc -l <"$OUT/device.log")
  rss_end=$(awk '/^VmRSS:/ {printf "%.1f", $2 / 1024}' "/proc/$VIEWER_PID/status" 2>/dev/null)
  quit_viewer long
  kill "$SAMPLER" 2>/dev/null; wait "$SAMPLER" 2>/dev/null
fi

# One row per 10 s: time, RSS, live device allocations and bytes, budget usage; then the summary.
python3 - "$OUT/rss.txt" "$OUT/device.log" "$OUT/memory.tsv" "$MINUTES" "$RSS_BOUND" "$DEV_BOUND" "${rss_rows:-0}" \
  "${dev_rows:-0}" >"$OUT/summary.txt" <<'PY'
import statistics, sys
rss = [tuple(map(float, l.split())) for l in open(sys.argv[1]).readlines()[:int(sys.argv[7])] if len(l.split()) == 2]
dev = [tuple(map(float, l.split())) for l in open(sys.argv[2]).readlines()[:int(sys.argv[8])] if len(l.split()) == 5]
minutes, rss_bound, dev_bound = float(sys.argv[4]), float(sys.argv[5]), float(sys.argv[6])
def at(rows, ms, col):
    best = min(rows, key=lambda r: abs(r[0] - ms)) if rows else None
    return best[col] if best else float("nan")
end = max(rss[-1][0] if rss else 0, dev[-1][0] if dev else 0)
with open(sys.argv[3], "w") as f:
    f.write("t_s\trss_mb\tdevice_allocations\tdevice_mb\tbudget_used_mb\n")
    for ms in range(0, int(end) + 1, 10000):
        b = at(dev, ms, 4)
        f.write("%d\t%.1f\t%d\t%.1f\t%s\n" % (ms // 1000, at(rss, ms, 1) / 1024, at(dev, ms, 1), at(dev, ms, 2) / 2**20,
                                             "n/a" if b < 0 else "%.1f" % (b / 2**20)))
warm = min(180000.0, 0.1 * end)
def flat(rows, col, scale):
    v = [r[col] / scale for r in rows if r[0] >= warm]
    if len(v) < 10: return None
    k = max(1, len(v) // 10)
    return statistics.median(v[:k]), statistics.median(v[-k:]), max(r[col] / scale for r in rows)
ok = True
for name, rows, col, scale, bound in (("RSS", rss, 1, 1024.0, rss_bound), ("device memory (live vkAllocateMemory)", dev, 2, 2.0**20, dev_bound)):
    f = flat(rows, col, scale)
    if f is None:
        print("%s: too few samples" % name); ok = False; continue
    start, last, peak = f
    grew = last - start
    print("%s: %.1f MB after warm-up, %.1f MB at the end, peak %.1f MB, growth %+.1f MB (bound %g MB)" % (name, start, last, peak, grew, bound))
    ok = ok and grew <= bound
if dev:
    print("device allocations: %d live at the end of the run, %d made in all" % (dev[-1][1], dev[-1][3]))
    budget = [r[4] for r in dev if r[4] >= 0]
    print("VK_EXT_memory_budget: " + ("heap usage %.1f .. %.1f MB" % (min(budget) / 2**20, max(budget) / 2**20) if budget else "not on this device"))
print("run: %.1f minutes of cycles (the viewer's clock)" % (end / 60000.0))
sys.exit(0 if ok else 3)
PY
flat_rc=$?
{ echo "cycles: $CYCLES, files opened: $LOADS, screenshots: $SHOTS, retyped paths: $RETRIES, panel shown again: $PANEL_RESTORED"; } >>"$OUT/summary.txt"
cat "$OUT/summary.txt"
[ $flat_rc -eq 0 ] && pass "memory flat" || fail "memory grew (or too few samples): see $OUT/memory.tsv"
[ $bad -eq 0 ] || fail "some steps failed"
finish
