# Install rules: headers under include/logpsm/, the static libraries, the CLI, and a CMake
# package (logpsmConfig.cmake, a version file, the exported targets logpsm::hw and
# logpsm::logpsm in namespace logpsm::). A consumer writes
#   find_package(logpsm 0.1 CONFIG REQUIRED)
#   target_link_libraries(app PRIVATE logpsm::logpsm)   # or logpsm::hw alone
# examples/ are two such consumers (docs/api.md).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(LOGPSM_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/logpsm)
set(exported logpsm_hw)
if(LOGPSM_LIBRARY)
  list(APPEND exported logpsm_glm logpsm)
  foreach(module IN LISTS LOGPSM_MODULES)
    list(APPEND exported logpsm_${module})
  endforeach()
  install(DIRECTORY ${LOGPSM_INCLUDE_DIR}/logpsm DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
else()
  # The hardware model alone: its headers and the one header-only piece of core it uses.
  install(DIRECTORY ${LOGPSM_INCLUDE_DIR}/logpsm/hw DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/logpsm)
  install(FILES ${LOGPSM_INCLUDE_DIR}/logpsm/hw.h
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/logpsm)
  install(FILES ${LOGPSM_INCLUDE_DIR}/logpsm/core/error.h
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/logpsm/core)
endif()
if(TARGET logpsm_glm)
  set_target_properties(logpsm_glm PROPERTIES EXPORT_NAME glm_options)
endif()
install(TARGETS ${exported} EXPORT logpsmTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
if(LOGPSM_CLI)
  install(TARGETS logpsm_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(EXPORT logpsmTargets NAMESPACE logpsm:: DESTINATION ${LOGPSM_CMAKE_DIR})

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/logpsmConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/logpsmConfig.cmake
                              INSTALL_DESTINATION ${LOGPSM_CMAKE_DIR})
# 0.x: a minor version may change the API, so only the same minor version is compatible.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/logpsmConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/logpsmConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/logpsmConfigVersion.cmake
        DESTINATION ${LOGPSM_CMAKE_DIR})
