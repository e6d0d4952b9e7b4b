#include "sim/core/welds.h"

#include <algorithm>

#include "sim/core/check.h"

namespace drape {

void Welds::resize(Index n) {
  parent_.resize(static_cast<std::size_t>(n));
  for (Index p = 0; p < n; ++p) parent_[static_cast<std::size_t>(p)] = p;
  start_.clear();
  members_.clear();
  changed_ = false;
  ++version_;
}

Index Welds::find(Index p) {
  Index r = p;
  while (parent_[static_cast<std::size_t>(r)] != r) r = parent_[static_cast<std::size_t>(r)];
  while (parent_[static_cast<std::size_t>(p)] != r) {  // path compression
    const Index next = parent_[static_cast<std::size_t>(p)];
    parent_[static_cast<std::size_t>(p)] = r;
    p = next;
  }
  return r;
}

Index Welds::root(Index p) const {
  while (parent_[static_cast<std::size_t>(p)] != p) p = parent_[static_cast<std::size_t>(p)];
  return p;
}

bool Welds::join(Index p, Index q) {
  DRAPE_CHECK(p >= 0 && q >= 0 && p < size() && q < size());
  const Index a = find(p), b = find(q);
  if (a == b) return false;
  // the lower index is the representative
  parent_[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  changed_ = true;
  return true;
}

void Welds::finish() {
  if (!changed_) return;
  changed_ = false;
  ++version_;
  const Index n = size();
  for (Index p = 0; p < n; ++p) find(p);  // flat: root() is one lookup
  std::vector<Index> count(static_cast<std::size_t>(n), 0);
  for (Index p = 0; p < n; ++p) ++count[static_cast<std::size_t>(find(p))];
  std::vector<Index> group(static_cast<std::size_t>(n), -1);
  start_.assign(1, 0);
  for (Index p = 0; p < n; ++p)
    if (count[static_cast<std::size_t>(p)] > 1) {
      group[static_cast<std::size_t>(p)] = static_cast<Index>(start_.size()) - 1;
      start_.push_back(start_.back() + count[static_cast<std::size_t>(p)]);
    }
  members_.assign(static_cast<std::size_t>(start_.back()), -1);
  std::vector<Index> fill(start_.begin(), start_.end() - 1);
  for (Index p = 0; p < n; ++p) {  // ascending p: each group's members ascending
    const Index g = group[static_cast<std::size_t>(find(p))];
    if (g >= 0) members_[static_cast<std::size_t>(fill[static_cast<std::size_t>(g)]++)] = p;
  }
  if (start_.size() == 1) start_.clear();
}

void Welds::snap(const VectorX& mass, Matrix3X& x, Matrix3X& v) const {
  for (Index g = 0; g < groups(); ++g) {
    // members that agree already keep their bits (the mean of equal values can round off)
    const Index p0 = members_[static_cast<std::size_t>(first(g))];
    bool agree = true;
    for (Index k = first(g) + 1; k < first(g + 1) && agree; ++k) {
      const Index p = members_[static_cast<std::size_t>(k)];
      agree = x.col(p) == x.col(p0) && v.col(p) == v.col(p0);
    }
    if (agree) continue;
    Real m = 0;
    Vec3 mx = Vec3::Zero(), mv = Vec3::Zero();
    for (Index k = first(g); k < first(g + 1); ++k) {
      const Index p = members_[static_cast<std::size_t>(k)];
      m += mass[p];
      mx += mass[p] * x.col(p);
      mv += mass[p] * v.col(p);
    }
    const Vec3 xg = mx / m, vg = mv / m;
    for (Index k = first(g); k < first(g + 1); ++k) {
      x.col(members_[static_cast<std::size_t>(k)]) = xg;
      v.col(members_[static_cast<std::size_t>(k)]) = vg;
    }
  }
}

void Welds::share(const VectorX& mass, const Matrix3X& force, Matrix3X& accel) const {
  for (Index g = 0; g < groups(); ++g) {
    Real m = 0;
    Vec3 f = Vec3::Zero();
    for (Index k = first(g); k < first(g + 1); ++k) {
      const Index p = members_[static_cast<std::size_t>(k)];
      m += mass[p];
      f += force.col(p);
    }
    const Vec3 a = f / m;
    for (Index k = first(g); k < first(g + 1); ++k) accel.col(members_[static_cast<std::size_t>(k)]) = a;
  }
}

}  // namespace drape
