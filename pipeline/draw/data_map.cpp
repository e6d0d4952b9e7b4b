#include "pipeline/draw/data_map.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>

#include "pipeline/draw/draw_scene.h"
#include "pipeline/scene/bodies.h"
#include "render/image/annotate.h"
#include "sim/collision/geometry.h"
#include "sim/collision/mesh_grid.h"
#include "sim/collision/moving_body.h"
#include "sim/core/det_math.h"

namespace drape {

namespace {

// the grain angle (weft to the pattern's x, rad) of each triangle: its panel's, or the sheet's
std::vector<Real> triangle_grain(const SceneDesc& scene, const MeshFrame& frame) {
  const Index t = frame.triangles.cols();
  std::vector<Real> out(static_cast<size_t>(t), scene.sheet.grain_angle_deg * M_PI / 180);
  if (!scene.garment) return out;
  for (size_t g = 0; g < frame.groups.size(); ++g) {
    Real grain = 0;
    for (const PanelDesc& p : scene.garment->panels)
      if (p.outline.panel == frame.groups[g].first) grain = p.grain_deg * M_PI / 180;
    const Index end = g + 1 < frame.groups.size() ? frame.groups[g + 1].second : t;
    for (Index f = frame.groups[g].second; f < end; ++f) out[static_cast<size_t>(f)] = grain;
  }
  return out;
}

std::vector<double> stretch_values(const SceneDesc& scene, const MeshFrame& frame, MapKind kind) {
  const Index n = frame.positions_m.cols();
  if (frame.uv_m.cols() != n) throw std::invalid_argument("stretch map: the frame has no rest layout (texture coordinates)");
  const std::vector<Real> grain = triangle_grain(scene, frame);
  std::vector<double> sum(static_cast<size_t>(n), 0), weight(static_cast<size_t>(n), 0);
  for (Index f = 0; f < frame.triangles.cols(); ++f) {
    const Index i = frame.triangles(0, f), j = frame.triangles(1, f), k = frame.triangles(2, f);
    Eigen::Matrix<Real, 2, 2> dm;
    dm.col(0) = frame.uv_m.col(j) - frame.uv_m.col(i);
    dm.col(1) = frame.uv_m.col(k) - frame.uv_m.col(i);
    const Real rest_area = 0.5 * std::abs(dm.determinant());
    if (!(rest_area > 0)) continue;
    Eigen::Matrix<Real, 3, 2> ds;
    ds.col(0) = frame.positions_m.col(j) - frame.positions_m.col(i);
    ds.col(1) = frame.positions_m.col(k) - frame.positions_m.col(i);
    const Eigen::Matrix<Real, 3, 2> F = ds * dm.inverse();
    Real s = 0;
    if (kind == MapKind::stretch) {
      // the largest singular value: sqrt of the larger eigenvalue of F^T F
      const Eigen::Matrix<Real, 2, 2> c = F.transpose() * F;
      const Real tr = c.trace(), det = c.determinant();
      s = std::sqrt(0.5 * tr + std::sqrt(std::max<Real>(0, 0.25 * tr * tr - det))) - 1;
    } else {
      Real sn, cs;
      det::sincos(grain[static_cast<size_t>(f)], sn, cs);
      const Vec2 d = kind == MapKind::stretch_weft ? Vec2(cs, sn) : Vec2(-sn, cs);
      s = (F * d).norm() - 1;
    }
    for (const Index v : {i, j, k}) {
      sum[static_cast<size_t>(v)] += rest_area * 100 * s;
      weight[static_cast<size_t>(v)] += rest_area;
    }
  }
  for (size_t v = 0; v < sum.size(); ++v) sum[v] = weight[v] > 0 ? sum[v] / weight[v] : 0;
  return sum;
}

// nearest distance from each vertex to one triangle mesh (vertices 3 x V), capped
void mesh_distances(const Matrix3X& verts, const Faces& faces, const Matrix3X& x, double cap_m,
                    std::vector<double>& best) {
  TriangleMesh mesh;
  mesh.vertices_m = verts;
  mesh.faces = faces;
  const Real margin = std::isfinite(cap_m) && cap_m < 10 ? cap_m : 0.05;
  const MeshGrid grid(mesh, MeshGrid::automatic_cells(mesh), margin);
  for (Index p = 0; p < x.cols(); ++p) {
    const Vec3 xp = x.col(p);
    double d = best[static_cast<size_t>(p)];
    // candidates within the margin through the grid; beyond it every face, but only when
    // the cap lies further out (otherwise such vertices are capped anyway)
    auto visit = [&](Index f) {
      const Vec3 q = closest_point_on_triangle(xp, mesh.vertices_m.col(faces(0, f)), mesh.vertices_m.col(faces(1, f)),
                                               mesh.vertices_m.col(faces(2, f)));
      d = std::min(d, (q - xp).norm());
    };
    grid.for_each_near(xp - Vec3::Constant(margin), xp + Vec3::Constant(margin), visit);
    if (d > margin && cap_m > margin)
      for (Index f = 0; f < faces.cols(); ++f) visit(f);
    best[static_cast<size_t>(p)] = d;
  }
}

std::vector<double> distance_values(const SceneDesc& scene, const MeshFrame& frame, double t_s, double cap_mm) {
  const Index n = frame.positions_m.cols();
  std::vector<double> best(static_cast<size_t>(n), std::numeric_limits<double>::infinity());
  bool only_planes = true;
  for (const ColliderDesc& c : scene.colliders) only_planes &= c.type == ColliderType::plane;
  if (scene.colliders.empty()) throw std::invalid_argument("distance map: the scene has no body or collider");
  const double cap_m = cap_mm / 1000;
  for (const ColliderDesc& c : scene.colliders) {
    if (c.type == ColliderType::sphere) {
      for (Index p = 0; p < n; ++p)
        best[static_cast<size_t>(p)] = std::min(best[static_cast<size_t>(p)],
                                                std::abs((Vec3(frame.positions_m.col(p)) - c.center_m).norm() - c.radius_m));
    } else if (c.type == ColliderType::plane) {
      if (!only_planes) continue;
      for (Index p = 0; p < n; ++p)
        best[static_cast<size_t>(p)] = std::min(
            best[static_cast<size_t>(p)], std::abs((Vec3(frame.positions_m.col(p)) - c.point_m).dot(c.normal.normalized())));
    } else {
      const TriangleMesh body = collider_mesh(c);
      Matrix3X verts = body.vertices_m;
      if (!c.sequence.empty()) {
        body_vertices_at(collider_mesh_sequence(c, body), t_s, verts);
      } else if (!c.keyframes.empty()) {
        const auto pose = body_pose(c.keyframes, t_s);
        for (Index v = 0; v < verts.cols(); ++v) verts.col(v) = pose * Vec3(verts.col(v));
      }
      mesh_distances(verts, body.faces, frame.positions_m, cap_m, best);
    }
  }
  for (double& d : best) d = std::min(d * 1000, cap_mm);
  return best;
}

}  // namespace

MapKind map_kind(const std::string& name) {
  const std::vector<std::string> names = map_kind_names();
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<MapKind>(i);
  throw std::invalid_argument("--map: expected stretch, stretch_weft, stretch_warp or distance, got '" + name + "'");
}

std::string map_title(MapKind kind) {
  switch (kind) {
    case MapKind::stretch: return "STRETCH %";
    case MapKind::stretch_weft: return "WEFT STRETCH %";
    case MapKind::stretch_warp: return "WARP STRETCH %";
    default: return "DISTANCE MM";
  }
}

double default_map_max(MapKind kind) { return kind == MapKind::distance ? 50 : 5; }

std::vector<double> map_values(const SceneDesc& scene, const MeshFrame& frame, MapKind kind, double t_s, double cap_mm) {
  if (kind == MapKind::distance) return distance_values(scene, frame, t_s, cap_mm);
  return stretch_values(scene, frame, kind);
}

std::vector<float> map_colors_linear(const std::vector<double>& values, double lo, double hi) {
  std::vector<float> out;
  out.reserve(values.size() * 3);
  for (const double v : values) {
    const render::Vec3f c = render::map_color_srgb(hi > lo ? float((v - lo) / (hi - lo)) : 0.0f);
    for (int k = 0; k < 3; ++k) out.push_back(srgb_to_linear(c[k]));
  }
  return out;
}

}  // namespace drape
