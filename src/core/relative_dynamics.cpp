#include "reldyn/core/relative_dynamics.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <string>

#include "reldyn/core/error.hpp"

namespace reldyn {

namespace {

// Rotates both 3-row halves of a 6-row block: [R 0; 0 R] X.
template <typename In, typename Out>
void rotate_halves(const Matrix3& R, const Eigen::MatrixBase<In>& in, Eigen::MatrixBase<Out> const& out_) {
  auto& out = const_cast<Eigen::MatrixBase<Out>&>(out_);
  out.template topRows<3>().noalias() = R * in.template topRows<3>();
  out.template bottomRows<3>().noalias() = R * in.template bottomRows<3>();
}

// Q_A J (eq. 2) with a = R_Aᵀ J_lin, b = R_Aᵀ J_ang already in `out`:
// −Ψ [a; b] = [−a + p × b; −b], or [−a; −b] for Ψ = I.
template <typename Out>
void apply_minus_psi(const Vector3& p, bool identity_wrench, Eigen::MatrixBase<Out> const& out_) {
  auto& out = const_cast<Eigen::MatrixBase<Out>&>(out_);
  for (Eigen::Index c = 0; c < out.cols(); ++c) {
    const Vector3 b = out.col(c).template tail<3>();
    if (identity_wrench) {
      out.col(c).template head<3>() = -out.col(c).template head<3>();
    } else {
      out.col(c).template head<3>() = p.cross(b) - out.col(c).template head<3>();
    }
    out.col(c).template tail<3>() = -b;
  }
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

}  // namespace

RelativeModel::RelativeModel(int dof_A, int dof_B, const Pose& mounting)
    : dof_A_(dof_A), dof_B_(dof_B), mounting_(mounting) {
  if (dof_A < 1 || dof_B < 1) throw Error("each arm needs at least one joint");
}

RelativeData::RelativeData(const RelativeModel& model)
    : position(Vector3::Zero()),
      rotation(Matrix3::Identity()),
      velocity(Vector6::Zero()),
      jacobian(Matrix6X::Zero(6, model.dof())),
      jacobian_identity_wrench(Matrix6X::Zero(6, model.dof())),
      jdot_qdot(Vector6::Zero()),
      jdot_qdot_identity_wrench(Vector6::Zero()),
      inertia_factor_A(model.dof_A()),
      inertia_factor_B(model.dof_B()),
      minv_jt_A(MatrixX6::Zero(model.dof_A(), 6)),
      minv_jt_B(MatrixX6::Zero(model.dof_B(), 6)) {
  op.jacobian = Matrix6X::Zero(6, model.dof());
  op.jdot_qdot.setZero();
  op.inertia.setZero();
  op.dc_inverse = MatrixX6::Zero(model.dof(), 6);
}

void compute_relative_kinematics(const RelativeModel& model, const ArmTerms& arm_A,
                                 const ArmTerms& arm_B, const Eigen::Ref<const VectorX>& dq,
                                 RelativeData& data) {
  check_arm_sizes(model, arm_A, arm_B);
  if (dq.size() != model.dof()) {
    throw Error("dq has " + std::to_string(dq.size()) + " entries, the dual arm has " +
                std::to_string(model.dof()) + " joints");
  }
  const int nA = model.dof_A();
  const int nB = model.dof_B();
  const Matrix3& R_14 = model.mounting().rotation;
  const Vector3& p_14 = model.mounting().position;
  const Matrix3 R_A_t = arm_A.tip.rotation.transpose();  // 2R1
  const Matrix3 R_24 = R_A_t * R_14;                     // 2R4

  data.position.noalias() = R_A_t * (p_14 + R_14 * arm_B.tip.position - arm_A.tip.position);
  data.rotation.noalias() = R_24 * arm_B.tip.rotation;

  // J_R = [Q_A J_A, Q_B J_B] and J'_R, sharing the rotated blocks.
  auto JA = data.jacobian.leftCols(nA);
  auto JB = data.jacobian.rightCols(nB);
  rotate_halves(R_A_t, arm_A.jacobian, JA);
  rotate_halves(R_24, arm_B.jacobian, JB);
  data.jacobian_identity_wrench = data.jacobian;
  apply_minus_psi(data.position, false, JA);
  apply_minus_psi(data.position, true, data.jacobian_identity_wrench.leftCols(nA));

  data.velocity.noalias() = data.jacobian * dq;

  // Drift J̇_R q̇ (docs/relative-dynamics.md): with ω = R_Aᵀ ω_A and v_A2 = R_Aᵀ v_A,
  //   Q̇_A J_A q̇_A = [v_R × ω + ω × v_A2; 0],   Q̇'_A J_A q̇_A = [ω × v_A2; 0],
  //   Q̇_B J_B q̇_B = −[ω × (R_24 v_B); ω × (R_24 ω_B)],
  // plus Q_A (J̇q̇)_A + Q_B (J̇q̇)_B.
  const Vector6 twist_A = arm_A.jacobian * dq.head(nA);
  const Vector6 twist_B = arm_B.jacobian * dq.tail(nB);
  const Vector3 omega = R_A_t * twist_A.tail<3>();
  const Vector3 v_A2 = R_A_t * twist_A.head<3>();
  const Vector3 v_B2 = R_24 * twist_B.head<3>();
  const Vector3 w_B2 = R_24 * twist_B.tail<3>();
  const Vector3 v_R = data.velocity.head<3>();

  Vector6 acc_A;  // Q_A (J̇q̇)_A, via the same −Ψ rotation as the Jacobian
  rotate_halves(R_A_t, arm_A.jdot_qdot, acc_A);
  Vector6 acc_A_identity = -acc_A;
  apply_minus_psi(data.position, false, acc_A);
  Vector6 acc_B;
  rotate_halves(R_24, arm_B.jdot_qdot, acc_B);
  acc_B.head<3>() -= omega.cross(v_B2);
  acc_B.tail<3>() -= omega.cross(w_B2);

  data.jdot_qdot = acc_A + acc_B;
  data.jdot_qdot.head<3>() += v_R.cross(omega) + omega.cross(v_A2);
  data.jdot_qdot_identity_wrench = acc_A_identity + acc_B;
  data.jdot_qdot_identity_wrench.head<3>() += omega.cross(v_A2);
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

void factor_inertia(const ArmTerms& arm, const char* name, Eigen::LLT<MatrixX>& factor) {
  factor.compute(arm.inertia);
  if (factor.info() != Eigen::Success) {
    throw Error(std::string("joint inertia of arm ") + name + " is not positive definite");
  }
}

}  // namespace

void compute_operational_space(const RelativeModel& model, const ArmTerms& arm_A,
                               const ArmTerms& arm_B, const OperationalSpaceOptions& options,
                               RelativeData& data) {
  check_arm_sizes(model, arm_A, arm_B);
  const int nA = model.dof_A();
  const int nB = model.dof_B();
  const bool identity = options.jacobian == RelativeJacobian::identity_wrench;
  data.op_options = options;
  data.op.jacobian = identity ? data.jacobian_identity_wrench : data.jacobian;
  data.op.jdot_qdot = identity ? data.jdot_qdot_identity_wrench : data.jdot_qdot;

  // A_i⁻¹ (Q_i J_i)ᵀ per arm, from one Cholesky factorisation of each arm's inertia.
  factor_inertia(arm_A, "A", data.inertia_factor_A);
  factor_inertia(arm_B, "B", data.inertia_factor_B);
  data.minv_jt_A = data.op.jacobian.leftCols(nA).transpose();
  data.inertia_factor_A.solveInPlace(data.minv_jt_A);
  data.minv_jt_B = data.op.jacobian.rightCols(nB).transpose();
  data.inertia_factor_B.solveInPlace(data.minv_jt_B);

  if (options.inertia == InertiaFormula::exact) {
    // Inverse inertias of the two arms add (compliances in series); one 6x6 inverse combines them.
    Matrix6 inverse_inertia;
    inverse_inertia.noalias() = data.op.jacobian.leftCols(nA) * data.minv_jt_A;
    inverse_inertia.noalias() += data.op.jacobian.rightCols(nB) * data.minv_jt_B;
    const Eigen::LLT<Matrix6> factor(inverse_inertia);
    constexpr double kMinReciprocalCondition = 1e-12;
    if (factor.info() != Eigen::Success || factor.rcond() < kMinReciprocalCondition) {
      throw Error("relative Jacobian is singular here: the relative task-space inertia does not exist");
    }
    data.op.inertia = factor.solve(Matrix6::Identity());
  } else {
    paper_relative_inertia(model, arm_A, arm_B, options.jacobian, data.op.inertia);
  }

  // J̄ = A_T⁻¹ Jᵀ Λ, per arm.
  data.op.dc_inverse.topRows(nA).noalias() = data.minv_jt_A * data.op.inertia;
  data.op.dc_inverse.bottomRows(nB).noalias() = data.minv_jt_B * data.op.inertia;
}

void paper_relative_inertia(const RelativeModel& model, const ArmTerms& arm_A,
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
  projector.setIdentity();
  projector.noalias() -= data.op.jacobian.transpose() * data.op.dc_inverse.transpose();
}

void task_wrench_torque(const ArmTerms& arm_A, const ArmTerms& arm_B, RelativeData& data,
                        const Vector6& wrench, const Eigen::Ref<const VectorX>& tau0,
                        Eigen::Ref<VectorX> tau) {
  const Eigen::Index n = data.op.jacobian.cols();
  const int nA = arm_A.dof();
  const int nB = arm_B.dof();
  if (tau.size() != n) throw Error("tau must have " + std::to_string(n) + " entries");
  if (tau0.size() != 0 && tau0.size() != n) {
    throw Error("tau0 has " + std::to_string(tau0.size()) + " entries, expected " + std::to_string(n));
  }
  tau.noalias() = data.op.jacobian.transpose() * wrench;
  tau.head(nA) += arm_A.coriolis + arm_A.gravity;
  tau.tail(nB) += arm_B.coriolis + arm_B.gravity;
  if (tau0.size() != 0) {
    // Nᵀ τ0 = τ0 − Jᵀ (J̄ᵀ τ0): two thin products instead of the n x n projector.
    Vector6 task_part;
    task_part.noalias() = data.op.dc_inverse.transpose() * tau0;
    tau += tau0;
    tau.noalias() -= data.op.jacobian.transpose() * task_part;
  }
}

void relative_torque(const ArmTerms& arm_A, const ArmTerms& arm_B, RelativeData& data,
                     const Vector6& u, const Eigen::Ref<const VectorX>& tau0,
                     Eigen::Ref<VectorX> tau) {
  const Vector6 wrench = data.op.inertia * (u - data.op.jdot_qdot);
  task_wrench_torque(arm_A, arm_B, data, wrench, tau0, tau);
}

}  // namespace reldyn
