find_package(GTest REQUIRED)
include(GoogleTest)

if(PENDUBENCH_SANITIZE)  # see PENDUBENCH_SANITIZE_O0_SOURCES in the top-level CMakeLists.txt
  set_property(SOURCE core/batch_test.cc core/chain_problem_test.cc core/collocation_test.cc
               APPEND PROPERTY COMPILE_OPTIONS -O0)
endif()

# One test binary per top-level folder; test files mirror the source files (tests/core/rollout_test.cc
# for core/rollout.*).
foreach(area core optimizers experiments)
  file(GLOB_RECURSE TEST_SOURCES CONFIGURE_DEPENDS ${area}/*_test.cc)
  if(TEST_SOURCES)
    add_executable(${area}_tests ${TEST_SOURCES})
    pendubench_unity(${area}_tests)
    target_link_libraries(${area}_tests PRIVATE pendubench_experiments GTest::gtest_main pendubench_warnings)
    target_compile_definitions(${area}_tests PRIVATE
      PENDUBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PENDUBENCH_BINARY="$<TARGET_FILE:pendubench>")
    add_dependencies(${area}_tests pendubench)
    gtest_discover_tests(${area}_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endif()
endforeach()

# The installed CMake package works for a project outside this one.
add_test(NAME install.find_package COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/run.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install.find_package PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
# The SLURM path (scripts/slurm/) on a throwaway single-node cluster; exit 77 (skipped, with the reason)
# where slurm-wlm is missing or its daemons cannot start here.
add_test(NAME slurm.submit COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm/run_test.sh $<TARGET_FILE:pendubench> ${PROJECT_SOURCE_DIR})
set_tests_properties(slurm.submit PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
add_test(NAME slurm.submit_arguments
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm/submit_args_test.sh $<TARGET_FILE:pendubench> ${PROJECT_SOURCE_DIR})
# Fuzz targets: replayed over their seed and regression inputs in every build (tests/fuzz/).
add_subdirectory(fuzz)
