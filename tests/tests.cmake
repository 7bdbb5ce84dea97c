# tests.cmake — command-line integration tests (CTest), included from the top-level CMakeLists.txt.
# Every test runs with the Khronos validation layer: any validation message fails the run.
set(DIFFENV_TEST_OUT ${CMAKE_BINARY_DIR}/test-out)

# diffenv_cli_test(NAME SCRIPT LABELS [SERIAL]): runs tests/cli/SCRIPT with the binary, the source tree and
# an output folder of its own.
function(diffenv_cli_test name script labels)
  add_test(NAME ${name}
           COMMAND bash ${CMAKE_SOURCE_DIR}/tests/cli/${script} $<TARGET_FILE:diffenv> ${CMAKE_SOURCE_DIR}
                   ${DIFFENV_TEST_OUT}/${name})
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" ENVIRONMENT "DIFFENV_VALIDATION=1;LP_NUM_THREADS=2"
                                          TIMEOUT 900)
  if(ARGN)
    set_tests_properties(${name} PROPERTIES RUN_SERIAL TRUE)
  endif()
endfunction()

diffenv_cli_test(cli_usage usage_test.sh "cli")
diffenv_cli_test(cli_render render_test.sh "cli;gpu")
diffenv_cli_test(cli_compare compare_test.sh "cli;gpu")
# Look-dev: the background blurred by the kernel (--background-roughness).
diffenv_cli_test(cli_background background_test.sh "cli;gpu;accuracy")
# Look-dev: the debug views (--view) and captures larger than the window (--scale).
diffenv_cli_test(cli_views views_test.sh "cli;gpu")
diffenv_cli_test(cli_scale scale_test.sh "cli;gpu")
diffenv_cli_test(gpu_vs_reference gpu_vs_reference_test.sh "gpu;accuracy")
# The reference covers exactly the pixels the rasteriser covers (alpha masks of render and reference).
diffenv_cli_test(coverage coverage_test.sh "gpu;accuracy")
diffenv_cli_test(real_assets real_assets_test.sh "gpu;assets")
diffenv_cli_test(bad_inputs bad_inputs_test.sh "robustness")
diffenv_cli_test(cli_normal_maps normal_maps_test.sh "cli;gpu")
diffenv_cli_test(cli_gltf_extensions gltf_extensions_test.sh "cli;gpu;assets")
diffenv_cli_test(cli_cameras cameras_test.sh "cli;gpu")

# The glTF test assets of tests/data/gltf and their broken twins in tests/data/bad/gltf (committed), made
# with the libraries' own encoders: `build/make_test_gltf tests/data` (tests/gltf/test_assets.h).
add_executable(make_test_gltf ${CMAKE_SOURCE_DIR}/tests/gltf/make_test_gltf.cpp)
target_link_libraries(make_test_gltf PRIVATE diffenv_io)
# Settings files, recipes and timelines of diffenv 0.1.0 (tests/data/compat) load and render as they did.
diffenv_cli_test(compat compat_test.sh "cli;gpu")

include(${CMAKE_SOURCE_DIR}/tests/window/window_tests.cmake OPTIONAL)
diffenv_cli_test(estimators estimators_test.sh "gpu;accuracy")
diffenv_cli_test(bench_quick bench_test.sh "bench;gpu")

# The sanitizer stages' end-to-end runs (tests/run: asan, tsan), only in a sanitizer build: the command-line
# paths that start threads or decode files, small (sanitized_paths), and one viewer session (window_smoke).
if(DIFFENV_SANITIZER)
  diffenv_cli_test(sanitized_paths sanitized_paths_test.sh "cli;gpu;sanitizer")
  if(COMMAND diffenv_window_test)
    diffenv_window_test(smoke smoke_test.sh 900)
  endif()
endif()

# The paper's figures as named scenes (--scene figure5/figure6) and the presentation demo (--demo).
diffenv_cli_test(figures figures_test.sh "cli;gpu;figures")
diffenv_cli_test(demo demo_test.sh "cli;gpu;demo")
if(COMMAND diffenv_window_test)
  diffenv_window_test(demo demo_test.sh 300)
endif()

# Bad inputs end to end, confinement, output files, Vulkan failures, soak (tests/robustness/robustness.cmake).
include(${CMAKE_SOURCE_DIR}/tests/robustness/robustness.cmake)

# Numerical stability on hard cases, GPU against CPU (tests/stability/stability.cmake, docs/numerics.md).
include(${CMAKE_SOURCE_DIR}/tests/stability/stability.cmake)

# The layering rule (README, "Layout"): every include in renderer/ and app/ against it, after a self-test.
add_test(NAME layering COMMAND python3 ${CMAKE_SOURCE_DIR}/tests/layering/layering_test.py ${CMAKE_SOURCE_DIR} --self-test)
set_tests_properties(layering PROPERTIES LABELS "unit")

# The install: into a temporary prefix, moved, run from elsewhere without reading the source or build tree;
# the .deb (tests/install/install_test.sh).
add_test(NAME install
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/install/install_test.sh $<TARGET_FILE:diffenv> ${CMAKE_SOURCE_DIR}
                 ${DIFFENV_TEST_OUT}/install ${CMAKE_BINARY_DIR})
set_tests_properties(install PROPERTIES LABELS "cli;install" TIMEOUT 600 ENVIRONMENT "LP_NUM_THREADS=2")

# CTest starts the tests of highest COST first. A clean clone has no timings of an earlier run, so without
# these the longest tests would start last and leave a core idle at the end (seconds, roughly, on 2 cores).
# Last set 2026-12-23 from a quiet-ish run's times, scaled by the CPU each test's cuts saved (measured under load).
set_tests_properties(robustness_corpus PROPERTIES COST 320)
set_tests_properties(coverage PROPERTIES COST 185)
set_tests_properties(stability_gpu_mirror PROPERTIES COST 150)
set_tests_properties(bench_quick PROPERTIES COST 135)
set_tests_properties(soak_window window_watch PROPERTIES COST 90)
set_tests_properties(estimators PROPERTIES COST 73)
set_tests_properties(gpu_vs_reference stability_axes_poles PROPERTIES COST 60)
set_tests_properties(stability_normal_maps stability_environment PROPERTIES COST 52)
set_tests_properties(stability_grazing PROPERTIES COST 46)
set_tests_properties(window_input window_cameras cli_gltf_extensions PROPERTIES COST 45)
set_tests_properties(stability_geometry stability_quad_lod stability_accumulation PROPERTIES COST 30)
set_tests_properties(cli_background PROPERTIES COST 60)  # two 64x48 references of the blurred background

# The unit tests as a few processes (tests/run runs these, not the one-process-a-test list that
# gtest_discover_tests gives developers): each process costs ~0.8 s to start (the ~270 libraries OpenImageIO
# brings) and, under a sanitizer, more to start and to check for leaks at exit, while the ~340 tests
# themselves take ~20 s in all; so each binary runs whole, in two shards (GTEST_TOTAL_SHARDS), two at a
# time. Which tests: all in Release; under ASan + UBSan all but the minutes of double-precision quadrature
# (Reference.AgreesWith*: the same code runs in the other Reference tests) and the environment truncations
# (the fuzz stage cuts far more files); under TSan the suites whose code starts threads, less the three
# single-threaded quadrature checks of the kernel (their environment build is the parallel path the other
# Reference and EnvBuiltin tests run).
if(DIFFENV_SANITIZER STREQUAL "address")
  set(DIFFENV_UNIT_FILTER "*-Reference.AgreesWith*:EnvFuzz.TruncationsLoadCleanOrFail")
elseif(DIFFENV_SANITIZER STREQUAL "thread")
  set(DIFFENV_UNIT_FILTER "Parallel.*:Pyramid.*:PyramidSimd.*:Reference.*:EnvBuiltin.*:ErrorView.*:ViewerLoader.*:ViewerReload.*\
-Reference.AgreesWith*:Reference.LinearEnvironmentMatchesClosedForm:Reference.WrongKernelIsDetected:Reference.TinyConeIsThePointLookup")
else()
  set(DIFFENV_UNIT_FILTER "*")
endif()
foreach(bin diffenv_cpu_tests diffenv_tests)
  foreach(shard 0 1)
    add_test(NAME unit_${bin}_${shard} COMMAND ${bin} --gtest_filter=${DIFFENV_UNIT_FILTER} --gtest_brief=1)
    set_tests_properties(unit_${bin}_${shard} PROPERTIES LABELS "shards" TIMEOUT 1800 COST 60
                         ENVIRONMENT "GTEST_TOTAL_SHARDS=2;GTEST_SHARD_INDEX=${shard};DIFFENV_VALIDATION=1;LP_NUM_THREADS=2")
  endforeach()
endforeach()
