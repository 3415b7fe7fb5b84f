cmake_minimum_required(VERSION 3.22)
project(pendubench VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Position-independent code everywhere, so the Python extension links the same libraries as the
# CLI (one compile of every source).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # build/compile_commands.json for clangd and clang-tidy
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")

option(PENDUBENCH_WERROR "Treat warnings as errors (on in CI)" OFF)
option(PENDUBENCH_NATIVE "Tune for the build machine (-march=native)" OFF)
option(PENDUBENCH_BENCHMARKS "Build the Google Benchmark binaries in bench/" ON)
set(PENDUBENCH_SANITIZE "" CACHE STRING
  "Sanitizers for every target, e.g. address,undefined (scripts/test --sanitize builds build-sanitize/)")
if(PENDUBENCH_SANITIZE)
  # Every finding stops the test that caused it: no report is only printed.
  add_compile_options(-fsanitize=${PENDUBENCH_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${PENDUBENCH_SANITIZE})
endif()
option(PENDUBENCH_FUZZ "Build the libFuzzer targets of tests/fuzz/ (clang only; tests/fuzz/run)" OFF)
# Unity builds of the libraries and tests whose files share heavy headers (Ceres, Eigen, CLI11,
# nlohmann-json, toml++, GoogleTest): their files are compiled 8 to a translation unit, which halves
# their share of a clean build. core/ stays file by file (its few heavy files instantiate the rollout
# and gain nothing from sharing). OFF compiles every file on its own (quicker edit-compile cycles).
option(PENDUBENCH_UNITY "Unity-build optimizers/, experiments/, tests and the Python module" ON)
function(pendubench_unity target)
  if(PENDUBENCH_UNITY)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  endif()
endfunction()
if(PENDUBENCH_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

include(cmake/Dependencies.cmake)

add_library(pendubench_warnings INTERFACE)
target_compile_options(pendubench_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-unused-parameter)
if(PENDUBENCH_WERROR)
  target_compile_options(pendubench_warnings INTERFACE -Werror)
endif()
if(PENDUBENCH_NATIVE)
  target_compile_options(pendubench_warnings INTERFACE -march=native)
endif()

# core/: model, controller, integrators, problem, objective, observer, case loading.
file(GLOB CORE_SOURCES CONFIGURE_DEPENDS core/*.cc)
# core/batch_*.cc: the SIMD lanes, each file with its own ISA flags; core/batch.cc picks one at run
# time, so the rest of the build stays portable.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(core/batch_avx2.cc PROPERTIES
    COMPILE_OPTIONS "-mavx2;-mfma;-ffp-contract=off")
  set_source_files_properties(core/batch_avx512.cc PROPERTIES
    COMPILE_OPTIONS "-mavx512f;-mfma;-ffp-contract=off")
  set(PENDUBENCH_SIMD_PATHS ON)
else()
  list(FILTER CORE_SOURCES EXCLUDE REGEX ".*/core/batch_avx(2|512)\\.cc$")
endif()
add_library(pendubench_core STATIC ${CORE_SOURCES})
# GCC with the sanitizers at -O1 spends more than 15 minutes on each translation unit that
# instantiates the 12-stage rollout for Jets or SIMD lanes, and well under one at -O0; those stay
# instrumented, only unoptimized (tests/CMakeLists.txt does the same for their tests).
set(PENDUBENCH_SANITIZE_O0_SOURCES core/batch.cc core/batch_avx2.cc core/batch_avx512.cc core/chain_problem.cc
                                   core/collocation.cc)
if(PENDUBENCH_SANITIZE)
  set_property(SOURCE ${PENDUBENCH_SANITIZE_O0_SOURCES} APPEND PROPERTY COMPILE_OPTIONS -O0)
endif()
if(PENDUBENCH_SIMD_PATHS)
  target_compile_definitions(pendubench_core PRIVATE PENDUBENCH_HAVE_SIMD_PATHS)
endif()
target_include_directories(pendubench_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                                  $<INSTALL_INTERFACE:include/pendubench>)
target_compile_definitions(pendubench_core PUBLIC PENDUBENCH_VERSION="${PROJECT_VERSION}")
target_link_libraries(pendubench_core
  PUBLIC Eigen3::Eigen Ceres::ceres tomlplusplus::tomlplusplus Threads::Threads
  PRIVATE pendubench::sundials Boost::headers pendubench_warnings)

# optimizers/: the interface, the registry and one file per backend.
file(GLOB OPTIMIZER_SOURCES CONFIGURE_DEPENDS optimizers/*.cc)
add_library(pendubench_optimizers STATIC ${OPTIMIZER_SOURCES})
pendubench_unity(pendubench_optimizers)
target_link_libraries(pendubench_optimizers
  PUBLIC pendubench_core
  PRIVATE Pagmo::pagmo pendubench::nlopt pendubench::ipopt pendubench_warnings)

# experiments/: cli/ (subcommands), suite/ (schema, runner, merge), analysis/ (statistics, report),
# paper/ (the paper job), io/ (files written and read); cli/main.cc is the binary.
file(GLOB EXPERIMENT_SOURCES CONFIGURE_DEPENDS experiments/*/*.cc)
list(FILTER EXPERIMENT_SOURCES EXCLUDE REGEX ".*/cli/main\\.cc$")
add_library(pendubench_experiments STATIC ${EXPERIMENT_SOURCES})
pendubench_unity(pendubench_experiments)
target_link_libraries(pendubench_experiments
  PUBLIC pendubench_optimizers nlohmann_json::nlohmann_json pendubench::cli11
  PRIVATE pendubench_warnings)

string(TOUPPER "${CMAKE_BUILD_TYPE}" BUILD_TYPE_UPPER)
target_compile_definitions(pendubench_experiments PRIVATE
  PENDUBENCH_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
  PENDUBENCH_CXX_FLAGS="${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${BUILD_TYPE_UPPER}}"
  PENDUBENCH_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
  PENDUBENCH_LIBRARY_VERSIONS="SUNDIALS ${SUNDIALS_VERSION}, NLopt ${NLopt_VERSION}, pagmo ${Pagmo_VERSION}, Ipopt ${IPOPT_VERSION}, toml++ ${tomlplusplus_VERSION}")

# The git commit of the source the binary is built from (experiments/cli/build_info.cc), refreshed at
# every build; the header changes only when the commit or the tree's state does.
add_custom_target(pendubench_git_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/git_info.h
          -P ${CMAKE_SOURCE_DIR}/cmake/GitInfo.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/git_info.h)
add_dependencies(pendubench_experiments pendubench_git_info)
set_source_files_properties(experiments/cli/build_info.cc PROPERTIES INCLUDE_DIRECTORIES ${CMAKE_BINARY_DIR}/generated)

add_executable(pendubench experiments/cli/main.cc)
target_link_libraries(pendubench PRIVATE pendubench_experiments pendubench_warnings)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(PENDUBENCH_BENCHMARKS)
  add_subdirectory(bench)
endif()

include(cmake/Install.cmake)

# python/: the pybind11 module and the Python package, assembled in build/python (README: Python).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)  # Debian's, with python3-numpy/scipy/pandas; not a PATH shim
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 CONFIG QUIET)
# Not in a sanitized build: the interpreter would need the sanitizer runtime preloaded.
if(Python3_FOUND AND pybind11_FOUND AND NOT PENDUBENCH_SANITIZE)
  add_subdirectory(python)
endif()
