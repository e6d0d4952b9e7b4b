// A draw list written out for another renderer (tests/bench/blender_reference.py): the same
// meshes, materials, lights and camera that drape draws, to compare pictures of one frame.
#pragma once

#include <filesystem>

#include "render/gl/renderer.h"

namespace drape {

/// The equirectangular image the draw list's environment harmonics were taken from (none:
/// no environment), turned by rotation_deg about +y and scaled by intensity as the scene says.
struct EnvironmentSource {
  const render::Environment* image = nullptr;
  float rotation_deg = 0, intensity = 1;
};

/// Writes `dir`/scene.json (camera, picture size, lights, ambient and background, exposure
/// and tone curve, materials, and per mesh its OBJ file, material, sidedness and subdivision
/// levels) and `dir`/mesh_N.obj (positions in m, normals and uvs when the mesh has them),
/// with an environment image also `dir`/environment.hdr (Radiance RGBE) and its rotation and
/// intensity in scene.json, each file atomically. Per-vertex colours (data maps) and
/// textures are not written. Throws std::runtime_error when a file cannot be written.
void write_draw_list(const render::DrawList& list, const render::RenderSettings& settings,
                     const std::filesystem::path& dir, const EnvironmentSource& environment = {});

}  // namespace drape
