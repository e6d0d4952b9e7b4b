#include "render/scene/draw_list.h"

#include "render/scene/subdivision.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <tuple>

namespace drape::render {

Vec3f cloth_brdf(const Material& m, const Vec3f& albedo, const Vec3f& n, const Vec3f& l, const Vec3f& v) {
  // the shader's formula (render/gl/shaders.h, cloth_light), term for term
  const float pi = 3.14159265358979f;
  const float ndl = n.dot(l);
  if (ndl <= 0) return Vec3f::Zero();
  const Vec3f h = (l + v).normalized();
  const float ndv = std::max(n.dot(v), 1e-4f), ndh = std::max(n.dot(h), 0.0f), ldh = std::max(l.dot(h), 0.0f);
  const float a = std::max(m.roughness * m.roughness, 1e-4f), a2 = a * a;
  const float d = ndh * ndh * (a2 - 1) + 1;
  const float ggx = a2 / (pi * d * d);
  const float vis = 0.5f / (ndl * std::sqrt(ndv * ndv * (1 - a2) + a2) + ndv * std::sqrt(ndl * ndl * (1 - a2) + a2));
  const float fresnel = m.specular + (1 - m.specular) * std::pow(1 - ldh, 5.0f);
  const float spec = pi * ggx * vis * fresnel * ndl;
  const float inv_r = 1 / std::max(m.sheen_roughness, 0.07f);
  const float charlie = (2 + inv_r) * std::pow(std::max(1 - ndh * ndh, 0.0f), 0.5f * inv_r) / (2 * pi);
  const float neubelt = 1 / (4 * (ndl + ndv - ndl * ndv));
  const Vec3f tint = albedo / std::max({albedo.x(), albedo.y(), albedo.z(), 1e-4f});
  return albedo * ndl + Vec3f::Constant(spec) + (m.sheen * pi * charlie * neubelt * ndl) * tint;
}

Vec3f tone_map(const Vec3f& c) {
  Vec3f out;
  for (int k = 0; k < 3; ++k) {
    const float x = std::max(c[k], 0.0f);
    out[k] = std::clamp(x * (2.51f * x + 0.03f) / (x * (2.43f * x + 0.59f) + 0.14f), 0.0f, 1.0f);
  }
  return out;
}

Vec3f inverse_tone_map(const Vec3f& c) {
  // x (2.51 x + 0.03) = y (x (2.43 x + 0.59) + 0.14): (2.51 - 2.43 y) x^2 + (0.03 - 0.59 y) x - 0.14 y = 0,
  // whose positive root is the answer (the curve rises monotonically to 2.51 / 2.43 > 1)
  Vec3f out;
  for (int k = 0; k < 3; ++k) {
    const double y = std::clamp(double(c[k]), 0.0, 0.999);
    const double a = 2.51 - 2.43 * y, b = 0.03 - 0.59 * y, q = -0.14 * y;
    out[k] = float((-b + std::sqrt(b * b - 4 * a * q)) / (2 * a));
  }
  return out;
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> boundary_edges(const std::vector<std::uint32_t>& indices) {
  // every edge under its (low, high) key with its place, sorted by key: a key that occurs
  // once is a boundary edge
  struct Edge {
    std::uint32_t low, high;
    size_t place;  // 3 x triangle + its edge
  };
  std::vector<Edge> edges;
  edges.reserve(indices.size());
  for (size_t t = 0; t + 2 < indices.size(); t += 3)
    for (size_t k = 0; k < 3; ++k) {
      const std::uint32_t a = indices[t + k], b = indices[t + (k + 1) % 3];
      edges.push_back({std::min(a, b), std::max(a, b), t + k});
    }
  std::sort(edges.begin(), edges.end(),
            [](const Edge& x, const Edge& y) { return std::tie(x.low, x.high, x.place) < std::tie(y.low, y.high, y.place); });
  std::vector<size_t> places;
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j].low == edges[i].low && edges[j].high == edges[i].high) ++j;
    if (j - i == 1) places.push_back(edges[i].place);
    i = j;
  }
  std::sort(places.begin(), places.end());
  std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
  out.reserve(places.size());
  for (size_t p : places) out.emplace_back(indices[p], indices[p - p % 3 + (p % 3 + 1) % 3]);
  return out;
}

Mesh thickened_sheet(const Mesh& m, float t) {
  const size_t n = m.positions.size() / 3;
  if (m.positions.size() % 3 != 0 || m.indices.size() % 3 != 0 || (!m.uvs.empty() && m.uvs.size() != 2 * n) ||
      (!m.colors.empty() && m.colors.size() != 3 * n) || (!m.normals.empty() && m.normals.size() != 3 * n))
    throw std::invalid_argument("thickened sheet: the mesh's arrays disagree in size");
  const std::vector<float> normals = m.normals.empty() ? smooth_normals(m) : m.normals;
  auto at = [](const std::vector<float>& a, size_t v) { return Vec3f(a[3 * v], a[3 * v + 1], a[3 * v + 2]); };
  Mesh out = m;
  out.thickness_m = 0;
  out.positions.assign(6 * n, 0);
  out.normals.assign(6 * n, 0);
  for (size_t v = 0; v < n; ++v) {
    const Vec3f p = at(m.positions, v), nv = at(normals, v);
    for (int k = 0; k < 3; ++k) {
      out.positions[3 * v + k] = p[k] + 0.5f * t * nv[k];
      out.positions[3 * (n + v) + k] = p[k] - 0.5f * t * nv[k];
      out.normals[3 * v + k] = out.normals[3 * (n + v) + k] = nv[k];
    }
  }
  auto copy2 = [n](std::vector<float>& a, size_t dims) {
    if (a.empty()) return;
    a.resize(2 * n * dims);
    std::copy(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(n * dims), a.begin() + static_cast<std::ptrdiff_t>(n * dims));
  };
  copy2(out.uvs, 2);
  copy2(out.colors, 3);
  out.indices.reserve(2 * m.indices.size());
  for (std::uint32_t i : m.indices) out.indices.push_back(i + static_cast<std::uint32_t>(n));
  const std::vector<std::pair<std::uint32_t, std::uint32_t>> rim = boundary_edges(m.indices);
  // the rim's own vertices (top and bottom copies of each boundary vertex), their normals
  // the sum of their rim edges' outward directions (b - a) x n
  std::map<std::uint32_t, std::uint32_t> top;
  std::vector<Vec3f> outward;
  auto rim_vertex = [&](std::uint32_t v) {
    auto it = top.find(v);
    if (it != top.end()) return it->second;
    const auto base = static_cast<std::uint32_t>(out.positions.size() / 3);
    for (const size_t copy : {size_t(v), n + v}) {
      const Vec3f p = at(out.positions, copy);  // a copy: the push_backs may move the array
      out.positions.insert(out.positions.end(), {p.x(), p.y(), p.z()});
      if (!out.uvs.empty()) out.uvs.insert(out.uvs.end(), {m.uvs[2 * v], m.uvs[2 * v + 1]});
      if (!out.colors.empty()) out.colors.insert(out.colors.end(), {m.colors[3 * v], m.colors[3 * v + 1], m.colors[3 * v + 2]});
      out.normals.insert(out.normals.end(), {0, 0, 0});
    }
    outward.resize(outward.size() + 2, Vec3f::Zero());
    top[v] = base;
    return base;
  };
  const auto first_rim = static_cast<std::uint32_t>(out.positions.size() / 3);
  for (const auto& [a, b] : rim) {
    const std::uint32_t ta = rim_vertex(a), tb = rim_vertex(b);
    const Vec3f o = (at(m.positions, b) - at(m.positions, a)).cross(at(normals, a) + at(normals, b));
    for (const std::uint32_t r : {ta, tb}) {
      outward[r - first_rim] += o;
      outward[r + 1 - first_rim] += o;
    }
    // (top a, bottom a, bottom b), (top a, bottom b, top b): facing o
    out.indices.insert(out.indices.end(), {ta, ta + 1, tb + 1, ta, tb + 1, tb});
  }
  for (size_t r = 0; r < outward.size(); ++r) {
    const Vec3f o = outward[r].norm() > 0 ? Vec3f(outward[r].normalized()) : Vec3f::Zero();
    for (int k = 0; k < 3; ++k) out.normals[3 * (first_rim + r) + k] = o[k];
  }
  return out;
}

namespace {

// The vertices of `edges` (undirected) in order along the one path they form; empty when
// they form none (a branch, a loop, or pieces)
std::vector<std::uint32_t> ordered_path(const std::vector<std::pair<std::uint32_t, std::uint32_t>>& edges) {
  if (edges.empty()) return {};
  std::vector<std::pair<std::uint32_t, std::uint32_t>> ends;  // (vertex, other end), both ways, sorted
  for (const auto& [a, b] : edges) ends.insert(ends.end(), {{a, b}, {b, a}});
  std::sort(ends.begin(), ends.end());
  // v's entries in `ends`: [first, last)
  const auto neighbours = [&](std::uint32_t v) {
    const auto lo = std::lower_bound(ends.begin(), ends.end(), std::make_pair(v, std::uint32_t(0)));
    auto hi = lo;
    while (hi != ends.end() && hi->first == v) ++hi;
    return std::make_pair(lo, hi);
  };
  std::uint32_t start = 0;
  size_t tips = 0;
  for (size_t i = 0; i < ends.size(); ++i) {
    if (i > 0 && ends[i].first == ends[i - 1].first) continue;
    const auto [lo, hi] = neighbours(ends[i].first);
    const auto d = hi - lo;
    if (d > 2) return {};
    if (d == 1 && tips++ == 0) start = ends[i].first;
  }
  if (tips != 2) return {};
  // from one tip to the other: each step to the neighbour it did not come from
  std::vector<std::uint32_t> path{start};
  for (std::uint32_t prev = start, v = start;;) {
    std::uint32_t next = v;
    const auto [lo, hi] = neighbours(v);
    for (auto it = lo; it != hi; ++it)
      if (it->second != prev || path.size() == 1) next = it->second;
    if (next == v) break;
    prev = v, v = next;
    path.push_back(v);
  }
  return path.size() == edges.size() + 1 ? path : std::vector<std::uint32_t>{};
}

}  // namespace

int close_seams(const Mesh& coarse, const LoopSubdivision* refined_by, Mesh& shown) {
  if (coarse.seams.empty()) return 0;
  const size_t n = coarse.positions.size() / 3, m = shown.positions.size() / 3;
  const size_t sides = 2 * coarse.seams.size();
  // a boundary's edges (as boundary_edges gives them), each (low, high), sorted
  const auto sorted_boundary = [](std::vector<std::pair<std::uint32_t, std::uint32_t>> out) {
    for (auto& [a, b] : out)
      if (a > b) std::swap(a, b);
    std::sort(out.begin(), out.end());
    return out;
  };
  // the coarse boundary's neighbours: a side's consecutive vertices may lie a few boundary
  // edges apart (a clipped grid's outline has vertices the seam does not pair)
  std::vector<std::vector<std::uint32_t>> next(n);
  for (const auto& [a, b] : sorted_boundary(boundary_edges(coarse.indices))) {
    next[a].push_back(b);
    next[b].push_back(a);
  }
  // the boundary path from a to b of at most 8 edges (breadth first): its inner vertices
  const auto between = [&](std::uint32_t a, std::uint32_t b) {
    std::vector<std::pair<std::uint32_t, std::uint32_t>> seen{{a, a}};  // (vertex, came from)
    for (size_t head = 0, depth_end = 1, depth = 0; head < seen.size() && depth < 8; ++depth) {
      for (; head < depth_end; ++head)
        for (std::uint32_t w : next[seen[head].first]) {
          if (std::any_of(seen.begin(), seen.end(), [&](const auto& e) { return e.first == w; })) continue;
          seen.emplace_back(w, seen[head].first);
          if (w != b) continue;
          std::vector<std::uint32_t> inner;
          for (std::uint32_t u = seen[head].first; u != a;)
            inner.push_back(u), u = std::find_if(seen.begin(), seen.end(), [&](const auto& e) { return e.first == u; })->second;
          return inner;
        }
      depth_end = seen.size();
    }
    return std::vector<std::uint32_t>{};
  };
  // shown's boundary edges as its triangles wind them (sorted: for the strip below), and
  // each as (low, high)
  std::vector<std::pair<std::uint32_t, std::uint32_t>> directed = boundary_edges(shown.indices);
  const std::vector<std::pair<std::uint32_t, std::uint32_t>> boundary = sorted_boundary(directed);
  std::sort(directed.begin(), directed.end());
  if (!refined_by && m != n) throw std::invalid_argument("close_seams: shown is not coarse and no refinement given");
  if (refined_by && refined_by->vertex_count() != m) throw std::invalid_argument("close_seams: the refinement is not shown's");
  // each side's shown boundary edges: both ends made of that side's coarse vertices (and
  // the boundary's between them) alone
  std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> side_edges(sides);
  std::vector<char> mask(n, 0);
  for (size_t s = 0; s < coarse.seams.size(); ++s)
    for (int k = 0; k < 2; ++k) {
      const std::vector<std::uint32_t>& side = k == 0 ? coarse.seams[s].first : coarse.seams[s].second;
      if (side.size() < 2) throw std::invalid_argument("seam polyline of fewer than 2 vertices");
      for (std::uint32_t v : side)
        if (v >= n) throw std::invalid_argument("seam vertex index out of range");
      std::vector<std::uint32_t> marked;
      for (size_t i = 0; i < side.size(); ++i) {
        marked.push_back(side[i]);
        if (i + 1 < side.size() && side[i] != side[i + 1] &&
            std::find(next[side[i]].begin(), next[side[i]].end(), side[i + 1]) == next[side[i]].end())
          for (std::uint32_t v : between(side[i], side[i + 1])) marked.push_back(v);
      }
      // a shown vertex made of these alone lies in their box (the stencils' weights are
      // positive): the box sorts out the rest of the boundary first
      Box box;
      for (std::uint32_t v : marked) {
        mask[v] = 1;
        box.extend(Vec3f(coarse.positions[3 * v], coarse.positions[3 * v + 1], coarse.positions[3 * v + 2]));
      }
      box.min -= Vec3f::Constant(1e-5f);
      box.max += Vec3f::Constant(1e-5f);
      const auto on = [&](std::uint32_t v) {
        const Vec3f q(shown.positions[3 * v], shown.positions[3 * v + 1], shown.positions[3 * v + 2]);
        if ((q.array() < box.min.array()).any() || (q.array() > box.max.array()).any()) return false;
        return refined_by ? refined_by->draws_only_on(v, mask) : mask[v] != 0;
      };
      for (const auto& e : boundary)
        if (on(e.first) && on(e.second)) side_edges[2 * s + static_cast<size_t>(k)].push_back(e);
      for (std::uint32_t v : marked) mask[v] = 0;
    }
  // a vertex on more than one side (a corner where seams meet) stays: moved for one seam it
  // would open the other
  std::vector<std::uint8_t> sides_on(m, 0);
  for (const auto& edges : side_edges) {
    std::vector<std::uint32_t> on;
    for (const auto& e : edges) on.insert(on.end(), {e.first, e.second});
    std::sort(on.begin(), on.end());
    on.erase(std::unique(on.begin(), on.end()), on.end());
    for (std::uint32_t v : on) sides_on[v] = static_cast<std::uint8_t>(std::min(2, sides_on[v] + 1));
  }
  auto at = [](const std::vector<float>& p, size_t v) { return Vec3f(p[3 * v], p[3 * v + 1], p[3 * v + 2]); };
  std::vector<float> moved = shown.positions;
  std::vector<char> closed(m, 0);  // moved onto the seam, or a corner where seams meet
  for (std::uint32_t v = 0; v < m; ++v) closed[v] = sides_on[v] > 1;
  int count = 0;
  for (size_t s = 0; s < coarse.seams.size(); ++s) {
    // half the seam's mean spacing: a gap wider than that is the simulation's, not a crack
    float length = 0;
    size_t segments = 0;
    for (const std::vector<std::uint32_t>* side : {&coarse.seams[s].first, &coarse.seams[s].second})
      for (size_t i = 0; i + 1 < side->size(); ++i, ++segments)
        length += (at(coarse.positions, (*side)[i + 1]) - at(coarse.positions, (*side)[i])).norm();
    const float reach = 0.5f * length / float(segments);
    std::vector<std::uint32_t> vertices[2];
    const std::vector<std::pair<std::uint32_t, std::uint32_t>>* polyline[2] = {&side_edges[2 * s], &side_edges[2 * s + 1]};
    for (int k = 0; k < 2; ++k)
      for (const auto& e : *polyline[k]) {
        vertices[k].push_back(e.first);
        vertices[k].push_back(e.second);
      }
    for (int k = 0; k < 2; ++k) {
      std::sort(vertices[k].begin(), vertices[k].end());
      vertices[k].erase(std::unique(vertices[k].begin(), vertices[k].end()), vertices[k].end());
    }
    for (int k = 0; k < 2; ++k)
      for (std::uint32_t v : vertices[k]) {
        if (sides_on[v] > 1) continue;
        const Vec3f p = at(shown.positions, v);
        float best = reach * reach;
        Vec3f nearest = p;
        bool found = false;
        for (const auto& [a, b] : *polyline[1 - k]) {
          const Vec3f pa = at(shown.positions, a), ab = at(shown.positions, b) - pa;
          const float l2 = ab.squaredNorm();
          const float u = l2 > 0 ? std::clamp((p - pa).dot(ab) / l2, 0.0f, 1.0f) : 0.0f;
          const Vec3f q = pa + u * ab;
          const float d2 = (q - p).squaredNorm();
          if (d2 <= best) best = d2, nearest = q, found = true;
        }
        if (!found) continue;
        const Vec3f mid = 0.5f * (p + nearest);
        for (int c = 0; c < 3; ++c) moved[3 * v + static_cast<size_t>(c)] = mid[c];
        closed[v] = 1;
        ++count;
      }
  }
  shown.positions = std::move(moved);
  // the two sides' polylines, moved halfway, still cross between their vertices (each bends
  // at its own), leaving slivers open between them: a strip of triangles zips them. Each
  // takes one side's edge against the winding of the panel's triangle on it (so the strip
  // faces as the panels do) and the nearer vertex of the other side; only where all three
  // vertices closed. Where the two panels overlap instead, its triangle lies over them,
  // turned over, and hidden by them
  for (size_t s = 0; s < coarse.seams.size(); ++s) {
    std::vector<std::uint32_t> a = ordered_path(side_edges[2 * s]), b = ordered_path(side_edges[2 * s + 1]);
    if (a.size() < 2 || b.size() < 2) continue;
    const auto dist = [&](std::uint32_t x, std::uint32_t y) { return (at(shown.positions, x) - at(shown.positions, y)).norm(); };
    if (dist(a.front(), b.front()) + dist(a.back(), b.back()) > dist(a.front(), b.back()) + dist(a.back(), b.front()))
      std::reverse(b.begin(), b.end());
    const auto add = [&](std::uint32_t u, std::uint32_t v, std::uint32_t w) {  // edge u-v of one side, w of the other
      if (!closed[u] || !closed[v] || !closed[w] || w == u || w == v) return;
      if (std::binary_search(directed.begin(), directed.end(), std::make_pair(u, v))) std::swap(u, v);
      shown.indices.insert(shown.indices.end(), {u, v, w});
    };
    for (size_t i = 0, j = 0; i + 1 < a.size() || j + 1 < b.size();) {
      const bool take_a = j + 1 == b.size() || (i + 1 < a.size() && dist(a[i + 1], b[j]) <= dist(a[i], b[j + 1]));
      if (take_a) {
        add(a[i], a[i + 1], b[j]);
        ++i;
      } else {
        add(b[j], b[j + 1], a[i]);
        ++j;
      }
    }
  }
  return count;
}

Box bounds(const DrawList& list, bool only_shadow_casters) {
  Box b;
  for (const Mesh& m : list.meshes) {
    if (only_shadow_casters && !m.casts_shadow) continue;
    for (size_t i = 0; i + 2 < m.positions.size(); i += 3)
      b.extend(Vec3f(m.positions[i], m.positions[i + 1], m.positions[i + 2]));
  }
  return b;
}

std::vector<float> smooth_normals(const Mesh& mesh) {
  std::vector<float> n(mesh.positions.size(), 0.0f);
  auto p = [&](std::uint32_t i) {
    return Vec3f(mesh.positions[3 * i], mesh.positions[3 * i + 1], mesh.positions[3 * i + 2]);
  };
  // the cross product of two edges is the face normal times twice the area
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const std::uint32_t a = mesh.indices[t], b = mesh.indices[t + 1], c = mesh.indices[t + 2];
    const Vec3f fn = (p(b) - p(a)).cross(p(c) - p(a));
    for (std::uint32_t v : {a, b, c})
      for (int k = 0; k < 3; ++k) n[3 * v + static_cast<std::uint32_t>(k)] += fn[k];
  }
  for (size_t i = 0; i + 2 < n.size(); i += 3) {
    const float len = std::sqrt(n[i] * n[i] + n[i + 1] * n[i + 1] + n[i + 2] * n[i + 2]);
    if (len > 0)
      for (int k = 0; k < 3; ++k) n[i + static_cast<size_t>(k)] /= len;
  }
  return n;
}

std::vector<std::string> camera_preset_names() {
  return {"front", "back", "left", "right", "side", "three_quarter", "detail"};
}

Camera camera_framing(const Vec3f& direction, const Box& box, float aspect, float fov_y_deg) {
  const Vec3f dir = direction.normalized();
  Camera c;
  c.fov_y_deg = fov_y_deg;
  const Vec3f center = box.empty() ? Vec3f::Zero() : Vec3f(0.5f * (box.min + box.max));
  const Box b = box.empty() ? Box{Vec3f::Constant(-1), Vec3f::Constant(1)} : box;
  // camera basis; a corner at (x, y) across and z towards the camera needs a distance of
  // z + |x| / tan(half_h) and z + |y| / tan(half_v)
  const Vec3f right = Vec3f::UnitY().cross(dir).normalized(), up = dir.cross(right);
  const float tv = std::tan(0.5f * fov_y_deg * float(M_PI) / 180.0f), th = tv * aspect;
  float distance = 0.1f;
  for (int k = 0; k < 8; ++k) {
    const Vec3f corner((k & 1) ? b.max.x() : b.min.x(), (k & 2) ? b.max.y() : b.min.y(),
                       (k & 4) ? b.max.z() : b.min.z());
    const Vec3f d = corner - center;
    distance = std::max({distance, d.dot(dir) + std::abs(d.dot(right)) / th,
                         d.dot(dir) + std::abs(d.dot(up)) / tv});
  }
  distance *= 1.08f;  // a margin around the framed box
  c.target = center;
  c.position = center + distance * dir;
  c.up = Vec3f(0, 1, 0);
  return c;
}

Camera camera_orbit(const Box& box, float azimuth_deg, float elevation_deg, float aspect, float fov_y_deg) {
  const float a = azimuth_deg * float(M_PI) / 180.0f, e = elevation_deg * float(M_PI) / 180.0f;
  // azimuth 0 looks from the front (+z), 90 from the right (+x)
  return camera_framing(Vec3f(std::sin(a) * std::cos(e), std::sin(e), std::cos(a) * std::cos(e)), box, aspect, fov_y_deg);
}

Camera camera_preset(const std::string& name, const Box& box, float aspect, float fov_y_deg) {
  // view directions (from the target towards the camera), y up, the scene facing +z
  if (name == "front") return camera_framing(Vec3f(0, 0.25f, 1), box, aspect, fov_y_deg);
  if (name == "back") return camera_framing(Vec3f(0, 0.25f, -1), box, aspect, fov_y_deg);
  if (name == "left") return camera_framing(Vec3f(-1, 0.25f, 0), box, aspect, fov_y_deg);
  if (name == "right" || name == "side") return camera_framing(Vec3f(1, 0.25f, 0), box, aspect, fov_y_deg);
  if (name == "three_quarter") return camera_framing(Vec3f(0.7f, 0.45f, 1), box, aspect, fov_y_deg);
  if (name == "detail") {
    // the top third of the box (a waistband, a neckline) from a low three-quarter view
    Box top = box.empty() ? Box{Vec3f::Constant(-1), Vec3f::Constant(1)} : box;
    top.min.y() = top.max.y() - (top.max.y() - top.min.y()) / 3;
    return camera_framing(Vec3f(0.5f, 0.2f, 1), top, aspect, fov_y_deg);
  }
  throw std::invalid_argument("unknown camera preset '" + name + "'");
}

std::vector<Light> studio_lights() {
  Light key, fill, rim;
  key.direction = Vec3f(0.45f, -0.8f, -0.55f).normalized();
  key.color_linear = Vec3f(2.6f, 2.5f, 2.35f);
  key.casts_shadow = true;
  fill.direction = Vec3f(-0.8f, -0.35f, -0.45f).normalized();
  fill.color_linear = Vec3f(0.45f, 0.5f, 0.6f);
  rim.direction = Vec3f(-0.2f, -0.45f, 0.9f).normalized();
  rim.color_linear = Vec3f(0.9f, 0.9f, 1.0f);
  return {key, fill, rim};
}

}  // namespace drape::render
