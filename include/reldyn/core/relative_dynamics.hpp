// Modular relative dynamics of a dual arm (Pinocchio-style model/data split).
//
// Frames (see docs/frames.md): {1} base of arm A (reference arm), {2} tip of A, {3} tip of B
// (tool arm), {4} base of B. The relative task is the pose of {3} in {2}:
//   position 2p3 = R_Aᵀ (1p4 + 1R4 p_B − p_A),  rotation 2R3 = R_Aᵀ 1R4 R_B,
// and the relative twist J_R q̇ = [d/dt 2p3; ω_23], both expressed in {2}. The joint vector is
// q = [q_A; q_B]. Every quantity is assembled from the two arms' own ArmTerms and the fixed
// mounting (1R4, 1p4): no combined model of the dual arm is ever needed.
//
// Usage, once per control cycle:
//   compute_relative_kinematics(model, terms_A, terms_B, dq, data);
//   compute_operational_space(model, terms_A, terms_B, options, data);
//   relative_torque(model, terms_A, terms_B, data, u, tau0, tau);
#pragma once

#include <Eigen/Cholesky>

#include "reldyn/core/arm_model.hpp"

namespace reldyn {

// Which relative Jacobian the operational-space quantities are built on.
enum class RelativeJacobian {
  relative,         // J_R (eq. 1) with the wrench transformation Ψ (eq. 3): the correct one
  identity_wrench,  // J'_R: Ψ = I, the approximation of earlier work (paper, Experiment 2)
};

// Which relative task-space inertia Λ_R is used.
enum class InertiaFormula {
  exact,  // (J_R A_T⁻¹ J_Rᵀ)⁻¹ = (Σ_i Q_i J_i A_i⁻¹ J_iᵀ Q_iᵀ)⁻¹: the operational-space inertia
  paper,  // eq. 17, Σ_i Q_i⁻ᵀ J_i⁺ᵀ A_i J_i⁺ Q_i⁻¹: reproduces the paper, not a true inertia
};

struct OperationalSpaceOptions {
  RelativeJacobian jacobian = RelativeJacobian::relative;
  InertiaFormula inertia = InertiaFormula::exact;
};

// The constant part: arm sizes and how B's base is mounted in A's base.
class RelativeModel {
 public:
  // mounting: pose of {4} (B's base) in {1} (A's base), i.e. 1R4 and 1p4.
  RelativeModel(int dof_A, int dof_B, const Pose& mounting);

  int dof_A() const { return dof_A_; }
  int dof_B() const { return dof_B_; }
  int dof() const { return dof_A_ + dof_B_; }
  const Pose& mounting() const { return mounting_; }

 private:
  int dof_A_;
  int dof_B_;
  Pose mounting_;
};

// Jacobian, inertia and dynamically consistent inverse of one task, bundled (cf. SAI2).
struct OperationalSpaceMatrices {
  Matrix6X jacobian;     // J (6 x n): J_R or J'_R, per OperationalSpaceOptions::jacobian
  Vector6 jdot_qdot;     // J̇ q̇ of that Jacobian
  Matrix6 inertia;       // Λ (6 x 6), per OperationalSpaceOptions::inertia
  MatrixX6 dc_inverse;   // J̄ = A_T⁻¹ Jᵀ Λ (n x 6), the dynamically consistent inverse (eq. 8)
};

// The workspace: every output and every scratch buffer, sized once for a model, so that the
// per-cycle functions below never allocate.
struct RelativeData {
  explicit RelativeData(const RelativeModel& model);

  // Relative kinematics (compute_relative_kinematics).
  Vector3 position;                    // 2p3, in {2}
  Matrix3 rotation;                    // 2R3
  Vector6 velocity;                    // J_R q̇ = [d/dt 2p3; ω_23], in {2}
  Matrix6X jacobian;                   // J_R = [Q_A J_A, Q_B J_B] (6 x n)
  Matrix6X jacobian_identity_wrench;   // J'_R (Ψ = I)
  Vector6 jdot_qdot;                   // J̇_R q̇
  Vector6 jdot_qdot_identity_wrench;   // J̇'_R q̇

  // Operational space of the chosen Jacobian and inertia (compute_operational_space).
  OperationalSpaceMatrices op;
  OperationalSpaceOptions op_options;

  // Scratch: per-arm Cholesky factors of A_i and A_i⁻¹ (Q_i J_i)ᵀ.
  Eigen::LLT<MatrixX> inertia_factor_A, inertia_factor_B;
  MatrixX6 minv_jt_A, minv_jt_B;
};

// Fills position, rotation, velocity, both Jacobians and both drift terms. dq = [q̇_A; q̇_B].
void compute_relative_kinematics(const RelativeModel& model, const ArmTerms& arm_A,
                                 const ArmTerms& arm_B, const Eigen::Ref<const VectorX>& dq,
                                 RelativeData& data);

// Fills data.op for the chosen Jacobian and inertia formula. Needs the kinematics first.
// Throws reldyn::Error if an arm's joint inertia is not positive definite, or (exact
// formula) if the relative Jacobian has lost rank so that Λ does not exist.
void compute_operational_space(const RelativeModel& model, const ArmTerms& arm_A,
                               const ArmTerms& arm_B, const OperationalSpaceOptions& options,
                               RelativeData& data);

// Λ_R of the paper's eq. (17) for the chosen Jacobian, written into `inertia`. Uses
// pseudoinverses, so it exists at arm singularities (where it is not an inertia either).
void paper_relative_inertia(const RelativeModel& model, const ArmTerms& arm_A,
                            const ArmTerms& arm_B, RelativeJacobian jacobian, Matrix6& inertia);

// Nᵀ = I − Jᵀ J̄ᵀ ((n x n)) of data.op: torques through it cause no relative acceleration.
void null_space_projector(const RelativeData& data, Eigen::Ref<MatrixX> projector);

// Joint torques for a task wrench F in {2} ([force; moment]) plus a null-space torque τ0:
//   τ = Jᵀ F + Nᵀ τ0 + h + g  (Nᵀ τ0 applied without forming Nᵀ). tau0 may be empty (= 0).
void task_wrench_torque(const ArmTerms& arm_A, const ArmTerms& arm_B, RelativeData& data,
                        const Vector6& wrench, const Eigen::Ref<const VectorX>& tau0,
                        Eigen::Ref<VectorX> tau);

// The paper's eq. (6) with the operational-space drift term: for a commanded relative
// acceleration u, F = Λ (u − J̇ q̇) and τ as in task_wrench_torque. With the exact inertia
// and a perfect model the closed loop gives ẍ_R = J q̈ + J̇ q̇ = u.
void relative_torque(const ArmTerms& arm_A, const ArmTerms& arm_B, RelativeData& data,
                     const Vector6& u, const Eigen::Ref<const VectorX>& tau0,
                     Eigen::Ref<VectorX> tau);

}  // namespace reldyn
