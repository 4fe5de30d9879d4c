cmake_minimum_required(VERSION 3.25)
project(logpsm VERSION 0.1.0 LANGUAGES CXX)

# One build for the library, the hardware model, the CLI and the tests.
option(LOGPSM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LOGPSM_NATIVE "Compile for the build machine's SIMD extensions (-march=native)" OFF)
option(LOGPSM_BENCHMARKS "Build the Google Benchmark suite (apps/bench)" ON)
option(LOGPSM_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(LOGPSM_TESTS "Build the GoogleTest suite" ON)
option(LOGPSM_FUZZ "Build the libFuzzer targets in fuzz/ (clang only)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(glm 0.9.9 REQUIRED)
find_package(OpenEXR 3.1 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(TinyGLTF 2.7 REQUIRED)
find_package(embree 3.13 REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

# Warnings and instrumentation apply to our targets only (an interface target they all link).
add_library(logpsm_options INTERFACE)
target_compile_options(logpsm_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                 -Wno-missing-field-initializers)
# No fused multiply-add contraction: GCC contracts a * b + c by default in C++ wherever the target
# has FMA (the AVX-512 functions of the hardware model, every function under LOGPSM_NATIVE), and
# a fused result rounds once where the scalar code rounds twice, so the lanes and the scalar setup
# (and builds for different machines) would give different maps.
target_compile_options(logpsm_options INTERFACE -ffp-contract=off)
if(LOGPSM_WERROR)
  target_compile_options(logpsm_options INTERFACE -Werror)
endif()
if(LOGPSM_NATIVE)
  target_compile_options(logpsm_options INTERFACE -march=native)
endif()
if(LOGPSM_SANITIZE)
  target_compile_options(logpsm_options INTERFACE -fsanitize=address,undefined
                                                   -fno-sanitize-recover=undefined
                                                   -fno-omit-frame-pointer)
  target_link_options(logpsm_options INTERFACE -fsanitize=address,undefined)
endif()
# glm: radians everywhere, no experimental warnings.
target_compile_definitions(logpsm_options INTERFACE GLM_FORCE_RADIANS GLM_ENABLE_EXPERIMENTAL
                                                    GLM_FORCE_XYZW_ONLY)

add_subdirectory(hwmodel)
add_subdirectory(lib)
add_subdirectory(apps)
if(LOGPSM_FUZZ)
  add_subdirectory(fuzz)
endif()
if(LOGPSM_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
