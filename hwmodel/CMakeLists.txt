# Library `logpsm_hw` (namespace logpsm::hw): the simulated fixed-point units. It depends on
# nothing in lib/: the plan arrives as plain data (see docs/design.md sec. 3).
file(GLOB HW_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(logpsm_hw STATIC ${HW_SOURCES})
target_include_directories(logpsm_hw PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
# nlohmann_json: HwConfig files (hw_config.cpp). lib/core/error.h is header-only (InputError).
target_link_libraries(logpsm_hw PUBLIC TBB::tbb PRIVATE logpsm_options nlohmann_json::nlohmann_json)
