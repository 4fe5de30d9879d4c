# libFuzzer targets (LOGPSM_FUZZ, clang only): the glTF loader and the view/light JSON specs.
# Our code is built with -fsanitize=fuzzer-no-link (coverage for libFuzzer) on top of whatever
# LOGPSM_SANITIZE adds (the `fuzz` preset turns both on); the targets link the fuzzer's main.
# Run: scripts in docs/robustness.md, or fuzz/run.sh TARGET SECONDS.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "LOGPSM_FUZZ needs clang (libFuzzer): configure with the `fuzz` preset "
                      "or -DCMAKE_CXX_COMPILER=clang++")
endif()
target_compile_options(logpsm_options INTERFACE -fsanitize=fuzzer-no-link)

foreach(target gltf_loader_fuzz view_spec_fuzz)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE logpsm_scene logpsm_options)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
