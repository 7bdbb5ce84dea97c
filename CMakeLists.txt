# diffenv: real-time Diffused Environment Mapping (Hirokawa & Ikedo) on Vulkan.
cmake_minimum_required(VERSION 3.25)
project(diffenv LANGUAGES C CXX VERSION 0.1.0)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(DIFFENV_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DIFFENV_FUZZ "Build libFuzzer targets (needs clang)" OFF)
if(DIFFENV_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=vptr -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Vulkan REQUIRED)
find_package(glslang CONFIG REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(glfw3 CONFIG REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(GTest CONFIG REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
# Debian's OpenImageIO CMake config names a missing opencv4 include dir: use pkg-config.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

add_compile_options(-Wall -Wextra -Wno-missing-field-initializers)

# ---- shaders: GLSL -> SPIR-V -> C header with a uint32_t array, embedded in the binary.
set(SHADER_DIR ${CMAKE_SOURCE_DIR}/shaders)
set(SHADER_OUT ${CMAKE_BINARY_DIR}/shaders)
file(MAKE_DIRECTORY ${SHADER_OUT})
file(GLOB SHADER_SOURCES CONFIGURE_DEPENDS ${SHADER_DIR}/*.vert ${SHADER_DIR}/*.frag ${SHADER_DIR}/*.comp)
file(GLOB SHADER_INCLUDES CONFIGURE_DEPENDS ${SHADER_DIR}/shared/*)
set(SHADER_HEADERS)
foreach(src ${SHADER_SOURCES})
  get_filename_component(name ${src} NAME)
  string(MAKE_C_IDENTIFIER ${name} ident)
  set(out ${SHADER_OUT}/${name}.h)
  add_custom_command(OUTPUT ${out}
    COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.2 -I${SHADER_DIR}/shared --vn spv_${ident} -o ${out} ${src}
    DEPENDS ${src} ${SHADER_INCLUDES}
    COMMENT "glslang ${name}" VERBATIM)
  list(APPEND SHADER_HEADERS ${out})
endforeach()
add_custom_target(diffenv_shaders DEPENDS ${SHADER_HEADERS})

# ---- renderer: everything but the CLI, window and UI. Never includes GLFW or ImGui.
file(GLOB RENDERER_SOURCES CONFIGURE_DEPENDS renderer/*.cpp)
list(FILTER RENDERER_SOURCES EXCLUDE REGEX "_test\\.cpp$")
add_library(diffenv_renderer STATIC ${RENDERER_SOURCES})
add_dependencies(diffenv_renderer diffenv_shaders)
target_include_directories(diffenv_renderer PUBLIC ${CMAKE_SOURCE_DIR} ${SHADER_DIR}/shared ${SHADER_OUT})
target_compile_definitions(diffenv_renderer PUBLIC GLM_FORCE_DEPTH_ZERO_TO_ONE GLM_FORCE_RADIANS
  DIFFENV_ASSET_DIR="${CMAKE_SOURCE_DIR}/assets"
  DIFFENV_SHADER_DIR="${SHADER_DIR}")
target_link_libraries(diffenv_renderer PUBLIC Vulkan::Vulkan glm::glm TinyGLTF::TinyGLTF
  nlohmann_json::nlohmann_json PkgConfig::OIIO Threads::Threads
  glslang::glslang glslang::SPIRV glslang::glslang-default-resource-limits)

# ---- app: CLI, viewer (GLFW + ImGui), demo, bench.
file(GLOB APP_SOURCES CONFIGURE_DEPENDS app/*.cpp)
list(FILTER APP_SOURCES EXCLUDE REGEX "(_test|/main)\\.cpp$")
add_library(diffenv_app STATIC ${APP_SOURCES})
target_link_libraries(diffenv_app PUBLIC diffenv_renderer CLI11::CLI11 glfw PkgConfig::IMGUI)
add_executable(diffenv app/main.cpp)
target_link_libraries(diffenv PRIVATE diffenv_app)

# ---- tests: one gtest binary from every *_test.cpp beside the code, plus integration tests.
enable_testing()
file(GLOB UNIT_TEST_SOURCES CONFIGURE_DEPENDS renderer/*_test.cpp app/*_test.cpp)
add_executable(diffenv_tests ${UNIT_TEST_SOURCES})
target_link_libraries(diffenv_tests PRIVATE diffenv_app GTest::gtest GTest::gtest_main)
target_compile_definitions(diffenv_tests PRIVATE DIFFENV_TEST_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data")
include(GoogleTest)
gtest_discover_tests(diffenv_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit ENVIRONMENT "DIFFENV_VALIDATION=1;LP_NUM_THREADS=2")
include(tests/tests.cmake)
if(DIFFENV_FUZZ)
  include(tests/fuzz/fuzz.cmake)
endif()
