#include "sim/linalg/system_matrix.h"

namespace drape {

namespace {
// the 9 slots of blocks (p, q) for p, q in (a, b, c), appended in that order
void append_triple_slots(const BlockCsr& matrix, Index a, Index b, Index c, std::vector<Index>& slots) {
  const Index p[3] = {a, b, c};
  for (Index r = 0; r < 3; ++r)
    for (Index q = 0; q < 3; ++q) slots.push_back(matrix.find(p[r], p[q]));
}
}  // namespace

SystemMatrix SystemMatrix::for_model(const ClothModel& model, bool hinges) {
  std::vector<std::pair<Index, Index>> pairs;
  for (const LinkSet& s : model.links)
    for (Index k = 0; k < s.size(); ++k) pairs.emplace_back(s.i[k], s.j[k]);
  const HingeSet& h = model.hinges;
  for (Index k = 0; k < (hinges ? h.size() : 0); ++k) {
    pairs.emplace_back(h.a[k], h.m[k]);
    pairs.emplace_back(h.m[k], h.b[k]);
    pairs.emplace_back(h.a[k], h.b[k]);
  }
  const MembraneSet& tri = model.membranes;
  for (Index k = 0; k < tri.size(); ++k) {
    pairs.emplace_back(tri.a[k], tri.b[k]);
    pairs.emplace_back(tri.b[k], tri.c[k]);
    pairs.emplace_back(tri.a[k], tri.c[k]);
  }
  pairs.insert(pairs.end(), model.coupled.begin(), model.coupled.end());
  SystemMatrix out;
  out.hinges_in_matrix = hinges;
  out.matrix = BlockCsr(model.num_particles, pairs);
  for (const LinkSet& s : model.links) {
    std::vector<Index> slots;
    slots.reserve(4 * static_cast<std::size_t>(s.size()));
    for (Index k = 0; k < s.size(); ++k) {
      const Index i = s.i[k], j = s.j[k];
      slots.insert(slots.end(), {out.matrix.find(i, i), out.matrix.find(i, j), out.matrix.find(j, i), out.matrix.find(j, j)});
    }
    out.link_gather.push_back(Gather::build(slots, out.matrix.nonzero_blocks()));
    if (out.link_block.size() < static_cast<std::size_t>(s.size()))
      out.link_block.assign(static_cast<std::size_t>(s.size()), Mat3::Zero());
    out.link_slots.push_back(std::move(slots));
  }
  out.membrane_slots.reserve(9 * static_cast<std::size_t>(tri.size()));
  for (Index k = 0; k < tri.size(); ++k) append_triple_slots(out.matrix, tri.a[k], tri.b[k], tri.c[k], out.membrane_slots);
  if (!hinges) return out;
  out.hinge_slots.reserve(9 * static_cast<std::size_t>(h.size()));
  for (Index k = 0; k < h.size(); ++k) append_triple_slots(out.matrix, h.a[k], h.m[k], h.b[k], out.hinge_slots);
  out.hinge_gather = Gather::build(out.hinge_slots, out.matrix.nonzero_blocks());
  out.hinge_product.assign(3 * static_cast<std::size_t>(h.size()), Mat3::Zero());
  return out;
}

}  // namespace drape
