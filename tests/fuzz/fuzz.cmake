# fuzz.cmake — libFuzzer targets for the glTF and image loaders, included from CMakeLists.txt when
# DIFFENV_FUZZ is ON. Needs clang (Debian: clang, libclang-rt-14-dev):
#   cmake -S . -B build-fuzz -G Ninja -DDIFFENV_FUZZ=ON -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++
#   cmake --build build-fuzz --target diffenv_fuzzers
#   ctest --test-dir build-fuzz -L fuzz          (each fuzzer for DIFFENV_FUZZ_SECONDS, default 60)
# Only the loader sources are compiled, with coverage and ASan + UBSan, plus tinygltf's implementation
# (tinygltf_impl.cpp) so that libFuzzer sees inside it; they need OIIO, tinygltf's header, nlohmann, glm and
# stb, not Vulkan. OIIO and its codecs, draco and meshoptimizer are the system's shared libraries (not
# instrumented). A new target is a file tests/fuzz/fuzz_KIND.cpp with its seeds in tests/fuzz/corpus_KIND/
# and a dictionary KIND.dict.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DIFFENV_FUZZ needs clang: -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++")
endif()
if(DIFFENV_SANITIZER)
  message(FATAL_ERROR "DIFFENV_FUZZ brings its own sanitizers: configure it without DIFFENV_SANITIZE")
endif()

set(DIFFENV_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize=vptr -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer -g -O1)
set(DIFFENV_FUZZ_SECONDS 60 CACHE STRING "seconds each fuzzer runs in ctest -L fuzz")

# The loaders: every source of renderer/io and renderer/core (so a decoder added to the loaders is fuzzed
# through them with no change here), plus tinygltf's implementation; linked against what diffenv_io links
# (a decoder library added there, such as draco or meshoptimizer, comes along), less the libraries built here.
file(GLOB DIFFENV_FUZZ_SOURCES CONFIGURE_DEPENDS renderer/io/*.cpp renderer/core/*.cpp)
list(FILTER DIFFENV_FUZZ_SOURCES EXCLUDE REGEX "_test\\.cpp$")
add_library(diffenv_fuzz_loaders STATIC ${DIFFENV_FUZZ_SOURCES} tests/fuzz/tinygltf_impl.cpp)
get_target_property(DIFFENV_FUZZ_LIBS diffenv_io LINK_LIBRARIES)
list(FILTER DIFFENV_FUZZ_LIBS EXCLUDE REGEX "^(diffenv_core|TinyGLTF::TinyGLTF)$")
find_path(DIFFENV_STB_INCLUDE stb_image.h PATH_SUFFIXES stb REQUIRED)  # Debian: libstb-dev (with libtinygltf-dev)
set_source_files_properties(tests/fuzz/tinygltf_impl.cpp PROPERTIES INCLUDE_DIRECTORIES ${DIFFENV_STB_INCLUDE})
target_compile_options(diffenv_fuzz_loaders PUBLIC ${DIFFENV_FUZZ_FLAGS})
target_link_options(diffenv_fuzz_loaders PUBLIC -fsanitize=address,undefined)
target_include_directories(diffenv_fuzz_loaders PUBLIC ${CMAKE_SOURCE_DIR} ${SHADER_DIR}/shared ${SHADER_OUT})
target_compile_definitions(diffenv_fuzz_loaders PUBLIC GLM_FORCE_DEPTH_ZERO_TO_ONE GLM_FORCE_RADIANS)
target_link_libraries(diffenv_fuzz_loaders PUBLIC glm::glm ${DIFFENV_FUZZ_LIBS} Threads::Threads stb)

# One target per tests/fuzz/fuzz_KIND.cpp, run by run_fuzz.sh on tests/fuzz/corpus_KIND with KIND.dict.
file(GLOB DIFFENV_FUZZ_TARGETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/fuzz_*.cpp)
set(DIFFENV_FUZZ_TARGET_NAMES)
foreach(src ${DIFFENV_FUZZ_TARGETS})
  get_filename_component(target ${src} NAME_WE)
  list(APPEND DIFFENV_FUZZ_TARGET_NAMES ${target})
  add_executable(${target} ${src})
  target_link_libraries(${target} PRIVATE diffenv_fuzz_loaders)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  string(REPLACE "fuzz_" "" kind ${target})
  add_test(NAME ${target}
           COMMAND bash ${CMAKE_SOURCE_DIR}/tests/fuzz/run_fuzz.sh $<TARGET_FILE:${target}> ${kind}
                   ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/fuzz-out/${kind} ${DIFFENV_FUZZ_SECONDS})
  set_tests_properties(${target} PROPERTIES LABELS "fuzz" TIMEOUT 900)
endforeach()
add_custom_target(diffenv_fuzzers DEPENDS ${DIFFENV_FUZZ_TARGET_NAMES})  # tests/run builds this
