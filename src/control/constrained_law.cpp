#include "reldyn/control/constrained_law.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "control/block_product.hpp"
#include "core/kernel_clones.hpp"
#include "reldyn/core/error.hpp"

namespace reldyn {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The largest joint acceleration that keeps the joint at distance `room` from its limit (moving
// towards it at `velocity`) inside it at the next sample, and able to stop before it at
// deceleration `decel` from there (Del Prete, "Joint position and velocity bounds in discrete-time
// acceleration/torque control of robot manipulators", IEEE RA-L 2018, in its simplest form):
// with v⁺ = v + q̈ dt and q⁺ = q + (v + v⁺) dt / 2, require q⁺ ≤ limit and v⁺² ≤ 2 a (limit − q⁺);
// and with approach_s = T > 0, v⁺ ≤ room / T (a velocity damper: the room shrinks at most as
// e^(−t/T), so the torque steps near the limit stay small where the stop alone would plan one
// within a cycle or two). For every joint at once (array operations, as vector instructions: a
// square root and two divisions per joint and side); `c` and `next` are scratch of the joints' size.
template <class Room, class Velocity, class Decel, class Out, class Scratch>
void accelerations_towards_limits(const Room& room, const Velocity& velocity, double dt, const Decel& decel,
                                  double approach_s, Out&& out, Scratch&& c, Scratch&& next) {
  out = 2.0 * (room - velocity * dt) / (dt * dt);
  // v⁺² + a dt v⁺ − 2a (room − v dt / 2) ≤ 0
  c = (room - 0.5 * velocity * dt).max(0.0);
  next = 0.5 * (-decel * dt + (decel * decel * dt * dt + 8.0 * decel * c).sqrt());
  out = decel.isFinite().select(out.min((next - velocity) / dt), out);
  if (approach_s > 0.0) out = out.min((room / approach_s - velocity) / dt);
}

template <int R, int C>
using ConstMap = Eigen::Map<const Eigen::Matrix<double, R, C>>;
template <int R, int C>
using MutableMap = Eigen::Map<Eigen::Matrix<double, R, C>>;

// At a fixed size Ni: X = L⁻¹ a row at a time, X(i, :) = (e_iᵀ − Σ_{k<i} L(i, k) X(k, :)) / L(i, i),
// and A⁻¹ = Xᵀ X a column at a time, A⁻¹(:, c) = Σ_{k ≥ c} X(k, c) X(k, :)ᵀ, on rows padded to whole
// 4-wide packets: each step is a vector operation. The sums take the terms in the triangular
// loops' order (the zeros the padding adds change no bit).
template <int Ni, class Lower, class Inverse>
void padded_inverses(const MatrixX& cholesky, const VectorX& reciprocal, Lower& X_out, Inverse& inverse) {
  constexpr int P = (Ni + 3) / 4 * 4;
  using Row = Eigen::Matrix<double, 1, P>;
  const ConstMap<Ni, Ni> L(cholesky.data(), Ni, Ni);
  Eigen::Matrix<double, P, P, Eigen::RowMajor> X = Eigen::Matrix<double, P, P, Eigen::RowMajor>::Zero();
  for (int i = 0; i < Ni; ++i) {
    Row v = Row::Zero();
    for (int k = 0; k < i; ++k) v -= L(i, k) * X.row(k);
    v(i) = 1.0;
    X.row(i) = v * reciprocal(i);
  }
  Eigen::Matrix<double, P, P> product = Eigen::Matrix<double, P, P>::Zero();
  for (int k = 0; k < Ni; ++k) {
    for (int c = 0; c <= k; ++c) product.col(c) += X(k, c) * X.row(k).transpose();
  }
  X_out = X.template topLeftCorner<Ni, Ni>();
  inverse = product.template topLeftCorner<Ni, Ni>();
}

// One arm's blocks from the Cholesky factor L of its inertia that the operational space computed
// (lower triangle of `cholesky`, 1 / diag(L) in `reciprocal`): L⁻¹, A⁻¹ = L⁻ᵀ L⁻¹ and
// J_i A⁻¹ = (J_i L⁻ᵀ) L⁻¹ from the half-solved Jacobian. Ni: the arm's size if fixed (7: padded
// rows, padded_inverses()), else Dynamic (plain loops over the triangles). Eigen's triangular
// kernels are made for large blocks and took most of this function's time at 7 x 7.
template <int Ni>
void arm_blocks(const MatrixX& cholesky, const VectorX& reciprocal, const Matrix6X& half_solved_j, int offset,
                ConstraintData& data) {
  const int n = Ni == Eigen::Dynamic ? static_cast<int>(cholesky.rows()) : Ni;  // fixed: the loops unroll
  Eigen::Block<MatrixX, Ni, Ni> X(data.inverse_cholesky, offset, offset, n, n);
  Eigen::Block<MatrixX, Ni, Ni> inverse(data.inverse_inertia, offset, offset, n, n);
  if constexpr (Ni != Eigen::Dynamic) {
    padded_inverses<Ni>(cholesky, reciprocal, X, inverse);
  } else {
    const ConstMap<Ni, Ni> L(cholesky.data(), n, n);
    // X = L⁻¹, lower (its upper triangle stays the constructor's zeros: nothing reads it)
    for (int c = 0; c < n; ++c) {
      X(c, c) = reciprocal(c);
      for (int i = c + 1; i < n; ++i) {
        double v = 0.0;
        for (int k = c; k < i; ++k) v -= L(i, k) * X(k, c);
        X(i, c) = v * reciprocal(i);
      }
    }
    for (int c = 0; c < n; ++c) {  // (Xᵀ X)(r, c) = Σ_{k ≥ max(r, c)} X(k, r) X(k, c)
      for (int r = c; r < n; ++r) {
        double v = 0.0;
        for (int k = r; k < n; ++k) v += X(k, r) * X(k, c);
        inverse(r, c) = inverse(c, r) = v;
      }
    }
  }
  const ConstMap<6, Ni> Z(half_solved_j.data(), 6, n);
  Eigen::Block<Matrix6X, 6, Ni> task_map(data.task_map, 0, offset, 6, n);
  for (int c = 0; c < n; ++c) {  // (Z X)(:, c) = Σ_{k ≥ c} Z(:, k) X(k, c)
    Vector6 v = Vector6::Zero();
    for (int k = c; k < n; ++k) v += Z.col(k) * X(k, c);
    task_map.col(c) = v;
  }
}

// The task's metric S of H = A⁻¹ + (J A⁻¹)ᵀ S (J A⁻¹): S = D Λ D with D = (W − I)^½ =
// √(w_m − 1) Ω + √(w_f − 1) (I − Ω) on the hybrid frame's motion (Ω) and force axes, so the
// relative task's acceleration change costs ‖D δẍ‖²_Λ on top of its share of ‖δq̈‖²_A. S is
// positive semidefinite for weights ≥ 1 (H ≥ A⁻¹), and (w − 1) Λ when w_m = w_f = w.
void task_metric(const ConstraintConfig& c, const Matrix6& motion_axes, const Matrix6& task_inertia, Matrix6& S) {
  const double motion = std::sqrt(c.task_weight - 1.0), force = std::sqrt(c.task_force_weight - 1.0);
  Matrix6 D = (motion - force) * motion_axes;
  D.diagonal().array() += force;
  S.noalias() = D * task_inertia * D;
}

// H = A⁻¹ + (J A⁻¹)ᵀ S (J A⁻¹) into H_out, both triangles (weighted: scratch for (J A⁻¹)ᵀ S): the
// objective the solver factorises itself when the factor F is not there, and objective_matrix()'s.
// Coefficient-wise products: at these sizes Eigen's blocked kernels cost more than the sums.
template <int N>
void objective(const Matrix6& S, const Matrix6X& task_map, const MatrixX& inverse_inertia, MatrixX6& weighted,
               MatrixX& H_out) {
  const int n = N == Eigen::Dynamic ? static_cast<int>(task_map.cols()) : N;
  const ConstMap<6, N> T(task_map.data(), 6, n);
  MutableMap<N, 6> W(weighted.data(), n, 6);
  W.noalias() = T.transpose().lazyProduct(S);
  MutableMap<N, N> H(H_out.data(), n, n);
  const ConstMap<N, N> inverse(inverse_inertia.data(), n, n);
  for (int c = 0; c < n; ++c) {  // a column at a time (vector operations), its upper part mirrored
    H.col(c).noalias() = W.lazyProduct(T.col(c));
    H.col(c) += inverse.col(c);
    for (int r = 0; r < c; ++r) H(r, c) = H(c, r);
  }
}

// H's diagonal alone, the rest zero: with the factor F given, the solver reads no more of H (the
// elastic phase's weights); objective_matrix() gives the whole.
template <int N>
void objective_diagonal(const Matrix6& S, ConstraintData& data) {
  const int n = N == Eigen::Dynamic ? static_cast<int>(data.task_map.cols()) : N;
  const ConstMap<6, N> T(data.task_map.data(), 6, n);
  MutableMap<N, N> H(data.problem.H.data(), n, n);
  H.setZero();
  for (int c = 0; c < n; ++c) {
    const Vector6 st = S.lazyProduct(T.col(c));
    H(c, c) = T.col(c).dot(st) + data.inverse_inertia(c, c);
  }
}

// F with F Fᵀ = H⁻¹ for the objective H = A⁻¹ + Tᵀ S T (T = J A⁻¹, S = data.task_metric), so
// that the solver factorises nothing. With A = L Lᵀ per arm and Z = J L⁻ᵀ (the half-solved
// Jacobian), H = L⁻ᵀ (I + Zᵀ S Z) L⁻¹. With Z Zᵀ = Rᵀ R, Q = R⁻ᵀ Z has orthonormal rows and
// Zᵀ S Z = Qᵀ K Q, K = R S Rᵀ; with C Cᵀ = (I + K)⁻¹, F₀ = I + Qᵀ (C − I) Q has
// F₀ F₀ᵀ = (I − QᵀQ) + Qᵀ (I + K)⁻¹ Q = (I + Zᵀ S Z)⁻¹, so F = L F₀ = L + Jᵀ M Z with
// M = R⁻¹ (C − I) R⁻ᵀ (L Zᵀ = Jᵀ). Holds for any symmetric S with H positive definite (then
// I + K is). False where Z Zᵀ or I + K is not numerically positive definite: the solver then
// factorises H itself.
// X = L⁻¹ of a 6 x 6 lower triangular L, a row at a time on rows padded to 8 as padded_inverses()
// does (Eigen's triangular kernels allocate at run time sizes and are made for large blocks).
Matrix6 lower_inverse(const Matrix6& L) {
  using Row = Eigen::Matrix<double, 1, 8>;
  Eigen::Matrix<double, 8, 8, Eigen::RowMajor> X = Eigen::Matrix<double, 8, 8, Eigen::RowMajor>::Zero();
  for (int i = 0; i < 6; ++i) {
    Row v = Row::Zero();
    for (int k = 0; k < i; ++k) v -= L(i, k) * X.row(k);
    v(i) = 1.0;
    X.row(i) = v / L(i, i);
  }
  return X.topLeftCorner<6, 6>();
}

template <int Ni>
bool objective_factor(const MatrixX& cholesky_A, const MatrixX& cholesky_B, const Matrix6X& z_A_in,
                      const Matrix6X& z_B_in, const Matrix6X& jacobian, ConstraintData& data) {
  constexpr int N = Ni == Eigen::Dynamic ? Eigen::Dynamic : 2 * Ni;
  const int nA = Ni == Eigen::Dynamic ? static_cast<int>(z_A_in.cols()) : Ni;
  const int nB = Ni == Eigen::Dynamic ? static_cast<int>(z_B_in.cols()) : Ni;
  const ConstMap<6, Ni> z_A(z_A_in.data(), 6, nA), z_B(z_B_in.data(), 6, nB);
  const Matrix6 gram = z_A.lazyProduct(z_A.transpose()) + z_B.lazyProduct(z_B.transpose());
  const Eigen::LLT<Matrix6> g_llt(gram);  // gram = Lg Lgᵀ, R = Lgᵀ
  if (g_llt.info() != Eigen::Success) return false;
  const Matrix6 Lg = g_llt.matrixL();
  if (!(Lg.diagonal().minCoeff() > 1e-7 * Lg.diagonal().maxCoeff())) return false;  // J near rank loss
  Matrix6 K = Lg.transpose().lazyProduct(data.task_metric.lazyProduct(Lg).eval());
  K.diagonal().array() += 1.0;
  const Eigen::LLT<Matrix6> k_llt(K);  // I + K = Lk Lkᵀ, C = Lk⁻ᵀ
  if (k_llt.info() != Eigen::Success) return false;
  const Matrix6 Lk = k_llt.matrixL();
  Matrix6 c_minus_identity = lower_inverse(Lk).transpose();
  c_minus_identity.diagonal().array() -= 1.0;
  const Matrix6 Lg_inverse = lower_inverse(Lg);  // R⁻¹ = Lg⁻ᵀ
  const Matrix6 M = Lg_inverse.transpose().lazyProduct(c_minus_identity.lazyProduct(Lg_inverse).eval());
  MutableMap<N, 6> W(data.weighted_task.data(), nA + nB, 6);  // Jᵀ M (scratch: H formed whole writes its own)
  W.noalias() = ConstMap<6, N>(jacobian.data(), 6, nA + nB).transpose().lazyProduct(M);
  MutableMap<N, N> F(data.objective_factor.data(), nA + nB, nA + nB);
  F.leftCols(nA).noalias() = W.lazyProduct(z_A);
  F.rightCols(nB).noalias() = W.lazyProduct(z_B);
  for (int c = 0; c < nA; ++c) {
    for (int r = c; r < nA; ++r) F(r, c) += cholesky_A(r, c);
  }
  for (int c = 0; c < nB; ++c) {
    for (int r = c; r < nB; ++r) F(nA + r, nA + c) += cholesky_B(r, c);
  }
  return true;
}

}  // namespace

namespace {

// The objective of the cycle: the factor F, and H whole only where F is not there.
template <int Ni, int N>
void objective_and_factor(const RelativeData& relative, ConstraintData& data) {
  data.has_objective_factor = objective_factor<Ni>(relative.cholesky_A, relative.cholesky_B, relative.half_solved_j_A,
                                                   relative.half_solved_j_B, relative.op.jacobian, data);
  if (data.has_objective_factor) {
    objective_diagonal<N>(data.task_metric, data);
  } else {
    objective<N>(data.task_metric, data.task_map, data.inverse_inertia, data.weighted_task, data.problem.H);
  }
}

// The 7 + 7 arms' blocks, objective and factor in one kernel (RELDYN_KERNEL: flattened, and cloned
// for the CPUs with FMA).
RELDYN_KERNEL void objective_blocks_7(const RelativeData& relative, ConstraintData& data) {
  arm_blocks<7>(relative.cholesky_A, relative.cholesky_reciprocal_A, relative.half_solved_j_A, 0, data);
  arm_blocks<7>(relative.cholesky_B, relative.cholesky_reciprocal_B, relative.half_solved_j_B, 7, data);
  objective_and_factor<7, 14>(relative, data);
}

std::vector<std::array<int, 2>> distance_pairs(const ConstraintConfig& c) {
  return c.arm_distance ? capsule_pairs(c.geometry, c.arm_distance_pairs) : std::vector<std::array<int, 2>>{};
}

qp::Sizes qp_sizes(const ConstraintConfig& c, int n) {
  return qp::Sizes{n, 0, n + static_cast<int>(distance_pairs(c).size())};
}

// The cycle reads neither the solution's objective nor its violation (qp::objective() and
// qp::violation() give them on request).
qp::Settings cycle_settings() {
  qp::Settings s;
  s.evaluate = false;
  return s;
}

}  // namespace

ConstraintData::ConstraintData(const ConstraintConfig& config, int dof_A, int dof_B)
    : problem(qp_sizes(config, dof_A + dof_B)),
      solver(qp_sizes(config, dof_A + dof_B), cycle_settings()),
      first_extra_row(dof_A + dof_B),
      inverse_cholesky(MatrixX::Zero(dof_A + dof_B, dof_A + dof_B)),
      inverse_inertia(MatrixX::Zero(dof_A + dof_B, dof_A + dof_B)),
      task_map(Matrix6X::Zero(6, dof_A + dof_B)),
      task_metric(Matrix6::Zero()),
      weighted_task(MatrixX6::Zero(dof_A + dof_B, 6)),
      objective_factor(MatrixX::Zero(dof_A + dof_B, dof_A + dof_B)),
      drift(VectorX::Zero(dof_A + dof_B)),
      free_acceleration(VectorX::Zero(dof_A + dof_B)),
      tau_unconstrained(VectorX::Zero(dof_A + dof_B)),
      tau_previous(VectorX::Constant(dof_A + dof_B, std::numeric_limits<double>::quiet_NaN())),
      previous_acceleration(VectorX::Zero(dof_A + dof_B)),
      q_ahead(VectorX::Zero(dof_A + dof_B)),
      dq_ahead(VectorX::Zero(dof_A + dof_B)),
      joint_scratch(Eigen::ArrayXXd::Zero(dof_A + dof_B, 6)) {
  if (config.arm_distance) arm_distance = ArmDistanceData(config.geometry, config.arm_distance_pairs);
  contact_torque = VectorX::Zero(dof_A + dof_B);
  external_torque = VectorX::Zero(dof_A + dof_B);
}

void check_constraint_config(const ConstraintConfig& c, const VectorX& torque_limit, int dof) {
  const auto need = [dof](bool on, const VectorX& v, const char* family, const char* what) {
    if (on && v.size() != dof)
      throw Error(std::string("controller: '") + family + "' needs " + what + " (" + std::to_string(dof) +
                  " values, got " + std::to_string(v.size()) + ")");
  };
  need(c.joint_position, c.joint_lower, "constraint_joint_position", "joint_lower");
  need(c.joint_position, c.joint_upper, "constraint_joint_position", "joint_upper");
  need(c.joint_velocity, c.joint_velocity_limit, "constraint_joint_velocity", "joint_velocity_limit");
  need(c.torque, torque_limit, "constraint_torque", "torque_limit");
  if (c.joint_position) {
    for (int i = 0; i < dof; ++i) {
      if (!(c.joint_upper(i) - c.joint_lower(i) > 2.0 * c.margin_rad))
        throw Error("controller: 'constraint_position_margin_rad' leaves no room in joint " + std::to_string(i + 1) +
                    "'s limits");
    }
  }
  if (!(c.velocity_fraction > 0.0 && c.velocity_fraction <= 1.0))
    throw Error("controller: 'constraint_velocity_fraction' must be in (0, 1]");
  if (!(c.deceleration_share > 0.0 && c.deceleration_share <= 1.0))
    throw Error("controller: 'constraint_deceleration_share' must be in (0, 1]");
  if (!(c.approach_s >= 0.0 && std::isfinite(c.approach_s)))
    throw Error("controller: 'constraint_position_approach_s' must be finite and >= 0 (0: off)");
  if (!(c.latency_cycles >= 0.0 && c.latency_cycles <= 10.0))
    throw Error("controller: 'constraint_latency_cycles' must be in [0, 10]");
  if (c.arm_distance) {
    if (c.geometry.empty() || c.geometry.chains[0].dof + c.geometry.chains[1].dof != dof)
      throw Error("controller: 'constraint_arm_distance' needs the arms' capsules, fitted to their URDFs' collision "
                  "geometry (a scenario's setup gives them)");
    if (!(c.arm_distance_min_m >= 0.0) || !std::isfinite(c.arm_distance_min_m))
      throw Error("controller: 'constraint_arm_distance_min_m' must be finite and >= 0");
    if (!(c.arm_distance_omega > 0.0) || !std::isfinite(c.arm_distance_omega))
      throw Error("controller: 'constraint_arm_distance_omega' must be finite and > 0");
    capsule_pairs(c.geometry, c.arm_distance_pairs);  // names every pair's links
  }
  if (!(c.task_weight >= 1.0) || !std::isfinite(c.task_weight))
    throw Error("controller: 'constraint_task_weight' must be finite and >= 1");
  if (!(c.task_force_weight >= 1.0) || !std::isfinite(c.task_force_weight))
    throw Error("controller: 'constraint_task_force_weight' must be finite and >= 1");
}

void reset_constraints(ConstraintData& data) {
  data.infeasible = false;
  data.active = data.iterations = 0;
  data.infeasible_cycles = 0;
  data.active_max = data.iterations_max = 0;
  data.solver.forget_active_set();
  data.tau_previous.setConstant(std::numeric_limits<double>::quiet_NaN());  // none yet
  data.external_torque.setZero();
  std::fill(data.arm_distance.keep.begin(), data.arm_distance.keep.end(), 0);
}

namespace {

// The distance pairs whose rows the last solution holds active: rows from the start of the next
// cycle (ArmDistanceData::keep), where the solver's reuse of its active set looks for them.
void keep_active_pairs(ConstraintData& data) {
  std::vector<unsigned char>& keep = data.arm_distance.keep;
  std::fill(keep.begin(), keep.end(), 0);
  const int* ids = data.solver.active_set();
  const int rows = static_cast<int>(data.problem.lower.size());
  for (int i = 0; i < data.solver.result().active; ++i) {
    const int pair = ids[i] / 2 - data.first_extra_row;  // ids below 2 × rows are rows' sides
    if (ids[i] < 2 * rows && pair >= 0) keep[static_cast<std::size_t>(pair)] = 1;
  }
}

// Rows: the joint accelerations A⁻¹ δτ within what the position and velocity limits allow.
void joint_rows(const ConstraintConfig& c, double dt, const VectorX& torque_limit, Eigen::Index nA,
                const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq, ConstraintData& data) {
  qp::Problem& p = data.problem;
  const Eigen::Index n = q.size(), nB = n - nA;
  // A⁻¹'s diagonal blocks (the rest of these rows stays the constructor's zeros).
  p.A.topLeftCorner(nA, nA) = data.inverse_inertia.topLeftCorner(nA, nA);
  p.A.block(nA, nA, nB, nB) = data.inverse_inertia.bottomRightCorner(nB, nB);
  auto lo = data.joint_scratch.col(0), hi = data.joint_scratch.col(1), decel = data.joint_scratch.col(2),
       room = data.joint_scratch.col(3), a = data.joint_scratch.col(4), b = data.joint_scratch.col(5);
  lo.setConstant(-kInf);
  hi.setConstant(kInf);
  if (c.joint_position) {
    if (torque_limit.size() == n) {
      const auto limit = torque_limit.array();
      const auto spare = (limit - data.drift.array().abs()).max(0.05 * limit);
      decel = c.deceleration_share * spare * data.inverse_inertia.diagonal().array();
    } else {
      decel.setConstant(kInf);
    }
    room = (c.joint_upper.array() - c.margin_rad) - q.array();
    accelerations_towards_limits(room, dq.array(), dt, decel, c.approach_s, hi, a, b);
    room = q.array() - (c.joint_lower.array() + c.margin_rad);  // towards the lower limit at −q̇
    accelerations_towards_limits(room, -dq.array(), dt, decel, c.approach_s, lo, a, b);
    lo = -lo;
  }
  if (c.joint_velocity) {
    const auto v = c.velocity_fraction * c.joint_velocity_limit.array();
    hi = hi.min((v - dq.array()) / dt);
    lo = lo.max((-v - dq.array()) / dt);
  }
  p.lower.head(n) = lo.matrix() - data.free_acceleration;
  p.upper.head(n) = hi.matrix() - data.free_acceleration;
}

}  // namespace

void constrain_torques(const ConstraintConfig& c, double rate_hz, const VectorX& torque_limit, const ArmTerms& arm_A,
                       const ArmTerms& arm_B, const RelativeData& relative, const Matrix6& motion_axes, const Eigen::Ref<const VectorX>& q,
                       const Eigen::Ref<const VectorX>& dq, const VectorX& tau_friction, VectorX& tau_requested,
                       ConstraintData& data) {
  const int nA = arm_A.dof(), nB = arm_B.dof(), n = nA + nB;
  const double dt = 1.0 / rate_hz;
  task_metric(c, motion_axes, relative.op.inertia, data.task_metric);
  // The arms' Cholesky factors of this cycle's operational space: A⁻¹ and J A⁻¹ without a new
  // factorisation. Fixed sizes at 7 + 7, where Eigen unrolls the small products.
  if (nA == 7 && nB == 7) {
    objective_blocks_7(relative, data);
  } else {
    arm_blocks<Eigen::Dynamic>(relative.cholesky_A, relative.cholesky_reciprocal_A, relative.half_solved_j_A, 0, data);
    arm_blocks<Eigen::Dynamic>(relative.cholesky_B, relative.cholesky_reciprocal_B, relative.half_solved_j_B, nA, data);
    objective_and_factor<Eigen::Dynamic, Eigen::Dynamic>(relative, data);
  }
  data.drift.head(nA) = arm_A.coriolis + arm_A.gravity;
  data.drift.tail(nB) = arm_B.coriolis + arm_B.gravity;
  data.drift += tau_friction;
  if (c.external_torque) {
    // Every row's q̈ = A⁻¹(τ − drift) then counts the push and the tool's measured contact; the
    // distance rows, which count the contact by themselves, are given none.
    data.drift -= data.external_torque;
    data.drift += data.contact_torque;
    data.contact_torque.setZero();
  }
  data.tau_unconstrained = tau_requested - data.drift;  // scratch for the product
  block_product(data.inverse_inertia, nA, data.tau_unconstrained, data.free_acceleration);
  data.tau_unconstrained = tau_requested;

  qp::Problem& p = data.problem;
  p.g.setZero();  // the unconstrained minimum is δτ = 0
  // With latency, the bounds hold for the state the command will meet: the present one moved on
  // under the previous command (none yet: constant velocity).
  data.q_ahead = q;
  data.dq_ahead = dq;
  if (c.latency_cycles > 0.0) {
    const double t = c.latency_cycles * dt;
    if (all_finite(data.tau_previous)) {
      data.tau_unconstrained = data.tau_previous - data.drift;  // scratch for the product
      block_product(data.inverse_inertia, nA, data.tau_unconstrained, data.previous_acceleration);
      data.tau_unconstrained = tau_requested;
    } else {
      data.previous_acceleration.setZero();
    }
    data.q_ahead += t * dq + (0.5 * t * t) * data.previous_acceleration;
    data.dq_ahead += t * data.previous_acceleration;
  }
  joint_rows(c, dt, torque_limit, nA, data.q_ahead, data.dq_ahead, data);
  const bool lazy_pairs = c.arm_distance && !c.arm_distance_every_pair;
  if (lazy_pairs)
    arm_distance_pairs(c.geometry, c.arm_distance_min_m, c.arm_distance_omega, data.q_ahead, data.dq_ahead,
                       data.inverse_inertia, data.free_acceleration, data.contact_torque, n, p, data.arm_distance,
                       c.arm_distance_bound);
  else if (c.arm_distance)
    arm_distance_rows(c.geometry, c.arm_distance_min_m, c.arm_distance_omega, data.q_ahead, data.dq_ahead,
                      data.inverse_inertia, data.free_acceleration, data.contact_torque, n, p, data.arm_distance);
  if (c.torque && torque_limit.size() == n) {
    p.x_lower = -torque_limit - tau_requested;
    p.x_upper = torque_limit - tau_requested;
  }

  // The pairs the free acceleration keeps clear are no rows; a solution that brings one into
  // its barrier gets its row and the solver goes on from its solution, until none is violated: then it
  // is the solution with every pair a row (least violation too: an absent row that holds adds
  // no slack). Each round adds a row, so the rounds are bounded.
  int iterations = 0;
  const auto solve = [&data, &p]() -> const qp::Result& {
    return data.has_objective_factor ? data.solver.solve(p, data.objective_factor) : data.solver.solve(p);
  };
  const qp::Result* solved_result = &solve();
  iterations += solved_result->iterations;
  while (lazy_pairs &&
         (solved_result->status == qp::Status::optimal || solved_result->status == qp::Status::least_violation) &&
         arm_distance_add_violated(c.geometry, solved_result->x, data.inverse_inertia, n, p, data.arm_distance) > 0) {
    // The solver goes on from the last solution with the new rows (rows added to infeasible
    // rows are infeasible: it stays in the least-violation problem).
    solved_result = &data.solver.solve_with_added_rows(p, data.has_objective_factor ? &data.objective_factor : nullptr);
    iterations += solved_result->iterations;
  }
  const qp::Result& r = *solved_result;
  if (lazy_pairs) keep_active_pairs(data);
  data.status = r.status;
  data.iterations = iterations;
  data.active = r.active;
  const bool solved = r.status == qp::Status::optimal || r.status == qp::Status::least_violation;
  data.infeasible = r.status != qp::Status::optimal;
  if (solved) tau_requested += r.x;
  data.tau_previous = tau_requested;
  if (torque_limit.size() == n) data.tau_previous = data.tau_previous.cwiseMax(-torque_limit).cwiseMin(torque_limit);
  if (data.infeasible) ++data.infeasible_cycles;
  data.active_max = std::max(data.active_max, data.active);
  data.iterations_max = std::max(data.iterations_max, data.iterations);
}

MatrixX objective_matrix(const ConstraintData& data) {
  const Eigen::Index n = data.task_map.cols();
  if (data.inverse_inertia.rows() != n || data.problem.H.rows() != n) {
    throw Error("objective_matrix: the constraint data is not sized for " + std::to_string(n) + " joints");
  }
  if (!data.has_objective_factor) return data.problem.H;  // the cycle formed it whole
  MatrixX6 weighted(n, 6);
  MatrixX H(n, n);
  objective<Eigen::Dynamic>(data.task_metric, data.task_map, data.inverse_inertia, weighted, H);
  return H;
}

}  // namespace reldyn
