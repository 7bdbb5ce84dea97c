# diffenv: real-time Diffused Environment Mapping (Hirokawa & Ikedo) on Vulkan.
cmake_minimum_required(VERSION 3.25)
project(diffenv LANGUAGES C CXX VERSION 0.1.0)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

# DIFFENV_SANITIZE: address (or ON: AddressSanitizer + UndefinedBehaviorSanitizer), thread (ThreadSanitizer), OFF.
# DIFFENV_SANITIZER is what the test configuration reads: "address", "thread" or empty.
set(DIFFENV_SANITIZE OFF CACHE STRING "Sanitizers: OFF, address (ON: ASan + UBSan) or thread (TSan)")
set_property(CACHE DIFFENV_SANITIZE PROPERTY STRINGS OFF address thread)
option(DIFFENV_FUZZ "Build libFuzzer targets (needs clang)" OFF)
string(TOLOWER "${DIFFENV_SANITIZE}" _diffenv_sanitize)
if(_diffenv_sanitize MATCHES "^(on|yes|true|y|1|address|asan)$")
  set(DIFFENV_SANITIZER address)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=vptr -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(_diffenv_sanitize MATCHES "^(thread|tsan)$")
  set(DIFFENV_SANITIZER thread)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(_diffenv_sanitize MATCHES "^(off|no|false|n|0|)$")
  set(DIFFENV_SANITIZER "")
else()
  message(FATAL_ERROR "DIFFENV_SANITIZE=${DIFFENV_SANITIZE}: use OFF, address (or ON) or thread")
endif()

find_package(Vulkan REQUIRED)
find_package(glslang CONFIG REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(draco CONFIG REQUIRED)          # KHR_draco_mesh_compression (Debian: libdraco-dev)
find_package(meshoptimizer CONFIG REQUIRED)  # EXT_meshopt_compression (Debian: libmeshoptimizer-dev)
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
pkg_check_modules(FFTW REQUIRED IMPORTED_TARGET fftw3)  # the CPU pyramid build (renderer/cpu/pyramid_build.cpp)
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

# ---- renderer: one static library per folder; the link lines are the layering rule (README, "Layout").
#   core  the scene model, camera, settings and the shared kernel in C++ (glm only)
#   io    loaders and image files (OIIO, tinygltf, draco, meshoptimizer): never Vulkan
#   cpu   the CPU ground truth: BVH, reference, the pyramid's plan and CPU build (FFTW): never Vulkan
#   vk    Vulkan plumbing: context, checks, buffers/images, driver quirks
#   gpu   the renderer: scene/environment/pyramid on the GPU, pipelines, the frame, runtime shader compiler
# Nothing under renderer/ includes GLFW or ImGui; tests/layering_test.py checks every include against this.
function(diffenv_layer name)
  file(GLOB srcs CONFIGURE_DEPENDS renderer/${name}/*.cpp)
  list(FILTER srcs EXCLUDE REGEX "_test\\.cpp$")
  add_library(diffenv_${name} STATIC ${srcs})
  target_include_directories(diffenv_${name} PUBLIC ${CMAKE_SOURCE_DIR} ${SHADER_DIR}/shared)
  target_link_libraries(diffenv_${name} PUBLIC ${ARGN})
endfunction()
diffenv_layer(core glm::glm)
target_compile_definitions(diffenv_core PUBLIC GLM_FORCE_DEPTH_ZERO_TO_ONE GLM_FORCE_RADIANS)
diffenv_layer(io diffenv_core TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json PkgConfig::OIIO draco::draco
  meshoptimizer::meshoptimizer)
# The data folders (renderer/io/data_dirs.cpp): the source tree is the last resort, and never for an
# installed binary; the build folder tells a developer's binary to prefer it.
set_source_files_properties(renderer/io/data_dirs.cpp PROPERTIES COMPILE_DEFINITIONS
  "DIFFENV_SOURCE_DIR=\"${CMAKE_SOURCE_DIR}\";DIFFENV_BUILD_DIR=\"${CMAKE_BINARY_DIR}\"")
diffenv_layer(cpu diffenv_core diffenv_io Threads::Threads PkgConfig::FFTW)
diffenv_layer(vk Vulkan::Vulkan)
diffenv_layer(gpu diffenv_vk diffenv_cpu diffenv_io diffenv_core Vulkan::Vulkan
  glslang::glslang glslang::SPIRV glslang::glslang-default-resource-limits)
add_dependencies(diffenv_gpu diffenv_shaders)
target_include_directories(diffenv_gpu PUBLIC ${SHADER_OUT})

# ---- app: CLI, viewer (GLFW + ImGui), demo, bench; one library, folders by command.
file(GLOB APP_SOURCES CONFIGURE_DEPENDS app/*/*.cpp)
list(FILTER APP_SOURCES EXCLUDE REGEX "(_test|/main)\\.cpp$")
add_library(diffenv_app STATIC ${APP_SOURCES})
target_compile_definitions(diffenv_app PUBLIC DIFFENV_VERSION="${PROJECT_VERSION}")
target_link_libraries(diffenv_app PUBLIC diffenv_gpu CLI11::CLI11 glfw PkgConfig::IMGUI nlohmann_json::nlohmann_json)
add_executable(diffenv app/main/main.cpp)
target_link_libraries(diffenv PRIVATE diffenv_app)

# ---- install: the executable and what it reads at run time, found relative to it (PREFIX/share/diffenv).
include(GNUInstallDirs)
install(TARGETS diffenv RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
set(DIFFENV_DATA ${CMAKE_INSTALL_DATADIR}/diffenv)
install(DIRECTORY assets/hdri assets/demo DESTINATION ${DIFFENV_DATA})
install(DIRECTORY assets/gltf DESTINATION ${DIFFENV_DATA})  # the Khronos sample models, to try the viewer on
install(DIRECTORY shaders/ DESTINATION ${DIFFENV_DATA}/shaders)  # the sources for hot reload (SPIR-V is embedded)
install(PROGRAMS app/bench/plot.py DESTINATION ${DIFFENV_DATA}/bench)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

# ---- package: `cpack -G DEB` in the build folder. Library dependencies come from dpkg-shlibdeps; the
# Vulkan driver and the tools diffenv starts (python3-matplotlib for bench plots, ffmpeg for videos) by name.
set(CPACK_PACKAGE_NAME diffenv)
set(CPACK_PACKAGE_VENDOR "diffenv developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Real-time Diffused Environment Mapping viewer (Vulkan)")
set(CPACK_PACKAGE_CONTACT "diffenv developers <diffenv@localhost>")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "mesa-vulkan-drivers | vulkan-icd, fonts-dejavu-core")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3-matplotlib")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "ffmpeg, vulkan-validationlayers")
include(CPack)

# ---- tests: one gtest binary from every *_test.cpp beside the code, plus integration tests.
enable_testing()
# The core, io and cpu tests link without Vulkan (diffenv_cpu_tests): a Vulkan call there fails the link.
file(GLOB CPU_TEST_SOURCES CONFIGURE_DEPENDS renderer/core/*_test.cpp renderer/io/*_test.cpp renderer/cpu/*_test.cpp)
file(GLOB UNIT_TEST_SOURCES CONFIGURE_DEPENDS renderer/vk/*_test.cpp renderer/gpu/*_test.cpp app/*/*_test.cpp)
# Under ThreadSanitizer only the suites whose code starts threads run (the filter in tests/tests.cmake): the
# test binaries hold just their files, so the tsan build compiles no test it would not run (a third of it).
if(DIFFENV_SANITIZER STREQUAL "thread")
  list(FILTER CPU_TEST_SOURCES INCLUDE REGEX "/(core/parallel|cpu/pyramid|cpu/reference|io/environment)_test\\.cpp$")
  list(FILTER UNIT_TEST_SOURCES INCLUDE REGEX "/app/viewer/(error_view|reload)_test\\.cpp$")
endif()
add_executable(diffenv_cpu_tests ${CPU_TEST_SOURCES})
target_link_libraries(diffenv_cpu_tests PRIVATE diffenv_cpu GTest::gtest GTest::gtest_main)
add_executable(diffenv_tests ${UNIT_TEST_SOURCES})
target_link_libraries(diffenv_tests PRIVATE diffenv_app GTest::gtest GTest::gtest_main)
# The tests' own code is compiled for build time, not speed (what they test keeps the build's level): a third
# of a cold build was test files at -O3. The app's tests run in ~2 s even at -O0; the CPU tests do some
# arithmetic of their own (quadrature checks), so -O1, and the JSON-heavy loader tests -O0.
target_compile_options(diffenv_tests PRIVATE -O0)
target_compile_options(diffenv_cpu_tests PRIVATE -O1)
set_source_files_properties(renderer/io/gltf_loader_test.cpp renderer/io/image_io_test.cpp PROPERTIES COMPILE_OPTIONS -O0)
foreach(t diffenv_cpu_tests diffenv_tests)
  target_compile_definitions(${t} PRIVATE DIFFENV_TEST_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data"
    DIFFENV_ASSET_DIR="${CMAKE_SOURCE_DIR}/assets" DIFFENV_SHADER_DIR="${SHADER_DIR}")
endforeach()
include(GoogleTest)
gtest_discover_tests(diffenv_cpu_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit ENVIRONMENT "LP_NUM_THREADS=2")
gtest_discover_tests(diffenv_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit ENVIRONMENT "DIFFENV_VALIDATION=1;LP_NUM_THREADS=2")
include(tests/tests.cmake)
if(DIFFENV_FUZZ)
  include(tests/fuzz/fuzz.cmake)
endif()
