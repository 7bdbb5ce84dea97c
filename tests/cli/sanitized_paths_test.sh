#!/usr/bin/env bash
# sanitized_paths_test.sh — the command-line paths the sanitizer stages run end to end (tests/run: asan, tsan),
# small: `reference` on all cores and on more threads than cores (parallelFor), `render` with the prefiltered
# estimator's pyramid built on the CPU by every core and on the GPU, a textured model, the headless demo
# (environments loaded in the background while frames render), one bench scene, and `compare` with coverage.
# (A textured model's prefiltered level plan takes minutes even in Release: the unit tests cover it.) Each must exit 0 without a sanitizer report on stderr (a report
# also makes the process exit non-zero: ASan/UBSan 1, TSan 66).
source "$(dirname "$0")/lib.sh"
TIME_LIMIT=${TIME_LIMIT:-600}
MODEL="$ASSETS/gltf/Cube/glTF/Cube.gltf"  # a metallicRoughness texture
ENV="$DATA/hdri/courtyard.hdr"

clean() {  # NAME CMD...: exit 0 and no sanitizer report
  local name=$1; shift
  run_capture "$name" "$@"
  local r
  r=$(grep -E -m3 "ERROR: (Address|Leak)Sanitizer|runtime error:|WARNING: ThreadSanitizer|SUMMARY: .*Sanitizer" \
    "$OUT/$name.err" "$OUT/$name.out")
  if [ $RC -ne 0 ]; then fail "$name: exit $RC: ${r:-$(tail -3 "$OUT/$name.err")}"
  elif [ -n "$r" ]; then fail "$name: sanitizer report: $r"
  else pass "$name"; fi
}

clean reference_all_cores "$DIFFENV" reference --size 48x36 --roughness 0.3 --threads 0 --env "$ENV" -o "$OUT/ref.exr"
clean reference_more_threads "$DIFFENV" reference "$MODEL" --size 40x30 --threads 5 --density 1 --no-background \
  --env "$ENV" -o "$OUT/cube.exr"
clean render_pyramid_cpu "$DIFFENV" render --size 64x48 --method prefiltered --pyramid build=cpu --env "$ENV" \
  --frames 2 -o "$OUT/pre-cpu.exr"
clean render_pyramid_gpu "$DIFFENV" render --size 64x48 --method prefiltered --pyramid build=gpu --env "$ENV" \
  -o "$OUT/pre-gpu.exr"
clean render_cube "$DIFFENV" render "$MODEL" --size 40x30 --no-background --env "$ENV" -o "$OUT/cube-gpu.exr"
clean compare_coverage "$DIFFENV" compare "$OUT/cube-gpu.exr" "$OUT/cube.exr"
grep -q "coverage_differs=" "$OUT/compare_coverage.out" && fail "coverage differs: $(cat "$OUT/compare_coverage.out")" ||
  pass "compare: $(cat "$OUT/compare_coverage.out")"
# 9 frames 10 s apart: every estimator and the environments going by (loaded in the background).
clean demo_headless "$DIFFENV" --demo --headless --frames 9 --fps 0.1 --size 96x54 -o "$OUT/demo"
clean bench_one_scene "$DIFFENV" bench --quick --scenes fig6 --methods stratified,prefiltered --spp 1 \
  --ref-size 64x36 -o "$OUT/bench"
finish
