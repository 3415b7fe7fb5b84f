# `cmake --install build --prefix P` installs the pendubench binary, the core, optimizer and
# experiment libraries with their headers (P/include/pendubench/core/..., included as
# "core/model.h"), and a CMake package, so another project can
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
foreach(dir core optimizers experiments)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pendubench/${dir}
          FILES_MATCHING PATTERN "*.h")
endforeach()

set(PENDUBENCH_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/pendubench)
install(EXPORT pendubenchTargets NAMESPACE pendubench:: DESTINATION ${PENDUBENCH_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/pendubenchConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/pendubenchConfig.cmake INSTALL_DESTINATION ${PENDUBENCH_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/pendubenchConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/pendubenchConfig.cmake ${PROJECT_BINARY_DIR}/pendubenchConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/Dependencies.cmake
        DESTINATION ${PENDUBENCH_CMAKE_DIR})
