# Library `logpsm` (logpsm::logpsm): one static library per module folder (logpsm::core,
# logpsm::scene, ...), `logpsm` links them all and the hardware model.
# Sources are gathered per folder, so a new file needs no edit here. Per-module targets keep
# test builds small: test_<module> builds only that module and what it depends on.
function(logpsm_module name)
  cmake_parse_arguments(ARG "" "" "PUBLIC;PRIVATE" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  if(NOT sources)
    set(sources ${CMAKE_CURRENT_SOURCE_DIR}/core/empty.cpp)
  endif()
  add_library(logpsm_${name} STATIC ${sources})
  add_library(logpsm::${name} ALIAS logpsm_${name})
  set_target_properties(logpsm_${name} PROPERTIES EXPORT_NAME ${name})
  target_compile_features(logpsm_${name} PUBLIC cxx_std_20)
  # Public headers: include/logpsm/<module>/; lib/ itself only for internal headers.
  target_include_directories(logpsm_${name} PUBLIC $<BUILD_INTERFACE:${LOGPSM_INCLUDE_DIR}>
                                                   $<INSTALL_INTERFACE:include>
                                            PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(logpsm_${name} PUBLIC logpsm_glm ${ARG_PUBLIC}
                                       PRIVATE $<BUILD_INTERFACE:logpsm_options> ${ARG_PRIVATE})
endfunction()

logpsm_module(core)
set(LOGPSM_MODULES core scene param analysis truth io plot render config sweep PARENT_SCOPE)
# The tool's version comes from project(VERSION) alone (core/version.h).
target_compile_definitions(logpsm_core PRIVATE LOGPSM_VERSION="${PROJECT_VERSION}")
logpsm_module(scene PUBLIC logpsm_core PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
logpsm_module(param PUBLIC logpsm_scene)
logpsm_module(analysis PUBLIC logpsm_param logpsm_plot PRIVATE TBB::tbb)
logpsm_module(truth PUBLIC logpsm_scene PRIVATE embree TBB::tbb)
logpsm_module(io PUBLIC logpsm_core logpsm_hw
              PRIVATE OpenEXR::OpenEXR ZLIB::ZLIB PkgConfig::STB nlohmann_json::nlohmann_json)
logpsm_module(plot PUBLIC logpsm_core PRIVATE logpsm_io PkgConfig::STB)
logpsm_module(render PUBLIC logpsm_param logpsm_truth logpsm_io logpsm_hw
              PRIVATE TBB::tbb nlohmann_json::nlohmann_json)
logpsm_module(config PUBLIC logpsm_render PRIVATE nlohmann_json::nlohmann_json)
logpsm_module(sweep PUBLIC logpsm_render logpsm_config logpsm_analysis PRIVATE TBB::tbb nlohmann_json::nlohmann_json)

add_library(logpsm INTERFACE)
add_library(logpsm::logpsm ALIAS logpsm)
target_link_libraries(logpsm INTERFACE logpsm_hw logpsm_core logpsm_scene logpsm_param logpsm_analysis
                                       logpsm_truth logpsm_io logpsm_plot logpsm_render
                                       logpsm_config logpsm_sweep)
