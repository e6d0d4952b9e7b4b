# Google Benchmark programs (cmake -DDRAPE_BUILD_BENCHMARKS=ON). None asserts a time.
find_package(benchmark REQUIRED)

# a benchmark program on one of drape's libraries, with the source folder for its scenes
function(drape_bench name library)
  add_executable(${name} ${name}.cpp)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${library} benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE DRAPE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

drape_bench(bench_step drape_pipeline)
drape_bench(bench_render drape_render)
drape_bench(bench_contact drape_pipeline)
drape_bench(bench_garment drape_pipeline)
drape_bench(bench_catalogue drape_pipeline)
drape_bench(bench_solver drape_pipeline)
