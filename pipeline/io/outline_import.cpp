#include "pipeline/io/outline_import.h"

#include "pipeline/io/dxf_groups.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace drape {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error(path + ": " + what);
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open the outline file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// DXF: the first (LW)POLYLINE on the layer
ImportedOutline read_dxf(const std::string& path, Real unit, Real tol, const std::string& layer) {
  const std::vector<DxfGroup> groups = read_dxf_groups(path);
  auto num = [&](const DxfGroup& g) { return static_cast<Real>(dxf_number(path, g)); };
  struct Vertex {
    Vec2 p;
    Real bulge;
  };
  for (std::size_t k = 0; k < groups.size(); ++k) {
    if (groups[k].code != 0 || (groups[k].value != "LWPOLYLINE" && groups[k].value != "POLYLINE")) continue;
    const bool lw = groups[k].value == "LWPOLYLINE";
    std::vector<Vertex> v;
    std::string on_layer;
    int flags = 0;
    std::size_t q = k + 1;
    // the entity's own groups, then (POLYLINE) its VERTEX entities up to SEQEND
    for (; q < groups.size() && groups[q].code != 0; ++q) {
      const int c = groups[q].code;
      const std::string& val = groups[q].value;
      if (c == 8) on_layer = val;
      if (c == 70) flags = dxf_integer(path, groups[q]);
      if (lw && c == 10) v.push_back({Vec2(num(groups[q]), 0), 0});
      if (lw && c == 20 && !v.empty()) v.back().p.y() = num(groups[q]);
      if (lw && c == 42 && !v.empty()) v.back().bulge = num(groups[q]);
    }
    while (!lw && q < groups.size() && groups[q].code == 0 && groups[q].value == "VERTEX") {
      Vertex vx{Vec2::Zero(), 0};
      for (++q; q < groups.size() && groups[q].code != 0; ++q) {
        if (groups[q].code == 10) vx.p.x() = num(groups[q]);
        if (groups[q].code == 20) vx.p.y() = num(groups[q]);
        if (groups[q].code == 42) vx.bulge = num(groups[q]);
      }
      v.push_back(vx);
    }
    if (!layer.empty() && on_layer != layer) continue;
    if (!(flags & 1)) fail(path, "the polyline" + (on_layer.empty() ? "" : " on layer '" + on_layer + "'") +
                                     " is open (flag 70 bit 1 unset); a panel outline must be closed");
    ImportedOutline out;
    for (std::size_t i = 0; i < v.size(); ++i) {
      out.points.push_back(unit * v[i].p);
      std::vector<Vec2> pts{unit * v[i].p};
      flatten_arc(unit * v[i].p, unit * v[(i + 1) % v.size()].p, v[i].bulge, tol, pts);
      out.inner.emplace_back(pts.begin() + 1, pts.end() - 1);
    }
    return out;
  }
  fail(path, layer.empty() ? "no LWPOLYLINE or POLYLINE in the file" : "no LWPOLYLINE or POLYLINE on layer '" + layer + "'");
}

// the value of attribute `name` in an XML start tag
std::string attribute(const std::string& tag, const std::string& name) {
  for (std::size_t at = tag.find(name + "="); at != std::string::npos; at = tag.find(name + "=", at + 1)) {
    if (at > 0 && !std::isspace(static_cast<unsigned char>(tag[at - 1]))) continue;
    const std::size_t q = at + name.size() + 1;
    if (q >= tag.size() || (tag[q] != '"' && tag[q] != '\'')) continue;
    const std::size_t end = tag.find(tag[q], q + 1);
    if (end == std::string::npos) return "";
    return tag.substr(q + 1, end - q - 1);
  }
  return "";
}

// the d attribute of the file's first <path> (with `id` when not empty) that has one
std::string svg_path_data(const std::string& path, const std::string& id) {
  const std::string text = read_all(path);
  std::string d;
  for (std::size_t at = text.find("<path"); at != std::string::npos; at = text.find("<path", at + 1)) {
    const std::size_t end = text.find('>', at);
    if (end == std::string::npos) break;
    const std::string tag = text.substr(at, end - at);
    if (!id.empty() && attribute(tag, "id") != id) continue;
    d = attribute(tag, "d");
    if (!d.empty()) break;
  }
  if (d.empty()) fail(path, id.empty() ? "no <path> with a d attribute" : "no <path> with id '" + id + "'");
  return d;
}

// An SVG path's data read as one closed outline: its commands and numbers in order, each
// segment's end a corner, each curve's flattened points the inner points of its side.
class SvgOutline {
 public:
  SvgOutline(const std::string& path, const std::string& d, Real unit, Real tol)
      : path_(path), d_(d), unit_(unit), tol_(tol) {}

  ImportedOutline read() {
    char cmd = 0, last_cmd = 0;
    while (true) {
      skip();
      if (i_ >= d_.size()) break;
      if (std::isalpha(static_cast<unsigned char>(d_[i_]))) {
        cmd = d_[i_++];
      } else if (cmd == 0) {
        fail(path_, "path data does not start with a command");
      }
      if (!started_ && std::toupper(static_cast<unsigned char>(cmd)) != 'M')
        fail(path_, std::string("path data must start with a moveto (M or m), not '") + cmd + "'");
      command(cmd, last_cmd);
      last_cmd = cmd;
      if (closed_) {
        skip();
        if (i_ < d_.size()) fail(path_, "the path goes on after Z; a panel outline is one closed path");
        break;
      }
    }
    if (!closed_) fail(path_, "the path is open (no Z); a panel outline must be closed");
    // a last segment back onto the start adds a repeated corner: drop it (its curve, if
    // any, stays on the side before)
    if (out_.points.size() > 1 && (out_.points.back() - out_.points.front()).norm() < 1e-12 * std::max<Real>(1, unit_)) {
      out_.points.pop_back();
      std::vector<Vec2> tail = out_.inner.back();
      out_.inner.pop_back();
      out_.inner.back().insert(out_.inner.back().end(), tail.begin(), tail.end());
    }
    return std::move(out_);
  }

 private:
  void skip() {
    while (i_ < d_.size() && (std::isspace(static_cast<unsigned char>(d_[i_])) || d_[i_] == ',')) ++i_;
  }
  Real number() {
    skip();
    const char* start = d_.c_str() + i_;
    char* end = nullptr;
    const Real x = std::strtod(start, &end);
    if (end == start) fail(path_, "path data: expected a number at offset " + std::to_string(i_));
    i_ += static_cast<std::size_t>(end - start);
    return x;
  }
  Vec2 point() {  // x then y (argument order is unspecified in C++)
    const Real x = number();
    const Real y = number();
    return Vec2(x, y);
  }
  // SVG's y points down: turn it up, so the outline reads as drawn
  Vec2 out_pt(const Vec2& p) const { return Vec2(unit_ * p.x(), -unit_ * p.y()); }
  void corner(const Vec2& p) {  // a segment ends at a new corner point
    out_.points.push_back(out_pt(p));
    out_.inner.emplace_back();
  }
  void curve_to(const Vec2& c1, const Vec2& c2, const Vec2& p) {
    std::vector<Vec2> pts{out_pt(cur_)};
    flatten_cubic(out_pt(cur_), out_pt(c1), out_pt(c2), out_pt(p), tol_, pts);
    out_.inner.back().insert(out_.inner.back().end(), pts.begin() + 1, pts.end() - 1);
    last_control_ = c2;
    cur_ = p;
    corner(p);
  }
  static bool is(char cmd, char a, char b) {
    const int c = std::toupper(static_cast<unsigned char>(cmd));
    return c == a || c == b;
  }

  // one command's arguments (cmd is changed from a moveto to a lineto for the pairs after it)
  void command(char& cmd, char last_cmd) {
    const bool rel = std::islower(static_cast<unsigned char>(cmd));
    const Vec2 base = rel ? cur_ : Vec2::Zero();
    switch (std::toupper(static_cast<unsigned char>(cmd))) {
      case 'M':
        if (started_) fail(path_, "the path has more than one subpath; a panel outline is one closed path");
        cur_ = start_ = base + point();
        started_ = true;
        corner(cur_);
        cmd = rel ? 'l' : 'L';  // further pairs are line-tos
        break;
      case 'L':
        cur_ = base + point();
        corner(cur_);
        break;
      case 'H':
        cur_ = Vec2((rel ? cur_.x() : 0) + number(), cur_.y());
        corner(cur_);
        break;
      case 'V':
        cur_ = Vec2(cur_.x(), (rel ? cur_.y() : 0) + number());
        corner(cur_);
        break;
      case 'C': {
        const Vec2 c1 = base + point(), c2 = base + point(), p = base + point();
        curve_to(c1, c2, p);
        break;
      }
      case 'S': {
        const Vec2 c1 = is(last_cmd, 'C', 'S') ? Vec2(2 * cur_ - last_control_) : cur_;
        const Vec2 c2 = base + point(), p = base + point();
        curve_to(c1, c2, p);
        break;
      }
      case 'Q':
      case 'T': {  // a quadratic as the cubic it equals
        const bool smooth_t = std::toupper(static_cast<unsigned char>(cmd)) == 'T';
        const Vec2 q = !smooth_t ? Vec2(base + point()) : is(last_cmd, 'Q', 'T') ? Vec2(2 * cur_ - last_control_) : cur_;
        const Vec2 p = base + point();
        curve_to(cur_ + 2.0 / 3 * (q - cur_), p + 2.0 / 3 * (q - p), p);
        last_control_ = q;
        break;
      }
      case 'Z':
        closed_ = true;
        cur_ = start_;
        break;
      default:
        fail(path_, std::string("path command '") + cmd + "' is not supported (use M, L, H, V, C, S, Q, T, Z)");
    }
  }

  const std::string& path_;
  const std::string& d_;
  const Real unit_, tol_;
  std::size_t i_ = 0;
  ImportedOutline out_;
  Vec2 cur_ = Vec2::Zero(), start_ = Vec2::Zero(), last_control_ = Vec2::Zero();
  bool closed_ = false, started_ = false;
};

ImportedOutline read_svg(const std::string& path, Real unit, Real tol, const std::string& id) {
  const std::string d = svg_path_data(path, id);
  return SvgOutline(path, d, unit, tol).read();
}

}  // namespace

ImportedOutline import_outline(const std::string& path, Real unit_m, Real tolerance_m, const std::string& layer) {
  namespace fs = std::filesystem;
  if (!fs::is_regular_file(path)) fail(path, "no such file");
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  ImportedOutline o = ext == ".dxf"   ? read_dxf(path, unit_m, tolerance_m, layer)
                      : ext == ".svg" ? read_svg(path, unit_m, tolerance_m, layer)
                                      : (fail(path, "outline files are .dxf or .svg"), ImportedOutline{});
  if (o.points.size() < 3) fail(path, "the outline has " + std::to_string(o.points.size()) + " points; at least 3 are needed");
  return o;
}

}  // namespace drape
