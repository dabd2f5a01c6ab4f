cmake_minimum_required(VERSION 3.22)
project(Relief VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(RELIEF_BUILD_TESTS "Build the test suite" ON)
option(RELIEF_BUILD_ASSET_GENERATOR "Build relief-gen-assets (regenerates assets/textures)" ON)
option(RELIEF_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RELIEF_FUZZ "Build the libFuzzer targets (clang) and run each for a bounded time in the tests" OFF)

# Every dependency comes from Debian's packages; nothing is vendored or downloaded.
set(OpenGL_GL_PREFERENCE GLVND)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(glm CONFIG REQUIRED)
find_package(nlohmann_json 3 CONFIG REQUIRED)
find_package(Threads REQUIRED)          # glslang's targets reference Threads::Threads
find_package(glslang CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
# OpenImageIO through pkg-config: Debian's CMake package for it checks for its command-line tools
# (openimageio-tools) and lists a missing /usr/include/opencv4, neither of which Relief needs.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
# SPIRV-Cross (its C API): the export's HLSL target, cross-compiled from the SPIR-V.
pkg_check_modules(SPIRV_CROSS REQUIRED IMPORTED_TARGET spirv-cross-c-shared)
# tinygltf (libtinygltf-dev): glTF 2.0 scenes. Its header is compiled into relief_io with the image decoders off
# (io/scene_io.cpp), so nothing of it is needed at run time.
find_path(TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)

if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  add_compile_options(-Wall -Wextra -Wno-missing-field-initializers)
endif()

if(RELIEF_SANITIZE)
  # glslang is built without RTTI in Debian: the vptr check cannot see its types.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=vptr -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined -fno-sanitize=vptr)
endif()

if(RELIEF_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "RELIEF_FUZZ needs clang (configure with CXX=clang++; Debian: clang libclang-rt-14-dev)")
  endif()
  # Coverage instrumentation for everything Relief compiles; the fuzz executables link libFuzzer itself.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

add_subdirectory(runtime)
add_subdirectory(editor)
if(RELIEF_BUILD_ASSET_GENERATOR)
  add_subdirectory(assets/generate)
endif()

if(RELIEF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# cmake --install, the CMake package (find_package(Relief)) and cpack -G DEB.
include(cmake/install.cmake)
