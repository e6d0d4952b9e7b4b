# The fuzz harnesses: libFuzzer with AddressSanitizer and UndefinedBehaviorSanitizer, built
# by Debian's clang in a build tree of their own (tests/fuzz/run.sh), from the readers'
# sources only (sim/, the scene, pattern, outline, cache and catalogue readers): no GL, no
# FFmpeg. docs/fuzzing.md says how to run them.
cmake_minimum_required(VERSION 3.20)
project(drape_fuzz CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
get_filename_component(ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(tinyobjloader CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)  # the scene reader checks an environment image

set(SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -O1)
file(GLOB_RECURSE SIM_SOURCES "${ROOT}/sim/*.cpp")
add_library(drape_readers STATIC
  ${SIM_SOURCES}
  ${ROOT}/render/image/environment.cpp
  ${ROOT}/render/scene/draw_list.cpp
  ${ROOT}/render/scene/subdivision.cpp
  ${ROOT}/pipeline/cache/obj_cache.cpp
  ${ROOT}/pipeline/io/aama_import.cpp
  ${ROOT}/pipeline/io/atomic_file.cpp
  ${ROOT}/pipeline/io/dxf_groups.cpp
  ${ROOT}/pipeline/io/outline_import.cpp
  ${ROOT}/pipeline/jobs/catalogue_manifest.cpp
  ${ROOT}/pipeline/scene/body_measurements.cpp
  ${ROOT}/pipeline/scene/fabric_file.cpp
  ${ROOT}/pipeline/scene/pattern_file.cpp
  ${ROOT}/pipeline/scene/garmentcode_file.cpp
  ${ROOT}/pipeline/scene/scene.cpp
  ${ROOT}/pipeline/scene/scene_key.cpp)
target_include_directories(drape_readers PUBLIC ${ROOT})
target_compile_options(drape_readers PUBLIC ${SANITIZE} PRIVATE -fsanitize=fuzzer-no-link)
target_link_libraries(drape_readers PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX tomlplusplus::tomlplusplus
                      nlohmann_json::nlohmann_json tinyobjloader::tinyobjloader_double PkgConfig::YAML PkgConfig::STB)

foreach(target scene pattern dxf aama svg obj_cache catalogue measurements)
  add_executable(fuzz_${target} fuzz_${target}.cpp fuzz_support.h)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${target} PRIVATE drape_readers)
endforeach()
# the GarmentCode reader: the pattern harness with a pattern.json (read by its content)
add_executable(fuzz_garmentcode fuzz_pattern.cpp fuzz_support.h)
target_compile_definitions(fuzz_garmentcode PRIVATE DRAPE_FUZZ_PATTERN_FILE="pattern.json")
target_compile_options(fuzz_garmentcode PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_garmentcode PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_garmentcode PRIVATE drape_readers)
