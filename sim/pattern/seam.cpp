#include "sim/pattern/seam.h"

#include <algorithm>
#include <cmath>

namespace drape {

SeamSideNodes seam_side(const std::string& seam, const PanelRange& panel, const PanelGrid& grid, const SeamSide& side) {
  const GridEdge* e = nullptr;
  for (const GridEdge& g : grid.edges)
    if (g.name == side.edge) e = &g;
  auto fail = [&](const std::string& what) {
    throw PatternError("seam '" + seam + "': panel '" + side.panel + "', edge '" + side.edge + "': " + what);
  };
  if (e == nullptr) fail("the panel has no edge of this name");
  const Real to = side.to_m < 0 ? e->length_m : side.to_m;
  const Real tol = 1e-9 * std::max<Real>(1, e->length_m);
  if (side.from_m < 0 || to > e->length_m + tol || !(to > side.from_m))
    fail("the range " + std::to_string(side.from_m) + " to " + std::to_string(to) + " m is not within the edge's 0 to " +
         std::to_string(e->length_m) + " m");
  SeamSideNodes out;
  out.length_m = to - side.from_m;
  for (std::size_t k = 0; k < e->nodes.size(); ++k) {
    if (e->s[k] < side.from_m - tol || e->s[k] > to + tol) continue;
    const Index lattice = e->nodes[k];
    out.particles.push_back(panel.node[static_cast<std::size_t>(lattice)]);
    out.f.push_back(std::clamp((e->s[k] - side.from_m) / out.length_m, Real(0), Real(1)));
    // the edge's direction here (from its neighbours along it) and the inward normal:
    // the interior is on the left of a counter-clockwise outline
    const std::size_t prev = k > 0 ? k - 1 : k, next = k + 1 < e->nodes.size() ? k + 1 : k;
    const Vec2 t = grid.uv_m.col(e->nodes[next]) - grid.uv_m.col(e->nodes[prev]);
    const Vec2 inward(-t.y(), t.x());
    const Index i = lattice % grid.count_u, j = lattice / grid.count_u;
    Index best = -1;
    Real best_dot = 0;
    for (const auto& [di, dj] : {std::pair<Index, Index>{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
      const Index q = panel.at(i + di, j + dj);
      if (q < 0) continue;
      const Real d = (grid.uv_m.col(grid.lattice(i + di, j + dj)) - grid.uv_m.col(lattice)).normalized().dot(inward.normalized());
      if (d > best_dot + 1e-12) best_dot = d, best = q;
    }
    out.inward.push_back(best_dot > 0.5 ? best : -1);  // within 60 degrees of the normal
  }
  if (out.particles.size() < 2)
    fail("only " + std::to_string(out.particles.size()) + " grid node(s) in the seam's range; make the grid finer");
  if (side.reversed) {
    std::reverse(out.particles.begin(), out.particles.end());
    std::reverse(out.inward.begin(), out.inward.end());
    std::reverse(out.f.begin(), out.f.end());
    for (Real& f : out.f) f = 1 - f;
  }
  return out;
}

void pair_seam(Index seam_index, const SeamSideNodes& a_in, const SeamSideNodes& b_in, Real pull_N_per_m,
               Real stiffness_N_per_m, Real damping_N_s_per_m, Real bend_N_m, Real spacing_m, SeamPairs& out) {
  const bool swap = b_in.particles.size() < a_in.particles.size();
  const SeamSideNodes& a = swap ? b_in : a_in;
  const SeamSideNodes& b = swap ? a_in : b_in;
  const std::size_t n = a.particles.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Real f = a.f[k];
    // the bracketing nodes of the other side
    std::size_t j = 1;
    while (j + 1 < b.f.size() && b.f[j] < f) ++j;
    const Real span = b.f[j] - b.f[j - 1];
    const Real w = span > 0 ? std::clamp((f - b.f[j - 1]) / span, Real(0), Real(1)) : 0;
    // the length of seam this pair stands for: half way to each neighbour
    const Real lo = k == 0 ? f : (f - a.f[k - 1]) / 2, hi = k + 1 == n ? 1 - f : (a.f[k + 1] - f) / 2;
    const Real share = (lo + hi) * std::max(a.length_m, b.length_m);
    out.seam.push_back(seam_index);
    out.a.push_back(a.particles[k]);
    out.b0.push_back(b.particles[j - 1]);
    out.b1.push_back(b.particles[j]);
    out.w.push_back(w);
    out.pull_N.push_back(pull_N_per_m * share);
    out.stiffness_N_per_m.push_back(stiffness_N_per_m);
    out.damping_N_s_per_m.push_back(damping_N_s_per_m);
    const Index b_in = w < 0.5 ? b.inward[j - 1] : b.inward[j];
    const bool thread = a.inward[k] >= 0 && b_in >= 0 && bend_N_m > 0;
    out.a_inward.push_back(thread ? a.inward[k] : -1);
    out.b_inward.push_back(thread ? b_in : -1);
    out.bend_N_m.push_back(thread ? bend_N_m * share / spacing_m : 0);
  }
}

void check_single_layer(const std::vector<SeamSpec>& seams, const std::vector<std::vector<Real>>& lengths) {
  struct Use {
    std::string seam, panel, edge;
    Real from, to;
  };
  std::vector<Use> uses;
  for (std::size_t s = 0; s < seams.size(); ++s) {
    const SeamSide* sides[2] = {&seams[s].a, &seams[s].b};
    for (int k = 0; k < 2; ++k) {
      const SeamSide& side = *sides[k];
      const Real to = side.to_m < 0 ? lengths[s][size_t(k)] : side.to_m;
      for (const Use& u : uses)
        if (u.panel == side.panel && u.edge == side.edge && std::min(u.to, to) - std::max(u.from, side.from_m) > 1e-9)
          throw PatternError("seam '" + seams[s].name + "' and seam '" + u.seam + "' both use panel '" + side.panel +
                             "', edge '" + side.edge + "' (" + std::to_string(std::max(u.from, side.from_m)) + " to " +
                             std::to_string(std::min(u.to, to)) +
                             " m): seams of three or more layers are not supported yet");
      uses.push_back({seams[s].name, side.panel, side.edge, side.from_m, to});
    }
  }
}

}  // namespace drape
