// DrawList: a GL-free description of one picture (meshes, materials, lights, camera).
// The renderer draws it; it knows nothing of where the meshes came from.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "render/image/environment.h"
#include "render/image/image.h"
#include "render/image/vec3f.h"

namespace drape::render {

class LoopSubdivision;

/// Surface appearance. Colours are linear RGB in [0, 1].
struct Material {
  Vec3f front_linear = Vec3f(0.8f, 0.8f, 0.8f);  ///< albedo of front faces
  Vec3f back_linear = Vec3f(0.8f, 0.8f, 0.8f);   ///< albedo of back faces (two-sided meshes)
  /// blinn_phong: albedo x (n.l) plus specular x (n.h)^shininess. cloth: a diffuse base
  /// (albedo x (n.l)), a GGX specular lobe of `roughness` with Schlick's Fresnel from
  /// `specular` (its reflectance at normal incidence) for leather and satin, and a sheen
  /// lobe for the fibres (Estevez and Kulla's "Charlie" distribution of
  /// `sheen_roughness`, Neubelt and Pettineo's visibility) of `sheen` times the albedo's
  /// tint (cloth_brdf() is the formula).
  enum class Shading { blinn_phong, cloth };
  Shading shading = Shading::blinn_phong;
  float specular = 0.04f;   ///< Blinn-Phong specular weight; cloth: the specular lobe's F0
  float shininess = 24.0f;  ///< Blinn-Phong exponent
  float roughness = 0.6f;   ///< cloth: the specular lobe's perceptual roughness (alpha = r^2), 0.02..1
  float sheen = 0.0f;       ///< cloth: the sheen lobe's weight, 0..1
  float sheen_roughness = 0.5f;  ///< cloth: the sheen's roughness, 0.07..1 (low: a narrow rim)
  bool unlit = false;       ///< output front_linear as is (for tests and emissive props)
  int texture = -1;         ///< index into DrawList::textures multiplying the front albedo; -1 none
  float texture_tile_m = 0.1f;  ///< one repeat of the texture covers this many uv units (m of pattern)
  /// index into DrawList::normal_maps perturbing the shading normal; -1 none. Its tangent
  /// frame follows the uvs (x along +u, y along +v, from the screen-space derivatives of
  /// position and uv), its tilts (x, y) scaled by normal_strength (0..4)
  int normal_map = -1;
  float normal_tile_m = 0.004f;  ///< one repeat of the normal map covers this many uv units (m)
  float normal_strength = 1.0f;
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
  /// Drawn after this many levels of Loop subdivision (0..3; LoopSubdivision): positions,
  /// uvs and colours refined by its stencils, smooth normals from the refined positions.
  /// The list keeps the coarse mesh; the renderer keeps the stencils of the last topology.
  int subdivision_levels = 0;
  /// A two-sided sheet drawn this thick, m (0: a sheet of no thickness): two copies of it
  /// half the thickness along each vertex's normal either side, and a rim joining them
  /// along its boundary edges, facing out (thickened_sheet()). After the subdivision.
  float thickness_m = 0;
  /// A backdrop: a surface with no edge of its own to be seen in the picture (the studio
  /// floor, lit to the background's grey). Where no other mesh can reach it is drawn at one
  /// sample a pixel, the multisampled pass kept to the other meshes' rectangle on screen
  /// (Renderer::render); the picture is the same.
  bool backdrop = false;
  /// A closed surface wound counter-clockwise seen from outside (normals outward): its back
  /// faces lie behind its front faces wherever it is seen from outside, so they are not
  /// drawn (back-face culling in every pass). Not for a camera inside it.
  bool closed = false;
  /// Seams that the simulation holds closed: each the two sides' boundary polylines (vertex
  /// indices, 2 or more each). Drawn closed (close_seams(), after the subdivision): the two
  /// sides are separate boundaries whose vertices do not pair up, each refined on its own,
  /// so they part in a thin crack that shows what lies behind.
  std::vector<std::pair<std::vector<std::uint32_t>, std::vector<std::uint32_t>>> seams;
  /// Drawn this much farther from the camera in the depth test only, m (its pixels and its
  /// shading stay where they are): a body under cloth that sinks into it by less than this
  /// between the cloth's particles (a flat triangle across a convex curve) is drawn behind
  /// the cloth. 0: as it is.
  float depth_offset_m = 0;
};

/// A mesh's boundary: the edges of one triangle only, each as its triangle orders it (a to
/// b in the triangle's winding), in the order of their triangles.
std::vector<std::pair<std::uint32_t, std::uint32_t>> boundary_edges(const std::vector<std::uint32_t>& indices);

/// The sheet `m` (smooth normals when it has none) as a closed shell `thickness_m` thick: its
/// vertices moved +t/2 and -t/2 along their normals (both copies keep the winding and the
/// normals, so the back copy shows its back faces from behind), and for every boundary
/// edge (an edge of one triangle) a quad between the copies facing away from that triangle,
/// its vertices the boundary's own, with normals averaged over their two rim edges. Uvs
/// and colours are copied. Throws std::invalid_argument when the arrays disagree.
Mesh thickened_sheet(const Mesh& m, float thickness_m);

/// Closes `coarse`'s seams in `shown` (the mesh drawn: `coarse` itself, or refined by
/// `refined_by`, whose stencils take the coarse vertices to shown's): each side's boundary
/// vertices (in shown: on edges of one triangle, made of that side's coarse vertices alone)
/// moved halfway to the nearest point of the other side's boundary polyline, where that
/// lies within half the seam's mean coarse spacing (a seam left open by more stays open);
/// a vertex on the sides of two seams (a corner where they meet) stays where it is. The
/// two polylines then still cross between their vertices (each bends at its own), so a
/// strip of triangles zips them (each a side's edge and the nearer vertex of the other,
/// wound against the panel's triangle on that edge, so it faces as the panels do), where
/// all three of its vertices closed; the seam's edges are then no longer boundary edges.
/// Returns how many vertices moved. Throws std::invalid_argument for a seam index out of
/// range or a polyline of fewer than 2 vertices.
int close_seams(const Mesh& coarse, const LoopSubdivision* refined_by, Mesh& shown);

/// A directional light. direction points from the light into the scene.
struct Light {
  Vec3f direction = Vec3f(0, -1, 0);
  Vec3f color_linear = Vec3f(1, 1, 1);  ///< radiance scale per channel
  bool casts_shadow = false;            ///< at most one light casts a shadow
  /// The shadow-casting light's angular diameter, degrees (0..60): 0 gives a hard edge
  /// (four bilinear comparisons, about a texel wide); above 0, percentage-closer soft
  /// shadows: a blocker search, then a penumbra as wide as a disc light of that size gives
  /// (2 tan(diameter / 2) times the blocker's distance to the receiver)
  float angular_diameter_deg = 0;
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
  /// tangent-space normal maps, RGB = n * 0.5 + 0.5 in linear 8-bit (weave_normal_map()),
  /// repeated and mipmapped (a weave finer than a pixel averages to the flat normal)
  std::vector<Image> normal_maps;
  std::vector<Light> lights;
  Camera camera;
  Vec3f background_linear = Vec3f(0.18f, 0.19f, 0.21f);
  Vec3f ambient_linear = Vec3f(0.08f, 0.08f, 0.09f);  ///< added to every lit surface, times albedo
  /// Image-based ambient light, added to ambient_linear: an environment's irradiance at the
  /// surface's normal (irradiance_sh(); all zero, the default: none), times albedo
  IrradianceSH environment;
  /// Every lit colour (not unlit materials, not the background) is multiplied by
  /// 2^exposure_ev and, with filmic, mapped by tone_map() (an ACES-like curve: highlights
  /// roll off instead of clipping) before its sRGB encoding.
  float exposure_ev = 0.0f;
  bool filmic = false;
  /// Screen-space ambient occlusion (render/gl/shaders.h, kOcclusionFragment: the formula):
  /// darkens the ambient light and the lights that cast no shadow in folds, creases and the
  /// gap between garment and body, from the depth buffer at half the picture's resolution.
  struct Occlusion {
    bool enabled = false;
    float radius_m = 0.05f;  ///< the reach of the occluders, m (0.001..1)
    float strength = 1.0f;   ///< the obscurance's scale (0..4); 1: a tap on the normal's line counts fully
  };
  Occlusion occlusion;
};

/// The occlusion's bias: a point Q occludes only where the angle between the normal and
/// Q - P is under acos(0.1) (84 degrees), so gently curved surfaces do not darken themselves.
inline constexpr float kOcclusionBias = 0.1f;

/// The cloth shading model's reflected radiance factor for one light (the shader's
/// formula, for tests): the returned value times the light's colour is what a surface of
/// `material` with albedo `albedo` adds, for unit vectors n (normal), l (to the light)
/// and v (to the camera); 0 when n.l <= 0.
Vec3f cloth_brdf(const Material& material, const Vec3f& albedo, const Vec3f& n, const Vec3f& l, const Vec3f& v);
/// The filmic curve, per channel: Narkowicz's fit of the ACES reference rendering
/// transform, x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14), clamped to [0, 1].
Vec3f tone_map(const Vec3f& linear);
/// The linear colour that tone_map() takes to `display` (each channel in [0, 0.999]).
Vec3f inverse_tone_map(const Vec3f& display);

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
