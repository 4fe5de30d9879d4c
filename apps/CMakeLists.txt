# The `logpsm` CLI: thin mains over the library. CLI11 is included in exactly one file
# (main.cpp) because it costs ~9 s per translation unit.
if(LOGPSM_CLI)
  file(GLOB APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  add_executable(logpsm_cli ${APP_SOURCES})
  set_target_properties(logpsm_cli PROPERTIES OUTPUT_NAME logpsm)
  target_link_libraries(logpsm_cli PRIVATE logpsm logpsm_hw logpsm_options CLI11::CLI11
                                           nlohmann_json::nlohmann_json TBB::tbb)
endif()

if(LOGPSM_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  if(BENCH_SOURCES)
    add_executable(logpsm_bench ${BENCH_SOURCES})
    target_link_libraries(logpsm_bench PRIVATE logpsm logpsm_hw logpsm_options
                                               benchmark::benchmark TBB::tbb)
  endif()
endif()
