# robustness.cmake — bad inputs end to end, confinement, output files, Vulkan failures, soak (CTest).
# Included at the end of tests/tests.cmake. Every test runs with the Khronos validation layer on.
#   robustness_corpus    ~650 malformed .gltf/.glb/.hdr/.exr through `diffenv render` (+ `compare`) under a
#                        time limit and strace: exit 0 or 2, one-line errors, finite output, no file opened
#                        outside the model folder (make_corpus.py, run_corpus.py)
#   robustness_vulkan    no driver, --device 99, no layer, device lost (vk_shim), leak controls
#   robustness_outputs   atomic writes, what may be replaced
#   soak_headless        10 000 frames in one process: flat RSS, no leaked Vulkan object, sane mean
#   soak_window          the viewer under Xvfb: reloads, refusals and resizes, flat RSS, clean exit
set(DIFFENV_ROBUSTNESS_DIR ${CMAKE_CURRENT_LIST_DIR})
set(DIFFENV_ROBUSTNESS_OUT ${CMAKE_BINARY_DIR}/robustness-out)

# vk_shim: an LD_PRELOAD library that fakes device loss and leaks; never instrumented (see vulkan_test.sh).
add_library(diffenv_vk_shim MODULE ${DIFFENV_ROBUSTNESS_DIR}/vk_shim.c)
target_include_directories(diffenv_vk_shim PRIVATE ${Vulkan_INCLUDE_DIRS})
target_link_libraries(diffenv_vk_shim PRIVATE ${CMAKE_DL_LIBS})
target_compile_options(diffenv_vk_shim PRIVATE -fno-sanitize=all)
target_link_options(diffenv_vk_shim PRIVATE -fno-sanitize=all)
add_dependencies(diffenv diffenv_vk_shim)  # built with the binary, so `cmake --build` is enough

# diffenv_robustness_test(NAME SCRIPT LABELS TIMEOUT [ENV...] [ARGS args...])
function(diffenv_robustness_test name script labels timeout)
  cmake_parse_arguments(T "" "" "ENV;ARGS" ${ARGN})
  add_test(NAME ${name}
           COMMAND bash ${script} $<TARGET_FILE:diffenv> ${CMAKE_SOURCE_DIR} ${DIFFENV_ROBUSTNESS_OUT}/${name} ${T_ARGS})
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" TIMEOUT ${timeout} SKIP_RETURN_CODE 77
                       ENVIRONMENT "DIFFENV_VALIDATION=1;LP_NUM_THREADS=2;${T_ENV}")
endfunction()

# Under the sanitizers every run is slower (25x on a 9 MB glTF) and bigger: the corpus keeps the hand-made
# groups and a third of the bitflips and truncations, leaves out inputs over 1 MB (the size and time limits
# are the Release run's job), allows 90 s and 3 GB per run, and runs without strace (LeakSanitizer does
# not work under ptrace; the Release run proves confinement).
# The Release run keeps every hand-made case and a third of the bitflips and truncations (the fuzz stage
# mutates the same loaders far more): it keeps CI under its time limit.
set(DIFFENV_CORPUS_ARGS --sample 3)
if(DIFFENV_SANITIZER)
  set(DIFFENV_CORPUS_ARGS --sample 3 --max-input-mb 1 --time-limit 90 --max-rss-mb 3072 --no-strace)
endif()
diffenv_robustness_test(robustness_corpus ${DIFFENV_ROBUSTNESS_DIR}/corpus_test.sh "robustness" 900
                        ENV "LP_NUM_THREADS=1" ARGS ${DIFFENV_CORPUS_ARGS})
diffenv_robustness_test(robustness_vulkan ${DIFFENV_ROBUSTNESS_DIR}/vulkan_test.sh "robustness;cli" 300
                        ARGS $<TARGET_FILE:diffenv_vk_shim>)
diffenv_robustness_test(robustness_outputs ${DIFFENV_ROBUSTNESS_DIR}/output_files_test.sh "robustness;cli" 300)
diffenv_robustness_test(soak_headless ${DIFFENV_ROBUSTNESS_DIR}/../soak/soak_headless.sh "soak" 600)
diffenv_robustness_test(soak_window ${DIFFENV_ROBUSTNESS_DIR}/../soak/soak_window.sh "soak;window" 600)

if(DIFFENV_SANITIZER STREQUAL "address")
  include(${CMAKE_SOURCE_DIR}/tests/asan/asan.cmake)
elseif(DIFFENV_SANITIZER STREQUAL "thread")
  include(${CMAKE_SOURCE_DIR}/tests/tsan/tsan.cmake)
endif()
