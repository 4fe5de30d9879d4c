cmake_minimum_required(VERSION 3.25)
project(logpsm VERSION 0.1.0 LANGUAGES CXX)

# One build for the library, the hardware model, the CLI and the tests. As a subproject
# (add_subdirectory, FetchContent) only the libraries build by default, with the parent's build
# type and language level; the hardware model alone (LOGPSM_LIBRARY=OFF) needs only TBB and
# nlohmann-json. docs/api.md shows both ways of consuming it.
option(LOGPSM_LIBRARY "Build the whole library (scenes, plans, truth, render, sweeps), not only the hardware model" ON)
option(LOGPSM_CLI "Build the logpsm command-line tool" ${PROJECT_IS_TOP_LEVEL})
option(LOGPSM_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(LOGPSM_BENCHMARKS "Build the Google Benchmark suite (apps/bench)" ${PROJECT_IS_TOP_LEVEL})
option(LOGPSM_INSTALL "Generate the install rules and logpsmConfig.cmake" ${PROJECT_IS_TOP_LEVEL})
option(LOGPSM_PYTHON "Build the Python module (python/; pip install . turns it on)" OFF)
option(LOGPSM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LOGPSM_NATIVE "Compile for the build machine's SIMD extensions (-march=native)" OFF)
option(LOGPSM_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(LOGPSM_FUZZ "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
if(NOT LOGPSM_LIBRARY AND (LOGPSM_CLI OR LOGPSM_TESTS OR LOGPSM_BENCHMARKS OR LOGPSM_PYTHON
                           OR LOGPSM_FUZZ))
  message(FATAL_ERROR "LOGPSM_LIBRARY=OFF builds the hardware model only: turn LOGPSM_CLI, "
                      "LOGPSM_TESTS, LOGPSM_BENCHMARKS, LOGPSM_PYTHON and LOGPSM_FUZZ off too")
endif()

# The language level is a usage requirement of every target (cxx_std_20); the cache defaults
# below are the top-level build's own and never touch a parent project's.
if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
endif()
# Position-independent static libraries: the Python module and a consumer's shared library link
# them.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(LOGPSM_INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/include)

find_package(TBB REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
if(LOGPSM_LIBRARY)
  find_package(glm 0.9.9 REQUIRED)
  find_package(OpenEXR 3.1 REQUIRED)
  find_package(ZLIB REQUIRED)
  find_package(TinyGLTF 2.7 REQUIRED)
  find_package(embree 3.13 REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
endif()
if(LOGPSM_CLI)
  find_package(CLI11 2.1 REQUIRED)
endif()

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
# glm: radians everywhere, no experimental warnings, and vectors without the rgba/stpq
# aliases. They change glm's types, so they are usage requirements of the library
# (logpsm_glm, linked PUBLIC by every module), not build options.
if(LOGPSM_LIBRARY)
  add_library(logpsm_glm INTERFACE)
  target_link_libraries(logpsm_glm INTERFACE glm::glm)
  target_compile_definitions(logpsm_glm INTERFACE GLM_FORCE_RADIANS GLM_ENABLE_EXPERIMENTAL
                                                  GLM_FORCE_XYZW_ONLY)
endif()

if(LOGPSM_TESTS)
  enable_testing()
endif()
add_subdirectory(hwmodel)
if(LOGPSM_LIBRARY)
  add_subdirectory(lib)
endif()
if(LOGPSM_CLI OR LOGPSM_BENCHMARKS)
  add_subdirectory(apps)
endif()
if(LOGPSM_PYTHON)
  add_subdirectory(python)
endif()
if(LOGPSM_FUZZ)
  add_subdirectory(fuzz)
endif()
if(LOGPSM_TESTS)
  add_subdirectory(tests)
endif()
if(LOGPSM_INSTALL)
  include(cmake/install.cmake)
endif()
