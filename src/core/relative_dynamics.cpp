#include "reldyn/core/relative_dynamics.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <string>

#include "reldyn/core/error.hpp"
#include "core/fixed_size.hpp"
#include "core/kernel_clones.hpp"
#include "core/two_lanes.hpp"

namespace reldyn {

namespace {

// Rotates both 3-row halves of a 6-row block: [R 0; 0 R] X.
template <typename In, typename Out>
void rotate_halves(const Matrix3& R, const Eigen::MatrixBase<In>& in, Eigen::MatrixBase<Out> const& out_) {
  auto& out = const_cast<Eigen::MatrixBase<Out>&>(out_);
  out.template topRows<3>().noalias() = R * in.template topRows<3>();
  out.template bottomRows<3>().noalias() = R * in.template bottomRows<3>();
}

// Q_A x (eq. 2) for x = [a; b] already rotated by R_Aᵀ: −Ψ [a; b] = [p × b − a; −b].
Vector6 minus_psi(const Vector3& p, const Vector6& x) {
  Vector6 out;
  out.head<3>() = p.cross(x.tail<3>()) - x.head<3>();
  out.tail<3>() = -x.tail<3>();
  return out;
}

void check_arm_sizes(const RelativeModel& model, const ArmTerms& arm_A, const ArmTerms& arm_B) {
  if (arm_A.dof() != model.dof_A() || arm_B.dof() != model.dof_B()) {
    throw Error("arm terms have " + std::to_string(arm_A.dof()) + " + " +
                std::to_string(arm_B.dof()) + " joints, the relative model expects " +
                std::to_string(model.dof_A()) + " + " + std::to_string(model.dof_B()));
  }
}

// Moore–Penrose pseudoinverse (rank decided by the SVD's default threshold).
MatrixX pseudoinverse(const MatrixX& m) {
  Eigen::JacobiSVD<MatrixX> svd(m, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const double tolerance = svd.threshold() * svd.singularValues()(0);
  VectorX inv = svd.singularValues();
  for (Eigen::Index i = 0; i < inv.size(); ++i) inv(i) = inv(i) > tolerance ? 1.0 / inv(i) : 0.0;
  return svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
}

using fixed_size::ConstMap;
using fixed_size::MutableMap;
using fixed_size::sum_of;

// for (i = begin; i < end; ++i) body(i), unrolled if Unroll. The triangular loops below unroll
// when their sizes are fixed: every index is then a constant, the branches and index arithmetic
// go, and the factors stay in registers from the factorisation to the solves. At dynamic sizes
// the unrolled short loops measure slower, so they stay loops (docs/performance.md#pitfalls).
template <bool Unroll, typename Body>
void for_index(Eigen::Index begin, Eigen::Index end, const Body& body) {
  if constexpr (Unroll) {
#pragma GCC unroll 8
    for (Eigen::Index i = begin; i < end; ++i) body(i);
  } else {
    for (Eigen::Index i = begin; i < end; ++i) body(i);
  }
}

template <typename M>
constexpr bool fixed_rows = M::RowsAtCompileTime != Eigen::Dynamic;

// In-place Cholesky A = L Lᵀ on the lower triangle, with 1 / diag(L) in `reciprocal`; false
// unless A is positive definite (in every lane, for TwoLanes; L is then garbage). Scalar loops:
// for these sizes they beat Eigen's LLT (blocked, dynamic-size inner products). The column below
// the diagonal is scaled by one reciprocal: a division per entry kept the divider busy on the
// critical path (sqrt → divisions → next column). The substitutions below reuse the same
// reciprocals.
template <typename M, typename V>
bool cholesky_in_place(Eigen::MatrixBase<M> const& a_, Eigen::MatrixBase<V> const& reciprocal_) {
  using Scalar = typename M::Scalar;
  constexpr bool unroll = fixed_rows<M>;
  auto& a = const_cast<Eigen::MatrixBase<M>&>(a_);
  auto& reciprocal_diagonal = const_cast<Eigen::MatrixBase<V>&>(reciprocal_);
  bool positive_definite = true;
  for_index<unroll>(0, a.rows(), [&](Eigen::Index j) {
    Scalar d = a(j, j);
    for_index<unroll>(0, j, [&](Eigen::Index k) { d -= a(j, k) * a(j, k); });
    positive_definite = positive_definite && positive(d);
    a(j, j) = square_root(d);
    const Scalar reciprocal = Scalar(1.0) / a(j, j);
    reciprocal_diagonal(j) = reciprocal;
    for_index<unroll>(j + 1, a.rows(), [&](Eigen::Index i) {
      Scalar s = a(i, j);
      for_index<unroll>(0, j, [&](Eigen::Index k) { s -= a(i, k) * a(j, k); });
      a(i, j) = s * reciprocal;
    });
  });
  return positive_definite;
}

// X ← L⁻¹ X for the lower triangle L, r = 1 / diag(L).
template <typename ML, typename VR, typename MX>
void forward_substitute(const Eigen::MatrixBase<ML>& L, const Eigen::MatrixBase<VR>& r, Eigen::MatrixBase<MX> const& x_) {
  constexpr bool unroll = fixed_rows<ML>;
  auto& x = const_cast<Eigen::MatrixBase<MX>&>(x_);
  for_index<unroll>(0, L.rows(), [&](Eigen::Index i) {
    for_index<unroll>(0, i, [&](Eigen::Index k) { x.row(i) -= L(i, k) * x.row(k); });
    x.row(i) *= r(i);
  });
}

// X ← X L⁻ᵀ for the lower triangle L, column by column (X Lᵀ = B; columns are contiguous).
template <typename ML, typename VR, typename MX>
void forward_substitute_columns(const Eigen::MatrixBase<ML>& L, const Eigen::MatrixBase<VR>& r,
                                Eigen::MatrixBase<MX> const& x_) {
  constexpr bool unroll = fixed_rows<ML>;
  auto& x = const_cast<Eigen::MatrixBase<MX>&>(x_);
  for_index<unroll>(0, L.rows(), [&](Eigen::Index i) {
    for_index<unroll>(0, i, [&](Eigen::Index k) { x.col(i) -= L(i, k) * x.col(k); });
    x.col(i) *= r(i);
  });
}

// X ← L⁻ᵀ X for the lower triangle L (rows from the last up).
template <typename ML, typename VR, typename MX>
void back_substitute(const Eigen::MatrixBase<ML>& L, const Eigen::MatrixBase<VR>& r, Eigen::MatrixBase<MX> const& x_) {
  constexpr bool unroll = fixed_rows<ML>;
  auto& x = const_cast<Eigen::MatrixBase<MX>&>(x_);
  const Eigen::Index n = L.rows();
  for_index<unroll>(0, n, [&](Eigen::Index up) {
    const Eigen::Index i = n - 1 - up;
    for_index<unroll>(i + 1, n, [&](Eigen::Index k) { x.row(i) -= L(k, i) * x.row(k); });
    x.row(i) *= r(i);
  });
}

// 1-norm of a matrix (maximum column sum).
double norm_1(const Matrix6& m) { return m.cwiseAbs().colwise().sum().maxCoeff(); }

}  // namespace

RelativeModel::RelativeModel(int dof_A, int dof_B, const Pose& mounting)
    : dof_A_(dof_A), dof_B_(dof_B), mounting_(mounting) {
  if (dof_A < 1 || dof_B < 1) throw Error("each arm needs at least one joint");
}

RelativeData::RelativeData(const RelativeModel& model)
    : position(Vector3::Zero()),
      rotation(Matrix3::Identity()),
      velocity(Vector6::Zero()),
      velocity_identity_wrench(Vector6::Zero()),
      tip_twist_A(Vector6::Zero()),
      tip_twist_B(Vector6::Zero()),
      jacobian(Matrix6X::Zero(6, model.dof())),
      jacobian_identity_wrench(Matrix6X::Zero(6, model.dof())),
      jdot_qdot(Vector6::Zero()),
      jdot_qdot_identity_wrench(Vector6::Zero()),
      cholesky_A(MatrixX::Zero(model.dof_A(), model.dof_A())),
      cholesky_B(MatrixX::Zero(model.dof_B(), model.dof_B())),
      cholesky_reciprocal_A(VectorX::Zero(model.dof_A())),
      cholesky_reciprocal_B(VectorX::Zero(model.dof_B())),
      half_solved_j_A(Matrix6X::Zero(6, model.dof_A())),
      half_solved_j_B(Matrix6X::Zero(6, model.dof_B())),
      joint_scratch(VectorX::Zero(model.dof())) {
  op.jacobian = Matrix6X::Zero(6, model.dof());
  op.jdot_qdot.setZero();
  op.velocity.setZero();
  op.inertia.setZero();
  op.dc_inverse = MatrixX6::Zero(model.dof(), 6);
}

namespace {

template <int NA, int NB>
RELDYN_KERNEL void relative_kinematics(const RelativeModel& model, const ArmTerms& arm_A, const ArmTerms& arm_B,
                         const Eigen::Ref<const VectorX>& dq_all, RelativeData& data) {
  constexpr int N = sum_of(NA, NB);
  const int nA = model.dof_A();
  const int nB = model.dof_B();
  const ConstMap<6, NA> J_A(arm_A.jacobian.data(), 6, nA);
  const ConstMap<6, NB> J_B(arm_B.jacobian.data(), 6, nB);
  const ConstMap<N, 1> dq(dq_all.data(), nA + nB);
  MutableMap<6, N> J(data.jacobian.data(), 6, nA + nB);
  MutableMap<6, N> J_identity(data.jacobian_identity_wrench.data(), 6, nA + nB);

  const Matrix3& R_14 = model.mounting().rotation;
  const Vector3& p_14 = model.mounting().position;
  const Matrix3 R_A_t = arm_A.tip.rotation.transpose();  // 2R1
  const Matrix3 R_24 = R_A_t * R_14;                     // 2R4

  data.position.noalias() = R_A_t * (p_14 + R_14 * arm_B.tip.position - arm_A.tip.position);
  data.rotation.noalias() = R_24 * arm_B.tip.rotation;

  // J_R = [Q_A J_A, Q_B J_B] and J'_R in one pass over the columns, sharing the rotated blocks:
  // with a = R_Aᵀ J_lin, b = R_Aᵀ J_ang, Q_A J = −Ψ [a; b] = [p × b − a; −b] (J'_R: [−a; −b]).
  const Vector3& p = data.position;
  for (int c = 0; c < nA; ++c) {
    const Vector3 a = R_A_t * J_A.col(c).template head<3>();
    const Vector3 b = R_A_t * J_A.col(c).template tail<3>();
    J.col(c).template head<3>() = p.cross(b) - a;
    J.col(c).template tail<3>() = -b;
    J_identity.col(c).template head<3>() = -a;
    J_identity.col(c).template tail<3>() = -b;
  }
  for (int c = 0; c < nB; ++c) {
    J.col(nA + c).template head<3>() = R_24 * J_B.col(c).template head<3>();
    J.col(nA + c).template tail<3>() = R_24 * J_B.col(c).template tail<3>();
  }
  J_identity.template rightCols<NB>(nB) = J.template rightCols<NB>(nB);

  // Drift J̇_R q̇ (docs/relative-dynamics.md#drift): with ω = R_Aᵀ ω_A and v_A2 = R_Aᵀ v_A,
  //   Q̇_A J_A q̇_A = [v_R × ω + ω × v_A2; 0],   Q̇'_A J_A q̇_A = [ω × v_A2; 0],
  //   Q̇_B J_B q̇_B = −[ω × (R_24 v_B); ω × (R_24 ω_B)],
  // plus Q_A (J̇q̇)_A + Q_B (J̇q̇)_B.
  Vector6& twist_A = data.tip_twist_A;
  Vector6& twist_B = data.tip_twist_B;
  twist_A.noalias() = J_A * dq.template head<NA>(nA);
  twist_B.noalias() = J_B * dq.template segment<NB>(nA, nB);
  const Vector3 omega = R_A_t * twist_A.tail<3>();
  const Vector3 v_A2 = R_A_t * twist_A.head<3>();
  const Vector3 v_B2 = R_24 * twist_B.head<3>();
  const Vector3 w_B2 = R_24 * twist_B.tail<3>();
  // J_R q̇ = Q_A twist_A + Q_B twist_B, from the rotated twists (not a 6 x n product).
  data.velocity.head<3>() = v_B2 - v_A2 + data.position.cross(omega);
  data.velocity.tail<3>() = w_B2 - omega;
  data.velocity_identity_wrench.head<3>() = v_B2 - v_A2;
  data.velocity_identity_wrench.tail<3>() = data.velocity.tail<3>();
  const Vector3 v_R = data.velocity.head<3>();

  Vector6 rotated_A;  // R_Aᵀ (J̇q̇)_A, both halves
  rotate_halves(R_A_t, arm_A.jdot_qdot, rotated_A);
  const Vector6 acc_A = minus_psi(data.position, rotated_A);  // Q_A (J̇q̇)_A
  const Vector6 acc_A_identity = -rotated_A;
  Vector6 acc_B;
  rotate_halves(R_24, arm_B.jdot_qdot, acc_B);
  acc_B.head<3>() -= omega.cross(v_B2);
  acc_B.tail<3>() -= omega.cross(w_B2);

  data.jdot_qdot = acc_A + acc_B;
  data.jdot_qdot.head<3>() += v_R.cross(omega) + omega.cross(v_A2);
  data.jdot_qdot_identity_wrench = acc_A_identity + acc_B;
  data.jdot_qdot_identity_wrench.head<3>() += omega.cross(v_A2);
}

}  // namespace

void compute_relative_kinematics(const RelativeModel& model, const ArmTerms& arm_A,
                                 const ArmTerms& arm_B, const Eigen::Ref<const VectorX>& dq,
                                 RelativeData& data) {
  check_arm_sizes(model, arm_A, arm_B);
  if (dq.size() != model.dof()) {
    throw Error("dq has " + std::to_string(dq.size()) + " entries, the dual arm has " +
                std::to_string(model.dof()) + " joints");
  }
  fixed_size::with_arm_sizes(model.dof_A(), model.dof_B(), [&](auto a, auto b) {
    relative_kinematics<decltype(a)::value, decltype(b)::value>(model, arm_A, arm_B, dq, data);
  });
}

namespace {

// The 6x6 maps of eq. (2): Q_A = −Ψ blkdiag(R_Aᵀ, R_Aᵀ) (Ψ = I for J'_R), Q_B = blkdiag(2R4, 2R4).
Matrix6 arm_A_map(const ArmTerms& arm_A, const Vector3& p_rel, RelativeJacobian kind) {
  Matrix6 psi = Matrix6::Identity();
  if (kind == RelativeJacobian::relative) psi.topRightCorner<3, 3>() = -skew(p_rel);
  Matrix6 d = Matrix6::Zero();
  d.topLeftCorner<3, 3>() = arm_A.tip.rotation.transpose();
  d.bottomRightCorner<3, 3>() = arm_A.tip.rotation.transpose();
  return -psi * d;
}

Matrix6 arm_B_map(const RelativeModel& model, const ArmTerms& arm_A) {
  const Matrix3 R_24 = arm_A.tip.rotation.transpose() * model.mounting().rotation;
  Matrix6 d = Matrix6::Zero();
  d.topLeftCorner<3, 3>() = R_24;
  d.bottomRightCorner<3, 3>() = R_24;
  return d;
}

// The inverse of a symmetric 3x3 matrix from its cofactors; false unless it is positive
// definite (Sylvester: its leading minors a₀₀, a₀₀a₁₁ − a₀₁² and det are positive).
bool invert_positive_3x3(const Matrix3& a, Matrix3& inverse) {
  const double c00 = a(1, 1) * a(2, 2) - a(1, 2) * a(1, 2);
  const double c01 = a(0, 2) * a(1, 2) - a(0, 1) * a(2, 2);
  const double c02 = a(0, 1) * a(1, 2) - a(0, 2) * a(1, 1);
  const double minor_2 = a(0, 0) * a(1, 1) - a(0, 1) * a(0, 1);
  const double det = a(0, 0) * c00 + a(0, 1) * c01 + a(0, 2) * c02;
  if (!(a(0, 0) > 0.0 && minor_2 > 0.0 && det > 0.0)) return false;
  const double r = 1.0 / det;
  inverse(0, 0) = c00 * r;
  inverse(1, 1) = (a(0, 0) * a(2, 2) - a(0, 2) * a(0, 2)) * r;
  inverse(2, 2) = minor_2 * r;
  inverse(0, 1) = inverse(1, 0) = c01 * r;
  inverse(0, 2) = inverse(2, 0) = c02 * r;
  inverse(1, 2) = inverse(2, 1) = (a(0, 1) * a(0, 2) - a(0, 0) * a(1, 2)) * r;
  return true;
}

// Λ = M⁻¹ for a symmetric M = [P Q; Qᵀ R] (linear rows P, angular rows R) by its 3x3 blocks;
// false unless M is positive definite (R and the Schur complement S = P − Q R⁻¹ Qᵀ both are).
// With W = R⁻¹ Qᵀ: M⁻¹ = [S⁻¹, −S⁻¹ Wᵀ; −W S⁻¹, R⁻¹ + W S⁻¹ Wᵀ]. Two divisions and no square
// root, where a 6x6 Cholesky factorisation and inverse is a chain of six square roots and twelve
// divisions (2.5 times as long here). The angular block goes first: on the LWR's bench states it
// is the well-conditioned one (condition 8–24, the linear one 130–2900), so W is accurate and the
// torques stay as close to the reference as with Cholesky (docs/performance.md).
bool invert_positive_6x6(const Matrix6& m, Matrix6& inverse) {
  Matrix3 R_inverse, S_inverse;
  if (!invert_positive_3x3(m.bottomRightCorner<3, 3>(), R_inverse)) return false;
  Matrix3 W;
  W.noalias() = R_inverse * m.bottomLeftCorner<3, 3>();
  Matrix3 S = m.topLeftCorner<3, 3>();
  S.noalias() -= m.topRightCorner<3, 3>() * W;
  if (!invert_positive_3x3(S, S_inverse)) return false;
  Matrix3 W_S_inverse;
  W_S_inverse.noalias() = W * S_inverse;
  Matrix3 bottom_right = R_inverse;
  bottom_right.noalias() += W_S_inverse * W.transpose();
  for (int i = 0; i < 3; ++i) {  // exactly symmetric, as Λ is
    for (int j = 0; j < i; ++j) bottom_right(j, i) = bottom_right(i, j);
  }
  inverse.topLeftCorner<3, 3>() = S_inverse;
  inverse.topRightCorner<3, 3>() = -W_S_inverse.transpose();
  inverse.bottomLeftCorner<3, 3>() = -W_S_inverse;
  inverse.bottomRightCorner<3, 3>() = bottom_right;
  return true;
}

// Λ = V diag(1 / max(σ, σ_min)) Vᵀ for Λ⁻¹ = V diag(σ) Vᵀ. Fixed size: no heap. Not inlined into
// the kernels: only near singularities.
[[gnu::noinline]] void clamped_inverse(const Matrix6& inverse_inertia, double min_eigenvalue, Matrix6& inertia) {
  const Eigen::SelfAdjointEigenSolver<Matrix6> eigen(inverse_inertia);
  Vector6 reciprocal;
  for (int i = 0; i < 6; ++i) reciprocal(i) = 1.0 / std::max(eigen.eigenvalues()(i), min_eigenvalue);
  inertia.noalias() = eigen.eigenvectors() * reciprocal.asDiagonal() * eigen.eigenvectors().transpose();
}

// The exact Λ from Λ⁻¹ per the singularity handling, with its condition number (header).
void exact_inertia(const Matrix6& inverse_inertia, const OperationalSpaceOptions& options,
                   OperationalSpaceMatrices& op) {
  const double min_eigenvalue = options.min_eigenvalue;
  if (options.singularity != SingularityHandling::none && !(std::isfinite(min_eigenvalue) && min_eigenvalue > 0.0)) {
    throw Error("'min_eigenvalue' must be finite and > 0 with singularity handling clamp or damped, got " +
                std::to_string(min_eigenvalue));
  }
  const bool positive_definite = invert_positive_6x6(inverse_inertia, op.inertia);
  const double inverse_norm = norm_1(inverse_inertia);
  double inertia_norm = 0.0;
  op.condition_number = kMaxConditionNumber;
  if (positive_definite) {
    inertia_norm = norm_1(op.inertia);
    op.condition_number = std::min(inverse_norm * inertia_norm, kMaxConditionNumber);
  }
  op.regularised = false;
  switch (options.singularity) {
    case SingularityHandling::none:
      if (!positive_definite || !(op.condition_number <= kSingularConditionNumber)) {
        throw SingularConfiguration("relative Jacobian is singular here: the relative task-space inertia does not exist");
      }
      break;
    case SingularityHandling::clamp:
      // λ_min(Λ⁻¹) = 1/‖Λ‖₂ ≥ 1/‖Λ‖₁: nothing to clamp when 1/‖Λ‖₁ ≥ σ_min.
      if (!positive_definite || !(inertia_norm * min_eigenvalue <= 1.0)) {
        clamped_inverse(inverse_inertia, min_eigenvalue, op.inertia);
        op.regularised = true;
      }
      break;
    case SingularityHandling::damped: {
      Matrix6 damped = inverse_inertia;
      damped.diagonal().array() += min_eigenvalue;
      // Indefinite only if Λ⁻¹ is indefinite beyond σ_min (not a PSD sum).
      if (!invert_positive_6x6(damped, op.inertia)) clamped_inverse(inverse_inertia, min_eigenvalue, op.inertia);
      op.regularised = true;
      break;
    }
  }
}

// L_i of A_i = L_i L_iᵀ for one arm, and 1 / diag(L_i).
template <int Ni>
void factor_arm(const ArmTerms& arm, const char* name, MatrixX& cholesky, VectorX& reciprocal) {
  const int n = arm.dof();
  MutableMap<Ni, Ni> L(cholesky.data(), n, n);
  L = ConstMap<Ni, Ni>(arm.inertia.data(), n, n);
  if (!cholesky_in_place(L, MutableMap<Ni, 1>(reciprocal.data(), n))) {
    throw Error(std::string("joint inertia of arm ") + name + " is not positive definite");
  }
}

// Z_i = J_i L_i⁻ᵀ for one arm's block J_i of the task Jacobian.
template <int Ni, typename JBlock>
void half_solve(const MatrixX& cholesky, const VectorX& reciprocal, const Eigen::MatrixBase<JBlock>& J_i,
                Matrix6X& half_solved_j) {
  const int n = static_cast<int>(cholesky.rows());
  MutableMap<6, Ni> Z(half_solved_j.data(), 6, n);
  Z = J_i;
  forward_substitute_columns(ConstMap<Ni, Ni>(cholesky.data(), n, n), ConstMap<Ni, 1>(reciprocal.data(), n), Z);
}

// factor_arm and half_solve for both arms at once, lane 0 arm A and lane 1 arm B (two_lanes.hpp):
// the two factorisations and solves are the same operations on different numbers, so each
// packed operation serves both arms. Fixed equal sizes only (the lanes live on the stack); false,
// with nothing thrown, if either joint inertia is not positive definite.
template <int N, typename JBlockA, typename JBlockB>
bool factor_and_half_solve_in_lockstep(const ArmTerms& arm_A, const ArmTerms& arm_B, const Eigen::MatrixBase<JBlockA>& J_A,
                                       const Eigen::MatrixBase<JBlockB>& J_B, RelativeData& data) {
  const ConstMap<N, N> A_A(arm_A.inertia.data(), N, N), A_B(arm_B.inertia.data(), N, N);
  Eigen::Matrix<TwoLanes, N, N> L = Eigen::Matrix<TwoLanes, N, N>::NullaryExpr(
      [&](Eigen::Index i, Eigen::Index j) { return TwoLanes(A_A(i, j), A_B(i, j)); });
  Eigen::Matrix<TwoLanes, N, 1> reciprocal;
  if (!cholesky_in_place(L, reciprocal)) return false;
  Eigen::Matrix<TwoLanes, 6, N> Z = Eigen::Matrix<TwoLanes, 6, N>::NullaryExpr(
      [&](Eigen::Index r, Eigen::Index c) { return TwoLanes(J_A(r, c), J_B(r, c)); });
  forward_substitute_columns(L, reciprocal, Z);
  const auto arm = [](int k) { return [k](const TwoLanes& x) { return lane(x, k); }; };
  MutableMap<N, N>(data.cholesky_A.data(), N, N) = L.unaryExpr(arm(0));
  MutableMap<N, N>(data.cholesky_B.data(), N, N) = L.unaryExpr(arm(1));
  MutableMap<N, 1>(data.cholesky_reciprocal_A.data(), N) = reciprocal.unaryExpr(arm(0));
  MutableMap<N, 1>(data.cholesky_reciprocal_B.data(), N) = reciprocal.unaryExpr(arm(1));
  MutableMap<6, N>(data.half_solved_j_A.data(), 6, N) = Z.unaryExpr(arm(0));
  MutableMap<6, N>(data.half_solved_j_B.data(), 6, N) = Z.unaryExpr(arm(1));
  return true;
}

// factor_arm and half_solve for each arm on its own: arms of other sizes, or an inertia that is
// not positive definite (which it names). A kernel of its own, called, not inlined: at 7 + 7 it
// is the cold path, and unrolled it made the operational-space kernel half as long again.
template <int NA, int NB>
RELDYN_KERNEL void factor_and_half_solve_each(const ArmTerms& arm_A, const ArmTerms& arm_B, RelativeData& data) {
  const int nA = arm_A.dof(), nB = arm_B.dof();
  const ConstMap<6, sum_of(NA, NB)> J(data.op.jacobian.data(), 6, nA + nB);
  // Both factorisations first: independent chains of square roots and divisions that the
  // core overlaps when they are next to each other.
  factor_arm<NA>(arm_A, "A", data.cholesky_A, data.cholesky_reciprocal_A);
  factor_arm<NB>(arm_B, "B", data.cholesky_B, data.cholesky_reciprocal_B);
  half_solve<NA>(data.cholesky_A, data.cholesky_reciprocal_A, J.template leftCols<NA>(nA), data.half_solved_j_A);
  half_solve<NB>(data.cholesky_B, data.cholesky_reciprocal_B, J.template rightCols<NB>(nB), data.half_solved_j_B);
}

template <int NA, int NB>
RELDYN_KERNEL void operational_space(const RelativeModel& model, const ArmTerms& arm_A, const ArmTerms& arm_B,
                       const OperationalSpaceOptions& options, RelativeData& data) {
  constexpr int N = sum_of(NA, NB);
  const int nA = model.dof_A();
  const int nB = model.dof_B();
  const bool identity = options.jacobian == RelativeJacobian::identity_wrench;
  data.op_options = options;
  MutableMap<6, N> J(data.op.jacobian.data(), 6, nA + nB);
  J = ConstMap<6, N>(identity ? data.jacobian_identity_wrench.data() : data.jacobian.data(), 6, nA + nB);
  data.op.jdot_qdot = identity ? data.jdot_qdot_identity_wrench : data.jdot_qdot;
  data.op.velocity = identity ? data.velocity_identity_wrench : data.velocity;

  // One Cholesky factorisation per arm; Z_i = J_i L_i⁻ᵀ, so that J_i A_i⁻¹ J_iᵀ = Z_i Z_iᵀ.
  bool in_lockstep = false;
  if constexpr (NA == NB && NA != Eigen::Dynamic) {
    in_lockstep = factor_and_half_solve_in_lockstep<NA>(arm_A, arm_B, J.template leftCols<NA>(), J.template rightCols<NB>(), data);
  }
  if (!in_lockstep) factor_and_half_solve_each<NA, NB>(arm_A, arm_B, data);
  const ConstMap<6, NA> Z_A(data.half_solved_j_A.data(), 6, nA);
  const ConstMap<6, NB> Z_B(data.half_solved_j_B.data(), 6, nB);

  if (options.inertia == InertiaFormula::exact) {
    // Inverse inertias of the two arms add (compliances in series); one 6x6 factorisation
    // inverts the sum, and its exact 1-norm condition number is cheap once Λ is formed.
    Matrix6 inverse_inertia;
    inverse_inertia.noalias() = Z_A * Z_A.transpose();
    inverse_inertia.noalias() += Z_B * Z_B.transpose();
    exact_inertia(inverse_inertia, options, data.op);
  } else {
    paper_relative_inertia(model, arm_A, arm_B, options.jacobian, data.op.inertia);
    data.op.condition_number = 0.0;
    data.op.regularised = false;
  }

  // J̄ = A_T⁻¹ Jᵀ Λ = L⁻ᵀ (Zᵀ Λ), per arm.
  if (options.dc_inverse) {
    MutableMap<N, 6> dc(data.op.dc_inverse.data(), nA + nB, 6);
    auto dc_A = dc.template topRows<NA>(nA);
    auto dc_B = dc.template bottomRows<NB>(nB);
    dc_A.noalias() = Z_A.transpose() * data.op.inertia;
    dc_B.noalias() = Z_B.transpose() * data.op.inertia;
    back_substitute(ConstMap<NA, NA>(data.cholesky_A.data(), nA, nA), ConstMap<NA, 1>(data.cholesky_reciprocal_A.data(), nA), dc_A);
    back_substitute(ConstMap<NB, NB>(data.cholesky_B.data(), nB, nB), ConstMap<NB, 1>(data.cholesky_reciprocal_B.data(), nB), dc_B);
  }
}

}  // namespace

void compute_operational_space(const RelativeModel& model, const ArmTerms& arm_A,
                               const ArmTerms& arm_B, const OperationalSpaceOptions& options,
                               RelativeData& data) {
  check_arm_sizes(model, arm_A, arm_B);
  fixed_size::with_arm_sizes(model.dof_A(), model.dof_B(), [&](auto a, auto b) {
    operational_space<decltype(a)::value, decltype(b)::value>(model, arm_A, arm_B, options, data);
  });
}

// Not inlined into the operational-space kernel: the SVDs are not the 1 kHz path.
[[gnu::noinline]] void paper_relative_inertia(const RelativeModel& model, const ArmTerms& arm_A,
                            const ArmTerms& arm_B, RelativeJacobian jacobian, Matrix6& inertia) {
  check_arm_sizes(model, arm_A, arm_B);
  const Vector3 p_rel = arm_A.tip.rotation.transpose() *
                        (model.mounting().position + model.mounting().rotation * arm_B.tip.position -
                         arm_A.tip.position);
  const Matrix6 maps[2] = {arm_A_map(arm_A, p_rel, jacobian), arm_B_map(model, arm_A)};
  const ArmTerms* arms[2] = {&arm_A, &arm_B};
  inertia.setZero();
  for (int i = 0; i < 2; ++i) {
    // Q_i⁻ᵀ J_i⁺ᵀ A_i J_i⁺ Q_i⁻¹ (eq. 17).
    const MatrixX j_pinv_q_inv = pseudoinverse(arms[i]->jacobian) * maps[i].inverse();
    inertia.noalias() += j_pinv_q_inv.transpose() * arms[i]->inertia * j_pinv_q_inv;
  }
}

void null_space_projector(const RelativeData& data, Eigen::Ref<MatrixX> projector) {
  const Eigen::Index n = data.op.jacobian.cols();
  if (projector.rows() != n || projector.cols() != n) {
    throw Error("null-space projector must be " + std::to_string(n) + "x" + std::to_string(n));
  }
  if (!data.op_options.dc_inverse) {
    throw Error("null-space projector needs J̄: compute the operational space with dc_inverse");
  }
  projector.setIdentity();
  projector.noalias() -= data.op.jacobian.transpose() * data.op.dc_inverse.transpose();
}

namespace {

template <int NA, int NB>
RELDYN_KERNEL void wrench_torque(const ArmTerms& arm_A, const ArmTerms& arm_B, RelativeData& data, const Vector6& wrench,
                   const Eigen::Ref<const VectorX>& tau0_all, Eigen::Ref<VectorX> tau_all) {
  constexpr int N = sum_of(NA, NB);
  const int nA = arm_A.dof();
  const int nB = arm_B.dof();
  const ConstMap<6, N> J(data.op.jacobian.data(), 6, nA + nB);
  MutableMap<N, 1> tau(tau_all.data(), nA + nB);
  tau.template head<NA>(nA) = ConstMap<NA, 1>(arm_A.coriolis.data(), nA) + ConstMap<NA, 1>(arm_A.gravity.data(), nA);
  tau.template segment<NB>(nA, nB) = ConstMap<NB, 1>(arm_B.coriolis.data(), nB) + ConstMap<NB, 1>(arm_B.gravity.data(), nB);
  if (tau0_all.size() == 0) {
    tau.noalias() += J.transpose() * wrench;
    return;
  }
  // Nᵀ τ0 = τ0 − Jᵀ Λ Σ_i J_i A_i⁻¹ τ0_i, with J_i A_i⁻¹ τ0_i = Z_i (L_i⁻¹ τ0_i); both task-space
  // parts go through one Jᵀ product: τ = Jᵀ (F − Λ J A_T⁻¹ τ0) + τ0 + h + g.
  const ConstMap<N, 1> tau0(tau0_all.data(), nA + nB);
  MutableMap<N, 1> z(data.joint_scratch.data(), nA + nB);
  z = tau0;
  auto z_A = z.template head<NA>(nA);
  auto z_B = z.template segment<NB>(nA, nB);
  forward_substitute(ConstMap<NA, NA>(data.cholesky_A.data(), nA, nA), ConstMap<NA, 1>(data.cholesky_reciprocal_A.data(), nA), z_A);
  forward_substitute(ConstMap<NB, NB>(data.cholesky_B.data(), nB, nB), ConstMap<NB, 1>(data.cholesky_reciprocal_B.data(), nB), z_B);
  Vector6 task_velocity;  // J A_T⁻¹ τ0
  task_velocity.noalias() = ConstMap<6, NA>(data.half_solved_j_A.data(), 6, nA) * z_A;
  task_velocity.noalias() += ConstMap<6, NB>(data.half_solved_j_B.data(), 6, nB) * z_B;
  Vector6 task_part = wrench;
  task_part.noalias() -= data.op.inertia * task_velocity;
  tau += tau0;
  tau.noalias() += J.transpose() * task_part;
}

}  // namespace

void task_wrench_torque(const ArmTerms& arm_A, const ArmTerms& arm_B, RelativeData& data,
                        const Vector6& wrench, const Eigen::Ref<const VectorX>& tau0,
                        Eigen::Ref<VectorX> tau) {
  const Eigen::Index n = data.op.jacobian.cols();
  if (arm_A.dof() + arm_B.dof() != n) {
    throw Error("arm terms have " + std::to_string(arm_A.dof()) + " + " + std::to_string(arm_B.dof()) +
                " joints, the relative data " + std::to_string(n));
  }
  if (tau.size() != n) throw Error("tau must have " + std::to_string(n) + " entries");
  if (tau0.size() != 0 && tau0.size() != n) {
    throw Error("tau0 has " + std::to_string(tau0.size()) + " entries, expected " + std::to_string(n));
  }
  fixed_size::with_arm_sizes(arm_A.dof(), arm_B.dof(), [&](auto a, auto b) {
    wrench_torque<decltype(a)::value, decltype(b)::value>(arm_A, arm_B, data, wrench, tau0, tau);
  });
}

void relative_torque(const ArmTerms& arm_A, const ArmTerms& arm_B, RelativeData& data,
                     const Vector6& u, const Eigen::Ref<const VectorX>& tau0,
                     Eigen::Ref<VectorX> tau) {
  const Vector6 wrench = data.op.inertia * (u - data.op.jdot_qdot);
  task_wrench_torque(arm_A, arm_B, data, wrench, tau0, tau);
}

}  // namespace reldyn
