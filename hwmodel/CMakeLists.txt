# Library `logpsm_hw` (logpsm::hw, namespace logpsm::hw): the simulated fixed-point units. It
# depends on nothing in lib/: the plan arrives as plain data (see docs/design.md sec. 3). Its
# public headers are include/logpsm/hw/; the headers beside the sources are internal to the
# rasterizer (the tests reach them through the source root).
file(GLOB HW_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(logpsm_hw STATIC ${HW_SOURCES})
add_library(logpsm::hw ALIAS logpsm_hw)
set_target_properties(logpsm_hw PROPERTIES EXPORT_NAME hw)
target_compile_features(logpsm_hw PUBLIC cxx_std_20)
target_include_directories(logpsm_hw PUBLIC $<BUILD_INTERFACE:${LOGPSM_INCLUDE_DIR}>
                                            $<INSTALL_INTERFACE:include>
                                     PRIVATE ${PROJECT_SOURCE_DIR})
# nlohmann_json: HwConfig files (hw_config.cpp). logpsm/core/error.h is header-only (InputError).
target_link_libraries(logpsm_hw PUBLIC TBB::tbb
                                PRIVATE $<BUILD_INTERFACE:logpsm_options>
                                        nlohmann_json::nlohmann_json)
