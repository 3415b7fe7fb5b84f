# A project outside pendubench that uses its installed CMake package (tests/install/run.sh).
cmake_minimum_required(VERSION 3.22)
project(pendubench_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(pendubench REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE pendubench::experiments)
