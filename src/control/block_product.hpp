// The product with the arms' block-diagonal matrices (A⁻¹ of the two arms), shared by the
// constrained law and the distance rows; not part of the API.
#pragma once

#include "reldyn/core/types.hpp"

namespace reldyn {

// out = blkdiag(M_A, M_B) v for M's diagonal blocks (A's nA x nA first); at 7 + 7 of fixed size
// (Eigen's run-time sized products cost more in their set-up than in the sums).
inline void block_product(const MatrixX& m, int nA, const VectorX& v, VectorX& out) {
  const Eigen::Index nB = m.rows() - nA;
  if (nA == 7 && nB == 7) {
    const Eigen::Block<const MatrixX, 7, 7> m_A(m, 0, 0), m_B(m, 7, 7);
    out.head<7>().noalias() = m_A * v.head<7>();
    out.tail<7>().noalias() = m_B * v.tail<7>();
    return;
  }
  out.head(nA).noalias() = m.topLeftCorner(nA, nA) * v.head(nA);
  out.tail(nB).noalias() = m.bottomRightCorner(nB, nB) * v.tail(nB);
}

}  // namespace reldyn
