// `drape cusick` (alias `drape-test`): a Cusick drape test (BS 5058 / ISO 9073-9) of fabric presets. A
// circular specimen lies centred on a support disc and falls into folds; seen from
// above, its shadow gives the drape coefficient DC = (A_shadow - A_disc) /
// (A_specimen - A_disc) (1: stiff, stays flat; 0: hangs straight down) and the number
// of nodes (folds) around the edge.
#pragma once

#include <string>
#include <vector>

#include "pipeline/scene/scene.h"
#include "render/gl/renderer.h"
#include "render/image/image.h"

namespace drape {

/// The shadow of a mesh seen from above (+y), projected onto the x-z plane and rasterised
/// at `cell_m` around (center_x_m, center_z_m): a cell is covered when its centre lies in a
/// projected triangle.
struct Shadow {
  Real cell_m = 0;
  int size = 0;                          ///< cells per side, the support's centre in the middle
  std::vector<std::uint8_t> covered;     ///< size x size, row-major (x along a row, z down the rows)
  Real area_m2() const;
  /// The outermost covered radius (m) along the direction phi (rad, from +x towards +z).
  Real outer_radius_m(Real phi_rad) const;
};

/// Rasterises the shadow of triangles `tris` at positions `x` (3 x N). `half_width_m`:
/// half the square's side around the centre. Throws std::invalid_argument for a
/// non-positive cell or half width.
Shadow shadow_of(const Matrix3X& x, const Eigen::Matrix<Index, 3, Eigen::Dynamic>& tris, Real center_x_m,
                 Real center_z_m, Real half_width_m, Real cell_m);

/// Nodes of a shadow: peaks of its outer radius around the centre (720 directions,
/// smoothed over 5 degrees) that stand at least `min_prominence_m` above the lowest
/// radius on either side before a higher peak.
int count_nodes(const Shadow& shadow, Real min_prominence_m);

/// DC = (shadow - disc) / (specimen - disc), areas in m^2. Throws std::invalid_argument
/// unless specimen > disc > 0.
Real drape_coefficient(Real shadow_area_m2, Real disc_area_m2, Real specimen_area_m2);

struct CusickOptions {
  std::vector<std::string> fabrics;  ///< preset names (scenes/fabrics/<name>.toml beside the scene)
  Real support_radius_m = 0.09;      ///< the support disc's radius (Cusick: 18 cm across)
  Real min_prominence_m = 0.005;     ///< a node stands at least this far out
  bool quiet = false;
  std::string output_dir;            ///< overrides the scene's output folder when not empty
  bool pictures = true;              ///< drapes.png: each specimen rendered from above and at three quarters
  /// Runs per preset (1..20). Repeat k > 1 lays the specimen off the support's centre by
  /// repeat_shift_m times (1 + (k - 2) / 3) (whole thirds: 1, 1, 1, 2, 2, 2, ...) in the
  /// direction (k - 2) x 120 degrees from +x towards +z, as a drape meter's specimens are
  /// placed within a millimetre or two: the fold pattern a specimen buckles into depends on
  /// such details, and the mean over repeats is the less grid- and path-bound number.
  int repeats = 1;
  Real repeat_shift_m = 0.001;  ///< the last run's shift at most 0.01 m
};

/// The offset (x, z; m) of repeat k (1-based) of CusickOptions: (0, 0) for the first.
Vec2 cusick_repeat_shift_m(int k, Real shift_m);

/// One preset's result, measured on the scene's last state (over its repeats: the mean
/// drape coefficient, the first repeat's nodes and drop, the largest speed and stretch).
struct CusickRow {
  std::string fabric;
  Real bending_length_weft_cm = 0, bending_length_warp_cm = 0;  ///< (B / w g)^(1/3)
  Real drape_coefficient = 0;
  int nodes = 0;
  Real lowest_drop_m = 0;    ///< how far the specimen's lowest point fell below the support
  Real max_speed_m_s = 0;    ///< at the end: near 0 when it has settled
  Real max_stretch_pct = 0;
  std::vector<Real> repeat_dc;    ///< each repeat's drape coefficient, in order
  std::vector<int> repeat_nodes;  ///< each repeat's nodes
};

/// The two views of drapes.png, kCusickView pixels square each: from straight above
/// (orthographic, the shadow's square: x to the right, z down, as in shadows.png) and
/// from a three-quarter view 35 degrees above the floor, both lit as the scene's
/// frames are (make_scene_look), the top view without the key light's shadow.
inline constexpr int kCusickView = 320;
enum class CusickView { top, three_quarter };
/// Renders one specimen's state x (3 x N) of `model` in the scene; `center_x_m`,
/// `center_z_m` and `half_width_m` give the top view's square (the shadow's).
render::Image render_cusick_view(render::Renderer& renderer, const SceneDesc& scene, const ClothModel& model,
                                 const Matrix3X& x, CusickView view, Real center_x_m, Real center_z_m,
                                 Real half_width_m);

/// Runs the scene (a garment or sheet resting on a support) once per preset (the
/// preset's quantities replace the scene's; what the preset leaves out, such as damping
/// and friction, stays the scene's) for the scene's duration, and writes
/// `<output>/drape_test/table.md`, `table.csv`, `shadows.png` (each specimen's shadow
/// from above, the support's outline drawn, labelled) and, with `pictures`,
/// `drapes.png` (each specimen rendered from above over its three-quarter view, a
/// column per preset, labelled), each atomically. Returns the rows. Throws SceneError for
/// a preset that cannot be read, std::invalid_argument for
/// an empty list or a support larger than the specimen, DivergenceError when a run
/// diverges.
std::vector<CusickRow> run_cusick(const SceneDesc& scene, const CusickOptions& options);

}  // namespace drape
