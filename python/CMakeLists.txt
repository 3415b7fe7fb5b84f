# The Python module: `pendubench` (python/pendubench/, pure Python) around the `_pendubench` pybind11
# extension (python/*.cc), assembled in build/python so that PYTHONPATH=build/python imports it.
# `cmake --install` puts the package into PENDUBENCH_PYTHON_INSTALL_DIR under the prefix.

# The extension is a shared object, so it links position-independent copies of the three libraries
# (the CLI and the benchmarks keep theirs: -fPIC costs nothing there, but changes their code).
add_library(pendubench_pic STATIC ${CORE_SOURCES} ${OPTIMIZER_SOURCES} ${EXPERIMENT_SOURCES})
set_target_properties(pendubench_pic PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(pendubench_pic PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(pendubench_pic
  PUBLIC $<TARGET_PROPERTY:pendubench_core,INTERFACE_COMPILE_DEFINITIONS>
  PRIVATE $<TARGET_PROPERTY:pendubench_experiments,COMPILE_DEFINITIONS>)
target_link_libraries(pendubench_pic
  PUBLIC Eigen3::Eigen Ceres::ceres tomlplusplus::tomlplusplus Threads::Threads nlohmann_json::nlohmann_json
         pendubench::cli11
  PRIVATE pendubench::sundials Pagmo::pagmo pendubench::nlopt pendubench::ipopt pendubench_warnings)

set(PENDUBENCH_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/pendubench)
pybind11_add_module(_pendubench MODULE module.cc objective.cc suite_runner.cc)
target_link_libraries(_pendubench PRIVATE pendubench_pic pendubench_warnings)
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
