# fuzz.cmake — libFuzzer targets for the glTF and image loaders, included from CMakeLists.txt when
# DIFFENV_FUZZ is ON. Needs clang (Debian: clang, libclang-rt-14-dev):
#   cmake -S . -B build-fuzz -G Ninja -DDIFFENV_FUZZ=ON -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++
#   cmake --build build-fuzz --target fuzz_gltf fuzz_image
#   ctest --test-dir build-fuzz -L fuzz          (each fuzzer for DIFFENV_FUZZ_SECONDS, default 60)
# Only the loader sources are compiled, with coverage and ASan + UBSan, plus tinygltf's implementation
# (tinygltf_impl.cpp) so that libFuzzer sees inside it; they need OIIO, tinygltf's header, nlohmann, glm and
# stb, not Vulkan. OIIO and its codecs, draco and meshoptimizer are the system's shared libraries (not instrumented).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DIFFENV_FUZZ needs clang: -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++")
endif()
if(DIFFENV_SANITIZE)
  message(FATAL_ERROR "DIFFENV_FUZZ brings its own sanitizers: configure it without DIFFENV_SANITIZE")
endif()

set(DIFFENV_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize=vptr -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer -g -O1)
set(DIFFENV_FUZZ_SECONDS 60 CACHE STRING "seconds each fuzzer runs in ctest -L fuzz")

add_library(diffenv_fuzz_loaders STATIC
  renderer/io/gltf_loader.cpp renderer/io/gltf_validate.cpp renderer/io/gltf_compression.cpp renderer/io/texture_decode.cpp renderer/core/scene.cpp
  renderer/io/environment.cpp renderer/io/env_sampling.cpp renderer/io/data_dirs.cpp renderer/io/hdr_header.cpp renderer/io/image_io.cpp renderer/io/oiio_input.cpp
  tests/fuzz/tinygltf_impl.cpp)
find_path(DIFFENV_STB_INCLUDE stb_image.h PATH_SUFFIXES stb REQUIRED)  # Debian: libstb-dev (with libtinygltf-dev)
set_source_files_properties(tests/fuzz/tinygltf_impl.cpp PROPERTIES INCLUDE_DIRECTORIES ${DIFFENV_STB_INCLUDE})
target_compile_options(diffenv_fuzz_loaders PUBLIC ${DIFFENV_FUZZ_FLAGS})
target_link_options(diffenv_fuzz_loaders PUBLIC -fsanitize=address,undefined)
target_include_directories(diffenv_fuzz_loaders PUBLIC ${CMAKE_SOURCE_DIR} ${SHADER_DIR}/shared ${SHADER_OUT})
target_compile_definitions(diffenv_fuzz_loaders PUBLIC GLM_FORCE_DEPTH_ZERO_TO_ONE GLM_FORCE_RADIANS)
target_link_libraries(diffenv_fuzz_loaders PUBLIC glm::glm nlohmann_json::nlohmann_json PkgConfig::OIIO
                      draco::draco meshoptimizer::meshoptimizer Threads::Threads stb)

foreach(target fuzz_gltf fuzz_image)
  add_executable(${target} tests/fuzz/${target}.cpp)
  target_link_libraries(${target} PRIVATE diffenv_fuzz_loaders)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  string(REPLACE "fuzz_" "" kind ${target})
  add_test(NAME ${target}
           COMMAND bash ${CMAKE_SOURCE_DIR}/tests/fuzz/run_fuzz.sh $<TARGET_FILE:${target}> ${kind}
                   ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/fuzz-out/${kind} ${DIFFENV_FUZZ_SECONDS})
  set_tests_properties(${target} PROPERTIES LABELS "fuzz" TIMEOUT 600)
endforeach()
