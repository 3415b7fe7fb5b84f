# Fuzz targets for the parsers a user feeds (README.md here). Every build has a replay executable
# per target, run by ctest over the seed inputs and the regression inputs (no clang needed); with
# PENDUBENCH_FUZZ=ON and clang, the libFuzzer binaries too (tests/fuzz/run builds them in
# build-fuzz/ and runs each for a bounded time).
set(src ${PROJECT_SOURCE_DIR})
if(PENDUBENCH_FUZZ)
  # The parsers alone, so that the fuzz build compiles a few files and not the whole project.
  add_library(pendubench_fuzz_parsers STATIC
    ${src}/core/toml_view.cc ${src}/core/format.cc ${src}/core/case.cc ${src}/core/model.cc
    ${src}/core/fourier.cc ${src}/experiments/io/theta_input.cc)
  target_include_directories(pendubench_fuzz_parsers PUBLIC ${src})
  target_link_libraries(pendubench_fuzz_parsers PUBLIC tomlplusplus::tomlplusplus)
  set(parsers pendubench_fuzz_parsers)
else()
  set(parsers pendubench_experiments)
endif()

set(seeds_case ${src}/experiments/cases ${src}/tests/corpus/case)
set(seeds_solution ${src}/tests/corpus/solution ${CMAKE_CURRENT_SOURCE_DIR}/seeds/solution)
set(seeds_theta_list ${CMAKE_CURRENT_SOURCE_DIR}/seeds/theta_list)
set(seeds_format ${CMAKE_CURRENT_SOURCE_DIR}/seeds/format)
set(seeds_suite ${src}/experiments/suites ${src}/tests/corpus/suite)

foreach(target case solution theta_list format suite)
  if(target STREQUAL "suite")
    set(lib pendubench_experiments)
  else()
    set(lib ${parsers})
  endif()
  add_executable(fuzz_${target}_replay fuzz_${target}.cc replay_main.cc)
  target_link_libraries(fuzz_${target}_replay PRIVATE ${lib})
  target_compile_definitions(fuzz_${target}_replay PRIVATE PENDUBENCH_SOURCE_DIR="${src}")
  add_test(NAME fuzz_${target}_replay
           COMMAND fuzz_${target}_replay ${seeds_${target}} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target})
  if(PENDUBENCH_FUZZ)
    add_executable(fuzz_${target} fuzz_${target}.cc)
    target_link_libraries(fuzz_${target} PRIVATE ${lib})
    target_compile_definitions(fuzz_${target} PRIVATE PENDUBENCH_SOURCE_DIR="${src}")
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
