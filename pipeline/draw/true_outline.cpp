#include "pipeline/draw/true_outline.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace drape {

OutlineSnap snap_boundary_to_outlines(const MeshFrame& frame, const std::vector<PanelOutline>& outlines, Real max_m,
                                      std::vector<float>& positions, std::vector<float>& uvs) {
  OutlineSnap out;
  const Index n = static_cast<Index>(frame.positions_m.cols()), nt = static_cast<Index>(frame.triangles.cols());
  if (frame.uv_m.cols() != n || frame.groups.empty() || outlines.empty()) return out;
  if (positions.size() != static_cast<std::size_t>(3 * n) || uvs.size() != static_cast<std::size_t>(2 * n)) return out;
  // a seam's vertices stay where the simulation sewed them
  std::vector<char> on_seam(static_cast<std::size_t>(n), 0);
  for (const MeshFrame::Lines& l : frame.lines)
    for (const auto& poly : l.polylines)
      for (Index v : poly)
        if (v >= 0 && v < n) on_seam[static_cast<std::size_t>(v)] = 1;
  const Matrix3X& x = frame.positions_m;
  const auto& uv = frame.uv_m;
  for (std::size_t g = 0; g < frame.groups.size(); ++g) {
    const auto it = std::find_if(outlines.begin(), outlines.end(), [&](const PanelOutline& o) { return o.panel == frame.groups[g].first; });
    if (it == outlines.end() || it->points.size() < 3) continue;
    const Index t0 = std::clamp<Index>(frame.groups[g].second, 0, nt);
    const Index t1 = g + 1 < frame.groups.size() ? std::clamp<Index>(frame.groups[g + 1].second, t0, nt) : nt;
    // boundary edges: on one triangle of the group
    std::map<std::pair<Index, Index>, int> edge_count;
    for (Index t = t0; t < t1; ++t)
      for (int k = 0; k < 3; ++k) {
        const Index a = frame.triangles(k, t), b = frame.triangles((k + 1) % 3, t);
        ++edge_count[{std::min(a, b), std::max(a, b)}];
      }
    std::vector<Index> boundary;
    for (const auto& [e, c] : edge_count)
      if (c == 1) {
        boundary.push_back(e.first);
        boundary.push_back(e.second);
      }
    std::sort(boundary.begin(), boundary.end());
    boundary.erase(std::unique(boundary.begin(), boundary.end()), boundary.end());
    if (boundary.empty()) continue;
    // each boundary vertex's map from uv to position: its triangles' maps, weighted by their uv areas
    std::map<Index, std::pair<Eigen::Matrix<Real, 3, 2>, Real>> jacobian;
    for (Index v : boundary) jacobian[v] = {Eigen::Matrix<Real, 3, 2>::Zero(), 0};
    for (Index t = t0; t < t1; ++t) {
      const Index a = frame.triangles(0, t), b = frame.triangles(1, t), c = frame.triangles(2, t);
      Eigen::Matrix<Real, 2, 2> du;
      du << uv.col(b) - uv.col(a), uv.col(c) - uv.col(a);
      const Real area = std::abs(du.determinant()) / 2;
      if (!(area > 1e-14)) continue;
      Eigen::Matrix<Real, 3, 2> dx;
      dx << x.col(b) - x.col(a), x.col(c) - x.col(a);
      const Eigen::Matrix<Real, 3, 2> j = dx * du.inverse();
      for (Index v : {a, b, c}) {
        const auto at = jacobian.find(v);
        if (at == jacobian.end()) continue;
        at->second.first += area * j;
        at->second.second += area;
      }
    }
    for (Index v : boundary) {
      if (on_seam[static_cast<std::size_t>(v)]) continue;
      const auto& [jsum, wsum] = jacobian[v];
      if (!(wsum > 0)) continue;
      const Vec2 u = uv.col(v);
      const Vec2 target = closest_on_polygon(it->points, u).at;
      const Vec2 d = target - u;
      const Real dist = d.norm();
      if (!(dist > 1e-6) || dist > max_m) continue;
      const Vec3 moved = x.col(v) + (jsum / wsum) * d;
      for (int k = 0; k < 3; ++k) positions[static_cast<std::size_t>(3 * v + k)] = float(moved[k]);
      for (int k = 0; k < 2; ++k) uvs[static_cast<std::size_t>(2 * v + k)] = float(target[k]);
      ++out.moved;
      out.largest_m = std::max(out.largest_m, dist);
    }
  }
  return out;
}

}  // namespace drape
