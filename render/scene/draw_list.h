// DrawList: a GL-free description of one picture (meshes, materials, lights, camera).
// The renderer draws it; it knows nothing of where the meshes came from.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "render/image/image.h"
#include "render/image/vec3f.h"

namespace drape::render {

/// Surface appearance. Colours are linear RGB in [0, 1].
struct Material {
  Vec3f front_linear = Vec3f(0.8f, 0.8f, 0.8f);  ///< albedo of front faces
  Vec3f back_linear = Vec3f(0.8f, 0.8f, 0.8f);   ///< albedo of back faces (two-sided meshes)
  float specular = 0.04f;   ///< Blinn-Phong specular weight
  float shininess = 24.0f;  ///< Blinn-Phong exponent
  bool unlit = false;       ///< output front_linear as is (for tests and emissive props)
  int texture = -1;         ///< index into DrawList::textures multiplying the front albedo; -1 none
  float texture_tile_m = 0.1f;  ///< one repeat of the texture covers this many uv units (m of pattern)
};

/// A triangle mesh. N vertices, T triangles; positions in m.
struct Mesh {
  std::vector<float> positions;     ///< 3N
  std::vector<float> normals;       ///< 3N, or empty: smooth normals are computed
  std::vector<float> uvs;           ///< 2N or empty (needed by a textured material)
  std::vector<float> colors;        ///< 3N linear RGB albedo (both sides) or empty: the material's
  std::vector<std::uint32_t> indices;  ///< 3T, counter-clockwise front faces
  int material = 0;                 ///< index into DrawList::materials
  bool two_sided = false;           ///< back faces lit with their own (flipped) normal
  bool casts_shadow = true;
};

/// A directional light. direction points from the light into the scene.
struct Light {
  Vec3f direction = Vec3f(0, -1, 0);
  Vec3f color_linear = Vec3f(1, 1, 1);  ///< radiance scale per channel
  bool casts_shadow = false;            ///< at most one light casts a shadow
};

/// Pinhole or orthographic camera; positions in m.
struct Camera {
  Vec3f position = Vec3f(0, 1, 3);
  Vec3f target = Vec3f(0, 1, 0);
  Vec3f up = Vec3f(0, 1, 0);
  float fov_y_deg = 35.0f;         ///< vertical field of view (perspective)
  bool orthographic = false;
  float ortho_half_height_m = 1.0f;  ///< half the visible height (orthographic)
  float near_m = 0.0f, far_m = 0.0f; ///< clip planes; 0 = fitted to the scene
};

struct DrawList {
  std::vector<Mesh> meshes;
  std::vector<Material> materials;
  std::vector<Image> textures;  ///< sRGB images, repeated (mipmapped, anisotropic where offered)
  std::vector<Light> lights;
  Camera camera;
  Vec3f background_linear = Vec3f(0.18f, 0.19f, 0.21f);
  Vec3f ambient_linear = Vec3f(0.08f, 0.08f, 0.09f);  ///< added to every lit surface, times albedo
};

/// Axis-aligned box, m.
struct Box {
  Vec3f min = Vec3f::Constant(1e30f), max = Vec3f::Constant(-1e30f);
  void extend(const Vec3f& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  bool empty() const { return (min.array() > max.array()).any(); }
};

/// Bounding box of every vertex of the given meshes (all when `only_shadow_casters` is false).
Box bounds(const DrawList& list, bool only_shadow_casters = false);

/// Smooth area-weighted vertex normals of a mesh (3N), zero where undefined.
std::vector<float> smooth_normals(const Mesh& mesh);

/// Names accepted by camera_preset(): front, back, left, right, side (= right),
/// three_quarter, detail (the top third of the box, closer).
std::vector<std::string> camera_preset_names();

/// A camera looking along -direction (direction points from the target to the camera)
/// at the box's centre, far enough that the whole box fits the frame, with 8 % margin.
Camera camera_framing(const Vec3f& direction, const Box& box, float aspect, float fov_y_deg);

/// A camera on an orbit around the box: azimuth 0 from the front (+z), 90 from the right
/// (+x); elevation above the horizontal; each framing the whole box (turntables).
Camera camera_orbit(const Box& box, float azimuth_deg, float elevation_deg, float aspect, float fov_y_deg);

/// A perspective camera named front, back, left, right or three_quarter, looking at the
/// centre of `box` from that side, slightly above, far enough for the box to fill the
/// view of the given aspect (width / height) and vertical field of view.
/// Throws std::invalid_argument for an unknown name.
Camera camera_preset(const std::string& name, const Box& box, float aspect, float fov_y_deg);

/// The default studio lights: a shadow-casting key from the front left above, a dim
/// fill from the right, and a rim light from behind.
std::vector<Light> studio_lights();

}  // namespace drape::render
