#include "pipeline/scene/scene.h"

#include "pipeline/io/outline_import.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <toml++/toml.h>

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
  sh.rotation = rotation_from_degrees(s.rotation_deg);
  r.finish();
}

// an array of [x, y] points, m
std::vector<Vec2> read_points(TableReader& r, const std::string& key, bool required) {
  const toml::node* n = r.find(key);
  std::vector<Vec2> out;
  if (n == nullptr) {
    if (required) r.fail(key, nullptr, "missing required key; expected an array of [x, y] points (m)");
    return out;
  }
  const toml::array* a = n->as_array();
  if (a == nullptr) r.fail(key, n, "expected an array of [x, y] points (m), got " + type_name(*n));
  for (const toml::node& e : *a) {
    const toml::array* q = e.as_array();
    if (q == nullptr || q->size() != 2 || !(*q)[0].is_number() || !(*q)[1].is_number())
      r.fail(key, &e, "expected each point to be [x, y], two numbers (m)");
    Vec2 p;
    for (int c = 0; c < 2; ++c) {
      const toml::node& v = (*q)[size_t(c)];
      p[c] = number_of(v);
    }
    if (!p.allFinite()) r.fail(key, &e, "expected finite numbers");
    out.push_back(p);
  }
  return out;
}

// [[panels]] of a pattern file: outline (with curves flattened), named edges, corners,
// grain, placement and pinned edges
PanelDesc read_panel(TableReader& r, Real tolerance_m) {
  PanelDesc d;
  Outline& o = d.outline;
  const std::optional<std::string> name = r.string("name");
  if (!name || name->empty()) r.fail("name", r.find("name"), "expected the panel's name, a non-empty string");
  o.panel = *name;
  // the outline: points (and curves) here, or a DXF or SVG file
  std::vector<Vec2> given;
  std::vector<std::vector<Vec2>> inner;
  const char* points_key = "points_m";
  if (const std::optional<std::string> file = r.string("outline_file")) {
    namespace fs = std::filesystem;
    points_key = "outline_file";
    if (r.find("points_m") != nullptr || r.find("curves") != nullptr)
      r.fail("outline_file", r.find("outline_file"), "give either outline_file or points_m (with curves), not both");
    fs::path p(*file);
    if (p.is_relative()) p = fs::path(r.file()).parent_path() / p;
    d.outline_file = p.string();
    const std::optional<std::string> units = r.string("outline_units");
    if (!units) r.fail("outline_units", nullptr, "missing required key; expected the outline file's unit: \"m\", \"cm\" or \"mm\"");
    Real unit = 1;
    try {
      unit = unit_in_metres(*units);
    } catch (const std::invalid_argument& e) {
      r.fail("outline_units", r.find("outline_units"), e.what());
    }
    try {
      ImportedOutline imported = import_outline(p.string(), unit, tolerance_m, r.string("outline_layer").value_or(""));
      given = std::move(imported.points);
      inner = std::move(imported.inner);
    } catch (const std::runtime_error& e) {
      r.fail("outline_file", r.find("outline_file"), "panel '" + o.panel + "': " + e.what());
    }
  } else {
    given = read_points(r, "points_m", true);
    inner.assign(given.size(), {});
  }
  for (std::size_t i = 0; i < given.size(); ++i)
    if (!given[i].allFinite() || given[i].cwiseAbs().maxCoeff() > TableReader::kMaxVectorComponent) {
      char at[96];
      std::snprintf(at, sizeof at, "point %zu is (%g, %g) m", i, given[i].x(), given[i].y());
      r.fail(points_key, r.find(points_key),
             "panel '" + o.panel + "': " + (d.outline_file.empty() ? "" : d.outline_file + ": ") + at +
                 "; expected finite coordinates within " + fmt(TableReader::kMaxVectorComponent) + " m");
    }
  const Index n = static_cast<Index>(given.size());
  if (n < 3)
    r.fail(points_key, r.find(points_key), "panel '" + o.panel + "': an outline needs at least 3 points, got " + std::to_string(n));
  // curves on sides: {after = i, controls_m = [[x, y], [x, y]]} (cubic) or {after = i, bulge = b} (arc)
  read_table_array(r, "curves", r.key_name("curves"), [&](TableReader& c, size_t) {
    const Index after = static_cast<Index>(c.integer("after", std::nullopt, 0, std::max<Index>(0, n - 1)));
    const Vec2 p0 = given[size_t(after)], p1 = given[size_t((after + 1) % n)];
    std::vector<Vec2> pts{p0};
    const std::vector<Vec2> controls = read_points(c, "controls_m", false);
    const bool has_bulge = c.find("bulge") != nullptr;
    if (controls.empty() == !has_bulge)
      c.fail("controls_m", nullptr, "give either controls_m (two control points of a cubic Bezier, m) or bulge (an arc)");
    if (!controls.empty()) {
      if (controls.size() != 2) c.fail("controls_m", c.find("controls_m"), "expected two control points");
      try {
        flatten_cubic(p0, controls[0], controls[1], p1, tolerance_m, pts);
      } catch (const std::runtime_error& e) {
        c.fail("controls_m", c.find("controls_m"), "panel '" + o.panel + "': " + e.what());
      }
    } else {
      const Real bulge = c.number("bulge", std::nullopt, Range::any, "tan of a quarter of the arc's angle");
      try {
        flatten_arc(p0, p1, bulge, tolerance_m, pts);
      } catch (const std::runtime_error& e) {
        c.fail("bulge", c.find("bulge"), "panel '" + o.panel + "': " + e.what());
      }
    }
    inner[size_t(after)].assign(pts.begin() + 1, pts.end() - 1);
  });
  std::vector<Index> index_of(given.size());
  for (std::size_t i = 0; i < given.size(); ++i) {
    index_of[i] = static_cast<Index>(o.points.size());
    o.points.push_back(given[i]);
    o.points.insert(o.points.end(), inner[i].begin(), inner[i].end());
  }
  auto point = [&](TableReader& t, const std::string& key) {
    const Index i = static_cast<Index>(t.integer(key, std::nullopt, 0, std::max<Index>(0, n - 1)));
    return index_of[size_t(i)];
  };
  read_table_array(r, "edges", r.key_name("edges"), [&](TableReader& e, size_t) {
    const std::optional<std::string> en = e.string("name");
    if (!en) e.fail("name", nullptr, "missing required key; expected the edge's name");
    for (const auto& other : o.edges)
      if (other.name == *en) e.fail("name", e.find("name"), "panel '" + o.panel + "': edge '" + *en + "' is named twice");
    o.edges.push_back({*en, point(e, "from"), point(e, "to")});
  });
  if (const toml::node* c = r.find("corners")) {
    const toml::array* a = c->as_array();
    if (a == nullptr || a->size() != 4)
      r.fail("corners", c, "expected 4 point indices: bottom-left, bottom-right, top-right, top-left");
    Corners k{};
    for (size_t q = 0; q < 4; ++q) {
      const toml::node& v = (*a)[q];
      if (!v.is_integer() || *v.value<std::int64_t>() < 0 || *v.value<std::int64_t>() >= n)
        r.fail("corners", &v, "expected point indices from 0 to " + std::to_string(n - 1));
      k[q] = index_of[size_t(*v.value<std::int64_t>())];
    }
    d.corners = k;
  }
  bool clockwise = false;
  try {
    clockwise = validate_outline(o);
  } catch (const PatternError& e) {
    r.fail(points_key, r.find(points_key), (d.outline_file.empty() ? "" : d.outline_file + ": ") + e.what());
  }
  if (clockwise && d.corners) {
    const Index m = o.size();
    for (Index& c : *d.corners) c = (m - c) % m;
  }
  d.grain_deg = r.number("grain_deg", 0.0, Range::any, "degrees, the grain line's angle to the pattern's y axis");
  if (std::abs(d.grain_deg) > 90) r.fail("grain_deg", r.find("grain_deg"), "expected an angle from -90 to 90 degrees");
  // placement
  const toml::table* pt = r.table("placement", true);
  TableReader pr(*pt, r.key_name("placement"), r.file());
  const std::optional<std::string> type = pr.string("type");
  if (type == std::optional<std::string>("flat")) {
    d.placement.kind = PanelPlacement::Kind::flat;
    d.placement.origin_m = pr.vec3("position_m", "m, where the pattern's origin goes").value_or(Vec3::Zero());
    d.placement.rotation = rotation_from_degrees(pr.vec3("rotation_deg", "degrees about x, y, z").value_or(Vec3::Zero()));
  } else if (type == std::optional<std::string>("cylinder")) {
    d.placement.kind = PanelPlacement::Kind::cylinder;
    d.placement.origin_m = pr.vec3("axis_m", "m, a point of the vertical axis at the pattern's y = 0").value_or(Vec3::Zero());
    d.placement.radius_m = pr.number("radius_m", std::nullopt, Range::positive, "m");
    d.placement.angle_deg = pr.number("angle_deg", 0.0, Range::any, "degrees from +z towards +x, where the pattern's x = 0 goes");
  } else if (type == std::optional<std::string>("around")) {
    PanelDesc::Around a;
    a.part = pr.string("part").value_or("");
    const std::vector<std::string> parts{"legs", "hip", "waist", "bust", "shoulder", "neck"};
    if (std::find(parts.begin(), parts.end(), a.part) == parts.end())
      pr.fail("part", pr.find("part"), "expected a dress-form level: " + join(parts) + "; got \"" + a.part + "\"");
    a.pattern_y_m = pr.number("pattern_y_m", 0.0, Range::any, "m, the pattern's y placed at the part's height");
    a.clearance_m = pr.number("clearance_m", a.clearance_m, Range::non_negative, "m over the body's radius there");
    a.centre_deg = pr.number("centre_deg", 0.0, Range::any, "degrees from +z towards +x, where the panel's middle goes");
    a.key = r.key_name("placement");
    a.line = static_cast<int>(pt->source().begin.line);
    d.around = a;
  } else {
    pr.fail("type", pr.find("type"), "expected \"flat\", \"cylinder\" or \"around\"");
  }
  pr.finish();
  if (const toml::node* pe = r.find("pin_edges")) {
    const toml::array* a = pe->as_array();
    if (a == nullptr) r.fail("pin_edges", pe, "expected an array of edge names");
    for (const toml::node& e : *a) {
      if (!e.is_string()) r.fail("pin_edges", &e, "expected edge names (strings)");
      const std::string en = *e.value<std::string>();
      try {
        o.edge(en);
      } catch (const PatternError& err) {
        r.fail("pin_edges", &e, err.what());
      }
      d.pin_edges.push_back(en);
    }
  }
  return d;
}

SeamSide read_seam_side(TableReader& r) {
  SeamSide side;
  const std::optional<std::string> panel = r.string("panel"), edge = r.string("edge");
  if (!panel || !edge) r.fail(panel ? "edge" : "panel", nullptr, "missing required key; a seam side needs panel and edge");
  side.panel = *panel;
  side.edge = *edge;
  side.from_m = r.number("from_m", 0.0, Range::non_negative, "m along the edge");
  side.to_m = r.find("to_m") ? r.number("to_m", std::nullopt, Range::positive, "m along the edge") : -1;
  side.reversed = r.boolean("reversed", false);
  return side;
}

// [garment]: the pattern file (panels and seams) and how panels are meshed
void read_garment(TableReader& r, SceneDesc& s, const std::string& scene_path) {
  namespace fs = std::filesystem;
  GarmentDesc g;
  const std::optional<std::string> file = r.string("pattern");
  if (!file) r.fail("pattern", nullptr, "missing required key; expected the pattern file (TOML with [[panels]] and [[seams]])");
  fs::path p(*file);
  if (p.is_relative()) p = fs::path(scene_path).parent_path() / p;
  if (!fs::is_regular_file(p)) r.fail("pattern", r.find("pattern"), "no such file: " + p.string());
  g.pattern_file = p.string();
  g.mesh = r.string("mesh").value_or("coons");
  if (g.mesh != "coons" && g.mesh != "uniform")
    r.fail("mesh", r.find("mesh"), "expected \"coons\" (the 4-boundary grid) or \"uniform\", got \"" + g.mesh + "\"");
  g.spacing_m = r.number("spacing_m", g.spacing_m, Range::positive, "m");
  g.smoothing = static_cast<int>(r.integer("smoothing", 0, 0, 1000));
  g.flatten_tolerance_m = r.number("flatten_tolerance_m", g.flatten_tolerance_m, Range::positive, "m");
  if (g.flatten_tolerance_m < 1e-6)
    r.fail("flatten_tolerance_m", r.find("flatten_tolerance_m"),
           "expected a tolerance of at least 1e-06 m (a micrometre), got " + fmt(g.flatten_tolerance_m));
  g.off_grain_nearest = r.choice("off_grain_cells", {"error", "nearest"}) == "nearest";
  r.finish();
  // the pattern file
  std::ifstream in(p, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  toml::table root;
  try {
    root = toml::parse(text.str(), g.pattern_file);
  } catch (const toml::parse_error& e) {
    throw SceneError(g.pattern_file, static_cast<int>(e.source().begin.line), "", "TOML syntax error: " + std::string(e.description()));
  }
  g.pattern_text = text.str();
  TableReader top(root, "", g.pattern_file);
  read_table_array(top, "panels", "panels", [&](TableReader& t, size_t) {
    g.panels.push_back(read_panel(t, g.flatten_tolerance_m));
    for (std::size_t q = 0; q + 1 < g.panels.size(); ++q)
      if (g.panels[q].outline.panel == g.panels.back().outline.panel)
        t.fail("name", t.find("name"), "panel '" + g.panels.back().outline.panel + "' is named twice");
  });
  if (g.panels.empty()) top.fail("panels", nullptr, "expected at least one [[panels]] table");
  // a bound on the particles the grids will have (the box of each outline, or a square of
  // a quarter of its perimeter, over the spacing squared): a 10 km panel or a spacing of
  // 1e-7 m is refused here rather than by running out of memory
  Real particles = 0;
  for (const PanelDesc& pd : g.panels) {
    Eigen::AlignedBox<Real, 2> box;
    Real perimeter = 0;
    const auto& pts = pd.outline.points;
    for (std::size_t k = 0; k < pts.size(); ++k) {
      box.extend(pts[k]);
      perimeter += (pts[(k + 1) % pts.size()] - pts[k]).norm();
    }
    const Vec2 size = box.sizes();
    particles += std::max(size.x() * size.y(), perimeter * perimeter / 16) / (g.spacing_m * g.spacing_m) +
                 perimeter / g.spacing_m;
  }
  if (!(particles <= kMaxGarmentParticles))
    r.fail("spacing_m", r.find("spacing_m"),
           "the panels would have about " + fmt(particles) + " particles at a spacing of " + fmt(g.spacing_m) +
               " m (at most " + fmt(kMaxGarmentParticles) + "): a larger spacing, or panels of garment size");
  std::vector<std::vector<Real>> lengths;
  read_table_array(top, "seams", "seams", [&](TableReader& t, size_t) {
    SeamSpec seam;
    const std::optional<std::string> name = t.string("name");
    if (!name) t.fail("name", nullptr, "missing required key; expected the seam's name");
    seam.name = *name;
    // the cache's OBJ names each panel and each seam as a group: one name, one thing
    for (const SeamSpec& other : g.seams)
      if (other.name == seam.name) t.fail("name", t.find("name"), "seam '" + seam.name + "' is named twice");
    for (const PanelDesc& pd : g.panels)
      if (pd.outline.panel == seam.name)
        t.fail("name", t.find("name"), "seam '" + seam.name + "' has a panel's name; expected a name of its own");
    std::vector<Real> len;
    for (const char* key : {"a", "b"}) {
      TableReader side(*t.table(key, true), t.key_name(key), t.file());
      SeamSide sd = read_seam_side(side);
      side.finish();
      const PanelDesc* panel = nullptr;
      for (const PanelDesc& pd : g.panels)
        if (pd.outline.panel == sd.panel) panel = &pd;
      if (panel == nullptr) t.fail(key, t.find(key), "seam '" + seam.name + "': no panel named '" + sd.panel + "'");
      try {
        len.push_back(polyline_length(panel->outline.edge_points(panel->outline.edge(sd.edge))));
      } catch (const PatternError& e) {
        t.fail(key, t.find(key), "seam '" + seam.name + "': " + e.what());
      }
      // the range by arc length must lie on the edge
      const Real to = sd.to_m < 0 ? len.back() : sd.to_m;
      if (!(sd.from_m < to) || to > len.back() * (1 + 1e-9) + 1e-12) {
        const char* which = sd.to_m >= 0 && to > len.back() * (1 + 1e-9) + 1e-12 ? "to_m" : "from_m";
        side.fail(which, side.find(which),
                  "seam '" + seam.name + "': the range " + fmt(sd.from_m) + " to " + fmt(to) +
                      " m is not within panel '" + sd.panel + "', edge '" + sd.edge + "' (0 to " + fmt(len.back()) +
                      " m), from_m below to_m");
      }
      (std::string(key) == "a" ? seam.a : seam.b) = sd;
    }
    g.seams.push_back(seam);
    lengths.push_back(len);
  });
  try {
    check_single_layer(g.seams, lengths);
  } catch (const PatternError& e) {
    top.fail("seams", top.find("seams"), e.what());
  }
  top.finish();
  s.garment = std::move(g);
}

// [assembly]: the two stages of a garment
void read_assembly(TableReader& r, GarmentDesc& g) {
  g.gap_tolerance_m = r.number("gap_tolerance_m", g.gap_tolerance_m, Range::positive, "m");
  g.max_assembly_s = r.number("max_time_s", g.max_assembly_s, Range::positive, "s");
  g.assembly_gravity_scale = r.number("gravity_scale", g.assembly_gravity_scale, Range::non_negative, "times the scene's gravity");
  g.assembly_air_drag_N_s_per_m3 = r.number("air_drag_N_s_per_m3", g.assembly_air_drag_N_s_per_m3, Range::non_negative, "N.s/m^3");
  g.assembly_friction_scale = r.number("friction_scale", g.assembly_friction_scale, Range::non_negative, "times the bodies' friction");
  g.pull_N_per_m = r.number("pull_N_per_m", g.pull_N_per_m, Range::positive, "N per m of seam");
  if (r.find("stitch_stiffness_N_per_m"))
    g.stitch_stiffness_N_per_m = r.number("stitch_stiffness_N_per_m", std::nullopt, Range::positive, "N/m per pair");
  g.seam_jacobian_full = r.choice("seam_jacobian", {"full", "diagonal"}) == "full";
  g.seam_join = r.choice("seam_join", {"auto", "weld", "stitch"});
  g.weld_gap_m = r.number("weld_gap_m", g.weld_gap_m, Range::positive, "m");
  if (g.weld_gap_m > g.gap_tolerance_m)
    r.fail("weld_gap_m", r.find("weld_gap_m"),
           "expected at most gap_tolerance_m (" + std::to_string(g.gap_tolerance_m) + " m): a pair is welded only once stitched");
  r.finish();
}

// one measured quantity that may be given in any of several units
struct Alternative {
  const char* key;
  const char* unit;
  Real (*to_si)(Real);
};

Real identity(Real x) { return x; }

// exactly one of the alternatives (or none, when a fallback exists), converted to SI
Real one_of(TableReader& r, const std::vector<Alternative>& alts, std::optional<Real> fallback,
            Range range) {
  std::vector<std::string> names;
  const Alternative* given = nullptr;
  for (const Alternative& a : alts) {
    names.push_back(a.key);
    if (r.find(a.key) == nullptr) continue;
    if (given != nullptr)
      r.fail(a.key, r.find(a.key), std::string("give only one of: ") + join(names) + " (" + given->key + " is given too)");
    given = &a;
  }
  if (given == nullptr) {
    if (fallback) return *fallback;
    std::string all;
    for (const Alternative& a : alts) all += (all.empty() ? "" : ", ") + std::string(a.key) + " (" + a.unit + ")";
    r.fail(alts.front().key, nullptr, "missing; expected one of: " + all);
  }
  return given->to_si(r.number(given->key, std::nullopt, range, given->unit));
}

// [fabric]: measured properties (sim/fabric/README.md), each in one of its units; with a
// base (a preset), every quantity is optional and falls back to the base's
void read_fabric(TableReader& r, Fabric& f, SceneDesc& s, const Fabric* base) {
  auto from = [&](Real Fabric::*field) { return base ? std::optional<Real>(base->*field) : std::nullopt; };
  f.density_kg_m2 = one_of(r, {{"density_kg_m2", "kg/m^2", identity},
                               {"density_g_m2", "g/m^2", units::density_from_g_m2}},
                           from(&Fabric::density_kg_m2), Range::positive);
  // tensile: per direction, or one value for a balanced fabric
  const std::optional<Real> both = r.find("tensile_N_per_m")
      ? std::optional<Real>(r.number("tensile_N_per_m", std::nullopt, Range::positive, "N/m"))
      : std::nullopt;
  f.tensile_weft_N_per_m = one_of(r, {{"tensile_weft_N_per_m", "N/m", identity},
                                      {"kes_emt_weft_pct", "% extension at 500 gf/cm", units::tensile_from_kes_emt}},
                                  both ? both : from(&Fabric::tensile_weft_N_per_m), Range::positive);
  f.tensile_warp_N_per_m = one_of(r, {{"tensile_warp_N_per_m", "N/m", identity},
                                      {"kes_emt_warp_pct", "% extension at 500 gf/cm", units::tensile_from_kes_emt}},
                                  both ? both : from(&Fabric::tensile_warp_N_per_m), Range::positive);
  // shear: measured directly, or from the tensile stiffness on the 45-degree bias
  std::optional<Real> shear_fallback = from(&Fabric::shear_N_per_m);
  if (r.find("tensile_bias_N_per_m") != nullptr) {
    if (r.find("shear_N_per_m") || r.find("kes_shear_gf_cm_deg"))
      r.fail("tensile_bias_N_per_m", r.find("tensile_bias_N_per_m"),
             "give only one of: shear_N_per_m, kes_shear_gf_cm_deg, tensile_bias_N_per_m");
    const Real bias = r.number("tensile_bias_N_per_m", std::nullopt, Range::positive, "N/m");
    try {
      shear_fallback = shear_from_bias(f.tensile_weft_N_per_m, f.tensile_warp_N_per_m, bias);
    } catch (const std::invalid_argument& e) {
      r.fail("tensile_bias_N_per_m", r.find("tensile_bias_N_per_m"), e.what());
    }
  }
  f.shear_N_per_m = one_of(r, {{"shear_N_per_m", "N/m per radian", identity},
                               {"kes_shear_gf_cm_deg", "gf/(cm.deg)", units::shear_from_kes_g}},
                           shear_fallback, Range::non_negative);
  const Real density = f.density_kg_m2;
  auto bending = [&](const char* si, const char* kes, const char* length, std::optional<Real> fallback) {
    const bool by_length = r.find(length) != nullptr;
    const Real value = one_of(r, {{si, "N.m", identity},
                                  {kes, "gf.cm^2/cm", units::bending_from_kes_b},
                                  {length, "cm, cantilever bending length", identity}},
                              fallback, Range::non_negative);
    return by_length ? units::bending_from_bending_length(value, density) : value;
  };
  const std::optional<Real> bend_both = r.find("bending_N_m")
      ? std::optional<Real>(r.number("bending_N_m", std::nullopt, Range::non_negative, "N.m"))
      : std::nullopt;
  f.bending_weft_N_m = bending("bending_weft_N_m", "kes_bending_weft_gf_cm2_cm", "bending_length_weft_cm",
                               bend_both ? bend_both : from(&Fabric::bending_weft_N_m));
  f.bending_warp_N_m = bending("bending_warp_N_m", "kes_bending_warp_gf_cm2_cm", "bending_length_warp_cm",
                               bend_both ? bend_both : from(&Fabric::bending_warp_N_m));
  f.damping_N_s_per_m = r.number("damping_N_s_per_m", base ? base->damping_N_s_per_m : 0.0, Range::non_negative, "N.s/m");
  f.friction = r.number("friction", base ? base->friction : 0.0, Range::non_negative, "Coulomb coefficient, dimensionless");
  f.thickness_m = r.number("thickness_m", base ? base->thickness_m : 0.0, Range::non_negative, "m");
  if (r.find("strain_limit") != nullptr) {
    s.strain_limit = r.number("strain_limit", std::nullopt, Range::positive, "strain, 0.05 = 5 %");
    s.strain_limit_iterations = static_cast<int>(r.integer("strain_limit_iterations", 4, 1, 100));
  }
  // the grid must be able to represent it (shear far stiffer than tension cannot be)
  try {
    map_to_grid(f, 1, 1);
  } catch (const std::invalid_argument& e) {
    r.fail("shear_N_per_m", r.find("shear_N_per_m"), e.what());
  }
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

ColliderDesc read_collider(TableReader& r, const Fabric& fabric, const std::string& scene_path) {
  ColliderDesc c;
  const std::optional<std::string> type = r.string("type");
  if (!type) r.fail("type", nullptr, "missing required key; expected \"sphere\", \"plane\", \"mesh\" or \"dress_form\"");
  c.type = *type;
  if (c.type == "sphere") {
    const std::optional<Vec3> center = r.vec3("center_m", "m");
    if (!center) r.fail("center_m", nullptr, "missing required key; expected an array of 3 numbers (m)");
    c.center_m = *center;
    c.radius_m = r.number("radius_m", std::nullopt, Range::positive, "m");
  } else if (c.type == "plane") {
    c.point_m = r.vec3("point_m", "m").value_or(Vec3::Zero());
    c.normal = r.vec3("normal", "direction, any length").value_or(Vec3::UnitY());
    if (c.normal.norm() == 0) r.fail("normal", r.find("normal"), "expected a non-zero vector");
  } else if (c.type == "mesh") {
    namespace fs = std::filesystem;
    auto resolve = [&](const std::string& key, const std::string& file, const toml::node* at) {
      fs::path p(file);
      if (p.is_relative()) p = fs::path(scene_path).parent_path() / p;
      if (!fs::is_regular_file(p)) r.fail(key, at, "no such file: " + p.string());
      return p.string();
    };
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
        c.sequence.emplace_back(time, resolve("sequence", *f->value<std::string>(), f));
      }
      c.file = c.sequence.front().second;
      c.file_line = line_of(r.find("sequence"));
    } else {
      const std::optional<std::string> file = r.string("file");
      if (!file)
        r.fail("file", nullptr, "missing required key; expected the body's mesh file (OBJ, STL, PLY, glTF, FBX, DAE, DXF), or a sequence of them");
      c.file = resolve("file", *file, r.find("file"));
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
  } else if (c.type == "dress_form") {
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
  } else {
    r.fail("type", r.find("type"), "expected \"sphere\", \"plane\", \"mesh\" or \"dress_form\", got \"" + c.type + "\"");
  }
  if (const toml::node* n = r.find("keyframes"); n != nullptr && (c.type == "mesh" || c.type == "dress_form")) {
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
  if ((c.type == "mesh" || c.type == "dress_form") && r.find("cells") != nullptr &&
      !(r.find("cells")->is_string() && *r.find("cells")->value<std::string>() == "auto")) {
    const Index k = static_cast<Index>(r.integer("cells", std::nullopt, 1, 256));
    c.cells = {k, k, k};
  }
  c.friction = r.number("friction", fabric.friction, Range::non_negative, "Coulomb coefficient, dimensionless");
  c.offset_m = r.number("offset_m", fabric.thickness_m > 0 ? fabric.thickness_m : 0.002, Range::non_negative, "m");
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
  s.tolerance_m = r.number("tolerance_m", 1e-6, Range::positive, "m, local position error per step (merson)");
  s.cg_tolerance = r.number("cg_tolerance", 1e-3, Range::positive, "a relative residual (implicit methods)");
  if (s.cg_tolerance >= 1)
    r.fail("cg_tolerance", r.find("cg_tolerance"),
           "expected a relative residual below 1 (at 1 or more a solve stops before its first iteration), got " +
               fmt(s.cg_tolerance));
  s.cg_max_iterations = static_cast<int>(r.integer("cg_max_iterations", 200, 1, 100000));
  s.cg_preconditioner = r.choice("cg_preconditioner", {"auto", "amg", "ssor", "block_jacobi"});
  s.cg_amg_refresh = static_cast<int>(r.integer("cg_amg_refresh", 1, 1, 1000000));
  s.cg_chunks = static_cast<int>(r.integer("cg_chunks", 2, 1, 4096));
  s.cg_order_by_height = r.choice("cg_row_order", {"auto", "model"}) == "auto";
  s.bending = r.choice("bending", {"auto", "implicit", "explicit"});
  s.cg_ssor_omega = r.number("cg_ssor_omega", 1.0, Range::positive, "SSOR's relaxation factor, 0 < omega < 2");
  if (!(s.cg_ssor_omega < 2))
    r.fail("cg_ssor_omega", r.find("cg_ssor_omega"),
           "expected SSOR's relaxation factor below 2 (0 < omega < 2), got " + fmt(s.cg_ssor_omega));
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
  r.finish();
}

// a fabric file: one [fabric] table; quantities it leaves out come from `base` (none:
// the file must give every required one)
Fabric read_fabric_file(const std::filesystem::path& file, const Fabric* base = nullptr) {
  const std::string shown = file.lexically_normal().string();
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  toml::table root;
  try {
    root = toml::parse(text.str(), shown);
  } catch (const toml::parse_error& e) {
    throw SceneError(shown, static_cast<int>(e.source().begin.line), "", "TOML syntax error: " + std::string(e.description()));
  }
  TableReader top(root, "", shown);
  TableReader r(*top.table("fabric", true), "fabric", shown);
  Fabric f;
  SceneDesc ignored;
  read_fabric(r, f, ignored, base);
  top.finish();
  return f;
}

// scenes/fabrics/<name>.toml beside the scene's folder, read as a [fabric] table
Fabric load_preset(TableReader& scene_reader, const std::string& name, const std::string& scene_path) {
  std::string looked_for;
  const std::string file = fabric_preset_file(scene_path, name, &looked_for);
  if (file.empty())
    scene_reader.fail("preset", scene_reader.find("preset"), "no fabric preset '" + name + "' (looked for " + looked_for + ")");
  return read_fabric_file(file);
}

std::string scene_name(const std::string& path) {
  namespace fs = std::filesystem;
  fs::path dir = fs::path(path).parent_path();
  if (dir.empty() || dir.filename().empty() || dir.filename() == "." || dir.filename() == "..")
    dir = fs::weakly_canonical(fs::absolute(fs::path(path))).parent_path();
  return dir.filename().string();
}

}  // namespace

std::string fabric_preset_file(const std::string& scene_path, const std::string& name, std::string* looked_for) {
  namespace fs = std::filesystem;
  const fs::path file = fs::path(scene_path).parent_path() / ".." / "fabrics" / (name + ".toml");
  if (looked_for) *looked_for = file.lexically_normal().string();
  if (name.empty() || name.find('/') != std::string::npos || !fs::is_regular_file(file)) return "";
  return file.string();
}

Fabric load_fabric_file(const std::string& path, const Fabric* base) {
  if (!std::filesystem::is_regular_file(path)) throw SceneError(path, 0, "", "no such fabric file");
  return read_fabric_file(path, base);
}

std::string fnv1a64_hex(const std::string& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

SceneDesc parse_scene_text(const std::string& text, const std::string& path) {
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    throw SceneError(path, static_cast<int>(e.source().begin.line), "",
                     "TOML syntax error: " + std::string(e.description()));
  }
  SceneDesc s;
  s.path = path;
  s.name = scene_name(path);
  s.inputs.push_back({"scene", path, "fnv1a64:" + fnv1a64_hex(text)});
  TableReader top(root, "", path);
  // the cloth first (pins need its resolution), or a garment's pattern
  if (const toml::table* g = top.table("garment", false)) {
    if (top.find("cloth") != nullptr) top.fail("cloth", top.find("cloth"), "a scene has either [cloth] (a sheet) or [garment], not both");
    if (top.find("pins") != nullptr) top.fail("pins", top.find("pins"), "a garment pins edges with pin_edges in its pattern file");
    TableReader r(*g, "garment", path);
    read_garment(r, s, path);
    if (const toml::table* a = top.table("assembly", false)) {
      TableReader ar(*a, "assembly", path);
      read_assembly(ar, *s.garment);
    }
  } else {
    if (top.find("assembly") != nullptr) top.fail("assembly", top.find("assembly"), "[assembly] belongs to a [garment]");
    TableReader r(*top.table("cloth", true), "cloth", path);
    read_cloth(r, s);
  }
  {
    TableReader r(*top.table("fabric", true), "fabric", path);
    std::optional<Fabric> preset;
    if (const std::optional<std::string> name = r.string("preset")) {
      preset = load_preset(r, *name, path);
      const std::string file = fabric_preset_file(path, *name);
      s.inputs.push_back({"fabric preset", file, file_hash(file)});
    }
    read_fabric(r, s.sheet.fabric, s, preset ? &*preset : nullptr);
  }
  if (const toml::table* t = top.table("pins", false)) {
    TableReader r(*t, "pins", path);
    read_pins(r, s.sheet);
  }
  if (const toml::table* t = top.table("forces", false)) {
    TableReader r(*t, "forces", path);
    read_forces(r, s);
  }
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
  if (const toml::node* n = top.find("colliders")) {
    const toml::array* a = n->as_array();
    if (a == nullptr || !a->is_array_of_tables())
      top.fail("colliders", n, "expected an array of tables ([[colliders]]), got " + type_name(*n));
    for (size_t k = 0; k < a->size(); ++k) {
      TableReader r(*(*a)[k].as_table(), "colliders[" + std::to_string(k) + "]", path);
      s.colliders.push_back(read_collider(r, s.sheet.fabric, path));
      s.colliders.back().index = static_cast<int>(k);
    }
  }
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
  // the cache key: every file the results depend on
  if (s.garment) {
    s.inputs.push_back({"pattern", s.garment->pattern_file, "fnv1a64:" + fnv1a64_hex(s.garment->pattern_text)});
    for (const PanelDesc& p : s.garment->panels)
      if (!p.outline_file.empty()) s.inputs.push_back({"outline", p.outline_file, file_hash(p.outline_file)});
  }
  for (const ColliderDesc& c : s.colliders) {
    if (c.sequence.empty() && !c.file.empty()) s.inputs.push_back({"body mesh", c.file, file_hash(c.file)});
    for (const auto& [t, file] : c.sequence) s.inputs.push_back({"body mesh", file, file_hash(file)});
  }
  s.rekey();
  return s;
}

const std::string& build_id() {
  static const std::string id = [] {
    const std::string h = file_hash("/proc/self/exe");
    return h == "missing" ? std::string("unknown") : h;
  }();
  return id;
}

std::string file_hash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "missing";
  std::uint64_t h = 0xcbf29ce484222325ull;
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    const std::streamsize n = in.gcount();
    for (std::streamsize i = 0; i < n; ++i) {
      h ^= static_cast<unsigned char>(buf[i]);
      h *= 0x100000001b3ull;
    }
  }
  if (in.bad()) return "missing";
  char out[32];
  std::snprintf(out, sizeof out, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
  return out;
}

void SceneDesc::rekey() {
  std::string key = "build " + build_id() + "\n";
  for (const SceneInput& i : inputs) key += i.role + " " + i.hash + "\n";
  files_hash = "fnv1a64:" + fnv1a64_hex(key);
  for (const auto& [flag, value] : overrides) key += flag + " " + value + "\n";
  hash = "fnv1a64:" + fnv1a64_hex(key);
}

void SceneDesc::add_override(const std::string& flag, const std::string& value) {
  overrides.emplace_back(flag, value);
  rekey();
}

nlohmann::json key_json(const SceneDesc& scene) {
  nlohmann::json inputs = nlohmann::json::array();
  for (const SceneInput& i : scene.inputs) inputs.push_back({{"role", i.role}, {"path", i.path}, {"hash", i.hash}});
  nlohmann::json overrides = nlohmann::json::object();
  for (const auto& [flag, value] : scene.overrides) overrides[flag] = value;
  return {{"hash", scene.hash},
          {"files_hash", scene.files_hash},
          {"build", build_id()},
          {"inputs", inputs},
          {"overrides", overrides}};
}

std::vector<std::string> key_changes(const SceneDesc& scene, const nlohmann::json& recorded) {
  std::vector<std::string> out;
  const nlohmann::json now = key_json(scene);
  if (!recorded.is_object() || !recorded.contains("inputs") || !recorded.contains("build")) {
    out.push_back("the result records no complete key (an older drape wrote it)");
    return out;
  }
  if (recorded.value("build", std::string()) != now["build"].get<std::string>()) out.push_back("drape was rebuilt");
  const nlohmann::json& before = recorded["inputs"];
  auto find = [](const nlohmann::json& list, const std::string& role, const std::string& path) -> const nlohmann::json* {
    if (!list.is_array()) return nullptr;
    for (const nlohmann::json& i : list)
      if (i.value("role", std::string()) == role && i.value("path", std::string()) == path) return &i;
    return nullptr;
  };
  for (const nlohmann::json& i : now["inputs"]) {
    const std::string role = i["role"], path = i["path"];
    const nlohmann::json* b = find(before, role, path);
    if (b == nullptr)
      out.push_back(role + " " + path + " is new");
    else if (b->value("hash", std::string()) != i["hash"].get<std::string>())
      out.push_back(role + " " + path + " changed");
  }
  if (before.is_array())
    for (const nlohmann::json& b : before)
      if (find(now["inputs"], b.value("role", std::string()), b.value("path", std::string())) == nullptr)
        out.push_back(b.value("role", std::string()) + " " + b.value("path", std::string()) + " is no longer used");
  const nlohmann::json was = recorded.value("overrides", nlohmann::json::object());
  for (const auto& [flag, value] : now["overrides"].items())
    if (!was.contains(flag) || was[flag] != value)
      out.push_back(flag + " " + value.get<std::string>() + " (was " +
                    (was.contains(flag) ? was[flag].get<std::string>() : std::string("not given")) + ")");
  for (const auto& [flag, value] : was.items())
    if (!now["overrides"].contains(flag)) out.push_back(flag + " no longer given (was " + value.get<std::string>() + ")");
  if (out.empty() && recorded.value("hash", std::string()) != scene.hash) out.push_back("the key changed");
  return out;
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
  const std::string& join = scene.garment->seam_join;
  return join == "weld" || (join == "auto" && implicit_method(scene.integrator));
}

}  // namespace drape
