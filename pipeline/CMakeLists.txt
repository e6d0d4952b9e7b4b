# drape_pipeline: scene files, OBJ caches and manifests, the stage jobs; and the drape
# executable. Depends on drape_sim and drape_render.
find_package(tomlplusplus REQUIRED)
find_package(tinyobjloader CONFIG REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(assimp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)
# stb_image_write: the environment image a saved draw list carries (Debian's libstb)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

add_library(drape_pipeline
  cache/cache_reader.cpp
  cache/manifest.cpp
  draw/data_map.cpp
  draw/draw_scene.cpp
  draw/true_outline.cpp
  jobs/catalogue.cpp
  jobs/catalogue_manifest.cpp
  jobs/compare.cpp
  jobs/executor.cpp
  jobs/golden.cpp
  jobs/render.cpp
  jobs/run.cpp
  jobs/stretch_study.cpp
  jobs/cusick.cpp
  jobs/study.cpp
  cache/obj_cache.cpp
  io/aama_import.cpp
  io/atomic_file.cpp
  io/dxf_groups.cpp
  io/draw_list_export.cpp
  io/mesh_export.cpp
  io/mesh_import.cpp
  io/outline_import.cpp
  jobs/progress.cpp
  jobs/simulate.cpp
  jobs/thread_governor.cpp
  scene/bodies.cpp
  scene/body_measurements.cpp
  scene/build_simulation.cpp
  scene/fabric_file.cpp
  scene/pattern_file.cpp
  scene/garmentcode_file.cpp
  scene/scene.cpp
  scene/scene_key.cpp
)
target_include_directories(drape_pipeline PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drape_pipeline
  PUBLIC drape_sim drape_render nlohmann_json::nlohmann_json
  PRIVATE tomlplusplus::tomlplusplus tinyobjloader::tinyobjloader_double assimp::assimp PkgConfig::YAML PkgConfig::STB)

add_executable(drape main.cpp
  cli/catalogue_command.cpp
  cli/pattern_command.cpp
  cli/picture_commands.cpp
  cli/regression_commands.cpp
  cli/stage_commands.cpp
  cli/study_commands.cpp
  cli/subcommand.cpp)
target_compile_definitions(drape PRIVATE DRAPE_VERSION="${PROJECT_VERSION}")
target_link_libraries(drape PRIVATE drape_pipeline CLI11::CLI11)
# the executable sits at the top of the build tree: build/drape
set_target_properties(drape PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
