# Tests (GoogleTest through CTest) and, with DRAPE_BUILD_BENCHMARKS, the benchmarks.
if(DRAPE_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)

  find_package(PkgConfig REQUIRED)
  pkg_check_modules(LIBAV_TEST REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil)
  add_library(drape_test_support STATIC support/test_support.cpp support/sim_models.cpp support/mp4_probe.cpp)
  target_include_directories(drape_test_support PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(drape_test_support PUBLIC drape_pipeline GTest::gtest PkgConfig::LIBAV_TEST)
  target_compile_definitions(drape_test_support PUBLIC
    DRAPE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DRAPE_EXE="$<TARGET_FILE:drape>")

  # one executable per area; each test case is its own CTest test
  function(drape_test name)
    add_executable(${name} ${ARGN})
    target_link_libraries(${name} PRIVATE drape_test_support GTest::gtest_main)
    add_dependencies(${name} drape)
    # ctest -j2 already runs two tests at once: one OpenMP thread each, or the spinning
    # threads of two processes fight over the two cores (tests that need threads set it)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 ENVIRONMENT OMP_NUM_THREADS=1)
  endfunction()

  drape_test(sim_tests
    sim/test_assembly.cpp
    sim/test_cloth_builder.cpp
    sim/test_contact.cpp
    sim/test_det_math.cpp
    sim/test_diagnostics.cpp
    sim/test_explicit_bending.cpp
    sim/test_fabric.cpp
    sim/test_forces.cpp
    sim/test_integrators.cpp
    sim/test_linalg.cpp
    sim/test_membrane.cpp
    sim/test_leapfrog.cpp
    sim/test_mesh_contact.cpp
    sim/test_pattern.cpp
    sim/test_repulsion.cpp
    sim/test_stability_edges.cpp
    sim/test_welds.cpp)
  # counts heap allocations with a replaced operator new, so it gets its own program
  drape_test(sim_allocation_tests sim/test_no_allocation.cpp)
  drape_test(pipeline_tests
    pipeline/test_aama_import.cpp
    pipeline/test_catalogue.cpp
    pipeline/test_cloth_look.cpp
    pipeline/test_data_map.cpp
    pipeline/test_architecture.cpp
    pipeline/test_cusick.cpp
    pipeline/test_executor.cpp
    pipeline/test_garment.cpp
    pipeline/test_garmentcode.cpp
    pipeline/test_golden.cpp
    pipeline/test_mesh_import.cpp
    pipeline/test_obj_cache.cpp
    pipeline/test_resume.cpp
    pipeline/test_outline_import.cpp
    pipeline/test_render_stage.cpp
    pipeline/test_scene_errors.cpp
    pipeline/test_simulate.cpp
    pipeline/test_stretch_study.cpp
    pipeline/test_study.cpp
    pipeline/test_thread_governor.cpp
    pipeline/test_true_outline.cpp)
  # the bad-input corpus (tests/corpus/bad_inputs.toml), read with toml++: one test per case
  drape_test(corpus_tests pipeline/test_bad_input_corpus.cpp)
  find_package(tomlplusplus REQUIRED)
  target_link_libraries(corpus_tests PRIVATE tomlplusplus::tomlplusplus)
  # the readers' fuzz harnesses (tests/fuzz), built by clang in a tree of their own and run
  # for 10 s each from the committed seeds (a minute in all; docs/fuzzing.md for long runs)
  find_program(DRAPE_CLANGXX NAMES clang++-14 clang++)
  if(DRAPE_CLANGXX)
    add_test(NAME Fuzz.EachReaderForTenSecondsFindsNothing
             COMMAND bash ${PROJECT_SOURCE_DIR}/tests/fuzz/run.sh ${CMAKE_BINARY_DIR}/fuzz 10)
    # (a high cost: ctest -j starts it first, its build beside the other tests)
    set_tests_properties(Fuzz.EachReaderForTenSecondsFindsNothing PROPERTIES TIMEOUT 1200 COST 10000
                         ENVIRONMENT "CXX_FUZZ=${DRAPE_CLANGXX}")
  else()
    message(WARNING "clang++ not found: the fuzz test fails until clang-14 and libclang-rt-14-dev are installed "
                    "(pipeline/setup.sh)")
    add_test(NAME Fuzz.EachReaderForTenSecondsFindsNothing
             COMMAND sh -c "echo 'clang++ is missing: run pipeline/setup.sh (clang-14, libclang-rt-14-dev)'; exit 1")
  endif()
  # the Slurm executor on a single-node cluster started for the test (tests/slurm/)
  add_test(NAME Slurm.CatalogueOnASingleNodeClusterMatchesTheLocalPool
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/slurm/catalogue_on_slurm.sh $<TARGET_FILE:drape>)
  set_tests_properties(Slurm.CatalogueOnASingleNodeClusterMatchesTheLocalPool PROPERTIES TIMEOUT 300 RUN_SERIAL FALSE)
  # the FBX import test writes its file with assimp's exporter
  find_package(assimp REQUIRED)
  target_link_libraries(pipeline_tests PRIVATE assimp::assimp)
  drape_test(scene_tests scenes/test_bundled_scenes.cpp)
  drape_test(render_tests render/test_renderer.cpp render/test_compare.cpp render/test_mp4.cpp render/test_plot.cpp
             render/test_subdivision.cpp render/test_weave.cpp)
endif()

if(DRAPE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
