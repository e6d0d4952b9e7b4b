// The garment readers: a scene's [garment] and [assembly] tables and the pattern file
// [garment] names (its panels' outlines, their placement, the seams).
#include <cmath>
#include <filesystem>
#include <set>

#include "pipeline/io/aama_import.h"
#include "pipeline/io/outline_import.h"
#include "pipeline/scene/scene_readers.h"
#include "sim/pattern/outline.h"

namespace drape {
namespace scene_input {
namespace {

using namespace toml_input;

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

// a panel's outline corners as given (points_m, or an outline_file read with its unit), and
// for each the points its side's curve adds (none, until read_curves); the key that gave them
struct GivenOutline {
  std::vector<Vec2> points;
  std::vector<std::vector<Vec2>> inner;
  const char* key = "points_m";
};

GivenOutline read_given_outline(TableReader& r, PanelDesc& d, Real tolerance_m) {
  GivenOutline g;
  const Outline& o = d.outline;
  if (const std::optional<std::string> file = r.string("outline_file")) {
    namespace fs = std::filesystem;
    g.key = "outline_file";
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
    const std::optional<std::string> layer = r.string("outline_layer");
    if (!layer && p.extension() == ".dxf" && is_aama_file(p.string()))
      r.fail("outline_file", r.find("outline_file"),
             "panel '" + o.panel + "': " + p.string() +
                 " is a DXF-AAMA / ASTM pattern file (its pieces in blocks); take a piece with from_aama = { file, "
                 "piece } (`drape pattern list` prints them), or name the polyline's layer (outline_layer)");
    try {
      ImportedOutline imported = import_outline(p.string(), unit, tolerance_m, layer.value_or(""));
      g.points = std::move(imported.points);
      g.inner = std::move(imported.inner);
    } catch (const std::runtime_error& e) {
      r.fail("outline_file", r.find("outline_file"), "panel '" + o.panel + "': " + e.what());
    }
  } else {
    g.points = read_points(r, "points_m", true);
    g.inner.assign(g.points.size(), {});
  }
  for (std::size_t i = 0; i < g.points.size(); ++i)
    if (!g.points[i].allFinite() || g.points[i].cwiseAbs().maxCoeff() > TableReader::kMaxVectorComponent) {
      char at[96];
      std::snprintf(at, sizeof at, "point %zu is (%g, %g) m", i, g.points[i].x(), g.points[i].y());
      r.fail(g.key, r.find(g.key),
             "panel '" + o.panel + "': " + (d.outline_file.empty() ? "" : d.outline_file + ": ") + at +
                 "; expected finite coordinates within " + fmt(TableReader::kMaxVectorComponent) + " m");
    }
  if (g.points.size() < 3)
    r.fail(g.key, r.find(g.key),
           "panel '" + o.panel + "': an outline needs at least 3 points, got " + std::to_string(g.points.size()));
  return g;
}

// curves on sides: {after = i, controls_m = [[x, y], [x, y]]} (cubic) or {after = i, bulge = b}
// (arc), flattened into the points their side adds
void read_curves(TableReader& r, const std::string& panel, Real tolerance_m, GivenOutline& g) {
  const Index n = static_cast<Index>(g.points.size());
  read_table_array(r, "curves", r.key_name("curves"), [&](TableReader& c, size_t) {
    const Index after = static_cast<Index>(c.integer("after", std::nullopt, 0, std::max<Index>(0, n - 1)));
    const Vec2 p0 = g.points[size_t(after)], p1 = g.points[size_t((after + 1) % n)];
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
        c.fail("controls_m", c.find("controls_m"), "panel '" + panel + "': " + e.what());
      }
    } else {
      const Real bulge = c.number("bulge", std::nullopt, Range::any, "tan of a quarter of the arc's angle");
      try {
        flatten_arc(p0, p1, bulge, tolerance_m, pts);
      } catch (const std::runtime_error& e) {
        c.fail("bulge", c.find("bulge"), "panel '" + panel + "': " + e.what());
      }
    }
    g.inner[size_t(after)].assign(pts.begin() + 1, pts.end() - 1);
  });
}

// corners = [a, b, c, d]: four numbers from `first` up, number k meaning outline point
// point_of[k - first] (the given points' indices, or a from_aama panel's turn points)
void read_corners(TableReader& r, PanelDesc& d, const std::vector<Index>& point_of, Index first, const std::string& what) {
  const toml::node* c = r.find("corners");
  if (c == nullptr) return;
  const Index n = static_cast<Index>(point_of.size());
  const toml::array* a = c->as_array();
  if (a == nullptr || a->size() != 4) r.fail("corners", c, "expected 4 " + what + ": bottom-left, bottom-right, top-right, top-left");
  Corners k{};
  for (size_t q = 0; q < 4; ++q) {
    const toml::node& v = (*a)[q];
    if (!v.is_integer() || *v.value<std::int64_t>() < first || *v.value<std::int64_t>() >= first + n)
      r.fail("corners", &v, "expected " + what + " from " + std::to_string(first) + " to " + std::to_string(first + n - 1));
    k[q] = point_of[size_t(*v.value<std::int64_t>() - first)];
  }
  d.corners = k;
}

// the named edges and the four corners, by the given points' indices (index_of: a given
// point's index in the flattened outline)
void read_edges_and_corners(TableReader& r, PanelDesc& d, const std::vector<Index>& index_of) {
  Outline& o = d.outline;
  const Index n = static_cast<Index>(index_of.size());
  auto point = [&](TableReader& t, const std::string& key) {
    const Index i = static_cast<Index>(t.integer(key, std::nullopt, 0, std::max<Index>(0, n - 1)));
    return index_of[size_t(i)];
  };
  read_table_array(r, "edges", r.key_name("edges"), [&](TableReader& e, size_t) {
    const std::optional<std::string> en = e.string("name");
    if (!en) e.fail("name", nullptr, "missing required key; expected the edge's name");
    for (const auto& other : o.edges)
      if (other.name == *en) e.fail("name", e.find("name"), "panel '" + o.panel + "': edge '" + *en + "' is named twice");
    const Index from = point(e, "from"), to = point(e, "to");
    o.edges.push_back({*en, from, to, e.string("label").value_or("")});
  });
  read_corners(r, d, index_of, 0, "point indices");
}

// from_aama = { file, piece, size, line, units, origin, turn_deg }: the outline of one piece of a
// DXF-AAMA / ASTM D6673 file, its edges named "1".."n" between turn points; false when the
// panel has no from_aama. grain_deg_from_file: the piece's grain line (layer 7), if any.
bool read_aama_panel(TableReader& r, PanelDesc& d, std::optional<Real>& grain_deg_from_file,
                     std::set<std::string>& warned) {
  constexpr Real kPi = 3.14159265358979323846;
  const toml::table* t = r.table("from_aama", false);
  if (t == nullptr) return false;
  for (const char* other : {"points_m", "outline_file", "curves", "edges"})
    if (r.find(other) != nullptr)
      r.fail(other, r.find(other),
             std::string("from_aama gives the outline and its numbered edges; expected no ") + other + " with it");
  TableReader a(*t, r.key_name("from_aama"), r.file());
  const std::optional<std::string> file = a.string("file");
  if (!file) a.fail("file", nullptr, "missing required key; expected the DXF-AAMA or ASTM file (.dxf)");
  const std::string path = a.existing_file("file", *file, a.find("file"));
  const std::optional<std::string> piece_name = a.string("piece");
  if (!piece_name) a.fail("piece", nullptr, "missing required key; expected the piece's name (its 'Piece Name:' text)");
  const std::optional<std::string> size = a.string("size");
  const std::string line = a.choice("line", {"auto", "sew", "cut"});
  Real unit = 0;
  if (const std::optional<std::string> units = a.string("units")) {
    if (*units == "in") {
      unit = 0.0254;
    } else {
      try {
        unit = unit_in_metres(*units);
      } catch (const std::invalid_argument&) {
        a.fail("units", a.find("units"), "expected the file's unit: \"mm\", \"cm\", \"m\" or \"in\", got \"" + *units + "\"");
      }
    }
  }
  const bool centre = a.choice("origin", {"centre", "file"}) == "centre";
  const Real turn_deg = a.number("turn_deg", 0.0, Range::any,
                                 "degrees counter-clockwise about the origin: a piece laid across the marker turned upright");
  a.finish();
  AamaStyle style;
  try {
    style = read_aama(path, unit);
  } catch (const std::runtime_error& e) {
    a.fail("file", a.find("file"), e.what());
  }
  for (const std::string& w : style.warnings)  // once a file, however many panels it gives
    if (warned.insert(w).second) std::fprintf(stderr, "warning: %s\n", w.c_str());
  // the piece by name (case-insensitive) and, when graded, size
  std::vector<const AamaPiece*> named;
  std::string names, sizes;
  for (const AamaPiece& p : style.pieces) {
    if (names.find("'" + p.name + "'") == std::string::npos) names += (names.empty() ? "" : ", ") + ("'" + p.name + "'");
    if (aama_lower(p.name) == aama_lower(*piece_name)) {
      named.push_back(&p);
      sizes += (sizes.empty() ? "" : ", ") + ("'" + p.size + "'");
    }
  }
  if (named.empty()) a.fail("piece", a.find("piece"), path + " has no piece '" + *piece_name + "'; its pieces: " + names);
  const AamaPiece* piece = nullptr;
  if (size) {
    for (const AamaPiece* p : named)
      if (aama_lower(p->size) == aama_lower(*size)) piece = p;
    if (piece == nullptr)
      a.fail("size", a.find("size"), "piece '" + *piece_name + "' of " + path + " has no size '" + *size + "'; its sizes: " + sizes);
  } else if (named.size() > 1) {
    a.fail("size", nullptr, "piece '" + *piece_name + "' of " + path + " is graded; expected size = one of " + sizes);
  } else {
    piece = named[0];
  }
  AamaOutline o;
  try {
    o = aama_outline(*piece, line == "sew" || (line == "auto" && !piece->sew_m.empty()));
  } catch (const std::runtime_error& e) {
    a.fail(line == "sew" ? "line" : "piece", a.find(line == "sew" ? "line" : "piece"), path + ": " + e.what());
  }
  Vec2 shift = Vec2::Zero();
  if (centre) {
    Eigen::AlignedBox<Real, 2> box;
    for (const Vec2& p : o.points) box.extend(p);
    shift = box.center();
  }
  const Real c = std::cos(turn_deg * kPi / 180), sn = std::sin(turn_deg * kPi / 180);
  auto turned = [&](const Vec2& v) { return Vec2(c * v.x() - sn * v.y(), sn * v.x() + c * v.y()); };
  for (const Vec2& p : o.points) d.outline.points.push_back(turned(p - shift));
  for (std::size_t k = 0; k < o.corners.size(); ++k)
    d.outline.edges.push_back({std::to_string(k + 1), o.corners[k], o.corners[(k + 1) % o.corners.size()]});
  d.turn_points = o.corners;
  d.notch_points = o.notches;
  d.outline_file = path;
  if (piece->grain_m) {
    const Vec2 g = turned((*piece->grain_m)[1] - (*piece->grain_m)[0]);
    Real deg = std::atan2(g.x(), g.y()) * 180 / kPi;  // from +y towards +x
    if (deg > 90) deg -= 180;
    if (deg <= -90) deg += 180;
    grain_deg_from_file = deg;
  }
  return true;
}

// [panels.placement]: flat, on a cylinder, or around a body part of the dress form
void read_placement(TableReader& r, PanelDesc& d) {
  const toml::table* pt = r.table("placement", true);
  TableReader pr(*pt, r.key_name("placement"), r.file());
  const std::optional<std::string> type = pr.string("type");
  if (type == std::optional<std::string>("flat")) {
    d.placement.kind = PanelPlacement::Kind::flat;
    d.placement.origin_m = pr.vec3("position_m", "m, where the pattern's origin goes").value_or(Vec3::Zero());
    d.rotation_deg = pr.vec3("rotation_deg", "degrees about x, y, z").value_or(Vec3::Zero());
    d.placement.rotation = rotation_from_degrees(d.rotation_deg);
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
}

// pin_edges: the panel's edges held in place
void read_pin_edges(TableReader& r, PanelDesc& d) {
  const toml::node* pe = r.find("pin_edges");
  if (pe == nullptr) return;
  const toml::array* a = pe->as_array();
  if (a == nullptr) r.fail("pin_edges", pe, "expected an array of edge names");
  for (const toml::node& e : *a) {
    if (!e.is_string()) r.fail("pin_edges", &e, "expected edge names (strings)");
    const std::string en = *e.value<std::string>();
    try {
      d.outline.edge(en);
    } catch (const PatternError& err) {
      r.fail("pin_edges", &e, err.what());
    }
    d.pin_edges.push_back(en);
  }
}

// [[panels]] of a pattern file: outline (with curves flattened), named edges, corners,
// grain, placement and pinned edges
PanelDesc read_panel(TableReader& r, Real tolerance_m, std::set<std::string>& warned) {
  PanelDesc d;
  Outline& o = d.outline;
  const std::optional<std::string> name = r.string("name");
  if (!name || name->empty()) r.fail("name", r.find("name"), "expected the panel's name, a non-empty string");
  o.panel = *name;
  std::optional<Real> file_grain_deg;
  GivenOutline given;
  if (read_aama_panel(r, d, file_grain_deg, warned)) {
    given.key = "from_aama";
    read_corners(r, d, d.turn_points, 1, "turn point numbers (edge k starts at turn point k)");
  } else {
    given = read_given_outline(r, d, tolerance_m);
    read_curves(r, o.panel, tolerance_m, given);
    std::vector<Index> index_of(given.points.size());
    for (std::size_t i = 0; i < given.points.size(); ++i) {
      index_of[i] = static_cast<Index>(o.points.size());
      o.points.push_back(given.points[i]);
      o.points.insert(o.points.end(), given.inner[i].begin(), given.inner[i].end());
    }
    read_edges_and_corners(r, d, index_of);
  }
  d.outer_by_winding = r.choice("outer_side", {"+z", "winding"}) == "winding";
  d.mirrored = d.outer_by_winding && mirror_if_clockwise(o);
  bool clockwise = false;
  try {
    clockwise = validate_outline(o);
  } catch (const PatternError& e) {
    r.fail(given.key, r.find(given.key), (d.outline_file.empty() ? "" : d.outline_file + ": ") + e.what());
  }
  if (clockwise && d.corners) {
    const Index m = o.size();
    for (Index& c : *d.corners) c = (m - c) % m;
  }
  // a from_aama piece's grain line gives the grain unless grain_deg is given
  d.grain_deg = r.number("grain_deg", file_grain_deg.value_or(0.0), Range::any,
                         "degrees, the grain line's angle to the pattern's y axis");
  if (std::abs(d.grain_deg) > 90) r.fail("grain_deg", r.find("grain_deg"), "expected an angle from -90 to 90 degrees");
  read_placement(r, d);
  if (d.mirrored) {
    if (d.placement.kind != PanelPlacement::Kind::flat || d.around)
      r.fail("outer_side", r.find("outer_side"),
             "panel '" + o.panel + "': a clockwise outline with outer_side = \"winding\" needs a flat placement (its "
             "outer side is -z); give the outline counter-clockwise to wrap it on a cylinder");
    turn_over(d);
  }
  read_pin_edges(r, d);
  return d;
}

// a seam side: {panel, edge} (a name, or a from_aama panel's edge number), or a from_aama
// panel's stretch between two notches {panel, from_notch, to_notch}, which becomes an edge
// of the panel named "notch <from>-<to>"
SeamSide read_seam_side(TableReader& r, std::vector<PanelDesc>& panels, const std::string& seam) {
  SeamSide side;
  const std::optional<std::string> panel = r.string("panel");
  if (!panel) r.fail("panel", nullptr, "missing required key; a seam side needs panel and edge");
  side.panel = *panel;
  PanelDesc* pd = nullptr;
  for (PanelDesc& p : panels)
    if (p.outline.panel == side.panel) pd = &p;
  if (pd == nullptr) r.fail("panel", r.find("panel"), "seam '" + seam + "': no panel named '" + side.panel + "'");
  const bool by_notch = r.find("from_notch") != nullptr || r.find("to_notch") != nullptr;
  if (by_notch) {
    if (r.find("edge") != nullptr)
      r.fail("edge", r.find("edge"), "give either edge or from_notch and to_notch, not both");
    const Index n = static_cast<Index>(pd->notch_points.size());
    if (n < 2)
      r.fail(r.find("from_notch") ? "from_notch" : "to_notch", r.find(r.find("from_notch") ? "from_notch" : "to_notch"),
             "seam '" + seam + "': panel '" + side.panel + "' has " + std::to_string(n) +
                 " notches; from_notch and to_notch name a from_aama panel's notches (`drape pattern list` numbers them)");
    const Index from = static_cast<Index>(r.integer("from_notch", std::nullopt, 1, n));
    const Index to = static_cast<Index>(r.integer("to_notch", std::nullopt, 1, n));
    if (from == to || pd->notch_points[size_t(from - 1)] == pd->notch_points[size_t(to - 1)])
      r.fail("to_notch", r.find("to_notch"), "expected a notch other than from_notch (and not at the same point)");
    side.edge = "notch " + std::to_string(from) + "-" + std::to_string(to);
    bool known = false;
    for (const OutlineEdge& e : pd->outline.edges) known = known || e.name == side.edge;
    if (!known) pd->outline.edges.push_back({side.edge, pd->notch_points[size_t(from - 1)], pd->notch_points[size_t(to - 1)]});
  } else {
    const toml::node* e = r.find("edge");
    if (e == nullptr) r.fail("edge", nullptr, "missing required key; a seam side needs panel and edge");
    if (e->is_integer() && !pd->turn_points.empty()) {
      const std::int64_t k = *e->value<std::int64_t>();
      const std::int64_t n = static_cast<std::int64_t>(pd->turn_points.size());
      if (k < 1 || k > n)
        r.fail("edge", e,
               "seam '" + seam + "': panel '" + side.panel + "' has edges 1 to " + std::to_string(n) + ", not " +
                   std::to_string(k) + " (`drape pattern list` prints them)");
      side.edge = std::to_string(k);
    } else if (!e->is_string()) {
      r.fail("edge", e,
             pd->turn_points.empty() ? "expected the edge's name (a string)"
                                     : "expected the edge's number (from 1) or name");
    } else {
      side.edge = *e->value<std::string>();
    }
  }
  side.from_m = r.number("from_m", 0.0, Range::non_negative, "m along the edge");
  side.to_m = r.find("to_m") ? r.number("to_m", std::nullopt, Range::positive, "m along the edge") : -1;
  side.reversed = r.boolean("reversed", false);
  return side;
}

// a bound on the particles the grids will have (the box of each outline, or a square of a
// quarter of its perimeter, over the spacing squared): a 10 km panel or a spacing of 1e-7 m
// is refused here rather than by running out of memory
void check_particle_bound(TableReader& r, const GarmentDesc& g) {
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
}

// [[seams]]: each a name and two sides (a panel's edge, or a range of it by arc length);
// the sides' lengths, m, for check_single_layer
std::vector<std::vector<Real>> read_seams(TableReader& top, GarmentDesc& g) {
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
    seam.gathered = t.boolean("gather", false);
    std::vector<Real> len;
    for (const char* key : {"a", "b"}) {
      TableReader side(*t.table(key, true), t.key_name(key), t.file());
      SeamSide sd = read_seam_side(side, g.panels, seam.name);
      side.finish();
      const PanelDesc* panel = nullptr;
      for (const PanelDesc& pd : g.panels)
        if (pd.outline.panel == sd.panel) panel = &pd;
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
  return lengths;
}

}  // namespace

InPlane read_in_plane(TableReader& r) {
  return r.choice<InPlane>("in_plane", {{"links", InPlane::links}, {"membrane", InPlane::membrane}});
}

bool mirror_if_clockwise(Outline& outline) {
  if (!(outline.signed_area_m2() < 0)) return false;
  for (Vec2& p : outline.points) p.x() = -p.x();
  return true;
}

void turn_over(PanelDesc& panel) {
  panel.placement.rotation.col(0) = -panel.placement.rotation.col(0);
  panel.placement.rotation.col(2) = -panel.placement.rotation.col(2);
  panel.grain_deg = -panel.grain_deg;
}

namespace {

// [garment.hold]: the label of the edges held, the height (a body's measured one, resolved
// once the colliders are read, or height_m) and the time the hold ends
GarmentDesc::Hold read_hold(const toml::table& t, int line, const std::string& scene_path) {
  TableReader h(t, "garment.hold", scene_path);
  GarmentDesc::Hold hold;
  hold.line = line;
  const std::optional<std::string> label = h.string("label");
  if (!label || label->empty())
    h.fail("label", h.find("label"), "expected the edge label to hold, e.g. \"lower_interface\"");
  hold.label = *label;
  if (h.find("at") != nullptr && h.find("height_m") != nullptr)
    h.fail("height_m", h.find("height_m"), "give either at (a body's measured height) or height_m, not both");
  if (h.find("height_m") != nullptr) {
    hold.height_m = h.number("height_m", std::nullopt, Range::any, "m");
  } else {
    if (h.find("at") == nullptr)
      h.fail("at", nullptr,
             "missing required key; expected at = \"waist\" (the body's measured waist height) or height_m (m)");
    hold.at = h.choice("at", {"waist"});
  }
  hold.until_s = h.number("until_s", std::nullopt, Range::positive, "s of simulated time");
  hold.place = h.boolean("place", false);
  h.finish();
  return hold;
}

}  // namespace

// [garment]: the pattern file (panels and seams) and how panels are meshed
void read_garment(TableReader& r, SceneDesc& s, const std::string& scene_path) {
  GarmentDesc g;
  const std::optional<std::string> file = r.string("pattern");
  if (!file) r.fail("pattern", nullptr, "missing required key; expected the pattern file (TOML with [[panels]] and [[seams]])");
  g.pattern_file = r.existing_file("pattern", *file, r.find("pattern"));
  if (const std::optional<std::string> mesh = r.string("mesh")) {
    if (*mesh != "coons" && *mesh != "uniform")
      r.fail("mesh", r.find("mesh"), "expected \"coons\" (the 4-boundary grid) or \"uniform\", got \"" + *mesh + "\"");
    g.mesh = *mesh == "uniform" ? GarmentDesc::Mesh::uniform : GarmentDesc::Mesh::coons;
  }
  g.spacing_m = r.number("spacing_m", g.spacing_m, Range::positive, "m");
  g.smoothing = static_cast<int>(r.integer("smoothing", 0, 0, 1000));
  g.flatten_tolerance_m = r.number("flatten_tolerance_m", g.flatten_tolerance_m, Range::positive, "m");
  if (g.flatten_tolerance_m < 1e-6)
    r.fail("flatten_tolerance_m", r.find("flatten_tolerance_m"),
           "expected a tolerance of at least 1e-06 m (a micrometre), got " + fmt(g.flatten_tolerance_m));
  using Cells = PanelSpec::OffGrainCells;
  g.off_grain_cells = r.choice<Cells>(
      "off_grain_cells", {{"membrane", Cells::membrane}, {"nearest", Cells::nearest}, {"error", Cells::error}});
  g.in_plane = read_in_plane(r);
  g.clear_bodies = r.boolean("clear_bodies", true);
  if (const toml::table* t = r.table("hold", false))
    g.hold = read_hold(*t, static_cast<int>(r.find("hold")->source().begin.line), scene_path);
  r.finish();
  // the pattern file
  g.pattern_text = file_text(g.pattern_file);
  if (is_garmentcode_json(g.pattern_text)) {
    read_garmentcode(g.pattern_text, g);
    check_particle_bound(r, g);
    s.garment = std::move(g);
    return;
  }
  const toml::table root = parse_toml_text(g.pattern_text, g.pattern_file);
  TableReader top(root, "", g.pattern_file);
  std::set<std::string> warned;  // the AAMA files' warnings already printed
  read_table_array(top, "panels", "panels", [&](TableReader& t, size_t) {
    g.panels.push_back(read_panel(t, g.flatten_tolerance_m, warned));
    for (std::size_t q = 0; q + 1 < g.panels.size(); ++q)
      if (g.panels[q].outline.panel == g.panels.back().outline.panel)
        t.fail("name", t.find("name"), "panel '" + g.panels.back().outline.panel + "' is named twice");
  });
  if (g.panels.empty()) top.fail("panels", nullptr, "expected at least one [[panels]] table");
  check_particle_bound(r, g);
  std::vector<std::vector<Real>> lengths = read_seams(top, g);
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
  g.pull_doubling_s = r.number("pull_doubling_s", g.pull_doubling_s, Range::non_negative, "s; 0: a constant pull");
  if (r.find("max_pull_N_per_m") != nullptr)  // absent: 0, 64 times the pull (assembly_settings)
    g.max_pull_N_per_m = r.number("max_pull_N_per_m", std::nullopt, Range::positive, "N per m of seam");
  if (g.max_pull_N_per_m > 0 && g.max_pull_N_per_m < g.pull_N_per_m)
    r.fail("max_pull_N_per_m", r.find("max_pull_N_per_m"),
           "expected at least pull_N_per_m (" + fmt(g.pull_N_per_m) + " N/m): the pull only grows");
  if (r.find("stitch_stiffness_N_per_m"))
    g.stitch_stiffness_N_per_m = r.number("stitch_stiffness_N_per_m", std::nullopt, Range::positive, "N/m per pair");
  g.seam_jacobian_full = r.choice("seam_jacobian", {"full", "diagonal"}) == "full";
  g.seam_join = r.choice<GarmentDesc::SeamJoin>("seam_join", {{"auto", GarmentDesc::SeamJoin::automatic},
                                                              {"weld", GarmentDesc::SeamJoin::weld},
                                                              {"stitch", GarmentDesc::SeamJoin::stitch}});
  g.weld_gap_m = r.number("weld_gap_m", g.weld_gap_m, Range::positive, "m");
  if (g.weld_gap_m > g.gap_tolerance_m)
    r.fail("weld_gap_m", r.find("weld_gap_m"),
           "expected at most gap_tolerance_m (" + std::to_string(g.gap_tolerance_m) + " m): a pair is welded only once stitched");
  r.finish();
}

}  // namespace scene_input
}  // namespace drape
