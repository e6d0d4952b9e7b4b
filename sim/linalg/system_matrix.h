// SystemMatrix: the block matrix of an implicit step, laid out once for a model, with
// the slots each link and hinge writes precomputed so a refill needs no search.
#pragma once

#include <vector>

#include "sim/core/cloth_model.h"
#include "sim/core/gather.h"
#include "sim/linalg/block_csr.h"

namespace drape {

/// The pattern holds the diagonal, every link (i, j), every hinge's three pairs
/// (a, m), (m, b), (a, b), every membrane triangle's three edges, and the model's other
/// coupled pairs.
struct SystemMatrix {
  /// the step's matrix A (M - beta df/dv - alpha df/dx for implicit Euler)
  BlockCsr matrix;
  /// Per model.links entry, 4 slots per link k: (i,i), (i,j), (j,i), (j,j).
  std::vector<std::vector<Index>> link_slots;
  /// 9 slots per hinge: block (p, q) for p, q in (a, m, b), at 9k + 3p + q.
  std::vector<Index> hinge_slots;
  /// 9 slots per membrane triangle: block (p, q) for p, q in (a, b, c), at 9k + 3p + q.
  std::vector<Index> membrane_slots;
  /// Per link family, its contributions 4k + q (q as in link_slots) grouped by slot, and
  /// scratch for each link's block, shared by the families (assembled one after another):
  /// the threaded assembly (sim/core/gather.h).
  std::vector<Gather> link_gather;
  std::vector<Mat3> link_block;
  /// The hinges' contributions 9k + 3p + q grouped by slot, and scratch for each hinge's
  /// three projector products (hinge_products: qaa, qab, qbb).
  Gather hinge_gather;
  std::vector<Mat3> hinge_product;

  /// hinges = false: no hinge blocks (the bend neighbours' pattern and slots left out;
  /// BendForce adds nothing), for an explicit bending.
  static SystemMatrix for_model(const ClothModel& model, bool hinges = true);
  bool hinges_in_matrix = true;

  /// Adds the block pattern of a two-particle interaction: +b at (i,i) and (j,j), -b at
  /// (i,j) and (j,i), with slots as in link_slots.
  void add_pair(const Index* slots, const Mat3& b) {
    matrix.block(slots[0]) += b;
    matrix.block(slots[1]) -= b;
    matrix.block(slots[2]) -= b;
    matrix.block(slots[3]) += b;
  }
};

}  // namespace drape
