find_package(GTest REQUIRED)
include(GoogleTest)
# One test executable per module folder: tests/<module>/*_test.cpp -> test_<module>, linked
# against that module only (integration and robustness: the whole library).
set(TEST_MODULES core scene param analysis render truth io plot hwmodel integration robustness
                 config sweep)
foreach(module IN LISTS TEST_MODULES)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
  if(NOT test_sources)
    continue()
  endif()
  if(module STREQUAL "hwmodel")
    set(under_test logpsm_hw)
  elseif(module STREQUAL "integration" OR module STREQUAL "robustness")
    set(under_test logpsm)
  else()
    set(under_test logpsm_${module})
  endif()
  add_executable(test_${module} ${test_sources})
  # tests/ for the shared helpers; the source root and lib/ for the internal headers under test.
  target_include_directories(test_${module} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}
                                                    ${PROJECT_SOURCE_DIR}/lib)
  target_link_libraries(test_${module} PRIVATE ${under_test} logpsm_options GTest::gtest
                                               GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(test_${module} PRIVATE
    LOGPSM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    LOGPSM_ASSIMP_MODELS="/usr/share/assimp/models")
  gtest_discover_tests(test_${module} DISCOVERY_TIMEOUT 60)
endforeach()

# The CLI end to end: exit statuses, messages, no partial output (tests/cli/cli_test.sh).
add_test(NAME cli.end_to_end COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh
                                     $<TARGET_FILE:logpsm_cli>)
set_tests_properties(cli.end_to_end PROPERTIES TIMEOUT 300)
# An interrupted sweep (SIGKILL, SIGTERM, SIGINT mid-way) resumes to the same results.
add_test(NAME cli.sweep_resume COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep_resume_test.sh
                                      $<TARGET_FILE:logpsm_cli>)
set_tests_properties(cli.sweep_resume PROPERTIES TIMEOUT 300)
# Sweeps split into shards and merged, the Slurm script's commands, versioned formats.
add_test(NAME cli.sweep_shards COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep_shard_test.sh
                                      $<TARGET_FILE:logpsm_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.sweep_shards PROPERTIES TIMEOUT 300)
# Every repository file a comment or document cites exists, and every cited section is a heading
# of its document (the rules are in the script's header).
add_test(NAME docs.citations COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_citations.py
                                     ${PROJECT_SOURCE_DIR})
# The umbrella headers name every public header; public headers include only public headers.
add_test(NAME docs.public_headers COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_headers.py
                                          ${PROJECT_SOURCE_DIR})
