# stability.cmake — numerical stability on hard cases, GPU against CPU (docs/numerics.md). Label: stability.
# Included at the end of tests/tests.cmake; same environment as every CLI test (validation layer on).
#   stability_numerics           the CPU-side cases: gtest suite Numerics (renderer/cpu/numerics_test.cpp)
#   stability_gpu_mirror         the GPU against its CPU mirror with the same samples (float vs double)
#   stability_gpu_mirror_quad_lod  the same for the checker and roughness cases with GALLIVM_PERF=none
#                                (lavapipe's quad-LOD optimisation allowed): right either way
#   stability_<case>             tests/stability/<case>_test.sh: `diffenv render` against `diffenv reference`
# `ctest -L stability` runs them all: about 4 minutes on 2 cores (docs/numerics.md has the breakdown).
set(DIFFENV_STABILITY_DIR ${CMAKE_CURRENT_LIST_DIR})
set(DIFFENV_STABILITY_OUT ${CMAKE_BINARY_DIR}/stability-out)
set(DIFFENV_STABILITY_ENV "DIFFENV_VALIDATION=1;LP_NUM_THREADS=2")

# The same-sample GPU test: its own gtest binary, so that the unit label stays free of GPU work.
add_executable(diffenv_stability_gpu ${DIFFENV_STABILITY_DIR}/gpu_mirror_test.cpp)
target_link_libraries(diffenv_stability_gpu PRIVATE diffenv_app GTest::gtest GTest::gtest_main)
target_compile_definitions(diffenv_stability_gpu PRIVATE DIFFENV_TEST_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data"
                           DIFFENV_ASSET_DIR="${CMAKE_SOURCE_DIR}/assets")

add_test(NAME stability_numerics COMMAND diffenv_cpu_tests --gtest_filter=Numerics.*)
add_test(NAME stability_gpu_mirror COMMAND diffenv_stability_gpu)
add_test(NAME stability_gpu_mirror_quad_lod
         COMMAND diffenv_stability_gpu --gtest_filter=GpuMirror.CheckerEdgesKeepPerPixelLod:GpuMirror.Roughness)
set_tests_properties(stability_numerics stability_gpu_mirror PROPERTIES LABELS "stability" TIMEOUT 600
                     ENVIRONMENT "${DIFFENV_STABILITY_ENV}")
set_tests_properties(stability_gpu_mirror_quad_lod PROPERTIES LABELS "stability" TIMEOUT 600
                     ENVIRONMENT "${DIFFENV_STABILITY_ENV};GALLIVM_PERF=none")

foreach(case roughness grazing axes_poles quad_lod environment accumulation geometry camera normal_maps prefiltered)
  add_test(NAME stability_${case}
           COMMAND bash ${DIFFENV_STABILITY_DIR}/${case}_test.sh $<TARGET_FILE:diffenv> ${CMAKE_SOURCE_DIR}
                   ${DIFFENV_STABILITY_OUT}/${case})
  set_tests_properties(stability_${case} PROPERTIES LABELS "stability" TIMEOUT 900 ENVIRONMENT "${DIFFENV_STABILITY_ENV}")
endforeach()
