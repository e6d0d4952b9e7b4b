#include "sim/collision/surface_contact.h"

#include "sim/collision/geometry.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace drape {

Real SurfaceContactForce::depth(const SurfacePair& p, const Matrix3X& x) const {
  const Vec3 at = p.weight[0] * x.col(p.particle[0]) + p.weight[1] * x.col(p.particle[1]) +
                  p.weight[2] * x.col(p.particle[2]);
  return std::max<Real>(0, pairs_->offset_m - p.normal.dot(at - p.vertex_m));
}

void SurfaceContactForce::add_force(const ClothModel&, const Matrix3X& x, const Matrix3X&, Matrix3X& f) const {
  const Real cap = kDepthCap * pairs_->offset_m;
  for (const SurfacePair& p : pairs_->pairs) {
    const Real d = std::min(depth(p, x), cap);
    if (d == 0) continue;
    for (int q = 0; q < 3; ++q)
      f.col(p.particle[static_cast<std::size_t>(q)]) += (k_ * p.area_m2 * d * p.weight[q]) * p.normal;
  }
}

Real SurfaceContactForce::potential_energy(const ClothModel&, const Matrix3X& x) const {
  const Real cap = kDepthCap * pairs_->offset_m;
  Real e = 0;
  for (const SurfacePair& p : pairs_->pairs) {
    const Real d = depth(p, x);
    // quadratic to the cap, then linear (the force constant past it)
    e += k_ * p.area_m2 * (d <= cap ? 0.5 * d * d : cap * (d - 0.5 * cap));
  }
  return e;
}

void SurfaceContactForce::add_jacobian(const ClothModel&, const Matrix3X& x, const Matrix3X&, Real alpha, Real,
                                       SystemMatrix& a) const {
  for (const SurfacePair& p : pairs_->pairs) {
    const Real d = depth(p, x);
    if (d == 0 || d > kDepthCap * pairs_->offset_m) continue;  // past the cap the force is constant
    const Mat3 nn = (alpha * k_ * p.area_m2) * p.normal * p.normal.transpose();
    std::array<Index, 6> off{};
    bool coupled = true;
    for (int q = 0, s = 0; q < 3; ++q)
      for (int r = 0; r < 3; ++r) {
        if (q == r) continue;
        off[static_cast<std::size_t>(s)] = a.matrix.find(p.particle[static_cast<std::size_t>(q)], p.particle[static_cast<std::size_t>(r)]);
        coupled &= off[static_cast<std::size_t>(s)] >= 0;
        ++s;
      }
    for (int q = 0, s = 0; q < 3; ++q)
      for (int r = 0; r < 3; ++r) {
        if (q == r) {
          a.matrix.block(a.matrix.diag(p.particle[static_cast<std::size_t>(q)])) += (p.weight[q] * p.weight[q]) * nn;
          continue;
        }
        if (coupled) a.matrix.block(off[static_cast<std::size_t>(s)]) += (p.weight[q] * p.weight[r]) * nn;
        ++s;
      }
  }
}

void archive_pairs(StateArchive& a, SurfacePairs& pairs) {
  constexpr std::size_t reals = 11;
  std::vector<Index> ids;
  std::vector<Real> values;
  if (!a.loading()) {
    for (const SurfacePair& p : pairs.pairs) {
      ids.insert(ids.end(), p.particle.begin(), p.particle.end());
      const Real v[reals] = {p.weight[0], p.weight[1], p.weight[2], p.normal[0], p.normal[1], p.normal[2],
                             p.vertex_m[0], p.vertex_m[1], p.vertex_m[2], p.area_m2, p.gap_m};
      values.insert(values.end(), v, v + reals);
    }
  }
  a.io("surface_pair_particles", ids);
  a.io("surface_pair_values", values);
  if (!a.loading()) return;
  if (ids.size() % 3 != 0 || values.size() != ids.size() / 3 * reals)
    throw std::runtime_error("the checkpoint's surface contact pairs do not fit together");
  pairs.pairs.clear();
  for (std::size_t k = 0; k < ids.size() / 3; ++k) {
    SurfacePair p;
    p.particle = {ids[3 * k], ids[3 * k + 1], ids[3 * k + 2]};
    const Real* v = &values[reals * k];
    p.weight = Vec3(v[0], v[1], v[2]);
    p.normal = Vec3(v[3], v[4], v[5]);
    p.vertex_m = Vec3(v[6], v[7], v[8]);
    p.area_m2 = v[9];
    p.gap_m = v[10];
    pairs.pairs.push_back(p);
  }
}

void VertexGrid::build(const Eigen::Ref<const Matrix3X>& vertices_m, Real cell_m, const std::vector<char>* keep) {
  const auto kept = [&](Index v) { return !keep || (*keep)[static_cast<std::size_t>(v)] != 0; };
  box_.setEmpty();
  for (Index v = 0; v < vertices_m.cols(); ++v)
    if (kept(v)) box_.extend(Vec3(vertices_m.col(v)));
  // none listed (a body without creases): a point box, one empty cell, instead of an
  // empty box's infinite sizes
  if (box_.isEmpty()) box_ = Eigen::AlignedBox<Real, 3>(Vec3::Zero(), Vec3::Zero());
  for (int a = 0; a < 3; ++a) {
    n_[static_cast<std::size_t>(a)] = std::clamp<Index>(static_cast<Index>(box_.sizes()[a] / cell_m) + 1, 1, 128);
    cell_[a] = box_.sizes()[a] > 0 ? box_.sizes()[a] / Real(n_[static_cast<std::size_t>(a)]) : 1;
  }
  const std::size_t cells = static_cast<std::size_t>(n_[0] * n_[1] * n_[2]);
  start_.assign(cells + 1, 0);  // same sizes as before: no allocation
  auto cell_index = [&](Index v) {
    const std::array<Index, 3> c = cell_of(vertices_m.col(v));
    return static_cast<std::size_t>(c[0] + n_[0] * (c[1] + n_[1] * c[2]));
  };
  for (Index v = 0; v < vertices_m.cols(); ++v)
    if (kept(v)) ++start_[cell_index(v) + 1];
  for (std::size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
  vertex_.resize(static_cast<std::size_t>(start_[cells]));
  fill_.assign(start_.begin(), start_.end() - 1);
  for (Index v = 0; v < vertices_m.cols(); ++v)
    if (kept(v)) vertex_[static_cast<std::size_t>(fill_[cell_index(v)]++)] = v;
}

std::array<Index, 3> VertexGrid::cell_of(const Vec3& p) const { return grid_cell(p, box_.min(), cell_, n_); }

}  // namespace drape
