#include "render/scene/subdivision.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

namespace drape::render {

namespace {

// a sparse stencil: coarse vertex -> weight
using Stencil = std::vector<std::pair<std::uint32_t, double>>;

// one level: the refined triangles and each refined vertex's stencil over this level's vertices
// corner[v]: v stays where it is (a corner of the outline); grown with the edge points
void refine_once(const std::vector<std::uint32_t>& tris, std::size_t n, std::vector<std::uint32_t>& out_tris,
                 std::vector<Stencil>& stencils, std::vector<char>& corner) {
  // edges (sorted vertex pairs) with the vertices opposite them
  struct Edge {
    std::uint32_t id = 0;
    std::vector<std::uint32_t> opposite;
  };
  std::map<std::pair<std::uint32_t, std::uint32_t>, Edge> edges;
  const std::size_t t_count = tris.size() / 3;
  for (std::size_t t = 0; t < t_count; ++t)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = tris[3 * t + k], b = tris[3 * t + (k + 1) % 3], c = tris[3 * t + (k + 2) % 3];
      Edge& e = edges[{std::min(a, b), std::max(a, b)}];
      e.opposite.push_back(c);
    }
  std::uint32_t next = static_cast<std::uint32_t>(n);
  for (auto& [key, e] : edges) e.id = next++;
  // each vertex's neighbours, and its crease neighbours (across boundary or non-manifold edges)
  std::vector<std::vector<std::uint32_t>> ring(n), crease(n);
  for (const auto& [key, e] : edges) {
    ring[key.first].push_back(key.second);
    ring[key.second].push_back(key.first);
    if (e.opposite.size() != 2) {
      crease[key.first].push_back(key.second);
      crease[key.second].push_back(key.first);
    }
  }
  stencils.assign(next, {});
  for (std::uint32_t v = 0; v < n; ++v) {
    Stencil& s = stencils[v];
    if (ring[v].empty()) {
      s = {{v, 1.0}};  // a vertex of no triangle
    } else if (!crease[v].empty()) {
      if (crease[v].size() == 2 && !corner[v])
        s = {{v, 0.75}, {crease[v][0], 0.125}, {crease[v][1], 0.125}};
      else
        s = {{v, 1.0}};  // a corner
    } else {
      const double m = double(ring[v].size());
      const double c = 0.375 + 0.25 * std::cos(2 * M_PI / m);
      const double beta = (0.625 - c * c) / m;
      s.push_back({v, 1 - m * beta});
      for (std::uint32_t u : ring[v]) s.push_back({u, beta});
    }
  }
  for (const auto& [key, e] : edges) {
    Stencil& s = stencils[e.id];
    if (e.opposite.size() == 2)
      s = {{key.first, 0.375}, {key.second, 0.375}, {e.opposite[0], 0.125}, {e.opposite[1], 0.125}};
    else
      s = {{key.first, 0.5}, {key.second, 0.5}};
  }
  corner.resize(next, 0);
  // each triangle into four, counter-clockwise as the coarse one
  out_tris.clear();
  out_tris.reserve(12 * t_count);
  auto mid = [&](std::uint32_t a, std::uint32_t b) { return edges.at({std::min(a, b), std::max(a, b)}).id; };
  for (std::size_t t = 0; t < t_count; ++t) {
    const std::uint32_t a = tris[3 * t], b = tris[3 * t + 1], c = tris[3 * t + 2];
    const std::uint32_t ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
    out_tris.insert(out_tris.end(), {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca});
  }
}

}  // namespace

LoopSubdivision::LoopSubdivision(const std::vector<std::uint32_t>& indices, std::size_t vertex_count, int levels,
                                 const std::vector<float>& uvs, float corner_deg)
    : coarse_count_(vertex_count) {
  if (levels < 0 || levels > 3) throw std::invalid_argument("subdivision levels must be 0..3, got " + std::to_string(levels));
  if (indices.size() % 3 != 0) throw std::invalid_argument("subdivision: triangle indices are not a multiple of 3");
  for (std::uint32_t i : indices)
    if (i >= vertex_count) throw std::invalid_argument("subdivision: triangle index out of range");
  if (!uvs.empty() && uvs.size() != 2 * vertex_count)
    throw std::invalid_argument("subdivision: expected 2 uvs a vertex");
  // the corners: on the boundary, where the rest layout (uvs) turns by more than corner_deg
  // between the two boundary edges, or without uvs, where one triangle alone meets
  std::vector<char> corner(vertex_count, 0);
  {
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> faces;
    std::vector<int> triangles_at(vertex_count, 0);
    for (std::size_t k = 0; k < indices.size(); k += 3)
      for (int e = 0; e < 3; ++e) {
        const std::uint32_t a = indices[k + e], b = indices[k + (e + 1) % 3];
        ++faces[{std::min(a, b), std::max(a, b)}];
        ++triangles_at[a];
      }
    std::vector<std::vector<std::uint32_t>> boundary(vertex_count);
    for (const auto& [e, count] : faces)
      if (count == 1) {
        boundary[e.first].push_back(e.second);
        boundary[e.second].push_back(e.first);
      }
    const double cos_corner = std::cos(corner_deg * M_PI / 180);
    for (std::uint32_t v = 0; v < vertex_count; ++v) {
      if (boundary[v].size() != 2) continue;
      if (uvs.empty()) {
        corner[v] = triangles_at[v] == 1;
        continue;
      }
      const std::uint32_t a = boundary[v][0], b = boundary[v][1];
      const double ux = uvs[2 * v] - uvs[2 * a], uy = uvs[2 * v + 1] - uvs[2 * a + 1];
      const double wx = uvs[2 * b] - uvs[2 * v], wy = uvs[2 * b + 1] - uvs[2 * v + 1];
      const double lu = std::hypot(ux, uy), lw = std::hypot(wx, wy);
      corner[v] = lu > 0 && lw > 0 && (ux * wx + uy * wy) / (lu * lw) < cos_corner;
    }
  }
  // the composed stencils over the coarse vertices, level by level
  std::vector<Stencil> total(vertex_count);
  for (std::uint32_t v = 0; v < vertex_count; ++v) total[v] = {{v, 1.0}};
  indices_ = indices;
  std::size_t n = vertex_count;
  for (int level = 0; level < levels; ++level) {
    std::vector<std::uint32_t> tris;
    std::vector<Stencil> step;
    refine_once(indices_, n, tris, step, corner);
    std::vector<Stencil> composed(step.size());
    std::map<std::uint32_t, double> acc;
    for (std::size_t r = 0; r < step.size(); ++r) {
      acc.clear();
      for (const auto& [u, w] : step[r])
        for (const auto& [c, wc] : total[u]) acc[c] += w * wc;
      composed[r].assign(acc.begin(), acc.end());
    }
    total = std::move(composed);
    indices_ = std::move(tris);
    n = total.size();
  }
  row_start_.assign(1, 0);
  for (const Stencil& s : total) {
    for (const auto& [c, w] : s) {
      column_.push_back(c);
      weight_.push_back(float(w));
    }
    row_start_.push_back(column_.size());
  }
}

std::vector<float> LoopSubdivision::refine(const std::vector<float>& coarse, int dims) const {
  if (dims < 1 || coarse.size() != coarse_count_ * static_cast<std::size_t>(dims))
    throw std::invalid_argument("subdivision: expected " + std::to_string(dims) + " values for each of " +
                                std::to_string(coarse_count_) + " vertices, got " + std::to_string(coarse.size()));
  const std::size_t rows = vertex_count(), d = static_cast<std::size_t>(dims);
  std::vector<float> out(rows * d, 0.0f);
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t k = row_start_[r]; k < row_start_[r + 1]; ++k)
      for (std::size_t j = 0; j < d; ++j) out[r * d + j] += weight_[k] * coarse[column_[k] * d + j];
  return out;
}

bool LoopSubdivision::draws_only_on(std::size_t r, const std::vector<char>& mask) const {
  if (r >= vertex_count() || mask.size() != coarse_count_)
    throw std::invalid_argument("subdivision: a refined vertex or a coarse mask out of range");
  for (std::size_t k = row_start_[r]; k < row_start_[r + 1]; ++k)
    if (!mask[column_[k]]) return false;
  return true;
}

}  // namespace drape::render
