#include "pipeline/scene/scene.h"

#include "pipeline/io/outline_import.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <toml++/toml.h>

#include "pipeline/scene/scene_readers.h"
#include "pipeline/scene/toml_reader.h"

#include "render/scene/draw_list.h"
#include "sim/integrators/integrator.h"

namespace drape {

SceneError::SceneError(std::string file_, int line_, std::string key_, std::string message_)
    : std::runtime_error(file_ + (line_ > 0 ? ":" + std::to_string(line_) : std::string()) +
                         ": " + (key_.empty() ? std::string() : key_ + ": ") + message_),
      file(std::move(file_)),
      line(line_),
      key(std::move(key_)),
      message(std::move(message_)) {}

namespace {

namespace units = drape::units;
using namespace toml_input;

// [cloth]: a rectangular sheet, its size, resolution and placement
void read_cloth(TableReader& r, SceneDesc& s) {
  SheetSpec& sh = s.sheet;
  sh.name = r.string("name").value_or("sheet");
  sh.width_m = r.number("width_m", std::nullopt, Range::positive, "m");
  sh.height_m = r.number("height_m", std::nullopt, Range::positive, "m");
  for (const char* key : {"width_m", "height_m"})
    if ((std::string(key) == "width_m" ? sh.width_m : sh.height_m) > TableReader::kMaxVectorComponent)
      r.fail(key, r.find(key), "expected a size of at most " + fmt(TableReader::kMaxVectorComponent) + " m");
  sh.count_u = static_cast<Index>(r.integer("particles_weft", std::nullopt, 2, 4096));
  sh.count_v = static_cast<Index>(r.integer("particles_warp", std::nullopt, 2, 4096));
  sh.center_m = r.vec3("center_m", "m").value_or(Vec3::Zero());
  s.rotation_deg = r.vec3("rotation_deg", "degrees about x, y, z").value_or(Vec3::Zero());
  sh.grain_angle_deg = r.number("grain_angle_deg", 0.0, Range::any, "degrees");
  if (std::abs(sh.grain_angle_deg) > 90)
    r.fail("grain_angle_deg", r.find("grain_angle_deg"), "expected an angle from -90 to 90 degrees");
  sh.in_plane = scene_input::read_in_plane(r);
  sh.rotation = rotation_from_degrees(s.rotation_deg);
  r.finish();
}

// [pins]: corners, whole edges, grid nodes and flat particle indices
void read_pins(TableReader& r, SheetSpec& sh) {
  const Index nu = sh.count_u, nv = sh.count_v;
  for (const std::string& c : r.choices("corners", {"bottom_left", "bottom_right", "top_left", "top_right"})) {
    const Index u = (c == "bottom_right" || c == "top_right") ? nu - 1 : 0;
    const Index v = (c == "top_left" || c == "top_right") ? nv - 1 : 0;
    sh.pins.push_back({u, v});
  }
  for (const std::string& e : r.choices("edges", {"bottom", "top", "left", "right"})) {
    if (e == "bottom" || e == "top")
      for (Index u = 0; u < nu; ++u) sh.pins.push_back({u, e == "top" ? nv - 1 : 0});
    else
      for (Index v = 0; v < nv; ++v) sh.pins.push_back({e == "right" ? nu - 1 : 0, v});
  }
  if (const toml::node* n = r.find("nodes")) {
    const std::string what = "an array of [column, row] pairs with column < " +
                             std::to_string(nu) + " and row < " + std::to_string(nv);
    const toml::array* a = n->as_array();
    if (a == nullptr) r.fail("nodes", n, "expected " + what + ", got " + type_name(*n));
    for (const toml::node& e : *a) {
      const toml::array* pair = e.as_array();
      if (pair == nullptr || pair->size() != 2 || !(*pair)[0].is_integer() || !(*pair)[1].is_integer())
        r.fail("nodes", &e, "expected " + what);
      const std::int64_t u = *(*pair)[0].value<std::int64_t>(), v = *(*pair)[1].value<std::int64_t>();
      if (u < 0 || u >= nu || v < 0 || v >= nv)
        r.fail("nodes", &e, "expected " + what + ", got [" + std::to_string(u) + ", " + std::to_string(v) + "]");
      sh.pins.push_back({static_cast<Index>(u), static_cast<Index>(v)});
    }
  }
  if (const toml::node* n = r.find("indices")) {
    const std::string what = "an array of particle indices from 0 to " + std::to_string(nu * nv - 1);
    const toml::array* a = n->as_array();
    if (a == nullptr) r.fail("indices", n, "expected " + what + ", got " + type_name(*n));
    for (const toml::node& e : *a) {
      if (!e.is_integer()) r.fail("indices", &e, "expected " + what + ", got " + type_name(e) + " inside");
      const std::int64_t p = *e.value<std::int64_t>();
      if (p < 0 || p >= std::int64_t(nu) * nv)
        r.fail("indices", &e, "expected " + what + ", got " + std::to_string(p));
      sh.pins.push_back({static_cast<Index>(p % nu), static_cast<Index>(p / nu)});
    }
  }
  r.finish();
}

// [forces]: which external forces exist
void read_forces(TableReader& r, SceneDesc& s) {
  s.gravity_m_s2 = r.vec3("gravity_m_s2", "m/s^2");
  if (r.find("air_drag_N_s_per_m3") != nullptr)
    s.air_drag_N_s_per_m3 = r.number("air_drag_N_s_per_m3", std::nullopt, Range::non_negative, "N.s/m^3");
  r.finish();
}

// one [[colliders]] entry; its type decides which keys it takes
int line_of(const toml::node* n) { return n != nullptr ? static_cast<int>(n->source().begin.line) : 0; }

// a mesh body's file (or a sequence of files, a deforming body) and its placement
void read_mesh_body(TableReader& r, ColliderDesc& c) {
  if (const toml::node* n = r.find("sequence"); n != nullptr) {
    // a deforming body: frames {t_s, file} of one topology
    if (r.find("file") != nullptr)
      r.fail("file", r.find("file"), "give either file (a rigid body) or sequence (a deforming one), not both");
    const toml::array* a = n->as_array();
    if (a == nullptr || !a->is_array_of_tables() || a->empty())
      r.fail("sequence", n, "expected a non-empty array of tables {t_s, file}");
    for (const toml::node& e : *a) {
      const toml::table& t = *e.as_table();
      const toml::node* ts = t.get("t_s");
      const toml::node* f = t.get("file");
      if (ts == nullptr || !ts->is_number() || f == nullptr || !f->is_string())
        r.fail("sequence", &e, "expected each frame to have t_s (a time in s) and file (a mesh file)");
      for (const auto& [key, value] : t)
        if (key.str() != "t_s" && key.str() != "file")
          r.fail("sequence", &value, "unknown key '" + std::string(key.str()) + "' in a frame (expected t_s, file)");
      const Real time = number_of(*ts);
      if (!c.sequence.empty() && !(time > c.sequence.back().first))
        r.fail("sequence", &e, "expected increasing times t_s");
      c.sequence.emplace_back(time, r.existing_file("sequence", *f->value<std::string>(), f));
    }
    c.file = c.sequence.front().second;
    c.file_line = line_of(r.find("sequence"));
  } else {
    const std::optional<std::string> file = r.string("file");
    if (!file)
      r.fail("file", nullptr, "missing required key; expected the body's mesh file (OBJ, STL, PLY, glTF, FBX, DAE, DXF), or a sequence of them");
    c.file = r.existing_file("file", *file, r.find("file"));
    c.file_line = line_of(r.find("file"));
  }
  const std::optional<std::string> unit = r.string("units");
  if (!unit) r.fail("units", nullptr, "missing required key; expected the file's unit: \"m\", \"cm\" or \"mm\"");
  try {
    c.placement.unit_m = unit_in_metres(*unit);
  } catch (const std::invalid_argument& e) {
    r.fail("units", r.find("units"), e.what());
  }
  c.placement.scale = r.number("scale", 1.0, Range::positive, "dimensionless");
  c.placement.rotation_deg = r.vec3("rotation_deg", "degrees").value_or(Vec3::Zero());
  c.placement.translation_m = r.vec3("translation_m", "m").value_or(Vec3::Zero());
  if (const std::optional<std::string> m = r.string("measurements"))
    c.measurements = read_body_measurements(r.existing_file("measurements", *m, r.find("measurements")));
}

// a body's keyframes {t_s, translation_m, rotation_deg}, in increasing time
void read_keyframes(TableReader& r, ColliderDesc& c) {
  const toml::node* n = r.find("keyframes");
  if (n == nullptr) return;
  if (!c.sequence.empty())
    r.fail("keyframes", n, "a mesh sequence moves by its frames; place it with rotation_deg and translation_m, not keyframes");
  const toml::array* a = n->as_array();
  if (a == nullptr || !a->is_array_of_tables() || a->empty())
    r.fail("keyframes", n, "expected a non-empty array of tables {t_s, translation_m, rotation_deg}");
  for (const toml::node& e : *a) {
    const toml::table& t = *e.as_table();
    BodyKeyframe k;
    const toml::node* ts = t.get("t_s");
    if (ts == nullptr || !(ts->is_number()))
      r.fail("keyframes", &e, "expected each keyframe to have t_s, a time in s");
    k.t_s = number_of(*ts);
    if (!std::isfinite(k.t_s)) r.fail("keyframes", ts, "expected t_s to be a finite time in s, got " + fmt(k.t_s));
    for (const auto& [key, out] : {std::pair<const char*, Vec3*>{"translation_m", &k.translation_m}, {"rotation_deg", &k.rotation_deg}}) {
      const toml::node* v = t.get(key);
      if (v == nullptr) continue;
      const toml::array* va = v->as_array();
      if (va == nullptr || va->size() != 3 || !(*va)[0].is_number() || !(*va)[1].is_number() || !(*va)[2].is_number())
        r.fail("keyframes", v, std::string("expected ") + key + " to be an array of 3 numbers");
      for (int i = 0; i < 3; ++i) {
        const toml::node& q = (*va)[static_cast<std::size_t>(i)];
        (*out)[i] = number_of(q);
        if (!std::isfinite((*out)[i]) || std::abs((*out)[i]) > TableReader::kMaxVectorComponent)
          r.fail("keyframes", &q, std::string("expected ") + key + " of finite numbers of magnitude at most 1e6, got " +
                                      fmt((*out)[i]));
      }
    }
    for (const auto& [key, value] : t)
      if (key.str() != "t_s" && key.str() != "translation_m" && key.str() != "rotation_deg")
        r.fail("keyframes", &value, "unknown key '" + std::string(key.str()) + "' in a keyframe (expected t_s, translation_m, rotation_deg)");
    if (!c.keyframes.empty() && !(k.t_s > c.keyframes.back().t_s))
      r.fail("keyframes", &e, "expected increasing times t_s");
    c.keyframes.push_back(k);
  }
}

ColliderDesc read_collider(TableReader& r, const Fabric& fabric) {
  ColliderDesc c;
  if (r.find("type") == nullptr) r.fail("type", nullptr, "missing required key; expected \"sphere\", \"plane\", \"mesh\" or \"dress_form\"");
  c.type = r.choice<ColliderType>("type", {{"sphere", ColliderType::sphere},
                                           {"plane", ColliderType::plane},
                                           {"mesh", ColliderType::mesh},
                                           {"dress_form", ColliderType::dress_form}});
  if (c.type == ColliderType::sphere) {
    const std::optional<Vec3> center = r.vec3("center_m", "m");
    if (!center) r.fail("center_m", nullptr, "missing required key; expected an array of 3 numbers (m)");
    c.center_m = *center;
    c.radius_m = r.number("radius_m", std::nullopt, Range::positive, "m");
  } else if (c.type == ColliderType::plane) {
    c.point_m = r.vec3("point_m", "m").value_or(Vec3::Zero());
    c.normal = r.vec3("normal", "direction, any length").value_or(Vec3::UnitY());
    if (c.normal.norm() == 0) r.fail("normal", r.find("normal"), "expected a non-zero vector");
  } else if (c.type == ColliderType::mesh) {
    read_mesh_body(r, c);
  } else if (c.type == ColliderType::dress_form) {
    DressFormSpec& d = c.dress_form;
    d.height_m = r.number("height_m", d.height_m, Range::positive, "m, the stature");
    d.bust_m = r.number("bust_m", d.bust_m, Range::positive, "m, the bust girth");
    d.waist_m = r.number("waist_m", d.waist_m, Range::positive, "m, the waist girth");
    d.hip_m = r.number("hip_m", d.hip_m, Range::positive, "m, the hip girth");
    d.triangles = static_cast<Index>(r.integer("triangles", d.triangles, 1000, 2000000));
    d.base_m = r.vec3("base_m", "m").value_or(Vec3::Zero());
    try {
      make_dress_form(d);
    } catch (const std::invalid_argument& e) {
      r.fail("bust_m", r.find("bust_m"), e.what());
    }
  }
  if (c.is_body()) read_keyframes(r, c);
  if (c.is_body() && r.find("cells") != nullptr &&
      !(r.find("cells")->is_string() && *r.find("cells")->value<std::string>() == "auto")) {
    const Index k = static_cast<Index>(r.integer("cells", std::nullopt, 1, 256));
    c.cells = {k, k, k};
  }
  c.friction = r.number("friction", fabric.friction, Range::non_negative, "Coulomb coefficient, dimensionless");
  c.offset_m = r.number("offset_m", fabric.thickness_m > 0 ? fabric.thickness_m : 0.002, Range::non_negative, "m");
  if (c.is_body()) {
    c.surface_contact = r.boolean("surface_contact", true);
    c.surface_stiffness_N_per_m3 = r.number("surface_stiffness_N_per_m3", c.surface_stiffness_N_per_m3, Range::positive,
                                            "N/m^3, the pressure per metre of depth inside half the offset");
  }
  r.finish();
  return c;
}

// [simulation]: integrator, step, duration, frame rate, divergence limit
void read_simulation(TableReader& r, SceneDesc& s) {
  s.integrator = r.string("integrator").value_or("leapfrog");
  const std::vector<std::string> names = integrator_names();
  if (std::find(names.begin(), names.end(), s.integrator) == names.end())
    r.fail("integrator", r.find("integrator"),
           "expected one of: " + join(names) + ", got \"" + s.integrator + "\"");
  if (const toml::node* n = r.find("step_s"); n != nullptr && n->is_string()) {
    if (*n->value<std::string>() != "auto")
      r.fail("step_s", n, "expected a positive number (s) or \"auto\", got \"" + *n->value<std::string>() + "\"");
    s.step_auto = true;
  } else {
    s.step_s = r.number("step_s", std::nullopt, Range::positive, "s, or \"auto\"");
    if (s.step_s < kMinStep_s)
      r.fail("step_s", r.find("step_s"), "expected a step of at least " + fmt(kMinStep_s) + " s, got " + fmt(s.step_s));
  }
  s.duration_s = r.number("duration_s", std::nullopt, Range::positive, "s");
  s.frame_rate_hz = r.number("frame_rate_hz", 24.0, Range::positive, "frames per second");
  if (s.step_auto) s.step_s = 1 / s.frame_rate_hz;  // an upper bound until the model is built
  s.max_strain = r.number("max_strain", 1.0, Range::positive, "strain, 1 = 100 %");
  s.step_retry_strain = r.number("step_retry_strain", -1.0, Range::non_negative, "strain, 0.1 = 10 %; 0: off");
  s.step_retry_halvings = static_cast<int>(r.integer("step_retry_halvings", 4, 0, 10));
  s.solver.tolerance_m = r.number("tolerance_m", 1e-6, Range::positive, "m, local position error per step (merson)");
  s.solver.cg_tolerance = r.number("cg_tolerance", 1e-3, Range::positive, "a relative residual (implicit methods)");
  if (s.solver.cg_tolerance >= 1)
    r.fail("cg_tolerance", r.find("cg_tolerance"),
           "expected a relative residual below 1 (at 1 or more a solve stops before its first iteration), got " +
               fmt(s.solver.cg_tolerance));
  s.solver.cg_max_iterations = static_cast<int>(r.integer("cg_max_iterations", 200, 1, 100000));
  const std::string preconditioner = r.choice("cg_preconditioner", {"auto", "amg", "ssor", "block_jacobi"});
  s.solver.cg_preconditioner = preconditioner == "auto"  ? Preconditioner::automatic
                               : preconditioner == "amg" ? Preconditioner::amg
                               : preconditioner == "ssor" ? Preconditioner::ssor
                                                          : Preconditioner::block_jacobi;
  s.solver.cg_amg_refresh = static_cast<int>(r.integer("cg_amg_refresh", 1, 1, 1000000));
  s.solver.cg_chunks = static_cast<int>(r.integer("cg_chunks", 2, 1, 4096));
  s.solver.cg_order_by_height = r.choice("cg_row_order", {"auto", "model"}) == "auto";
  s.bending = r.choice<SceneDesc::Bending>("bending", {{"auto", SceneDesc::Bending::automatic},
                                                      {"implicit", SceneDesc::Bending::implicit},
                                                      {"explicit", SceneDesc::Bending::explicit_}});
  s.solver.cg_ssor_omega = r.number("cg_ssor_omega", 1.0, Range::positive, "SSOR's relaxation factor, 0 < omega < 2");
  if (!(s.solver.cg_ssor_omega < 2))
    r.fail("cg_ssor_omega", r.find("cg_ssor_omega"),
           "expected SSOR's relaxation factor below 2 (0 < omega < 2), got " + fmt(s.solver.cg_ssor_omega));
  const Real frames = s.duration_s * s.frame_rate_hz;
  if (frames > kMaxFrames)
    r.fail("duration_s", r.find("duration_s"),
           "expected at most " + fmt(kMaxFrames) + " frames (duration_s * frame_rate_hz), got " + fmt(frames));
  if (frames < 0.5 || std::abs(frames - std::round(frames)) > 1e-6 * std::max(Real(1), frames))
    r.fail("duration_s", r.find("duration_s"),
           "expected a whole number (>= 1) of frames at " + fmt(s.frame_rate_hz) +
               " frames per second, got " + fmt(frames) + " frames");
  if (s.step_s > 1 / s.frame_rate_hz)
    r.fail("step_s", r.find("step_s"),
           "expected a step no longer than one frame (" + fmt(1 / s.frame_rate_hz) + " s)");
  r.finish();
}

// [render]: picture size, quality, camera and colours
void read_render(TableReader& r, RenderDesc& d) {
  d.width_px = static_cast<int>(r.integer("width_px", 1280, 2, 8192));
  d.height_px = static_cast<int>(r.integer("height_px", 720, 2, 8192));
  if (d.width_px % 2) r.fail("width_px", r.find("width_px"), "expected an even width (H.264 yuv420p), got " + std::to_string(d.width_px));
  if (d.height_px % 2) r.fail("height_px", r.find("height_px"), "expected an even height (H.264 yuv420p), got " + std::to_string(d.height_px));
  d.msaa = static_cast<int>(r.integer("msaa", 4, 1, 4));
  if (d.msaa == 3) r.fail("msaa", r.find("msaa"), "expected 1, 2 or 4 samples per pixel, got 3");
  d.shadows = r.boolean("shadows", true);
  d.ground = r.boolean("ground", true);
  const std::vector<std::string> presets = render::camera_preset_names();
  d.camera = r.string("camera").value_or("three_quarter");
  if (std::find(presets.begin(), presets.end(), d.camera) == presets.end())
    r.fail("camera", r.find("camera"), "expected one of: " + join(presets) + ", got \"" + d.camera + "\"");
  d.camera_position_m = r.vec3("camera_position_m", "m");
  const std::optional<Vec3> target = r.vec3("camera_target_m", "m");
  const std::optional<Vec3> up = r.vec3("camera_up", "direction");
  if (!d.camera_position_m && (target || up))
    r.fail(target ? "camera_target_m" : "camera_up", r.find(target ? "camera_target_m" : "camera_up"),
           "needs camera_position_m (an explicit camera)");
  if (d.camera_position_m) {
    if (!target) r.fail("camera_target_m", nullptr, "missing: an explicit camera needs camera_target_m (m)");
    d.camera_target_m = *target;
    d.camera_up = up.value_or(Vec3::UnitY());
    if ((d.camera_target_m - *d.camera_position_m).norm() == 0)
      r.fail("camera_target_m", r.find("camera_target_m"), "expected a point other than camera_position_m");
    if (d.camera_up.norm() == 0 || d.camera_up.cross(d.camera_target_m - *d.camera_position_m).norm() == 0)
      r.fail("camera_up", r.find("camera_up"), "expected a direction not parallel to the view direction");
  }
  d.fov_deg = r.number("fov_deg", 35.0, Range::positive, "degrees");
  if (d.fov_deg >= 170) r.fail("fov_deg", r.find("fov_deg"), "expected a field of view under 170 degrees");
  d.cloth_front_srgb = r.color("cloth_front_srgb", d.cloth_front_srgb);
  d.cloth_back_srgb = r.color("cloth_back_srgb", d.cloth_back_srgb);
  d.collider_srgb = r.color("collider_srgb", d.collider_srgb);
  d.ground_srgb = r.color("ground_srgb", d.ground_srgb);
  d.background_srgb = r.color("background_srgb", d.background_srgb);
  d.video_crf = static_cast<int>(r.integer("video_crf", 18, 0, 51));
  d.cloth_shading = r.choice("shading", {"cloth", "blinn_phong"}) == "cloth";
  scene_input::read_look(r, d.cloth_look, "cloth_");
  d.exposure_ev = r.number("exposure_ev", 0.0, Range::any, "stops");
  if (std::abs(d.exposure_ev) > 20)
    r.fail("exposure_ev", r.find("exposure_ev"), "expected -20 to 20 stops, got " + fmt(d.exposure_ev));
  d.filmic = r.choice("tone_map", {"filmic", "none"}) == "filmic";
  d.key_light_diameter_deg = r.number("key_light_diameter_deg", 10.0, Range::non_negative, "degrees");
  if (d.key_light_diameter_deg > 60)
    r.fail("key_light_diameter_deg", r.find("key_light_diameter_deg"),
           "expected 0 to 60 degrees, got " + fmt(d.key_light_diameter_deg));
  d.frame_last = r.choice("frame_over", {"last", "clip"}) == "last";
  d.studio_backdrop = r.choice("backdrop", {"studio", "horizon"}) == "studio";
  const std::optional<std::string> env = r.string("environment");
  d.studio_environment = !env || *env == "studio";
  if (env && *env != "studio" && *env != "none") {
    d.environment_file = r.existing_file("environment", *env, r.find("environment"));
    try {
      render::read_hdr_file(d.environment_file);
    } catch (const std::exception& e) {
      r.fail("environment", r.find("environment"), std::string("expected an equirectangular .hdr image: ") + e.what());
    }
  }
  d.environment_intensity = r.number("environment_intensity", 1.0, Range::non_negative, "dimensionless");
  if (d.environment_intensity > 100)
    r.fail("environment_intensity", r.find("environment_intensity"), "expected 0 to 100, got " + fmt(d.environment_intensity));
  d.environment_rotation_deg = r.number("environment_rotation_deg", 0.0, Range::any, "degrees");
  if (std::abs(d.environment_rotation_deg) > 360)
    r.fail("environment_rotation_deg", r.find("environment_rotation_deg"),
           "expected -360 to 360 degrees, got " + fmt(d.environment_rotation_deg));
  d.display_subdivision = static_cast<int>(r.integer("display_subdivision", 1, 0, 2));
  d.cloth_edges_outline = r.choice("cloth_edges", {"outline", "mesh"}) == "outline";
  if (r.find("cloth_thickness_m") != nullptr) {
    d.cloth_thickness_m = r.number("cloth_thickness_m", 0.0, Range::non_negative, "m");
    if (*d.cloth_thickness_m > 0.05)
      r.fail("cloth_thickness_m", r.find("cloth_thickness_m"), "expected 0 to 0.05 m, got " + fmt(*d.cloth_thickness_m));
  }
  d.ambient_occlusion = r.boolean("ambient_occlusion", true);
  d.occlusion_radius_m = r.number("occlusion_radius_m", 0.05, Range::positive, "m");
  if (d.occlusion_radius_m < 0.001 || d.occlusion_radius_m > 1)
    r.fail("occlusion_radius_m", r.find("occlusion_radius_m"), "expected 0.001 to 1 m, got " + fmt(d.occlusion_radius_m));
  d.body_depth_offset_m = r.number("body_depth_offset_m", 0.005, Range::non_negative, "m");
  if (d.body_depth_offset_m > 0.05)
    r.fail("body_depth_offset_m", r.find("body_depth_offset_m"), "expected 0 to 0.05 m, got " + fmt(d.body_depth_offset_m));
  d.occlusion_strength = r.number("occlusion_strength", 1.0, Range::non_negative, "-");
  if (d.occlusion_strength > 4)
    r.fail("occlusion_strength", r.find("occlusion_strength"), "expected 0 to 4, got " + fmt(d.occlusion_strength));
  r.finish();
}

std::string scene_name(const std::string& path) {
  namespace fs = std::filesystem;
  fs::path dir = fs::path(path).parent_path();
  if (dir.empty() || dir.filename().empty() || dir.filename() == "." || dir.filename() == "..")
    dir = fs::weakly_canonical(fs::absolute(fs::path(path))).parent_path();
  return dir.filename().string();
}

// [fabric]: a preset (its file one of the scene's inputs) with the scene's overrides, and the
// simulation's strain limit
void read_scene_fabric(TableReader& top, SceneDesc& s) {
  const std::string& path = s.path;
  TableReader r(*top.table("fabric", true), "fabric", path);
  std::optional<Fabric> preset;
  if (const std::optional<std::string> name = r.string("preset")) {
    preset = scene_input::load_preset(r, *name, path, &s.render.cloth_look);
    const std::string file = fabric_preset_file(path, *name);
    s.inputs.push_back({"fabric preset", file, file_hash(file)});
  }
  s.sheet.fabric = scene_input::read_fabric(r, preset ? &*preset : nullptr);
  // the scene's own key of its [fabric]: the strain limit is the simulation's, not the fabric's
  if (r.find("strain_limit") != nullptr) {
    s.strain_limit = r.number("strain_limit", std::nullopt, Range::positive, "strain, 0.05 = 5 %");
    s.strain_limit_iterations = static_cast<int>(r.integer("strain_limit_iterations", 4, 1, 100));
  }
  r.finish();
}

// [self_contact] and [repulsion], their distances by default the fabric's thickness
void read_contact_tables(TableReader& top, SceneDesc& s) {
  const std::string& path = s.path;
  if (const toml::table* t = top.table("self_contact", false)) {
    TableReader r(*t, "self_contact", path);
    const Real thick = s.sheet.fabric.thickness_m;
    const Real d = r.number("thickness_m", thick > 0 ? std::optional<Real>(thick) : std::nullopt, Range::positive, "m");
    const int it = static_cast<int>(r.integer("iterations", 2, 1, 20));
    s.self_contact = std::pair{d, it};
    r.finish();
  }
  if (const toml::table* t = top.table("repulsion", false)) {
    TableReader r(*t, "repulsion", path);
    const Real thick = s.sheet.fabric.thickness_m;
    const Real d = r.number("distance_m", thick > 0 ? std::optional<Real>(thick) : std::nullopt, Range::positive, "m");
    const Real k = r.number("stiffness_N_per_m", std::nullopt, Range::positive, "N/m");
    s.repulsion = std::pair{d, k};
    r.finish();
  }
}

// [garment.hold] at = "waist": the height of the first body with measurements, placed as
// the body is (its scale and translation; a body turned about x or z has no vertical
// heights to give)
void resolve_hold(SceneDesc& s) {
  GarmentDesc::Hold& h = *s.garment->hold;
  if (h.at.empty()) return;
  for (const ColliderDesc& c : s.colliders) {
    if (!c.measurements) continue;
    if (c.placement.rotation_deg.x() != 0 || c.placement.rotation_deg.z() != 0)
      throw SceneError(s.path, h.line, "garment.hold.at",
                       "colliders[" + std::to_string(c.index) + "] is turned about x or z (rotation_deg), so its "
                       "measured heights are not along y; give height_m instead");
    h.height_m = c.placement.translation_m.y() + c.placement.scale * waist_height_cm(*c.measurements) / 100;
    return;
  }
  throw SceneError(s.path, h.line, "garment.hold.at",
                   "\"waist\" needs a body with measurements ([[colliders]] measurements = \"body.yaml\"); none has "
                   "them (or give height_m)");
}

// the cache key's files: every file the results depend on besides the scene
void add_input_files(SceneDesc& s) {
  if (s.garment) {
    s.inputs.push_back({"pattern", s.garment->pattern_file, "fnv1a64:" + fnv1a64_hex(s.garment->pattern_text)});
    for (const PanelDesc& p : s.garment->panels)
      if (!p.outline_file.empty() && std::none_of(s.inputs.begin(), s.inputs.end(), [&](const SceneInput& i) {
            return i.role == "outline" && i.path == p.outline_file;
          }))
        s.inputs.push_back({"outline", p.outline_file, file_hash(p.outline_file)});
  }
  for (const ColliderDesc& c : s.colliders) {
    if (c.sequence.empty() && !c.file.empty()) s.inputs.push_back({"body mesh", c.file, file_hash(c.file)});
    for (const auto& [t, file] : c.sequence) s.inputs.push_back({"body mesh", file, file_hash(file)});
    if (c.measurements)
      s.inputs.push_back({"body measurements", c.measurements->file, file_hash(c.measurements->file)});
  }
}

}  // namespace

SceneDesc parse_scene_text(const std::string& text, const std::string& path) {
  const toml::table root = parse_toml_text(text, path);
  SceneDesc s;
  s.path = path;
  s.name = scene_name(path);
  // the simulation's key takes the scene without its [render] table (parsed and written
  // again, so comments and layout do not count either); the pictures' key takes that table
  {
    toml::table simulated = root;
    simulated.erase("render");
    std::ostringstream sim_text, render_text;
    sim_text << simulated;
    if (const toml::table* r = root["render"].as_table()) render_text << *r;
    s.inputs.push_back({"scene", path, "fnv1a64:" + fnv1a64_hex(sim_text.str())});
    s.render_hash = "fnv1a64:" + fnv1a64_hex("build " + build_id() + "\n" + render_text.str());
  }
  TableReader top(root, "", path);
  // the cloth first (pins need its resolution), or a garment's pattern
  if (const toml::table* g = top.table("garment", false)) {
    if (top.find("cloth") != nullptr) top.fail("cloth", top.find("cloth"), "a scene has either [cloth] (a sheet) or [garment], not both");
    if (top.find("pins") != nullptr) top.fail("pins", top.find("pins"), "a garment pins edges with pin_edges in its pattern file");
    TableReader r(*g, "garment", path);
    scene_input::read_garment(r, s, path);
    if (const toml::table* a = top.table("assembly", false)) {
      TableReader ar(*a, "assembly", path);
      scene_input::read_assembly(ar, *s.garment);
    }
  } else {
    if (top.find("assembly") != nullptr) top.fail("assembly", top.find("assembly"), "[assembly] belongs to a [garment]");
    TableReader r(*top.table("cloth", true), "cloth", path);
    read_cloth(r, s);
  }
  read_scene_fabric(top, s);
  if (const toml::table* t = top.table("pins", false)) {
    TableReader r(*t, "pins", path);
    read_pins(r, s.sheet);
  }
  if (const toml::table* t = top.table("forces", false)) {
    TableReader r(*t, "forces", path);
    read_forces(r, s);
  }
  read_contact_tables(top, s);
  if (const toml::node* n = top.find("colliders")) {
    const toml::array* a = n->as_array();
    if (a == nullptr || !a->is_array_of_tables())
      top.fail("colliders", n, "expected an array of tables ([[colliders]]), got " + type_name(*n));
    for (size_t k = 0; k < a->size(); ++k) {
      TableReader r(*(*a)[k].as_table(), "colliders[" + std::to_string(k) + "]", path);
      s.colliders.push_back(read_collider(r, s.sheet.fabric));
      s.colliders.back().index = static_cast<int>(k);
    }
  }
  if (s.garment && s.garment->hold) resolve_hold(s);
  {
    TableReader r(*top.table("simulation", true), "simulation", path);
    read_simulation(r, s);
  }
  if (const toml::table* t = top.table("render", false)) {
    TableReader r(*t, "render", path);
    read_render(r, s.render);
  }
  s.output_dir = "output/" + s.name;
  if (const toml::table* t = top.table("output", false)) {
    TableReader r(*t, "output", path);
    if (std::optional<std::string> folder = r.string("folder")) {
      if (folder->empty()) r.fail("folder", r.find("folder"), "expected a non-empty path");
      s.output_dir = *folder;
    }
    r.finish();
  }
  top.finish();
  // the environment image is one of the pictures' inputs, not the simulation's
  if (!s.render.environment_file.empty())
    s.render_hash = "fnv1a64:" + fnv1a64_hex(s.render_hash + "|" + file_hash(s.render.environment_file));
  add_input_files(s);
  s.rekey();
  return s;
}

SceneDesc parse_scene_file(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  // a symbolic-link loop or a folder without permission is not "not found": say what it is
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw SceneError(path, 0, "", "cannot be read: " + ec.message());
  if (!fs::is_regular_file(st))
    throw SceneError(path, 0, "", fs::exists(st) ? "not a regular file" : "file not found");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path, 0, "", "cannot be opened for reading");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_scene_text(text.str(), path);
}

std::int64_t SceneDesc::frame_count() const {
  return static_cast<std::int64_t>(std::llround(duration_s * frame_rate_hz));
}

std::int64_t SceneDesc::steps_per_frame() const {
  const Real frame_s = 1 / frame_rate_hz;
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(frame_s / step_s - 1e-5)));
}

Real SceneDesc::effective_step_s() const {
  return 1 / (frame_rate_hz * Real(steps_per_frame()));
}

Real SceneDesc::retry_strain() const {
  if (step_retry_strain >= 0) return step_retry_strain;
  return implicit_method(integrator) ? kImplicitRetryStrain : 0;
}

bool welds_seams(const SceneDesc& scene) {
  if (!scene.garment) return false;
  const GarmentDesc::SeamJoin join = scene.garment->seam_join;
  return join == GarmentDesc::SeamJoin::weld ||
         (join == GarmentDesc::SeamJoin::automatic && implicit_method(scene.integrator));
}

const char* mesh_name(GarmentDesc::Mesh mesh) { return mesh == GarmentDesc::Mesh::uniform ? "uniform" : "coons"; }

}  // namespace drape
