cmake_minimum_required(VERSION 3.20)
project(drape VERSION 0.1.0 LANGUAGES CXX)

option(DRAPE_BUILD_TESTS "Build the GoogleTest suite (run with ctest)" ON)
option(DRAPE_BUILD_BENCHMARKS "Build the Google Benchmark programs in tests/bench" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
add_compile_options(-Wall -Wextra -Wpedantic)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_subdirectory(sim)
add_subdirectory(render)
add_subdirectory(pipeline)

if(DRAPE_BUILD_TESTS OR DRAPE_BUILD_BENCHMARKS)
  enable_testing()
  add_subdirectory(tests)
endif()
