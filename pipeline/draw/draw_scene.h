// Turns a scene and a cache frame into the renderer's GL-free draw list.
#pragma once

#include "pipeline/cache/obj_cache.h"
#include "pipeline/scene/scene.h"
#include "render/scene/draw_list.h"

namespace drape {

/// The parts of a picture that stay the same for every frame of a scene: colliders,
/// the ground, materials, lights and the camera.
struct SceneLook {
  render::DrawList base;   ///< everything but the cloth and the moving bodies
  int cloth_material = 0;  ///< material index of the cloth
  /// Bodies with keyframes: the mesh in the body's frame and its poses.
  struct Moving {
    render::Mesh mesh;
    std::vector<BodyKeyframe> keyframes;
  };
  std::vector<Moving> moving;
  /// Deforming bodies (mesh sequences): the mesh's faces and its vertices over time.
  struct Deforming {
    render::Mesh mesh;
    std::vector<BodyFrame> frames;
  };
  std::vector<Deforming> deforming;
};

/// IEC 61966-2-1 sRGB decoding of one channel in [0, 1].
float srgb_to_linear(float c);

/// Builds the colliders (a tessellated sphere, a ground quad at each plane), the floor
/// under the scene when [render] ground is on and no plane is present, the studio
/// lights and the camera: the scene's explicit camera, or `camera` (a preset name,
/// the scene's own when empty) framing `cloth_bounds` and the spheres for the given
/// aspect (width / height).
SceneLook make_scene_look(const SceneDesc& scene, const render::Box& cloth_bounds,
                          const std::string& camera, float aspect);

/// The look plus this frame's cloth, two-sided, with the cache's normals, and the
/// moving bodies at their pose at t_s (the frame's time, s).
render::DrawList make_draw_list(const SceneLook& look, const MeshFrame& frame, Real t_s = 0);

}  // namespace drape
