#include "pipeline/io/aama_import.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <stdexcept>

#include "pipeline/io/dxf_groups.h"

namespace drape {

namespace {

constexpr Real kPi = 3.14159265358979323846;
constexpr Real kJoin_m = 1e-4;    // chain ends, points on a mirror line, notches on vertices: 0.1 mm
constexpr Real kOnCut_m = 1e-3;   // a turn point off the cut line by more than this is an error
constexpr Real kMaxCoordinate_m = 1e4;


std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

// text for SVG: & < > " escaped
std::string xml(const std::string& t) {
  std::string out;
  for (char c : t) {
    if (c == '&') out += "&amp;";
    else if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

std::string mm(const Vec2& p) {
  char b[64];
  std::snprintf(b, sizeof b, "(%.1f, %.1f) mm", 1000 * p.x(), 1000 * p.y());
  return b;
}

// One entity of a block or of ENTITIES, as read (file units, the block's own frame).
struct Entity {
  std::string type, layer, handle;
  int line = 0;
  std::vector<Vec2> pts;
  std::vector<Real> bulge;
  int flags = 0;
  Real angle_deg = 0;
  std::string text;
  std::string block;          // INSERT: the block it places
  Vec2 scale{1, 1};           // INSERT: 41, 42
  std::string where() const {  // "POLYLINE (handle 3A, line 120)"
    return type + " (" + (handle.empty() ? "" : "handle " + handle + ", ") + "line " + std::to_string(line) + ")";
  }
};

// The groups from `k` (a code-0 group naming the entity) to the next entity; a POLYLINE
// takes its VERTEX entities up to its SEQEND. k is left at the next entity.
Entity read_entity(const std::string& path, const std::vector<DxfGroup>& g, std::size_t& k) {
  Entity e;
  e.type = g[k].value;
  e.line = g[k].line;
  const bool lw = e.type == "LWPOLYLINE";
  auto num = [&](std::size_t q) { return static_cast<Real>(dxf_number(path, g[q])); };
  Vec2 second = Vec2::Zero();  // LINE's other end
  bool has_first = false;
  Vec2 first = Vec2::Zero();
  for (++k; k < g.size() && g[k].code != 0; ++k) {
    const int c = g[k].code;
    if (c == 5) e.handle = g[k].value;
    else if (c == 8) e.layer = g[k].value;
    else if (c == 1) e.text = g[k].value;
    else if (c == 2) e.block = g[k].value;
    else if (c == 70) e.flags = dxf_integer(path, g[k]);
    else if (c == 50) e.angle_deg = num(k);
    else if (c == 41) e.scale.x() = num(k);
    else if (c == 42 && lw) { if (!e.bulge.empty()) e.bulge.back() = num(k); }
    else if (c == 42) e.scale.y() = num(k);
    else if (c == 10 && lw) { e.pts.push_back(Vec2(num(k), 0)); e.bulge.push_back(0); }
    else if (c == 20 && lw) { if (!e.pts.empty()) e.pts.back().y() = num(k); }
    else if (c == 10) { first.x() = num(k); has_first = true; }
    else if (c == 20) first.y() = num(k);
    else if (c == 11) second.x() = num(k);
    else if (c == 21) second.y() = num(k);
  }
  if (e.type == "POLYLINE") {
    while (k < g.size() && g[k].code == 0 && g[k].value == "VERTEX") {
      Vec2 v = Vec2::Zero();
      Real b = 0;
      for (++k; k < g.size() && g[k].code != 0; ++k) {
        if (g[k].code == 10) v.x() = num(k);
        if (g[k].code == 20) v.y() = num(k);
        if (g[k].code == 42) b = num(k);
      }
      e.pts.push_back(v);
      e.bulge.push_back(b);
    }
    if (k < g.size() && g[k].code == 0 && g[k].value == "SEQEND")
      for (++k; k < g.size() && g[k].code != 0; ++k) {
      }
  } else if (e.type == "LINE") {
    e.pts = {first, second};
    e.bulge = {0, 0};
  } else if (!lw && has_first) {
    e.pts = {first};  // POINT, TEXT, INSERT: the insertion point
  }
  return e;
}

// The placement of a block's entities: file units to metres, the INSERT's transform
struct Transform {
  Vec2 base = Vec2::Zero(), at = Vec2::Zero(), scale{1, 1};
  Real rotation_rad = 0, unit_m = 1;
  Vec2 operator()(const Vec2& p) const {
    const Vec2 s = (p - base).cwiseProduct(scale);
    const Real c = std::cos(rotation_rad), n = std::sin(rotation_rad);
    return unit_m * (at + Vec2(c * s.x() - n * s.y(), n * s.x() + c * s.y()));
  }
  Real angle(Real deg) const {  // a direction's angle through the transform
    const Vec2 d = (*this)(base + Vec2(std::cos(deg * kPi / 180), std::sin(deg * kPi / 180))) - (*this)(base);
    return std::atan2(d.y(), d.x()) * 180 / kPi;
  }
};

struct Block {
  std::string name;
  int line = 0;
  Vec2 base = Vec2::Zero();
  std::vector<Entity> entities;
};

// "Key: value" text split at the first colon, the key lower-cased ("" when no colon)
std::pair<std::string, std::string> key_value(const std::string& text) {
  const std::size_t colon = text.find(':');
  if (colon == std::string::npos) return {"", trim(text)};
  return {aama_lower(trim(text.substr(0, colon))), trim(text.substr(colon + 1))};
}

bool layer_is(const Entity& e, int n) { return trim(e.layer) == std::to_string(n); }
int layer_number(const Entity& e) {
  const std::string l = trim(e.layer);
  if (l.empty() || l.size() > 4 || !std::all_of(l.begin(), l.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); }))
    return -1;
  return std::stoi(l);
}

Real signed_area(const std::vector<Vec2>& p) {
  Outline o;
  o.points = p;
  return o.signed_area_m2();
}

// A polyline entity's points in metres (bulges flattened as arcs to 0.1 mm); a point
// beyond 10 km (or not finite once placed) is refused
std::vector<Vec2> placed_points(const std::string& path, const Entity& e, const Transform& t, bool closed) {
  std::vector<Vec2> out;
  const std::size_t n = e.pts.size();
  for (const Vec2& p : e.pts)
    if (!t(p).allFinite() || t(p).cwiseAbs().maxCoeff() > kMaxCoordinate_m)
      throw std::runtime_error(path + ": " + e.where() + ": a point lies " + std::to_string(t(p).norm()) +
                               " m from the origin once placed; expected coordinates within 10 km");
  for (std::size_t i = 0; i < n; ++i) {
    out.push_back(t(e.pts[i]));
    if (e.bulge[i] != 0 && (i + 1 < n || closed)) {
      std::vector<Vec2> arc{t(e.pts[i])};
      const Real b = (t.scale.x() * t.scale.y() < 0 ? -1 : 1) * e.bulge[i];
      flatten_arc(t(e.pts[i]), t(e.pts[(i + 1) % n]), b, kJoin_m, arc);
      out.insert(out.end(), arc.begin() + 1, arc.end() - 1);
    }
  }
  return out;
}

// Consecutive repeated points dropped (and a last point equal to the first)
void drop_repeats(std::vector<Vec2>& p) {
  std::vector<Vec2> q;
  for (const Vec2& x : p)
    if (q.empty() || (x - q.back()).norm() > 1e-9) q.push_back(x);
  while (q.size() > 1 && (q.back() - q.front()).norm() <= kJoin_m) q.pop_back();
  p = std::move(q);
}

// The closed lines on one layer of a block: closed polylines, polylines whose last
// vertex repeats the first, and chains of open polylines and lines joined end to end
std::vector<std::vector<Vec2>> closed_lines(const std::string& path, const Block& b, int layer, const Transform& t,
                                            const char* what, std::vector<std::string>& from) {
  struct Piece {
    std::vector<Vec2> pts;
    std::string where;
  };
  std::vector<std::vector<Vec2>> out;
  std::vector<Piece> open;
  from.clear();
  for (const Entity& e : b.entities) {
    if (!layer_is(e, layer) || (e.type != "POLYLINE" && e.type != "LWPOLYLINE" && e.type != "LINE")) continue;
    if (e.pts.size() < 2) continue;
    const bool closed_flag = (e.flags & 1) != 0 && e.type != "LINE";
    std::vector<Vec2> p = placed_points(path, e, t, closed_flag);
    if (closed_flag || (p.size() > 3 && (p.back() - p.front()).norm() <= kJoin_m)) {
      drop_repeats(p);
      out.push_back(std::move(p));
      from.push_back(e.where());
    } else {
      open.push_back({std::move(p), e.where()});
    }
  }
  std::vector<bool> used(open.size(), false);
  for (std::size_t s = 0; s < open.size(); ++s) {
    if (used[s]) continue;
    used[s] = true;
    std::vector<Vec2> chain = open[s].pts;
    std::size_t parts = 1;
    while ((chain.back() - chain.front()).norm() > kJoin_m || parts == 1) {
      bool found = false;
      for (std::size_t q = 0; q < open.size() && !found; ++q) {
        if (used[q]) continue;
        const std::vector<Vec2>& p = open[q].pts;
        if ((p.front() - chain.back()).norm() <= kJoin_m) {
          chain.insert(chain.end(), p.begin() + 1, p.end());
        } else if ((p.back() - chain.back()).norm() <= kJoin_m) {
          chain.insert(chain.end(), p.rbegin() + 1, p.rend());
        } else {
          continue;
        }
        used[q] = found = true;
        ++parts;
      }
      if (!found) {
        if (parts == 1 && (chain.back() - chain.front()).norm() <= kJoin_m) break;
        throw std::runtime_error(path + ": block '" + b.name + "' (line " + std::to_string(b.line) + "): the " + what + " (layer " + std::to_string(layer) +
                                 ") does not close: the chain from " + open[s].where + " (" + std::to_string(parts) +
                                 " polylines and lines) ends at " + mm(chain.back()) + " away from its start at " +
                                 mm(chain.front()) + ", and no other polyline or line on the layer starts there");
      }
    }
    drop_repeats(chain);
    out.push_back(std::move(chain));
    from.push_back(open[s].where + (parts > 1 ? " and " + std::to_string(parts - 1) + " more joined to it" : ""));
  }
  for (std::size_t k = 0; k < out.size(); ++k) {
    if (out[k].size() < 3)
      throw std::runtime_error(path + ": block '" + b.name + "' (line " + std::to_string(b.line) + "): the " + what +
                               " (layer " + std::to_string(layer) + ") from " + from[k] + " has " +
                               std::to_string(out[k].size()) + " distinct points; a closed line needs at least 3");
    if (signed_area(out[k]) < 0) std::reverse(out[k].begin(), out[k].end());
  }
  return out;
}

// reflection about the line through a, b
Vec2 reflect(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 d = (b - a).normalized();
  const Vec2 r = p - a;
  return a + 2 * d * r.dot(d) - r;
}
Real line_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 d = (b - a).normalized();
  const Vec2 r = p - a;
  return std::abs(d.x() * r.y() - d.y() * r.x());
}

// A half piece's closed line unfolded about the mirror line a-b: the run of its points
// on the line is the fold; the rest is walked, then walked back reflected
std::vector<Vec2> unfold(const std::vector<Vec2>& p, const Vec2& a, const Vec2& b, const std::string& what) {
  const std::size_t n = p.size();
  std::vector<bool> on(n);
  for (std::size_t i = 0; i < n; ++i) on[i] = line_distance(p[i], a, b) <= kJoin_m;
  // the fold: a side whose both ends are on the line; widened to the longest such run
  std::size_t start = n;
  for (std::size_t i = 0; i < n; ++i)
    if (on[i] && on[(i + 1) % n] && !on[(i + n - 1) % n]) start = i;
  if (start == n) throw std::runtime_error("the mirror line (layer 6) is not a side of the " + what);
  std::size_t end = (start + 1) % n;
  while (on[(end + 1) % n] && (end + 1) % n != start) end = (end + 1) % n;
  // the half: from the fold's end around to its start
  std::vector<Vec2> half;
  for (std::size_t i = end;; i = (i + 1) % n) {
    half.push_back(p[i]);
    if (i == start) break;
  }
  if (half.size() < 3) throw std::runtime_error("the " + what + " lies along its mirror line (layer 6)");
  std::vector<Vec2> out = half;
  for (std::size_t i = half.size() - 2; i >= 1; --i) out.push_back(reflect(half[i], a, b));
  if (signed_area(out) < 0) std::reverse(out.begin(), out.end());
  return out;
}

// The turn (exterior) angle at point i of a closed line, degrees
Real turn_deg(const std::vector<Vec2>& p, std::size_t i) {
  const std::size_t n = p.size();
  const Vec2 u = p[i] - p[(i + n - 1) % n], v = p[(i + 1) % n] - p[i];
  return std::abs(std::atan2(u.x() * v.y() - u.y() * v.x(), u.dot(v))) * 180 / kPi;
}

std::size_t nearest_point(const std::vector<Vec2>& p, const Vec2& x) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < p.size(); ++i)
    if ((p[i] - x).squaredNorm() < (p[best] - x).squaredNorm()) best = i;
  return best;
}

// One point placed, refused like a polyline's beyond 10 km
Vec2 placed(const std::string& path, const Entity& e, const Transform& t, const Vec2& p) {
  const Vec2 x = t(p);
  if (!x.allFinite() || x.cwiseAbs().maxCoeff() > kMaxCoordinate_m)
    throw std::runtime_error(path + ": " + e.where() + ": a point lies beyond 10 km once placed");
  return x;
}

// A block read as a piece (t: its placement)
AamaPiece read_piece(const std::string& path, const Block& b, const Transform& t) {
  AamaPiece piece;
  piece.block = b.name;
  piece.name = b.name;
  piece.line = b.line;
  auto fail = [&](const std::string& what) -> void {
    throw std::runtime_error(path + ": block '" + b.name + "' (line " + std::to_string(b.line) + "): " + what);
  };
  bool named = false;
  for (const Entity& e : b.entities) {
    if (e.type != "TEXT" && e.type != "MTEXT") continue;
    const auto [key, value] = key_value(e.text);
    if (key == "piece name") { piece.name = value; named = true; }
    else if (key == "size") piece.size = value;
    else if (key == "annotation") piece.annotation = value;
    else if (key == "category") piece.category = value;
    else if (key == "fabric" || key == "material") piece.fabric = value;
    else if (key == "quantity") {
      char* end = nullptr;
      const long q = std::strtol(value.c_str(), &end, 10);
      if (value.empty() || *end != '\0' || q < 1 || q > 1000)
        fail(e.where() + ": 'Quantity: " + value + "'; expected a whole number from 1 to 1000");
      piece.quantity = static_cast<int>(q);
    }
  }
  // a graded block named <piece>_<size> without a Size: text
  if (piece.size.empty()) {
    const std::size_t u = b.name.rfind('_');
    if (u != std::string::npos && u + 1 < b.name.size() && named && aama_lower(b.name.substr(0, u)) == aama_lower(piece.name))
      piece.size = b.name.substr(u + 1);
  }
  std::vector<std::string> from;
  std::vector<std::vector<Vec2>> cut = closed_lines(path, b, 1, t, "cut line", from);
  if (cut.empty()) fail("the piece has no boundary: no closed cut line (a polyline or a chain of them) on layer 1");
  if (cut.size() > 1) fail("the piece has two boundaries on layer 1: " + from[0] + " and " + from[1] + "; expected one cut line");
  piece.cut_m = std::move(cut[0]);
  from.clear();
  std::vector<std::vector<Vec2>> sew = closed_lines(path, b, 14, t, "sew line", from);
  if (sew.size() > 1) fail("the piece has two sew lines on layer 14: " + from[0] + " and " + from[1] + "; expected one");
  if (!sew.empty()) piece.sew_m = std::move(sew[0]);
  std::optional<std::array<Vec2, 2>> mirror;
  for (const Entity& e : b.entities) {
    const int layer = layer_number(e);
    const bool is_line = (e.type == "LINE" || e.type == "POLYLINE" || e.type == "LWPOLYLINE") && e.pts.size() >= 2;
    if (layer == 2 && e.type == "POINT" && !e.pts.empty()) piece.turn_points_m.push_back(placed(path, e, t, e.pts[0]));
    if ((layer == 4 || (layer >= 80 && layer <= 87)) && e.type == "POINT" && !e.pts.empty())
      piece.notches.push_back({placed(path, e, t, e.pts[0]), t.angle(e.angle_deg), layer});
    if (layer == 4 && e.type == "LINE") {  // a notch drawn as a short line: its end on the cut line
      const Vec2 a = placed(path, e, t, e.pts[0]), c = placed(path, e, t, e.pts[1]);
      auto d = [&](const Vec2& x) { return (piece.cut_m[nearest_point(piece.cut_m, x)] - x).norm(); };
      const Vec2 at = d(a) <= d(c) ? a : c, to = d(a) <= d(c) ? c : a;
      piece.notches.push_back({at, std::atan2(to.y() - at.y(), to.x() - at.x()) * 180 / kPi, 4});
    }
    if (layer == 7 && is_line && !piece.grain_m) piece.grain_m = std::array<Vec2, 2>{placed(path, e, t, e.pts.front()), placed(path, e, t, e.pts.back())};
    if (layer == 6 && is_line) {
      if (mirror) fail("two mirror lines on layer 6 (the second: " + e.where() + "); expected one");
      mirror = std::array<Vec2, 2>{placed(path, e, t, e.pts.front()), placed(path, e, t, e.pts.back())};
      if (((*mirror)[1] - (*mirror)[0]).norm() <= kJoin_m) fail("the mirror line " + e.where() + " has no length");
    }
  }
  // a notch written on layer 4 and again on its ASTM type layer is one notch
  std::vector<AamaNotch> notches;
  for (const AamaNotch& n : piece.notches) {
    auto same = std::find_if(notches.begin(), notches.end(), [&](const AamaNotch& m) { return (m.at_m - n.at_m).norm() <= kJoin_m; });
    if (same == notches.end()) notches.push_back(n);
    else if (n.layer != 4) same->layer = n.layer;
  }
  piece.notches = std::move(notches);
  if (mirror) {
    const Vec2 a = (*mirror)[0], c = (*mirror)[1];
    try {
      piece.cut_m = unfold(piece.cut_m, a, c, "cut line");
      if (!piece.sew_m.empty()) piece.sew_m = unfold(piece.sew_m, a, c, "sew line");
    } catch (const std::runtime_error& e) {
      fail(e.what());
    }
    std::vector<Vec2> tps;
    for (const Vec2& p : piece.turn_points_m) {
      if (line_distance(p, a, c) > kJoin_m) {
        tps.push_back(p);
        tps.push_back(reflect(p, a, c));
      } else {
        // on the fold: a corner of the whole piece only where the unfolded line turns there
        const std::size_t i = nearest_point(piece.cut_m, p);
        if ((piece.cut_m[i] - p).norm() <= kOnCut_m && turn_deg(piece.cut_m, i) >= 1) tps.push_back(p);
      }
    }
    piece.turn_points_m = std::move(tps);
    std::vector<AamaNotch> ns;
    for (const AamaNotch& n : piece.notches) {
      ns.push_back(n);
      if (line_distance(n.at_m, a, c) > kJoin_m) {
        AamaNotch m = n;
        m.at_m = reflect(n.at_m, a, c);
        const Vec2 dir = reflect(n.at_m + Vec2(std::cos(n.angle_deg * kPi / 180), std::sin(n.angle_deg * kPi / 180)), a, c) - m.at_m;
        m.angle_deg = std::atan2(dir.y(), dir.x()) * 180 / kPi;
        ns.push_back(m);
      }
    }
    piece.notches = std::move(ns);
    piece.unfolded = true;
  }
  return piece;
}

struct Parsed {
  std::map<std::string, Block> blocks;
  std::vector<std::string> block_order;
  std::vector<Entity> entities;
};

Parsed parse(const std::string& path) {
  const std::vector<DxfGroup> g = read_dxf_groups(path);
  Parsed out;
  std::string section;
  for (std::size_t k = 0; k < g.size();) {
    if (g[k].code != 0) {
      ++k;
      continue;
    }
    const std::string& what = g[k].value;
    if (what == "SECTION") {
      section = k + 1 < g.size() && g[k + 1].code == 2 ? g[k + 1].value : "";
      k += 2;
    } else if (what == "ENDSEC") {
      section.clear();
      ++k;
    } else if (what == "EOF") {
      break;
    } else if (section == "BLOCKS" && what == "BLOCK") {
      Block b;
      b.line = g[k].line;
      for (++k; k < g.size() && g[k].code != 0; ++k) {
        if (g[k].code == 2) b.name = g[k].value;
        if (g[k].code == 10) b.base.x() = static_cast<Real>(dxf_number(path, g[k]));
        if (g[k].code == 20) b.base.y() = static_cast<Real>(dxf_number(path, g[k]));
      }
      while (k < g.size() && !(g[k].code == 0 && (g[k].value == "ENDBLK" || g[k].value == "ENDSEC")))
        b.entities.push_back(read_entity(path, g, k));
      if (k < g.size() && g[k].value == "ENDBLK") ++k;
      if (out.blocks.count(b.name))
        throw std::runtime_error(path + ": line " + std::to_string(b.line) + ": block '" + b.name + "' is defined twice");
      out.block_order.push_back(b.name);
      out.blocks[b.name] = std::move(b);
    } else if (section == "ENTITIES") {
      out.entities.push_back(read_entity(path, g, k));
    } else {
      ++k;
    }
  }
  return out;
}

bool is_layout_block(const std::string& name) {
  return name.empty() || name[0] == '$' || name[0] == '*';
}

}  // namespace

std::string aama_lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

AamaStyle read_aama(const std::string& path, Real unit_m) {
  const Parsed f = parse(path);
  AamaStyle s;
  s.file = path;
  const Entity* units_text = nullptr;
  auto style_text = [&](const Entity& e) {
    if (e.type != "TEXT" && e.type != "MTEXT") return;
    const auto [key, value] = key_value(e.text);
    if (key == "style name") s.style_name = value;
    else if (key == "sample size") s.sample_size = value;
    else if (key == "units") { s.units = value; units_text = &e; }
    else if (aama_lower(e.text).rfind("astm", 0) == 0) s.version = trim(e.text);
  };
  for (const Entity& e : f.entities) style_text(e);
  if (s.units.empty())  // some exporters write the style's text inside the pieces' blocks
    for (const std::string& name : f.block_order)
      for (const Entity& e : f.blocks.at(name).entities)
        if (key_value(e.text).first == "units" || (s.version.empty() && aama_lower(e.text).rfind("astm", 0) == 0)) style_text(e);
  if (unit_m > 0) {
    s.unit_m = unit_m;
  } else if (s.units.empty()) {
    throw std::runtime_error(path + ": the file has no 'Units:' text (METRIC or ENGLISH); state the file's unit (a "
                             "panel's from_aama units, or --units): \"mm\", \"cm\", \"m\" or \"in\"");
  } else if (aama_lower(s.units) == "metric") {
    s.unit_m = 0.001;
  } else if (aama_lower(s.units) == "english") {
    s.unit_m = 0.0254;
  } else {
    throw std::runtime_error(path + ": " + units_text->where() + ": unknown unit 'Units: " + s.units +
                             "'; expected METRIC (millimetres) or ENGLISH (inches), or state the unit (from_aama units)");
  }
  std::vector<std::pair<const Block*, Transform>> placed;
  bool any_insert = false;
  for (const Entity& e : f.entities) {
    if (e.type != "INSERT") continue;
    any_insert = true;
    const auto b = f.blocks.find(e.block);
    if (b == f.blocks.end())
      throw std::runtime_error(path + ": " + e.where() + ": INSERT of block '" + e.block + "', which the file does not define");
    if (is_layout_block(e.block)) continue;
    Transform t;
    t.base = b->second.base;
    t.at = e.pts.empty() ? Vec2::Zero() : e.pts[0];
    t.scale = e.scale;
    t.rotation_rad = e.angle_deg * kPi / 180;
    t.unit_m = s.unit_m;
    if (t.scale.x() == 0 || t.scale.y() == 0)
      throw std::runtime_error(path + ": " + e.where() + ": INSERT of block '" + e.block + "' with a zero scale");
    bool again = false;
    for (const auto& [pb, pt] : placed) again = again || pb == &b->second;
    if (!again) placed.push_back({&b->second, t});
  }
  if (!any_insert)
    for (const std::string& name : f.block_order) {
      if (is_layout_block(name)) continue;
      Transform t;
      t.base = Vec2::Zero();
      t.unit_m = s.unit_m;
      placed.push_back({&f.blocks.at(name), t});
    }
  for (const auto& [b, t] : placed) {
    // a block with neither a cut line nor a piece name is not a piece (a title block)
    bool piece_like = false;
    for (const Entity& e : b->entities)
      piece_like = piece_like || layer_is(e, 1) || ((e.type == "TEXT" || e.type == "MTEXT") && key_value(e.text).first == "piece name");
    if (piece_like) s.pieces.push_back(read_piece(path, *b, t));
  }
  if (s.pieces.empty())
    throw std::runtime_error(path + ": no pieces: no BLOCK with a cut line (layer 1) or a 'Piece Name:' text");
  // the size a garment's pieces have: the largest between 0.1 and 3 m across
  const AamaPiece* largest = &s.pieces.front();
  Real across = -1;
  for (const AamaPiece& p : s.pieces) {
    Eigen::AlignedBox<Real, 2> box;
    for (const Vec2& x : p.cut_m) box.extend(x);
    if (box.sizes().maxCoeff() > across) {
      across = box.sizes().maxCoeff();
      largest = &p;
    }
  }
  if (across < 0.1 || across > 3) {
    char b[320];
    std::snprintf(b, sizeof b,
                  "%s: the largest piece, '%s', is %.3g m across at %s (%.4g m a unit): a garment's largest piece is "
                  "0.1 to 3 m; if the file's unit is another, state it (from_aama units, or --units)",
                  path.c_str(), largest->name.c_str(), across, s.units.empty() || unit_m > 0 ? "the stated unit" : ("'Units: " + s.units + "'").c_str(),
                  s.unit_m);
    s.warnings.push_back(b);
  }
  return s;
}

bool is_aama_file(const std::string& path) {
  Parsed f;
  try {
    f = parse(path);
  } catch (const std::runtime_error&) {
    return false;
  }
  for (const auto& [name, b] : f.blocks) {
    bool cut = false, named = false;
    for (const Entity& e : b.entities) {
      cut = cut || layer_is(e, 1);
      named = named || ((e.type == "TEXT" || e.type == "MTEXT") && key_value(e.text).first == "piece name");
    }
    if (cut && named) return true;
  }
  return false;
}

AamaOutline aama_outline(const AamaPiece& piece, bool sew_line) {
  auto fail = [&](const std::string& what) -> void {
    throw std::runtime_error("piece '" + piece.name + "'" + (piece.size.empty() ? "" : " size '" + piece.size + "'") +
                             " (block '" + piece.block + "'): " + what);
  };
  if (sew_line && piece.sew_m.empty()) fail("the piece has no sew line (layer 14); take its cut line (line = \"cut\")");
  AamaOutline o;
  o.sew = sew_line;
  const std::vector<Vec2>& line = sew_line ? piece.sew_m : piece.cut_m;
  const std::size_t n = line.size();
  // the corners on the line as given
  std::vector<std::size_t> corners;
  if (!piece.turn_points_m.empty()) {
    for (const Vec2& tp : piece.turn_points_m) {
      if (!sew_line) {
        const std::size_t i = nearest_point(line, tp);
        if ((line[i] - tp).norm() > kOnCut_m)
          fail("the turn point (layer 2) at " + mm(tp) + " is " + std::to_string(std::lround(1000 * (line[i] - tp).norm())) +
               " mm from the cut line's nearest vertex; expected it on the cut line");
        corners.push_back(i);
      } else {
        // the sew line's corner nearest the cut line's turn point
        corners.push_back(nearest_point(line, tp));
      }
    }
  } else {
    o.corners_by_angle = true;
    for (std::size_t i = 0; i < n; ++i)
      if (turn_deg(line, i) >= 20) corners.push_back(i);
  }
  std::sort(corners.begin(), corners.end());
  corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
  if (corners.size() < 2)
    fail("its " + std::string(sew_line ? "sew" : "cut") + " line has " + std::to_string(corners.size()) +
         (o.corners_by_angle ? " corners (no turn points on layer 2, and it turns by 20 degrees or more at" : " turn points (at") +
         " fewer than 2 points): at least 2 are needed to number its edges");
  // notches projected onto the line: (side, parameter along it)
  struct OnSide {
    std::size_t side;
    Real t;
    std::size_t notch;
  };
  std::vector<OnSide> on;
  for (std::size_t k = 0; k < piece.notches.size(); ++k) {
    const PolygonPoint p = closest_on_polygon(line, piece.notches[k].at_m);
    OnSide best{static_cast<std::size_t>(p.side), p.t, k};
    const Real len = (line[(best.side + 1) % n] - line[best.side]).norm();
    if (best.t * len <= kJoin_m) best.t = 0;
    if ((1 - best.t) * len <= kJoin_m) {
      best.side = (best.side + 1) % n;
      best.t = 0;
    }
    on.push_back(best);
  }
  std::stable_sort(on.begin(), on.end(), [](const OnSide& a, const OnSide& b) { return a.side != b.side ? a.side < b.side : a.t < b.t; });
  // the points with the notches inserted; new index of each old point and each notch
  std::vector<Vec2> pts;
  std::vector<Index> new_index(n);
  std::vector<Index> notch_index(piece.notches.size());
  std::size_t q = 0;
  for (std::size_t i = 0; i < n; ++i) {
    new_index[i] = static_cast<Index>(pts.size());
    pts.push_back(line[i]);
    for (; q < on.size() && on[q].side == i; ++q) {
      if (on[q].t == 0) {
        notch_index[on[q].notch] = new_index[i];
      } else {
        const Vec2 x = line[i] + on[q].t * (line[(i + 1) % n] - line[i]);
        if ((x - pts.back()).norm() > kJoin_m) pts.push_back(x);
        notch_index[on[q].notch] = static_cast<Index>(pts.size() - 1);
      }
    }
  }
  // edge 1 starts at the lowest corner (the leftmost of those within 0.1 mm of the lowest)
  std::size_t first = corners[0];
  for (std::size_t c : corners) {
    const Vec2 a = line[c], b = line[first];
    if (a.y() < b.y() - kJoin_m || (std::abs(a.y() - b.y()) <= kJoin_m && a.x() < b.x())) first = c;
  }
  const Index shift = new_index[first], m = static_cast<Index>(pts.size());
  o.points.resize(pts.size());
  for (Index i = 0; i < m; ++i) o.points[size_t(i)] = pts[size_t((i + shift) % m)];
  for (std::size_t c : corners) o.corners.push_back((new_index[c] - shift + m) % m);
  std::sort(o.corners.begin(), o.corners.end());
  std::vector<std::pair<Index, std::size_t>> ns;
  for (std::size_t k = 0; k < notch_index.size(); ++k) ns.push_back({(notch_index[k] - shift + m) % m, k});
  std::stable_sort(ns.begin(), ns.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [i, k] : ns) o.notches.push_back(i);
  return o;
}

std::vector<Real> aama_edge_lengths(const AamaOutline& o) {
  const Index m = static_cast<Index>(o.points.size());
  std::vector<Real> out;
  for (std::size_t k = 0; k < o.corners.size(); ++k) {
    const Index from = o.corners[k], to = o.corners[(k + 1) % o.corners.size()];
    Real len = 0;
    Index i = from;
    do {
      len += (o.points[size_t((i + 1) % m)] - o.points[size_t(i)]).norm();
      i = (i + 1) % m;
    } while (i != to);
    out.push_back(len);
  }
  return out;
}

std::string aama_piece_svg(const AamaPiece& piece, const AamaOutline& o) {
  Eigen::AlignedBox<Real, 2> box;
  for (const Vec2& p : piece.cut_m) box.extend(p);
  for (const Vec2& p : piece.sew_m) box.extend(p);
  const Real pad = 0.03;
  const Vec2 lo = box.min() - Vec2(pad, pad), size = box.sizes() + Vec2(2 * pad, 2 * pad);
  auto X = [&](const Vec2& p) { return 1000 * (p.x() - lo.x()); };
  auto Y = [&](const Vec2& p) { return 1000 * (lo.y() + size.y() - p.y()); };  // y up
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(2);
  const Real font = std::clamp<Real>(1000 * size.maxCoeff() / 40, 6, 40);
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << 1000 * size.x() << "mm\" height=\"" << 1000 * size.y()
    << "mm\" viewBox=\"0 0 " << 1000 * size.x() << " " << 1000 * size.y() << "\">\n";
  s << "<title>" << xml(piece.name) << (piece.size.empty() ? "" : " size " + xml(piece.size)) << " (block " << xml(piece.block)
    << "): edges of the " << (o.sew ? "sew" : "cut") << " line numbered</title>\n";
  s << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  auto poly = [&](const std::vector<Vec2>& p, const char* style) {
    s << "<polygon " << style << " points=\"";
    for (const Vec2& x : p) s << X(x) << "," << Y(x) << " ";
    s << "\"/>\n";
  };
  poly(piece.cut_m, "fill=\"#f4efe6\" stroke=\"black\" stroke-width=\"1\"");
  if (!piece.sew_m.empty()) poly(piece.sew_m, "fill=\"none\" stroke=\"#555\" stroke-width=\"0.6\" stroke-dasharray=\"4 3\"");
  // the edges: each drawn in its own colour, its number at its middle
  const char* colours[] = {"#c0392b", "#2471a3", "#1e8449", "#b9770e", "#7d3c98", "#117a65"};
  const Index m = static_cast<Index>(o.points.size());
  const std::vector<Real> lengths = aama_edge_lengths(o);
  for (std::size_t k = 0; k < o.corners.size(); ++k) {
    const Index from = o.corners[k], to = o.corners[(k + 1) % o.corners.size()];
    std::vector<Vec2> e{o.points[size_t(from)]};
    for (Index i = (from + 1) % m;; i = (i + 1) % m) {
      e.push_back(o.points[size_t(i)]);
      if (i == to) break;
    }
    s << "<polyline fill=\"none\" stroke=\"" << colours[k % 6] << "\" stroke-width=\"2.5\" points=\"";
    for (const Vec2& x : e) s << X(x) << "," << Y(x) << " ";
    s << "\"/>\n";
    // the point half way along, the number set inside by a font's height
    Real half = lengths[k] / 2, run = 0;
    Vec2 mid = e.front(), dir(1, 0);
    for (std::size_t i = 0; i + 1 < e.size(); ++i) {
      const Real l = (e[i + 1] - e[i]).norm();
      if (run + l >= half && l > 0) {
        dir = (e[i + 1] - e[i]) / l;
        mid = e[i] + (half - run) * dir;
        break;
      }
      run += l;
    }
    const Vec2 inward(-dir.y(), dir.x());  // counter-clockwise: the inside is on the left
    const Vec2 at = mid + inward * (1.2 * font / 1000);
    s << "<text x=\"" << X(at) << "\" y=\"" << Y(at) << "\" font-size=\"" << font << "\" font-family=\"sans-serif\" fill=\""
      << colours[k % 6] << "\" text-anchor=\"middle\" dominant-baseline=\"middle\">" << k + 1 << "</text>\n";
  }
  for (std::size_t k = 0; k < o.corners.size(); ++k) {
    const Vec2& p = o.points[size_t(o.corners[k])];
    s << "<circle cx=\"" << X(p) << "\" cy=\"" << Y(p) << "\" r=\"" << font / 4 << "\" fill=\"black\"/>\n";
  }
  for (std::size_t k = 0; k < o.notches.size(); ++k) {
    const Vec2& p = o.points[size_t(o.notches[k])];
    s << "<rect x=\"" << X(p) - font / 4 << "\" y=\"" << Y(p) - font / 4 << "\" width=\"" << font / 2 << "\" height=\""
      << font / 2 << "\" fill=\"#e67e22\"/>\n";
    s << "<text x=\"" << X(p) + font / 2 << "\" y=\"" << Y(p) - font / 2 << "\" font-size=\"" << 0.7 * font
      << "\" font-family=\"sans-serif\" fill=\"#e67e22\">n" << k + 1 << "</text>\n";
  }
  if (piece.grain_m) {
    const Vec2 a = (*piece.grain_m)[0], b = (*piece.grain_m)[1];
    s << "<line x1=\"" << X(a) << "\" y1=\"" << Y(a) << "\" x2=\"" << X(b) << "\" y2=\"" << Y(b)
      << "\" stroke=\"#333\" stroke-width=\"1\" stroke-dasharray=\"8 2 2 2\"/>\n";
    s << "<text x=\"" << X(b) << "\" y=\"" << Y(b) - font / 2 << "\" font-size=\"" << 0.7 * font
      << "\" font-family=\"sans-serif\" text-anchor=\"middle\">grain</text>\n";
  }
  s << "</svg>\n";
  return s.str();
}

}  // namespace drape
