// GarmentCode pattern files: parsed into a SourcePattern, then into the garment's panels
// and seams (read_garmentcode) or written as drape's pattern TOML (pattern_toml).
#include "pipeline/scene/garmentcode_file.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "pipeline/scene/scene_error.h"
#include "pipeline/scene/scene_readers.h"
#include "sim/core/rotation.h"

namespace drape {

namespace {

using json = nlohmann::json;

// the largest coordinate a pattern may give (in its own unit), as TOML vectors allow
constexpr Real kMaxCoordinate = 1e6;

std::string fmt_g(Real x) {
  char b[40];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}

// Parses one GarmentCode file, with errors that name the file, a line (of the key the
// error is about, found in the text) and the key.
class Parser {
 public:
  Parser(const std::string& text, const std::string& file) : text_(text), file_(file) {}

  SourcePattern parse() {
    json root;
    try {
      root = json::parse(text_);
    } catch (const json::parse_error& e) {
      fail(line_at(e.byte > 0 ? e.byte - 1 : 0), "", std::string("not valid JSON: ") + e.what());
    } catch (const json::exception& e) {  // a number beyond a double's range, ...
      fail(0, "", std::string("not valid JSON: ") + e.what());
    }
    if (!root.is_object() || !root.contains("pattern") || !root["pattern"].is_object())
      fail(1, "pattern", "expected a GarmentCode specification: an object with \"pattern\" (its panels and stitches)");
    read_properties(root);
    const json& pattern = root["pattern"];
    if (!pattern.contains("panels") || !pattern["panels"].is_object() || pattern["panels"].empty())
      fail(line_of("\"pattern\""), "pattern.panels", "expected an object of panels, by name");
    SourcePattern out;
    out.file = file_;
    for (const std::string& name : panel_order(pattern)) out.panels.push_back(read_panel(name, pattern["panels"][name]));
    read_stitches(pattern, out);
    return out;
  }

 private:
  [[noreturn]] void fail(int line, const std::string& key, const std::string& message) const {
    throw SceneError(file_, line, key, message);
  }

  int line_at(std::size_t pos) const {
    pos = std::min(pos, text_.size());
    return 1 + static_cast<int>(std::count(text_.begin(), text_.begin() + static_cast<std::ptrdiff_t>(pos), '\n'));
  }
  // the line of the n-th (from 0) occurrence of `needle` at or after `from`; the line of
  // `from` when there are fewer
  int line_of(const std::string& needle, std::size_t from = 0, int n = 0) const {
    std::size_t at = from;
    for (int k = 0; k <= n; ++k) {
      const std::size_t found = text_.find(needle, k == 0 ? at : at + 1);
      if (found == std::string::npos) return line_at(from);
      at = found;
    }
    return line_at(at);
  }
  std::size_t panel_pos(const std::string& name) const {
    const std::size_t panels = text_.find("\"panels\"");
    const std::size_t at = text_.find("\"" + name + "\"", panels == std::string::npos ? 0 : panels);
    return at == std::string::npos ? 0 : at;
  }
  int edge_line(const SourcePanel& p, std::size_t k) const {
    const std::size_t edges = text_.find("\"edges\"", panel_pos(p.name));
    return edges == std::string::npos ? p.line : line_of("\"endpoints\"", edges, static_cast<int>(k));
  }
  int stitch_line(std::size_t k) const {
    const std::size_t stitches = text_.find("\"stitches\"");
    if (stitches == std::string::npos) return 0;
    return line_of("\"panel\"", stitches, static_cast<int>(2 * k));
  }

  void read_properties(const json& root) {
    if (!root.contains("properties")) return;
    const json& p = root["properties"];
    const int line = line_of("\"properties\"");
    if (!p.is_object()) fail(line, "properties", "expected an object");
    if (p.contains("curvature_coords")) {
      const json& c = p["curvature_coords"];
      if (!c.is_string() || (c != "relative" && c != "absolute"))
        fail(line_of("\"curvature_coords\""), "properties.curvature_coords", "expected \"relative\" or \"absolute\"");
      relative_ = c == "relative";
    }
    if (p.contains("units_in_meter")) {
      const json& u = p["units_in_meter"];
      if (!u.is_number() || !(u.get<double>() > 0) || !std::isfinite(u.get<double>()))
        fail(line_of("\"units_in_meter\""), "properties.units_in_meter",
             "expected a positive number (100: the pattern is in centimetres)");
      metres_per_unit_ = 1 / u.get<double>();
    }
  }

  // the panels in the file's panel_order (every panel once), or by name
  std::vector<std::string> panel_order(const json& pattern) const {
    std::vector<std::string> order;
    const json& panels = pattern["panels"];
    if (!pattern.contains("panel_order")) {
      for (const auto& [name, value] : panels.items()) order.push_back(name);
      return order;
    }
    const json& o = pattern["panel_order"];
    const int line = line_of("\"panel_order\"");
    if (!o.is_array()) fail(line, "pattern.panel_order", "expected an array of panel names");
    for (const json& n : o) {
      if (!n.is_string()) fail(line, "pattern.panel_order", "expected panel names (strings)");
      const std::string name = n.get<std::string>();
      if (!panels.contains(name)) fail(line, "pattern.panel_order", "no panel named '" + name + "' in pattern.panels");
      if (std::find(order.begin(), order.end(), name) != order.end())
        fail(line, "pattern.panel_order", "panel '" + name + "' is listed twice");
      order.push_back(name);
    }
    for (const auto& [name, value] : panels.items())
      if (std::find(order.begin(), order.end(), name) == order.end())
        fail(line, "pattern.panel_order", "panel '" + name + "' is not listed");
    return order;
  }

  Vec2 point2(const json& v, int line, const std::string& key, const std::string& what) const {
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
      fail(line, key, "expected " + what + ": [x, y], two numbers");
    const Vec2 p(v[0].get<double>(), v[1].get<double>());
    if (!p.allFinite() || p.cwiseAbs().maxCoeff() > kMaxCoordinate)
      fail(line, key, "expected finite numbers of magnitude at most 1e6, got [" + fmt_g(p.x()) + ", " + fmt_g(p.y()) + "]");
    return p;
  }
  Vec3 vector3(const json& panel, const char* name, int line, const std::string& key) const {
    if (!panel.contains(name)) return Vec3::Zero();
    const json& v = panel[name];
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
      fail(line, key, "expected [x, y, z], three numbers");
    const Vec3 r(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
    if (!r.allFinite() || r.cwiseAbs().maxCoeff() > kMaxCoordinate) fail(line, key, "expected finite numbers of magnitude at most 1e6");
    return r;
  }

  SourcePanel read_panel(const std::string& name, const json& p) {
    SourcePanel out;
    out.name = name;
    out.line = line_at(panel_pos(name));
    const std::string key = "pattern.panels." + name;
    if (!p.is_object()) fail(out.line, key, "expected an object with vertices and edges");
    if (!p.contains("vertices") || !p["vertices"].is_array() || p["vertices"].size() < 2)
      fail(out.line, key + ".vertices", "expected an array of at least 2 points [x, y]");
    std::vector<Vec2> vertices;
    for (const json& v : p["vertices"]) vertices.push_back(metres_per_unit_ * point2(v, out.line, key + ".vertices", "a vertex"));
    if (!p.contains("edges") || !p["edges"].is_array() || p["edges"].size() < 2)
      fail(out.line, key + ".edges", "expected an array of at least 2 edges {endpoints: [i, j]}");
    const json& edges = p["edges"];
    const std::size_t n = edges.size();
    std::vector<std::array<std::size_t, 2>> ends(n);
    for (std::size_t k = 0; k < n; ++k) {
      const std::string ek = key + ".edges[" + std::to_string(k) + "]";
      const json& e = edges[k];
      const int line = edge_line(out, k);
      if (!e.is_object() || !e.contains("endpoints") || !e["endpoints"].is_array() || e["endpoints"].size() != 2)
        fail(line, ek, "expected an edge {endpoints: [i, j]}");
      for (int c = 0; c < 2; ++c) {
        const json& v = e["endpoints"][static_cast<std::size_t>(c)];
        if (!v.is_number_integer() || v.get<std::int64_t>() < 0 || v.get<std::int64_t>() >= std::int64_t(vertices.size()))
          fail(line, ek + ".endpoints",
               "expected vertex indices from 0 to " + std::to_string(vertices.size() - 1) + ", got " + v.dump());
        ends[k][size_t(c)] = v.get<std::size_t>();
      }
      if (ends[k][0] == ends[k][1]) fail(line, ek + ".endpoints", "an edge from a vertex to itself");
      out.edge_labels.push_back(e.contains("label") && e["label"].is_string() ? e["label"].get<std::string>() : "");
    }
    // a closed loop: the end of edge k is the start of edge k + 1, the last ends at the first
    for (std::size_t k = 0; k < n; ++k)
      if (ends[k][1] != ends[(k + 1) % n][0])
        fail(edge_line(out, k), key + ".edges[" + std::to_string(k) + "]",
             "the edges do not form a closed loop: edge " + std::to_string(k) + " ends at vertex " +
                 std::to_string(ends[k][1]) + ", edge " + std::to_string((k + 1) % n) + " starts at vertex " +
                 std::to_string(ends[(k + 1) % n][0]));
    std::vector<std::size_t> seen;
    for (std::size_t k = 0; k < n; ++k) {
      if (std::find(seen.begin(), seen.end(), ends[k][0]) != seen.end())
        fail(edge_line(out, k), key + ".edges[" + std::to_string(k) + "]",
             "the loop passes vertex " + std::to_string(ends[k][0]) + " twice");
      seen.push_back(ends[k][0]);
      out.points_m.push_back(vertices[ends[k][0]]);
    }
    for (std::size_t k = 0; k < n; ++k)
      if (edges[k].contains("curvature") && !edges[k]["curvature"].is_null())
        out.curves.push_back(read_curve(out, k, edges[k]["curvature"], key + ".edges[" + std::to_string(k) + "].curvature"));
    out.translation_m = metres_per_unit_ * vector3(p, "translation", out.line, key + ".translation");
    out.rotation_deg = vector3(p, "rotation", out.line, key + ".rotation");
    return out;
  }

  // a control point given for the chord s -> e: relative (along the chord, and across it
  // to its left, as fractions of its length) or absolute (in the pattern's unit)
  Vec2 control(const Vec2& s, const Vec2& e, const Vec2& given) const {
    if (!relative_) return metres_per_unit_ * given;
    const Vec2 d = e - s;
    return s + given.x() * d + given.y() * Vec2(-d.y(), d.x());
  }

  SourceCurve read_curve(const SourcePanel& panel, std::size_t k, const json& c, const std::string& key) const {
    const int line = edge_line(panel, k);
    const std::size_t n = panel.points_m.size();
    const Vec2 s = panel.points_m[k], e = panel.points_m[(k + 1) % n];
    SourceCurve out;
    out.after = static_cast<Index>(k);
    // the older form: a bare [a, b], a quadratic's control point
    const bool bare = c.is_array();
    if (!bare && (!c.is_object() || !c.contains("type") || !c["type"].is_string()))
      fail(line, key, "expected {\"type\": \"quadratic\" | \"cubic\" | \"circle\", \"params\": [...]} or [a, b]");
    const std::string type = bare ? "quadratic" : c["type"].get<std::string>();
    const json& params = bare ? c : (c.contains("params") ? c["params"] : json());
    if (type == "quadratic") {
      const Vec2 q = control(s, e, point2(bare ? params : (params.is_array() && params.size() == 1 ? params[0] : json()), line,
                                          key, "a quadratic's control point"));
      // the cubic a quadratic equals
      out.controls_m = {s + 2.0 / 3 * (q - s), e + 2.0 / 3 * (q - e)};
    } else if (type == "cubic") {
      if (!params.is_array() || params.size() != 2) fail(line, key + ".params", "expected a cubic's two control points");
      out.controls_m = {control(s, e, point2(params[0], line, key, "a control point")),
                        control(s, e, point2(params[1], line, key, "a control point"))};
    } else if (type == "circle") {
      if (!params.is_array() || params.size() != 3 || !params[0].is_number() || !params[1].is_number() || !params[2].is_number())
        fail(line, key + ".params", "expected a circle's [radius, large_arc 0 | 1, right 0 | 1]");
      const Real r = metres_per_unit_ * params[0].get<double>();
      const Real half = (e - s).norm() / 2;
      if (!(r > 0) || !std::isfinite(r) || r < half * (1 - 1e-9))
        fail(line, key + ".params",
             "the arc's radius " + fmt_g(params[0].get<double>()) + " is below half its chord (" +
                 fmt_g(half / metres_per_unit_) + ", in the pattern's unit)");
      const Real small = 2 * std::asin(std::min<Real>(1, half / r));
      const Real angle = params[1].get<double>() != 0 ? 2 * M_PI - small : small;
      // right: the arc lies to the right of s -> e, which is counter-clockwise from s to e
      out.bulge = (params[2].get<double>() != 0 ? 1 : -1) * std::tan(angle / 4);
    } else {
      fail(line, key + ".type", "unknown curvature type \"" + type + "\"; expected \"quadratic\", \"cubic\" or \"circle\"");
    }
    return out;
  }

  void read_stitches(const json& pattern, SourcePattern& out) const {
    if (!pattern.contains("stitches")) return;
    const json& st = pattern["stitches"];
    if (!st.is_array()) fail(line_of("\"stitches\""), "pattern.stitches", "expected an array of stitches");
    std::map<std::pair<std::string, std::size_t>, std::size_t> used;  // (panel, edge) -> stitch
    for (std::size_t k = 0; k < st.size(); ++k) {
      const std::string key = "pattern.stitches[" + std::to_string(k) + "]";
      const int line = stitch_line(k);
      const json& s = st[k];
      if (!s.is_array() || s.size() < 2 || s.size() > 3)
        fail(line, key, "expected [{panel, edge}, {panel, edge}] and optionally \"right_wrong\"");
      bool right_wrong = false;
      if (s.size() == 3) {
        if (!s[2].is_string() || s[2] != "right_wrong")
          fail(line, key, "expected the third entry to be \"right_wrong\", got " + s[2].dump());
        right_wrong = true;
      }
      SeamSide sides[2];
      std::string names[2];
      for (std::size_t c = 0; c < 2; ++c) {
        const json& side = s[c];
        if (!side.is_object() || !side.contains("panel") || !side["panel"].is_string() || !side.contains("edge") ||
            !side["edge"].is_number_integer())
          fail(line, key, "expected each side to be {\"panel\": name, \"edge\": index}");
        const std::string panel = side["panel"].get<std::string>();
        const auto p = std::find_if(out.panels.begin(), out.panels.end(), [&](const SourcePanel& q) { return q.name == panel; });
        if (p == out.panels.end()) fail(line, key, "no panel named '" + panel + "'");
        const std::int64_t edge = side["edge"].get<std::int64_t>();
        if (edge < 0 || edge >= std::int64_t(p->points_m.size()))
          fail(line, key, "panel '" + panel + "' has edges 0 to " + std::to_string(p->points_m.size() - 1) + ", not " +
                              std::to_string(edge));
        const auto [at, fresh] = used.emplace(std::pair{panel, std::size_t(edge)}, k);
        if (!fresh)
          fail(line, key, "panel '" + panel + "', edge " + std::to_string(edge) + " is in stitch " +
                              std::to_string(at->second) + " already; an edge is sewn at most once");
        sides[c] = SeamSide{panel, garmentcode_edge_name(std::size_t(edge)), 0, -1, c == 1 && !right_wrong};
        names[c] = panel + "." + sides[c].edge;
      }
      out.seams.push_back(SeamSpec{names[0] + "-" + names[1], sides[0], sides[1], true});
    }
  }

  const std::string& text_;
  const std::string& file_;
  bool relative_ = true;
  Real metres_per_unit_ = 0.01;
};

// a number that reads back as the same double
std::string exact(Real x) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", x);
  std::string s = b;
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // a TOML float
  return s;
}

std::string point_toml(const Vec2& p) { return "[" + exact(p.x()) + ", " + exact(p.y()) + "]"; }

// a TOML basic string: quotes, backslashes and control characters escaped
std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u == 0x7f) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", u);
      out += b;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace

std::string garmentcode_edge_name(std::size_t k) { return "e" + std::to_string(k); }

SourcePattern parse_garmentcode(const std::string& text, const std::string& file) {
  try {
    return Parser(text, file).parse();
  } catch (const nlohmann::json::exception& e) {  // a value of another type than checked for
    throw SceneError(file, 0, "", std::string("cannot be read as a GarmentCode specification: ") + e.what());
  }
}

SourcePattern read_garmentcode_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw SceneError(path, 0, "", "no such GarmentCode pattern file");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) throw SceneError(path, 0, "", "cannot be read");
  return parse_garmentcode(text.str(), path);
}

namespace scene_input {

bool is_garmentcode_json(const std::string& text) {
  const std::size_t at = text.find_first_not_of(" \t\r\n");
  return at != std::string::npos && text[at] == '{';
}

void read_garmentcode(const std::string& text, GarmentDesc& g) {
  const SourcePattern source = parse_garmentcode(text, g.pattern_file);
  for (const SourcePanel& sp : source.panels) {
    PanelDesc d;
    Outline& o = d.outline;
    o.panel = sp.name;
    const std::size_t n = sp.points_m.size();
    std::vector<std::vector<Vec2>> inner(n);
    for (const SourceCurve& c : sp.curves) {
      const Vec2 p0 = sp.points_m[size_t(c.after)], p1 = sp.points_m[(size_t(c.after) + 1) % n];
      std::vector<Vec2> pts{p0};
      try {
        if (c.controls_m.size() == 2)
          flatten_cubic(p0, c.controls_m[0], c.controls_m[1], p1, g.flatten_tolerance_m, pts);
        else
          flatten_arc(p0, p1, c.bulge, g.flatten_tolerance_m, pts);
      } catch (const std::runtime_error& e) {
        throw SceneError(g.pattern_file, sp.line, "pattern.panels." + sp.name + ".edges[" + std::to_string(c.after) + "]",
                         e.what());
      }
      inner[size_t(c.after)].assign(pts.begin() + 1, pts.end() - 1);
    }
    std::vector<Index> index_of(n);
    for (std::size_t i = 0; i < n; ++i) {
      index_of[i] = static_cast<Index>(o.points.size());
      o.points.push_back(sp.points_m[i]);
      o.points.insert(o.points.end(), inner[i].begin(), inner[i].end());
    }
    for (std::size_t k = 0; k < n; ++k)
      o.edges.push_back({garmentcode_edge_name(k), index_of[k], index_of[(k + 1) % n], sp.edge_labels[k]});
    // the winding tells the outer side (GarmentCode's back panels run clockwise)
    d.outer_by_winding = true;
    d.mirrored = mirror_if_clockwise(o);
    try {
      validate_outline(o);
    } catch (const PatternError& e) {
      throw SceneError(g.pattern_file, sp.line, "pattern.panels." + sp.name, e.what());
    }
    d.rotation_deg = sp.rotation_deg;
    d.placement.kind = PanelPlacement::Kind::flat;
    d.placement.origin_m = sp.translation_m;
    d.placement.rotation = rotation_from_degrees(sp.rotation_deg);
    if (d.mirrored) turn_over(d);
    g.panels.push_back(std::move(d));
  }
  g.seams = source.seams;
}

}  // namespace scene_input

std::string pattern_toml(const SourcePattern& pattern) {
  std::string out = "# drape pattern file, converted from " + pattern.file +
                    " (a GarmentCode specification) by `drape pattern convert`.\n"
                    "# Metres; each panel's outer side is told by its winding (outer_side = \"winding\":\n"
                    "# counter-clockwise faces +z, clockwise -z); edge k of a panel is \"e<k>\".\n";
  for (const SourcePanel& p : pattern.panels) {
    out += "\n[[panels]]\nname = " + quoted(p.name) + "\nouter_side = \"winding\"\npoints_m = [";
    for (std::size_t i = 0; i < p.points_m.size(); ++i) out += (i ? ", " : "") + point_toml(p.points_m[i]);
    out += "]\n";
    if (!p.curves.empty()) {
      out += "curves = [\n";
      for (const SourceCurve& c : p.curves) {
        out += "  { after = " + std::to_string(c.after);
        if (c.controls_m.size() == 2)
          out += ", controls_m = [" + point_toml(c.controls_m[0]) + ", " + point_toml(c.controls_m[1]) + "] },\n";
        else
          out += ", bulge = " + exact(c.bulge) + " },\n";
      }
      out += "]\n";
    }
    out += "edges = [\n";
    const std::size_t n = p.points_m.size();
    for (std::size_t k = 0; k < n; ++k) {
      out += "  { name = " + quoted(garmentcode_edge_name(k)) + ", from = " + std::to_string(k) + ", to = " +
             std::to_string((k + 1) % n) +
             (p.edge_labels[k].empty() ? "" : ", label = " + quoted(p.edge_labels[k])) + " },\n";
    }
    out += "]\nplacement = { type = \"flat\", position_m = [" + exact(p.translation_m.x()) + ", " +
           exact(p.translation_m.y()) + ", " + exact(p.translation_m.z()) + "], rotation_deg = [" +
           exact(p.rotation_deg.x()) + ", " + exact(p.rotation_deg.y()) + ", " + exact(p.rotation_deg.z()) + "] }\n";
  }
  for (const SeamSpec& s : pattern.seams) {
    out += "\n[[seams]]\nname = " + quoted(s.name) + "\n";
    if (s.gathered) out += "gather = true\n";
    for (const auto* side : {&s.a, &s.b})
      out += std::string(side == &s.a ? "a" : "b") + " = { panel = " + quoted(side->panel) + ", edge = " + quoted(side->edge) +
             (side->reversed ? ", reversed = true" : "") + " }\n";
  }
  return out;
}

}  // namespace drape
