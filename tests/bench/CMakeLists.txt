# Google Benchmark programs (cmake -DDRAPE_BUILD_BENCHMARKS=ON). None asserts a time.
find_package(benchmark REQUIRED)
add_executable(bench_step bench_step.cpp)
target_include_directories(bench_step PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_step PRIVATE drape_pipeline benchmark::benchmark)
target_compile_definitions(bench_step PRIVATE DRAPE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_render bench_render.cpp)
target_include_directories(bench_render PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_render PRIVATE drape_render benchmark::benchmark)

add_executable(bench_contact bench_contact.cpp)
target_include_directories(bench_contact PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_contact PRIVATE drape_pipeline benchmark::benchmark)
target_compile_definitions(bench_contact PRIVATE DRAPE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_garment bench_garment.cpp)
target_include_directories(bench_garment PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_garment PRIVATE drape_pipeline benchmark::benchmark)
target_compile_definitions(bench_garment PRIVATE DRAPE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
