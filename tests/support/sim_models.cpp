#include "tests/support/sim_models.h"

namespace drape::test {

ClothModel free_particles(Index n, Real m) {
  ClothModel model;
  model.num_particles = n;
  model.mass_kg = VectorX::Constant(n, m);
  model.inv_mass_per_kg = VectorX::Constant(n, 1 / m);
  model.area_m2 = VectorX::Constant(n, 1);
  model.pinned.assign(static_cast<size_t>(n), 0);
  model.rest_position_m = Matrix3X::Zero(3, n);
  return model;
}

ClothModel spring_pair(Real m, Real k, Real c, Real rest) {
  ClothModel model = free_particles(2, m);
  model.pinned[0] = 1;
  model.inv_mass_per_kg[0] = 0;
  model.rest_position_m(0, 1) = rest;
  model.links.push_back(LinkSet{"stretch", {0}, {1}, {rest}, {k}, {c}, {0}});
  return model;
}

}  // namespace drape::test
