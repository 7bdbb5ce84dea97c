# window_tests.cmake — the viewer under Xvfb (xdotool input, real window captures), label `window`.
# Include after enable_testing(): include(${CMAKE_SOURCE_DIR}/tests/window/window_tests.cmake).
# Needs xvfb, xdotool and python3 at test time (a test without them reports itself skipped).
set(DIFFENV_WINDOW_TEST_DIR ${CMAKE_CURRENT_LIST_DIR})
set(DIFFENV_WINDOW_TEST_OUT ${CMAKE_BINARY_DIR}/window-test-out)

function(diffenv_window_test name script timeout)
  add_test(NAME window_${name}
           COMMAND bash ${DIFFENV_WINDOW_TEST_DIR}/${script} $<TARGET_FILE:diffenv> ${CMAKE_SOURCE_DIR}
                   ${DIFFENV_WINDOW_TEST_OUT}/${name} ${ARGN})
  set_tests_properties(window_${name} PROPERTIES LABELS "window" TIMEOUT ${timeout} SKIP_RETURN_CODE 77
                       ENVIRONMENT "DIFFENV_VALIDATION=1;LP_NUM_THREADS=2")
endfunction()

diffenv_window_test(start start_test.sh 180)
diffenv_window_test(input input_test.sh 600)
diffenv_window_test(resize resize_test.sh 240)
# Also a numerics case: the zero-size (minimised) framebuffer must give no NaN matrix (docs/numerics.md, "Camera").
set_tests_properties(window_resize PROPERTIES LABELS "window;stability")
diffenv_window_test(identity identity_test.sh 300)
diffenv_window_test(reload reload_test.sh 300 ${CMAKE_SOURCE_DIR}/shaders)
diffenv_window_test(files files_test.sh 300)
diffenv_window_test(settings settings_test.sh 240)
diffenv_window_test(recipe recipe_test.sh 240)
# The interaction benchmark's smoke test (--quick: a 3 s script at 320x180; never timed).
diffenv_window_test(benchmark benchmark_test.sh 150)
diffenv_window_test(kernel_views kernel_views_test.sh 240)
diffenv_window_test(watch watch_test.sh 300)
diffenv_window_test(cameras cameras_test.sh 240)
# Look-dev: the blurred background, a debug view's recipe, --screenshot-scale.
diffenv_window_test(lookdev lookdev_test.sh 300)
