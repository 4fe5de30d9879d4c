# The Python module `logpsm` (LOGPSM_PYTHON; `pip install .` turns it on through
# scikit-build-core, pyproject.toml): the extension logpsm._logpsm, built with nanobind, and the
# pure-Python package python/logpsm/. In a build tree the package is assembled in
# <build>/python/logpsm, so that PYTHONPATH=<build>/python imports it (the tests do).
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
if(NOT nanobind_DIR)
  execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                  OUTPUT_VARIABLE nanobind_DIR OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE nanobind_found)
  if(NOT nanobind_found EQUAL 0)
    message(FATAL_ERROR "LOGPSM_PYTHON needs nanobind for ${Python_EXECUTABLE}: "
                        "pip install nanobind (scripts/install-deps.sh --python does)")
  endif()
endif()
find_package(nanobind CONFIG REQUIRED)

nanobind_add_module(_logpsm NB_STATIC src/module.cpp)
# nanobind's headers as system headers: our warnings (and -Werror) are for our code.
set_target_properties(nanobind-static PROPERTIES SYSTEM ON)
target_link_libraries(_logpsm PRIVATE logpsm logpsm_options nlohmann_json::nlohmann_json)
set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/logpsm)
set_target_properties(_logpsm PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})
file(GLOB package_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/logpsm/*.py)
foreach(source IN LISTS package_sources)
  get_filename_component(name ${source} NAME)
  configure_file(${source} ${package_dir}/${name} COPYONLY)
endforeach()

if(SKBUILD)
  # The wheel: the package and its extension under site-packages/logpsm.
  install(TARGETS _logpsm LIBRARY DESTINATION logpsm)
  install(FILES ${package_sources} DESTINATION logpsm)
endif()

if(LOGPSM_TESTS)
  # pytest on the package as assembled in the build tree; the CLI is the reference the tests
  # compare the module with (same messages, same rows).
  add_test(NAME python.pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python.pytest PROPERTIES
    TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};LOGPSM_CLI=$<TARGET_FILE:logpsm_cli>;LOGPSM_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
