# `cmake --install build --prefix P` installs the pendubench binary, the core, optimizer and
# experiment libraries with their public headers (P/include/pendubench/core/..., included as
# "core/model.h"; PENDUBENCH_PUBLIC_HEADERS below, closed under their includes, which
# tests/install/run.sh checks), and a CMake package, so another project can
#     find_package(pendubench REQUIRED)
#     target_link_libraries(app PRIVATE pendubench::optimizers)
# The package finds the same Debian dependencies again (cmake/Dependencies.cmake is installed with it).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set_target_properties(pendubench_core PROPERTIES EXPORT_NAME core)
set_target_properties(pendubench_optimizers PROPERTIES EXPORT_NAME optimizers)
set_target_properties(pendubench_experiments PROPERTIES EXPORT_NAME experiments)
set_target_properties(pendubench_warnings PROPERTIES EXPORT_NAME warnings)

install(TARGETS pendubench_core pendubench_optimizers pendubench_experiments pendubench_warnings
        EXPORT pendubenchTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS pendubench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The API: cases and problems, the fidelity, the Objective and the polish, the reference,
# collocation and SIMD batches; the run contract and the registry (backends are made by name, their
# headers stay inside); suites, the runner, merge, the run record, reports, export and the file
# helpers. Internals (SIMD lanes, the
# backends, Ipopt's shared set-up, the CLI, the runner's scheduler, lock and manifest) are not.
set(PENDUBENCH_PUBLIC_HEADERS
    core/batch.h core/case.h core/chain_problem.h core/collocation.h core/format.h core/fourier.h
    core/fidelity.h core/model.h core/objective.h core/parallel.h core/polish.h core/problem.h
    core/problem_interface.h core/random.h
    core/reference.h core/rollout.h core/toml_view.h
    optimizers/collocation_ipopt.h optimizers/optimizer.h optimizers/options.h
    experiments/analysis/export.h experiments/analysis/report.h experiments/analysis/statistics.h
    experiments/io/files.h experiments/io/theta_input.h experiments/optimal/free_control.h
    experiments/record/csv.h experiments/record/run_record.h
    experiments/suite/instances.h experiments/suite/merge.h experiments/suite/run_list.h
    experiments/suite/runner.h experiments/suite/suite.h)
foreach(header ${PENDUBENCH_PUBLIC_HEADERS})
  get_filename_component(dir ${header} DIRECTORY)
  install(FILES ${PROJECT_SOURCE_DIR}/${header} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pendubench/${dir})
endforeach()

set(PENDUBENCH_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/pendubench)
install(EXPORT pendubenchTargets NAMESPACE pendubench:: DESTINATION ${PENDUBENCH_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/pendubenchConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/pendubenchConfig.cmake INSTALL_DESTINATION ${PENDUBENCH_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/pendubenchConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/pendubenchConfig.cmake ${PROJECT_BINARY_DIR}/pendubenchConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/Dependencies.cmake
        DESTINATION ${PENDUBENCH_CMAKE_DIR})
