#!/usr/bin/env bash
# vulkan_test.sh — Vulkan failures end with one clear line and exit 1: no driver, a device index that does
# not exist, no validation layer, and a lost device (faked with vk_shim.so: lavapipe never loses one).
# Also the positive controls for leak checking: an object that is never destroyed must fail the run.
# $1 diffenv, $2 the source tree, $3 output folder, $4 the vk_shim library.
source "$(dirname "$0")/../cli/lib.sh"
SHIM=$4
TIME_LIMIT=120
export DIFFENV_VALIDATION=1

# expect_vulkan_error NAME PATTERN CMD...: exit 1, exactly one line on stderr, matching PATTERN, no output file.
expect_vulkan_error() {
  local name=$1 pattern=$2; shift 2
  rm -f "$OUT/x.png"
  run_capture "$name" "$@"
  local lines; lines=$(grep -c '' "$OUT/$name.err")
  if [ $RC -ne 1 ]; then fail "$name: exit $RC (want 1): $(head -3 "$OUT/$name.err")"
  elif [ "$lines" -ne 1 ]; then fail "$name: $lines lines on stderr (want one): $(head -5 "$OUT/$name.err")"
  elif ! grep -qE "$pattern" "$OUT/$name.err"; then fail "$name: message does not match '$pattern': $(cat "$OUT/$name.err")"
  elif [ -e "$OUT/x.png" ]; then fail "$name: wrote an output file anyway"
  else pass "$name: $(cat "$OUT/$name.err")"; fi
}

# No driver at all: the loader finds no ICD manifest.
for cmd in render devices; do
  args=(render --size 16x16 -o "$OUT/x.png"); [ $cmd = devices ] && args=(devices)
  expect_vulkan_error "no_driver_$cmd" '^diffenv: Vulkan error: no Vulkan driver found' \
    env VK_ICD_FILENAMES=/nonexistent/icd.json VK_DRIVER_FILES=/nonexistent/icd.json "$DIFFENV" "${args[@]}"
done
# Without validation too (the chained messenger is then absent).
expect_vulkan_error no_driver_novalidation '^diffenv: Vulkan error: no Vulkan driver found' \
  env DIFFENV_VALIDATION=0 VK_ICD_FILENAMES=/nonexistent/icd.json VK_DRIVER_FILES=/nonexistent/icd.json \
  "$DIFFENV" render --size 16x16 -o "$OUT/x.png"
expect_vulkan_error device_99 '^diffenv: Vulkan error: --device 99: only [0-9]+ Vulkan device' \
  "$DIFFENV" render --device 99 --size 16x16 -o "$OUT/x.png"
expect_vulkan_error no_layer '^diffenv: Vulkan error: validation requested but VK_LAYER_KHRONOS_validation is not installed' \
  env VK_LAYER_PATH=/nonexistent/layers XDG_DATA_DIRS=/nonexistent XDG_DATA_HOME=/nonexistent \
  "$DIFFENV" render --size 16x16 -o "$OUT/x.png"

if [ ! -f "$SHIM" ]; then
  fail "no shim library at $SHIM"
  finish
fi
# Under ASan the preloaded shim comes before the runtime; it is not instrumented, so that is harmless.
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}verify_asan_link_order=0"

# Device lost at every queue submission of a render in turn (environment and scene uploads, the frames,
# the readback) until N passes the last one and the render succeeds.
sites=""
for n in $(seq 0 40); do
  run_capture "device_lost_$n" env LD_PRELOAD="$SHIM${LD_PRELOAD:+ $LD_PRELOAD}" DIFFENV_SHIM_LOSE_AFTER=$n \
    "$DIFFENV" render --size 16x16 --frames 8 -o "$OUT/lost.png"
  [ $RC -eq 0 ] && break
  err="$OUT/device_lost_$n.err"
  if [ $RC -ne 1 ] || [ "$(grep -c '' "$err")" -ne 1 ] || ! grep -q '^diffenv: Vulkan error: .*VK_ERROR_DEVICE_LOST (the Vulkan device was lost' "$err"; then
    fail "device lost at submit $n: exit $RC: $(head -3 "$err")"
  fi
  sites="$sites $(sed -n 's/.* failed at \([a-z_]*\.cpp\):.*/\1/p' "$err")"
done
[ $RC -eq 0 ] && pass "device lost at each of the $n submits of a render: exit 1, one line (at:$(echo $sites | tr ' ' '\n' | sort | uniq -c | tr -s ' \n' ' '))" ||
  fail "device lost: still failing after 40 submits"
echo "$sites" | grep -q renderer.cpp || fail "device lost: no loss during the frames (renderer.cpp)"
rm -f "$OUT/lost.png"
# The prefiltered pyramid's GPU build (real GPUs) is many compute submissions: lose the device in the middle of them.
for n in 6 20; do
  expect_vulkan_error "device_lost_pyramid_$n" '^diffenv: Vulkan error: .*VK_ERROR_DEVICE_LOST' \
    env LD_PRELOAD="$SHIM${LD_PRELOAD:+ $LD_PRELOAD}" DIFFENV_SHIM_LOSE_AFTER=$n "$DIFFENV" render --method prefiltered --pyramid build=gpu,nodes=4 --size 16x16 -o "$OUT/x.png"
done
# The shim itself forwards faithfully when told nothing.
run_capture shim_passthrough env LD_PRELOAD="$SHIM${LD_PRELOAD:+ $LD_PRELOAD}" "$DIFFENV" render --size 16x16 -o "$OUT/x.png"
[ $RC -eq 0 ] && [ -s "$OUT/x.png" ] && pass "shim passes calls through" || fail "shim passthrough: exit $RC: $(tail -2 "$OUT/shim_passthrough.err")"

# Positive controls: leaks are reported by the validation layer and fail the run (exit 1).
for skip in vkDestroySampler vkDestroyDevice; do
  run_capture "leak_$skip" env LD_PRELOAD="$SHIM${LD_PRELOAD:+ $LD_PRELOAD}" DIFFENV_SHIM_SKIP=$skip "$DIFFENV" render --size 16x16 -o "$OUT/x.png"
  # Skipping vkDestroyDevice leaves lavapipe's worker threads running into process exit, where they
  # sometimes crash (SIGSEGV, ~15% of runs, in the driver) after the leak has been reported: a crash at
  # exit counts as failing the run too, but only with the leak reported.
  ok_rc=1; [ "$skip" = vkDestroyDevice ] && [ $RC -eq 139 ] && ok_rc=139
  if [ $RC -eq $ok_rc ] && grep -q 'diffenv: validation: .*\(ObjectTracker\|has not been destroyed\|VUID-vkDestroy\)' "$OUT/leak_$skip.err"; then
    pass "a leak ($skip skipped) fails the run: $(grep -m1 -o 'VUID-[A-Za-z0-9_-]*\|UNASSIGNED-ObjectTracker-[A-Za-z]*' "$OUT/leak_$skip.err" | head -1)"
  else
    fail "leak_$skip: exit $RC, validation lines: $(grep -c validation "$OUT/leak_$skip.err"): $(tail -2 "$OUT/leak_$skip.err")"
  fi
done
finish
