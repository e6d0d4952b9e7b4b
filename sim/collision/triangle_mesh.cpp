#include "sim/collision/triangle_mesh.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <queue>
#include <tuple>
#include <unordered_map>
#include <vector>

namespace drape {

std::string MeshRepair::summary() const {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "%d near-duplicate vertices merged, %d degenerate faces dropped, %d open edges, %d non-manifold "
                "edges, %d faces flipped%s%s",
                int(merged_vertices), int(dropped_degenerate), int(open_edges), int(nonmanifold_edges),
                int(flipped_faces), closed ? ", closed" : ", open", turned_outward ? ", turned outward" : "");
  return buf;
}

Vec3 face_normal(const TriangleMesh& m, Index f) {
  const Vec3 a = m.vertices_m.col(m.faces(0, f)), b = m.vertices_m.col(m.faces(1, f)),
             c = m.vertices_m.col(m.faces(2, f));
  const Vec3 n = (b - a).cross(c - a);
  const Real l = n.norm();
  return l > 0 ? Vec3(n / l) : Vec3::Zero();
}

void vertex_normals_into(const Matrix3X& x, const Faces& faces, Matrix3X& normals, std::vector<Real>* areas) {
  normals.setZero(3, x.cols());
  if (areas) areas->assign(static_cast<std::size_t>(x.cols()), 0);
  // the cross product of two edges is twice the area times the face normal
  for (Index t = 0; t < faces.cols(); ++t) {
    const Index a = faces(0, t), b = faces(1, t), c = faces(2, t);
    const Vec3 area_n = (x.col(b) - x.col(a)).cross(x.col(c) - x.col(a));
    for (const Index v : {a, b, c}) {
      normals.col(v) += area_n;
      if (areas) (*areas)[static_cast<std::size_t>(v)] += area_n.norm() / 6;
    }
  }
  for (Index p = 0; p < normals.cols(); ++p) {
    const Real len = normals.col(p).norm();
    if (len > 0) normals.col(p) /= len;
  }
}

std::vector<SharedEdge> shared_edges(const Faces& faces) {
  struct Side {
    Index lo, hi, face, corner;  // the edge's vertices sorted, the face, where it runs it
  };
  std::vector<Side> sides;
  sides.reserve(static_cast<std::size_t>(3 * faces.cols()));
  for (Index f = 0; f < faces.cols(); ++f)
    for (Index k = 0; k < 3; ++k) {
      const Index a = faces(k, f), b = faces((k + 1) % 3, f);
      sides.push_back({std::min(a, b), std::max(a, b), f, k});
    }
  std::sort(sides.begin(), sides.end(), [](const Side& x, const Side& y) {
    return std::tie(x.lo, x.hi, x.face, x.corner) < std::tie(y.lo, y.hi, y.face, y.corner);
  });
  std::vector<std::pair<Index, SharedEdge>> edges;  // (face0's corner, edge)
  for (std::size_t i = 0; i < sides.size();) {
    std::size_t j = i;
    while (j < sides.size() && sides[j].lo == sides[i].lo && sides[j].hi == sides[i].hi) ++j;
    if (j - i == 2) {
      const Side& s = sides[i];
      edges.push_back({s.corner, {faces(s.corner, s.face), faces((s.corner + 1) % 3, s.face), s.face, sides[i + 1].face}});
    }
    i = j;
  }
  std::sort(edges.begin(), edges.end(), [](const auto& x, const auto& y) {
    return std::tie(x.second.face0, x.first) < std::tie(y.second.face0, y.first);
  });
  std::vector<SharedEdge> out;
  out.reserve(edges.size());
  for (const auto& e : edges) out.push_back(e.second);
  return out;
}

Real mean_edge_m(const TriangleMesh& mesh) {
  Real edges = 0;
  for (Index f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      edges += (mesh.vertices_m.col(mesh.faces(k, f)) - mesh.vertices_m.col(mesh.faces((k + 1) % 3, f))).norm();
  return edges / std::max<Real>(1, 3 * Real(mesh.num_faces()));
}

namespace {

// each vertex's representative: the first earlier vertex within merge_m (a hash on a grid of
// cell merge_m, the 27 cells around searched), or itself
std::vector<Index> merge_vertices(const TriangleMesh& m, Real merge_m, MeshRepair& rep) {
  const Index nv = static_cast<Index>(m.vertices_m.cols());
  std::vector<Index> remap(static_cast<std::size_t>(nv));
  std::iota(remap.begin(), remap.end(), 0);
  if (!(merge_m > 0)) return remap;
  std::unordered_map<long long, std::vector<Index>> cells;
  auto key = [](long long x, long long y, long long z) { return (x * 73856093LL) ^ (y * 19349663LL) ^ (z * 83492791LL); };
  for (Index i = 0; i < nv; ++i) {
    const Vec3 p = m.vertices_m.col(i);
    const long long cx = std::llround(std::floor(p.x() / merge_m)), cy = std::llround(std::floor(p.y() / merge_m)),
                    cz = std::llround(std::floor(p.z() / merge_m));
    Index found = -1;
    for (long long dx = -1; dx <= 1 && found < 0; ++dx)
      for (long long dy = -1; dy <= 1 && found < 0; ++dy)
        for (long long dz = -1; dz <= 1 && found < 0; ++dz) {
          const auto it = cells.find(key(cx + dx, cy + dy, cz + dz));
          if (it == cells.end()) continue;
          for (Index j : it->second)
            if ((m.vertices_m.col(j) - p).norm() <= merge_m) {
              found = j;
              break;
            }
        }
    if (found >= 0) {
      remap[static_cast<std::size_t>(i)] = found;
      ++(m.vertices_m.col(found) == p ? rep.shared_vertices : rep.merged_vertices);
    } else {
      cells[key(cx, cy, cz)].push_back(i);
    }
  }
  return remap;
}

// the faces on the merged vertices, less those that are degenerate (two corners one vertex,
// or an area under merge_m^2, or not finite)
void drop_degenerate_faces(TriangleMesh& m, const std::vector<Index>& remap, Real merge_m, MeshRepair& rep) {
  std::vector<Eigen::Matrix<Index, 3, 1>> kept;
  kept.reserve(static_cast<std::size_t>(m.faces.cols()));
  for (Index f = 0; f < m.faces.cols(); ++f) {
    Eigen::Matrix<Index, 3, 1> t;
    for (int k = 0; k < 3; ++k) t[k] = remap[static_cast<std::size_t>(m.faces(k, f))];
    const Vec3 a = m.vertices_m.col(t[0]), b = m.vertices_m.col(t[1]), c = m.vertices_m.col(t[2]);
    const Real area2 = (b - a).cross(c - a).norm();
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || !(area2 > 2 * merge_m * merge_m) || !std::isfinite(area2)) {
      ++rep.dropped_degenerate;
      continue;
    }
    kept.push_back(t);
  }
  m.faces.resize(3, static_cast<Index>(kept.size()));
  for (std::size_t f = 0; f < kept.size(); ++f) m.faces.col(static_cast<Index>(f)) = kept[f];
}

using EdgeFaces = std::map<std::pair<Index, Index>, std::vector<Index>>;

// consistent winding: neighbours across a manifold edge traverse it in opposite directions
// (a breadth-first walk over each connected patch from its first face); each face's patch
std::vector<int> orient_patches(TriangleMesh& m, EdgeFaces& edge_faces, int& patches, MeshRepair& rep) {
  const Index nf = m.num_faces();
  auto has_directed = [&](Index f, Index a, Index b) {
    for (int k = 0; k < 3; ++k)
      if (m.faces(k, f) == a && m.faces((k + 1) % 3, f) == b) return true;
    return false;
  };
  std::vector<int> patch(static_cast<std::size_t>(nf), -1);
  patches = 0;
  for (Index seed = 0; seed < nf; ++seed) {
    if (patch[static_cast<std::size_t>(seed)] >= 0) continue;
    std::queue<Index> todo;
    todo.push(seed);
    patch[static_cast<std::size_t>(seed)] = patches;
    while (!todo.empty()) {
      const Index f = todo.front();
      todo.pop();
      for (int k = 0; k < 3; ++k) {
        const Index a = m.faces(k, f), b = m.faces((k + 1) % 3, f);
        const auto& fs = edge_faces[{std::min(a, b), std::max(a, b)}];
        if (fs.size() != 2) continue;
        const Index g = fs[0] == f ? fs[1] : fs[0];
        if (patch[static_cast<std::size_t>(g)] >= 0) continue;
        // g must run the edge b -> a; if it runs a -> b, flip it
        if (has_directed(g, a, b)) {
          std::swap(m.faces(1, g), m.faces(2, g));
          ++rep.flipped_faces;
        }
        patch[static_cast<std::size_t>(g)] = patches;
        todo.push(g);
      }
    }
    ++patches;
  }
  return patch;
}

}  // namespace

MeshRepair repair_mesh(TriangleMesh& m, Real merge_m) {
  MeshRepair rep;
  drop_degenerate_faces(m, merge_vertices(m, merge_m, rep), merge_m, rep);
  const Index nf = m.num_faces();
  // edges -> faces
  EdgeFaces edge_faces;
  for (Index f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const Index a = m.faces(k, f), b = m.faces((k + 1) % 3, f);
      edge_faces[{std::min(a, b), std::max(a, b)}].push_back(f);
    }
  for (const auto& [e, fs] : edge_faces) {
    if (fs.size() == 1) ++rep.open_edges;
    if (fs.size() > 2) ++rep.nonmanifold_edges;
  }
  rep.closed = rep.open_edges == 0 && rep.nonmanifold_edges == 0 && nf > 0;
  int patches = 0;
  const std::vector<int> patch = orient_patches(m, edge_faces, patches, rep);
  // outward: a closed patch with negative signed volume is turned
  if (rep.closed) {
    std::vector<Real> volume(static_cast<std::size_t>(patches), 0);
    for (Index f = 0; f < nf; ++f) {
      const Vec3 a = m.vertices_m.col(m.faces(0, f)), b = m.vertices_m.col(m.faces(1, f)),
                 c = m.vertices_m.col(m.faces(2, f));
      volume[static_cast<std::size_t>(patch[static_cast<std::size_t>(f)])] += a.dot(b.cross(c)) / 6;
    }
    for (Index f = 0; f < nf; ++f)
      if (volume[static_cast<std::size_t>(patch[static_cast<std::size_t>(f)])] < 0) {
        std::swap(m.faces(1, f), m.faces(2, f));
        rep.turned_outward = true;
      }
  }
  return rep;
}

}  // namespace drape
