find_package(GTest REQUIRED)
include(GoogleTest)
# One test executable per module folder: tests/<module>/*_test.cpp -> test_<module>.
set(TEST_MODULES core scene param analysis render truth io hwmodel integration)
foreach(module IN LISTS TEST_MODULES)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
  if(test_sources)
    add_executable(test_${module} ${test_sources})
    target_link_libraries(test_${module} PRIVATE logpsm logpsm_hw logpsm_options GTest::gtest
                                                 GTest::gtest_main TBB::tbb embree OpenEXR::OpenEXR
                                                 nlohmann_json::nlohmann_json)
    target_compile_definitions(test_${module} PRIVATE
      LOGPSM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      LOGPSM_ASSIMP_MODELS="/usr/share/assimp/models")
    gtest_discover_tests(test_${module} DISCOVERY_TIMEOUT 60
                         PROPERTIES ENVIRONMENT "LOGPSM_DATA_DIR=${PROJECT_SOURCE_DIR}/data")
  endif()
endforeach()
