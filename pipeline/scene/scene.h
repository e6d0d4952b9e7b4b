// SceneDesc: everything a scene file says, validated; parse_scene_file() reads one.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/scene/body_measurements.h"
#include "pipeline/scene/scene_error.h"
#include "pipeline/io/mesh_import.h"
#include "sim/collision/moving_body.h"
#include "sim/mesh/dress_form.h"
#include "sim/builder/cloth_builder.h"
#include "sim/integrators/integrator.h"
#include "sim/pattern/seam.h"

namespace drape {

/// The kinds of collider a scene names (`type = "sphere"` ...), parsed once.
enum class ColliderType { sphere, plane, mesh, dress_form };

/// A collider as the scene describes it. A sphere uses center_m and radius_m; a plane
/// point_m and normal.
struct ColliderDesc {
  ColliderType type = ColliderType::sphere;
  /// a triangle-mesh body: an imported mesh or the dress form
  bool is_body() const { return type == ColliderType::mesh || type == ColliderType::dress_form; }
  Vec3 center_m = Vec3::Zero();
  Real radius_m = 0;
  Vec3 point_m = Vec3::Zero();
  Vec3 normal = Vec3::UnitY();
  Real friction = 0;          ///< Coulomb friction coefficient, dimensionless
  Real offset_m = 0;          ///< distance kept between the surface and the particles, m
  /// bodies: the body's vertices also push the cloth's triangles out (MeshCollider::
  /// set_surface_contact), not only its faces the particles
  bool surface_contact = true;
  /// its penalty: the pressure per metre of depth inside the offset (SurfaceContactForce), N/m^3
  Real surface_stiffness_N_per_m3 = 1e6;
  // type "mesh": the body file (resolved against the scene's folder), its placement and
  // the contact grid's cells per axis (0: automatic)
  std::string file;
  BodyPlacement placement;
  std::array<Index, 3> cells{0, 0, 0};
  DressFormSpec dress_form;   ///< type "dress_form": its measurements
  std::vector<BodyKeyframe> keyframes;  ///< mesh and dress form: poses over time (empty: at rest)
  /// type "mesh": a deforming body, (t_s, file) frames of one topology, files resolved
  /// against the scene's folder (empty: a rigid body in `file`; else `file` is the first)
  std::vector<std::pair<Real, std::string>> sequence;
  int index = 0;      ///< its place in [[colliders]], for messages
  int file_line = 0;  ///< the scene line of `file` (or `sequence`), for messages
  /// type "mesh": `measurements = "body.yaml"`, the body's measurements (cm), read
  std::optional<BodyMeasurements> measurements;
};

/// How a fabric reflects light under the cloth shading model (a fabric file's [look]
/// table, dimensionless; render::Material's fields of the same names). The defaults are a
/// matte woven.
struct FabricLook {
  Real roughness = 0.8;        ///< the specular lobe's perceptual roughness, 0.02..1
  Real specular = 0.04;        ///< its reflectance at normal incidence (F0), 0..1
  Real sheen = 0.3;            ///< the fibres' sheen lobe's weight, 0..1
  Real sheen_roughness = 0.5;  ///< its roughness, 0.07..1 (low: a narrow, bright rim)
  /// weave = "none" (default), "plain" or "twill": a normal map of the threads
  /// (render::weave_normal_map) tiled on the pattern's uvs, one repeat every weave_repeat_m
  /// (2 threads each way for plain, 4 for twill), its tilts times weave_strength
  std::string weave = "none";
  Real weave_repeat_m = 0.002;  ///< m, 1e-4..0.1
  Real weave_strength = 1;      ///< 0..4
};

/// How the render stage draws the scene ([render] table). Colours are sRGB in [0, 1].
struct RenderDesc {
  int width_px = 1280;             ///< frame width, even (H.264 yuv420p)
  int height_px = 720;             ///< frame height, even
  int msaa = 4;                    ///< samples per pixel: 1, 2 or 4
  bool shadows = true;
  bool ground = true;              ///< draw a floor (at a plane collider, or under the scene)
  std::string camera = "three_quarter";   ///< preset, unless camera_position_m is given
  std::optional<Vec3> camera_position_m;  ///< explicit camera: position ...
  Vec3 camera_target_m = Vec3::Zero();    ///< ... the point it looks at ...
  Vec3 camera_up = Vec3::UnitY();         ///< ... and its up direction
  Real fov_deg = 35;               ///< vertical field of view, degrees
  Vec3 cloth_front_srgb = Vec3(0.72, 0.25, 0.22);
  Vec3 cloth_back_srgb = Vec3(0.85, 0.78, 0.70);
  Vec3 collider_srgb = Vec3(0.62, 0.64, 0.68);
  Vec3 ground_srgb = Vec3(0.55, 0.55, 0.53);
  Vec3 background_srgb = Vec3(0.42, 0.45, 0.50);
  int video_crf = 18;              ///< x264 constant rate factor, 0-51 (lower is better)
  /// shading = "cloth" (default): the cloth drawn with the cloth model and `cloth_look` (the
  /// fabric preset's [look], the scene's cloth_* keys over it); "blinn_phong": one
  /// Blinn-Phong lobe for every fabric
  bool cloth_shading = true;
  FabricLook cloth_look;
  Real exposure_ev = 0;            ///< lit colours times 2^exposure_ev, stops
  Real key_light_diameter_deg = 10; ///< the key light's angular size, degrees (0: a hard shadow edge)
  bool filmic = true;              ///< tone_map = "filmic" (default): the ACES-like curve; "none": clipped
  bool ambient_occlusion = true;   ///< screen-space ambient occlusion in folds and gaps
  Real occlusion_radius_m = 0.05;  ///< its occluders' reach, m
  Real occlusion_strength = 1.0;   ///< its scale, 0..4
  /// bodies (mesh colliders, the dress form, spheres) drawn this much farther from the
  /// camera in the depth test, m: cloth that sinks into a body between its particles by
  /// less than this is drawn in front of it (for the pictures only)
  Real body_depth_offset_m = 0.005;
  /// frame_over = "last" (default): a preset camera frames the last cached frame's cloth and
  /// the spheres (the settled garment); "clip": the cloth over every frame, the spheres and
  /// the bodies
  bool frame_last = true;
  /// backdrop = "studio" (default): a seamless light-grey backdrop whose floor, lit, comes
  /// out the same grey (no horizon); "horizon": the floor meets the background
  bool studio_backdrop = true;
  int display_subdivision = 1;
  /// cloth_edges = "outline" (default): a garment's free edges drawn on its pattern's
  /// outline (the clipped grid's steps smoothed away, pipeline/draw/true_outline.h);
  /// "mesh": as simulated
  bool cloth_edges_outline = true;
  /// cloth_thickness_m: the cloth drawn this thick (a rim along its edges), m; absent: the
  /// fabric's thickness_m (0, a sheet of no thickness, where the fabric gives none)
  std::optional<Real> cloth_thickness_m;  ///< the cloth drawn after this many levels of Loop subdivision, 0..2
  /// environment = "studio" (default): the bundled studio environment
  /// (render::studio_environment()); "none": the constant ambient light; else an
  /// equirectangular HDR image (environment_file, resolved) whose irradiance lights every
  /// surface in place of the constant ambient light
  bool studio_environment = true;
  std::string environment_file;
  Real environment_intensity = 1;     ///< its radiance scale, dimensionless
  Real environment_rotation_deg = 0;  ///< its turn about +y, degrees
};

/// One panel of a garment's pattern, as its pattern file gives it.
struct PanelDesc {
  Outline outline;                  ///< validated, counter-clockwise, curves flattened
  std::string outline_file;         ///< the DXF or SVG its outline came from (resolved; empty: points_m)
  /// from_aama: the piece's notches as outline points (notch k: [k-1]), for seams given
  /// by notches; empty for other panels
  std::vector<Index> notch_points;
  std::vector<Index> turn_points;   ///< from_aama: the edges' ends (edge k starts at [k-1])
  std::optional<Corners> corners;   ///< 4-boundary corners (outline points); none: automatic
  Real grain_deg = 0;               ///< the grain line's (warp's) angle to the pattern's y axis, degrees
  PanelPlacement placement;
  std::vector<std::string> pin_edges;  ///< edges whose particles are pinned where placed
  /// outer_side = "winding": the outline's winding tells its outer side (counter-clockwise:
  /// +z, clockwise: -z, as GarmentCode writes back panels); a clockwise outline is then
  /// mirrored (x -> -x, its points' order kept, so its edges walk as written) and its flat
  /// placement turned over about the pattern's y axis, so that it lands where given with
  /// its outer side on the -z side. false (outer_side = "+z", the default): the outer side
  /// is +z, and a clockwise outline is reversed (its edges then walk the other way).
  bool outer_by_winding = false;
  bool mirrored = false;            ///< outer_by_winding and clockwise: mirrored as above
  Vec3 rotation_deg = Vec3::Zero(); ///< a flat placement's rotation as given, degrees about x, y, z
  /// placement type "around": a cylinder around the dress form at a named level, fixed
  /// when the simulation is built (`placement` holds the result then)
  struct Around {
    std::string part;        ///< "legs", "hip", "waist", "bust", "shoulder", "neck"
    Real pattern_y_m = 0;    ///< the pattern's y that goes to the part's height, m
    Real clearance_m = 0.02; ///< the cylinder's radius over the body's at that height, m
    Real centre_deg = 0;     ///< where the panel's middle goes, degrees from +z towards +x
    std::string key;         ///< where it was given: the key ("panels[0].placement") and line
    int line = 0;
  };
  std::optional<Around> around;
};

/// A garment: its pattern (panels and seams), how the panels are meshed, and the
/// two-stage assembly ([garment] and [assembly] tables, and the pattern file).
struct GarmentDesc {
  std::string pattern_file;
  std::string pattern_text;          ///< the pattern file's bytes (part of the scene's hash)
  std::vector<PanelDesc> panels;
  std::vector<SeamSpec> seams;
  enum class Mesh { coons, uniform };
  Mesh mesh = Mesh::coons;           ///< mesh = "coons" (the 4-boundary grid) or "uniform"
  Real spacing_m = 0.01;             ///< node spacing, m
  int smoothing = 0;                 ///< Laplacian sweeps of a Coons grid's interior
  Real flatten_tolerance_m = 0.001;  ///< curves flattened to within this, m
  /// off_grain_cells: what a cell gets whose links cannot carry the fabric at its shape
  /// and angle: "membrane" (default) membrane elements, "nearest" the nearest angle that
  /// fits, "error" the build fails naming the cell (PanelSpec::OffGrainCells)
  PanelSpec::OffGrainCells off_grain_cells = PanelSpec::OffGrainCells::membrane;
  /// in_plane: "links" (default) or "membrane", every cell's in-plane stiffness by
  /// membrane triangles (PanelSpec::InPlane)
  PanelSpec::InPlane in_plane = PanelSpec::InPlane::links;
  /// clear_bodies (default true): a panel laid out partly inside a body is moved out along
  /// its outer side before the first step (build_simulation)
  bool clear_bodies = true;
  /// [garment.hold]: every particle of the panel edges labelled `label` held at a height
  /// (its y coordinate, m) from the start until `until_s` of simulated time, as
  /// GarmentCode's own simulator holds `lower_interface` edges at the waist
  struct Hold {
    std::string label;
    std::string at;     ///< "waist": the measured body's waist height ("": height_m given)
    Real height_m = 0;  ///< world y of the hold, m (from `at` and the body, or `height_m`)
    Real until_s = 0;   ///< simulated time the hold ends, s
    /// place = true: before the first step, each panel with edges of this label is moved
    /// along y so that their mean height (by length) is the hold's height
    bool place = false;
    int line = 0;       ///< the scene line of [garment.hold], for messages
  };
  std::optional<Hold> hold;
  // stage 1
  Real gap_tolerance_m = 0.002;      ///< a seam pair is closed (stitched) within this gap, m
  Real max_assembly_s = 2;           ///< stage 1 fails when seams are still open after this, s
  Real assembly_gravity_scale = 0;   ///< gravity during stage 1, times the scene's
  Real assembly_air_drag_N_s_per_m3 = 10;  ///< air drag during stage 1 (N.s/m^3)
  /// the bodies' friction during stage 1, times their own (0: the panels slide over the
  /// body while the seams close; with it the straight skirt's front waist edge snagged
  /// on the form and turned over, docs/garments.md)
  Real assembly_friction_scale = 0;
  Real pull_N_per_m = 2;             ///< the seams' pulling force per metre of seam, N/m
  /// the pull of pairs not yet stitched doubles every pull_doubling_s of stage 1, s (0:
  /// constant), up to max_pull_N_per_m (N/m): seams that a snug panel holds open close
  Real pull_doubling_s = 0;
  Real max_pull_N_per_m = 0;         ///< 0: 64 times pull_N_per_m
  std::optional<Real> stitch_stiffness_N_per_m;  ///< per pair, N/m; none: the fabric's stretch link at the spacing
  /// seam_jacobian = "full" (default): the seams' exact blocks in the implicit methods'
  /// matrix, coupling the paired particles; "diagonal": their diagonal blocks only
  bool seam_jacobian_full = true;
  /// seam_join = "weld": a stitched pair whose gap has fallen under weld_gap_m is welded
  /// (its two particles move as one, Simulator::weld()); "stitch": every pair stays a
  /// stitch spring; "auto" (default): "weld" under the implicit methods, "stitch" under
  /// the explicit ones (welds_seams())
  enum class SeamJoin { automatic, weld, stitch };
  SeamJoin seam_join = SeamJoin::automatic;
  Real weld_gap_m = 2e-4;            ///< a stitched pair is welded within this gap, m
};

/// "coons" or "uniform", as the scene file names it.
const char* mesh_name(GarmentDesc::Mesh mesh);

struct SceneDesc;
/// Whether a garment scene welds its closed seam pairs: seam_join "weld", or "auto" under
/// an implicit method (where the stitches' stiff blocks cost the solve: docs/garments.md;
/// under the explicit ones welding gains nothing and the 3 cm skirts slipped more after
/// settling welded). False for a scene without a garment.
bool welds_seams(const SceneDesc& scene);

/// One file a scene's results depend on, with the hash of its bytes.
struct SceneInput {
  std::string role;  ///< "scene", "pattern", "outline", "fabric preset", "body mesh"
  std::string path;  ///< as resolved
  std::string hash;  ///< "fnv1a64:<16 hex digits>" of its bytes ("missing" when unreadable)
};

/// A parsed and validated scene. Keys, units and defaults: scenes/README.md.
struct SceneDesc {
  std::string path;           ///< the scene file as given
  std::string name;           ///< the scene's folder name
  /// The cache key, "fnv1a64:<16 hex digits>": a hash over drape's build (build_id()),
  /// every input file's bytes (`inputs`) and every command-line override (`overrides`).
  /// Every stage's result records it and is reused only while it is the same.
  std::string hash;
  /// The same over the build and the input files alone (no overrides): what a picture of
  /// a cache must agree with (the render stage draws the bodies from their files)
  std::string files_hash;
  /// The [render] table's hash (with drape's build): the scene's `inputs` hash it out, so a
  /// change of look re-renders the frames but does not re-simulate the cache
  std::string render_hash;
  std::vector<SceneInput> inputs;  ///< every file the results depend on, the scene first (without its [render] table)
  /// command-line settings that replace the file's (e.g. {"--dt", "5e-05"}), in order
  std::vector<std::pair<std::string, std::string>> overrides;
  /// Records an override and recomputes `hash` (the caller changes the field itself).
  void add_override(const std::string& flag, const std::string& value);
  /// Recomputes `hash` from the build, `inputs` and `overrides`.
  void rekey();
  SheetSpec sheet;            ///< the cloth, its fabric and its pins (a garment: only the fabric)
  std::optional<GarmentDesc> garment;  ///< [garment]: panels from a pattern instead of the sheet
  Vec3 rotation_deg = Vec3::Zero();
  std::optional<Vec3> gravity_m_s2;          ///< absent: no gravity
  std::optional<Real> air_drag_N_s_per_m3;   ///< absent: no air drag
  std::vector<ColliderDesc> colliders;
  std::optional<std::pair<Real, Real>> repulsion;  ///< (distance_m, stiffness_N_per_m); absent: none
  std::optional<std::pair<Real, int>> self_contact;  ///< (thickness_m, iterations); absent: none
  std::string integrator = "leapfrog";
  Real step_s = 1e-4;         ///< largest step, s (ignored when step_auto)
  bool step_auto = false;     ///< step_s = "auto": 0.9 x the integrator's stable step bound
  Real duration_s = 4;
  Real frame_rate_hz = 24;
  Real max_strain = 1.0;      ///< divergence limit on stretch-link strain (1 = 100 %)
  /// a step straining a stretch link beyond this (or pushed this deep into a body) is
  /// retried as two halves (Simulator::set_step_retry); < 0: the method's default
  /// (kImplicitRetryStrain for the implicit methods, off for the others)
  Real step_retry_strain = -1;
  int step_retry_halvings = 4;  ///< at most this many halvings of a retried step
  /// The strain step_retry_strain resolves to for this scene's integrator (0: off).
  Real retry_strain() const;
  static constexpr Real kImplicitRetryStrain = 0.1;
  /// [simulation]'s solver keys as the integrator takes them: tolerance_m (adaptive
  /// methods), the cg_* keys (implicit methods; cg_row_order = "auto" is
  /// cg_order_by_height). implicit_bending is decided per model and step from `bending`
  /// (integrator_options()).
  IntegratorOptions solver;
  /// implicit integrators (`bending`): the bending in the matrix ("implicit"), explicit
  /// ("explicit"), or explicit where the step is within its bound ("auto":
  /// explicit_bending_stable())
  enum class Bending { automatic, implicit, explicit_ };
  Bending bending = Bending::automatic;
  Real strain_limit = 0;      ///< Provot strain limit on stretch links (0 = off)
  int strain_limit_iterations = 4;
  std::string output_dir;     ///< where results go: output/<name> unless the scene says
  RenderDesc render;

  /// Number of frames written: round(duration_s * frame_rate_hz).
  std::int64_t frame_count() const;
  /// Steps per frame: the smallest count whose step does not exceed step_s.
  std::int64_t steps_per_frame() const;
  /// The step actually taken, 1 / (frame_rate_hz * steps_per_frame()), s.
  Real effective_step_s() const;
};

/// The shortest step drape takes, s: anything shorter is a mistake in the input (a
/// frame of 1/24 s would need 4e7 steps).
constexpr Real kMinStep_s = 1e-9;
/// The most frames one run writes (a day of 24 fps is 2.1e6: a longer clip is a typo).
constexpr Real kMaxFrames = 1e6;
/// The most particles a garment's grids may have (about 2 GB of state and matrix).
constexpr Real kMaxGarmentParticles = 2e6;

/// What identifies this build of drape in cache keys: the hash of the running
/// executable's bytes (any rebuild that changes the code changes it), computed once.
const std::string& build_id();

/// The fnv1a64 hash of a file's bytes as "fnv1a64:<hex>", or "missing" when it cannot be
/// read.
std::string file_hash(const std::string& path);

/// For each recorded input and override whose hash or value differs between a result's
/// recorded key (`inputs` and `overrides` as a manifest holds them) and `scene`, a phrase
/// saying what changed ("body mesh ../body.obj changed", "--dt 5e-05 (was none)",
/// "drape was rebuilt"); empty when nothing did.
std::vector<std::string> key_changes(const SceneDesc& scene, const nlohmann::json& recorded);
/// The key as a manifest records it: {"hash", "files_hash", "build", "inputs": [{role,
/// path, hash}], "overrides": {flag: value}}.
nlohmann::json key_json(const SceneDesc& scene);

/// Reads and validates a scene file. Throws SceneError naming the file, the line (when
/// known), the key and what was expected, for a missing file, TOML syntax errors,
/// unknown keys, wrong types and out-of-range values. Writes nothing.
SceneDesc parse_scene_file(const std::string& path);

/// Same, from text already read; `path` is used for messages, the name and the hash.
SceneDesc parse_scene_text(const std::string& text, const std::string& path);

/// The file of fabric preset `name` for a scene at `scene_path`:
/// `<scene folder>/../fabrics/<name>.toml`; empty when there is no such preset (an
/// empty name, a name with a '/', or no regular file there). `looked_for` gets the path
/// tried, for messages.
std::string fabric_preset_file(const std::string& scene_path, const std::string& name, std::string* looked_for = nullptr);

/// Reads a fabric file (a [fabric] table, as the presets in scenes/fabrics/, and an
/// optional [look] table into `look` when given); what the file leaves out comes from
/// `base` when given (a scene's damping, friction, thickness). Throws SceneError naming
/// the file, line and key.
Fabric load_fabric_file(const std::string& path, const Fabric* base = nullptr, FabricLook* look = nullptr);

/// 64-bit FNV-1a hash of bytes, as 16 lowercase hex digits.
std::string fnv1a64_hex(const std::string& bytes);

}  // namespace drape
