# drape_sim: the particle cloth model; depends on Eigen and OpenMP only (no GL, no file
# formats). OpenMP runs the mesh contact loop across particles.
add_library(drape_sim
  assembly/assembly.cpp
  builder/cloth_builder.cpp
  collision/analytic_colliders.cpp
  collision/mesh_collider.cpp
  collision/surface_contact.cpp
  collision/mesh_grid.cpp
  collision/moving_body.cpp
  collision/self_contact.cpp
  collision/triangle_mesh.cpp
  constraints/strain_limit.cpp
  fabric/fabric.cpp
  forces/bend_force.cpp
  forces/repulsion.cpp
  forces/seam_force.cpp
  core/diagnostics.cpp
  core/welds.cpp
  forces/air_drag.cpp
  forces/hold_force.cpp
  forces/gravity.cpp
  forces/spring_force.cpp
  forces/membrane_force.cpp
  integrators/euler.cpp
  integrators/implicit.cpp
  integrators/leapfrog.cpp
  integrators/merson.cpp
  integrators/rk4.cpp
  integrators/registry.cpp
  linalg/block_csr.cpp
  linalg/amg.cpp
  linalg/block_kernels.cpp
  linalg/pcg.cpp
  linalg/system_matrix.cpp
  mesh/dress_form.cpp
  mesh/grid.cpp
  pattern/outline.cpp
  pattern/panel_grid.cpp
  pattern/seam.cpp
  simulator.cpp
)
target_include_directories(drape_sim PUBLIC ${PROJECT_SOURCE_DIR})
find_package(OpenMP REQUIRED)
target_link_libraries(drape_sim PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)
