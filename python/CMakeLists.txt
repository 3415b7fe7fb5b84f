# The Python module: `pendubench` (python/pendubench/, pure Python) around the `_pendubench` pybind11
# extension (python/*.cc), assembled in build/python so that PYTHONPATH=build/python imports it.
# `cmake --install` puts the package into PENDUBENCH_PYTHON_INSTALL_DIR under the prefix.

# The extension is a shared object linking the project's own libraries, which are built
# position-independent for that (top-level CMakeLists.txt): one compile of every source, not two.
set(PENDUBENCH_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/pendubench)
pybind11_add_module(_pendubench MODULE module.cc objective.cc suite_runner.cc)
pendubench_unity(_pendubench)
target_link_libraries(_pendubench PRIVATE pendubench_experiments pendubench_warnings)
set_target_properties(_pendubench PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PENDUBENCH_PYTHON_DIR})

# The pure-Python files next to the extension, refreshed on every build.
file(GLOB PENDUBENCH_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/pendubench/*.py)
add_custom_target(pendubench_python ALL
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PENDUBENCH_PYTHON_DIR}
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${PENDUBENCH_PY_SOURCES} ${PENDUBENCH_PYTHON_DIR}
  DEPENDS ${PENDUBENCH_PY_SOURCES}
  COMMENT "Python package into ${PENDUBENCH_PYTHON_DIR}")
add_dependencies(_pendubench pendubench_python)

set(PENDUBENCH_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "where `cmake --install` puts the pendubench Python package, relative to the prefix")
install(TARGETS _pendubench LIBRARY DESTINATION ${PENDUBENCH_PYTHON_INSTALL_DIR}/pendubench)
install(FILES ${PENDUBENCH_PY_SOURCES} DESTINATION ${PENDUBENCH_PYTHON_INSTALL_DIR}/pendubench)

# pytest under ctest, against the package in build/python and the CLI binary.
if(BUILD_TESTING)
  add_test(NAME python_tests
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(python_tests PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PENDUBENCH_BINARY=$<TARGET_FILE:pendubench>;PENDUBENCH_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    TIMEOUT 600)
endif()
