# Library `logpsm`: one folder per module (core, scene, param, analysis, render, truth, io).
# Sources are gathered per module folder so a new file needs no edit here.
set(LOGPSM_MODULES core scene param analysis render truth io)
set(LOGPSM_SOURCES "")
foreach(module IN LISTS LOGPSM_MODULES)
  file(GLOB module_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  list(APPEND LOGPSM_SOURCES ${module_sources})
endforeach()

add_library(logpsm STATIC ${LOGPSM_SOURCES})
target_include_directories(logpsm PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(logpsm
  PUBLIC glm::glm logpsm_hw
  PRIVATE logpsm_options OpenEXR::OpenEXR TinyGLTF::TinyGLTF embree TBB::tbb
          nlohmann_json::nlohmann_json PkgConfig::STB)
