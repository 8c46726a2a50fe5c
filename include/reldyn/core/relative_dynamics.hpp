/// @file
/// Modular relative dynamics of a dual arm (Pinocchio-style model/data split).
///
/// Frames (see docs/frames.md): {1} base of arm A (reference arm), {2} tip of A, {3} tip of B
/// (tool arm), {4} base of B. The relative task is the pose of {3} in {2}:
///   position 2p3 = R_Aᵀ (1p4 + 1R4 p_B − p_A),  rotation 2R3 = R_Aᵀ 1R4 R_B,
/// and the relative twist J_R q̇ = [d/dt 2p3; ω_23], both expressed in {2}. The joint vector is
/// q = [q_A; q_B]. Every quantity is assembled from the two arms' own ArmTerms and the fixed
/// mounting (1R4, 1p4): no combined model of the dual arm is ever needed.
///
/// Usage, once per control cycle:
///   compute_relative_kinematics(model, terms_A, terms_B, dq, data);
///   compute_operational_space(model, terms_A, terms_B, options, data);
///   relative_torque(model, terms_A, terms_B, data, u, tau0, tau);
#pragma once

#include <array>
#include <utility>

#include "reldyn/core/arm_model.hpp"
#include "reldyn/core/names.hpp"

namespace reldyn {

/// Which relative Jacobian the operational-space quantities are built on.
enum class RelativeJacobian {
  relative,         ///< J_R (eq. 1) with the wrench transformation Ψ (eq. 3): the correct one
  identity_wrench,  ///< J'_R: Ψ = I, the approximation of earlier work (paper, Experiment 2)
};

/// Which relative task-space inertia Λ_R is used.
enum class InertiaFormula {
  exact,  ///< (J_R A_T⁻¹ J_Rᵀ)⁻¹ = (Σ_i Q_i J_i A_i⁻¹ J_iᵀ Q_iᵀ)⁻¹: the operational-space inertia
  paper,  ///< eq. 17, Σ_i Q_i⁻ᵀ J_i⁺ᵀ A_i J_i⁺ Q_i⁻¹: reproduces the paper, not a true inertia
};

/// What the exact inertia does where Λ⁻¹ = J A_T⁻¹ Jᵀ is (nearly) singular, i.e. where the
/// relative Jacobian loses rank (docs/reliability.md). σ denotes the eigenvalues of Λ⁻¹
/// (1/kg along translations, 1/(kg·m²) along rotations) and σ_min
/// OperationalSpaceOptions::min_eigenvalue; with either regularisation ‖Λ‖₂ ≤ 1/σ_min, so the
/// task wrench Λ (u − J̇q̇) stays bounded for a bounded command.
enum class SingularityHandling {
  none,    ///< Λ = (Λ⁻¹)⁻¹ exactly; throws reldyn::Error where Λ⁻¹ is singular (rcond₁ < 1e-12)
  clamp,   ///< Λ = V diag(1 / max(σ, σ_min)) Vᵀ: exact wherever every σ ≥ σ_min; costs a 6x6
           /// eigen-decomposition only in cycles where 1/‖Λ‖₁ < σ_min (near a singularity)
  damped,  ///< Λ = (Λ⁻¹ + σ_min I)⁻¹: smooth everywhere, biased everywhere (relative error ≈ σ_min/σ)
};

template <>
struct EnumNames<RelativeJacobian> {
  static constexpr const char* what = "jacobian";
  static constexpr std::array<std::pair<RelativeJacobian, const char*>, 2> table{
      {{RelativeJacobian::relative, "relative"}, {RelativeJacobian::identity_wrench, "identity_wrench"}}};
};
template <>
struct EnumNames<InertiaFormula> {
  static constexpr const char* what = "inertia";
  static constexpr std::array<std::pair<InertiaFormula, const char*>, 2> table{
      {{InertiaFormula::exact, "exact"}, {InertiaFormula::paper, "paper"}}};
};
template <>
struct EnumNames<SingularityHandling> {
  static constexpr const char* what = "singularity";
  static constexpr std::array<std::pair<SingularityHandling, const char*>, 3> table{
      {{SingularityHandling::none, "none"}, {SingularityHandling::clamp, "clamp"}, {SingularityHandling::damped, "damped"}}};
};

struct OperationalSpaceOptions {
  RelativeJacobian jacobian = RelativeJacobian::relative;
  InertiaFormula inertia = InertiaFormula::exact;
  /// Fill op.dc_inverse (J̄). The torque functions do not need it; a control cycle saves about
  /// a third of compute_operational_space without it. null_space_projector() needs it.
  bool dc_inverse = true;
  /// Exact inertia only (the paper's eq. 17 uses pseudoinverses and never throws).
  SingularityHandling singularity = SingularityHandling::none;
  /// σ_min for clamp and damped: finite and > 0. The default bounds the task-space inertia by
  /// 1000 kg (kg·m²); on the dual LWR 4+ σ ≥ 0.068 over 300 random configurations (docs/reliability.md).
  double min_eigenvalue = 1e-3;
};

/// The constant part: arm sizes and how B's base is mounted in A's base.
class RelativeModel {
 public:
  /// mounting: pose of {4} (B's base) in {1} (A's base), i.e. 1R4 and 1p4.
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

/// Jacobian, inertia and dynamically consistent inverse of one task, bundled (cf. SAI2).
struct OperationalSpaceMatrices {
  Matrix6X jacobian;     ///< J (6 x n): J_R or J'_R, per OperationalSpaceOptions::jacobian
  Vector6 jdot_qdot;     ///< J̇ q̇ of that Jacobian
  Vector6 velocity;      ///< J q̇ of that Jacobian
  Matrix6 inertia;       ///< Λ (6 x 6), per OperationalSpaceOptions::inertia
  MatrixX6 dc_inverse;   ///< J̄ = A_T⁻¹ Jᵀ Λ (n x 6), the dynamically consistent inverse (eq. 8)
  /// Exact inertia: the 1-norm condition number ‖Λ⁻¹‖₁ ‖Λ‖₁ of the model's own (unregularised)
  /// Λ⁻¹, within a factor 6 of the 2-norm one; kMaxConditionNumber where Λ⁻¹ is not positive
  /// definite. 0 for the paper's formula.
  double condition_number = 0.0;
  /// True when the singularity handling changed Λ in the last compute_operational_space().
  bool regularised = false;
};

/// The largest condition_number reported (1/ε of double): "numerically singular".
inline constexpr double kMaxConditionNumber = 4.503599627370496e15;
/// Above this condition number of Λ⁻¹ the exact Λ does not exist (SingularityHandling::none throws).
inline constexpr double kSingularConditionNumber = 1e12;

/// The workspace: every output and every scratch buffer, sized once for a model, so that the
/// per-cycle functions below never allocate.
struct RelativeData {
  explicit RelativeData(const RelativeModel& model);

  /// Relative kinematics (compute_relative_kinematics).
  Vector3 position;                    ///< 2p3, in {2}
  Matrix3 rotation;                    ///< 2R3
  Vector6 velocity;                    ///< J_R q̇ = [d/dt 2p3; ω_23], in {2}
  Vector6 velocity_identity_wrench;    ///< J'_R q̇
  Vector6 tip_twist_A, tip_twist_B;    ///< J_i q̇_i: each tip's twist [v; ω] in its own base frame
  Matrix6X jacobian;                   ///< J_R = [Q_A J_A, Q_B J_B] (6 x n)
  Matrix6X jacobian_identity_wrench;   ///< J'_R (Ψ = I)
  Vector6 jdot_qdot;                   ///< J̇_R q̇
  Vector6 jdot_qdot_identity_wrench;   ///< J̇'_R q̇

  /// Operational space of the chosen Jacobian and inertia (compute_operational_space).
  OperationalSpaceMatrices op;
  OperationalSpaceOptions op_options;

  /// Scratch, per arm: the Cholesky factor L_i of A_i = L_i L_iᵀ (lower triangle) and 1 / diag(L_i)
  /// (each solve with L_i reuses them instead of dividing again), the half-solved Jacobian
  /// (Q_i J_i) L_i⁻ᵀ (6 x n_i) of op.jacobian, and a joint-space vector.
  MatrixX cholesky_A, cholesky_B;
  VectorX cholesky_reciprocal_A, cholesky_reciprocal_B;
  Matrix6X half_solved_j_A, half_solved_j_B;
  VectorX joint_scratch;
};

/// Fills position, rotation, both velocities, both Jacobians, both drift terms and the tips'
/// twists. dq = [q̇_A; q̇_B].
void compute_relative_kinematics(const RelativeModel& model, const ArmTerms& arm_A,
                                 const ArmTerms& arm_B, const Eigen::Ref<const VectorX>& dq,
                                 RelativeData& data);

/// Fills data.op for the chosen Jacobian and inertia formula. Needs the kinematics first.
/// Throws reldyn::Error if an arm's joint inertia is not positive definite, or (exact
/// formula, SingularityHandling::none) if the relative Jacobian has lost rank so that Λ does
/// not exist, or if min_eigenvalue is not finite and > 0 for clamp/damped.
void compute_operational_space(const RelativeModel& model, const ArmTerms& arm_A,
                               const ArmTerms& arm_B, const OperationalSpaceOptions& options,
                               RelativeData& data);

/// Λ_R of the paper's eq. (17) for the chosen Jacobian, written into `inertia`. Uses
/// pseudoinverses, so it exists at arm singularities (where it is not an inertia either).
void paper_relative_inertia(const RelativeModel& model, const ArmTerms& arm_A,
                            const ArmTerms& arm_B, RelativeJacobian jacobian, Matrix6& inertia);

/// Nᵀ = I − Jᵀ J̄ᵀ ((n x n)) of data.op: torques through it cause no relative acceleration.
/// Needs J̄ (OperationalSpaceOptions::dc_inverse).
void null_space_projector(const RelativeData& data, Eigen::Ref<MatrixX> projector);

/// Joint torques for a task wrench F in {2} ([force; moment]) plus a null-space torque τ0:
///   τ = Jᵀ F + Nᵀ τ0 + h + g. tau0 may be empty (= 0). Nᵀ τ0 = τ0 − Jᵀ Λ J A_T⁻¹ τ0 is applied
/// through the per-arm Cholesky factors, without forming Nᵀ or needing J̄.
void task_wrench_torque(const ArmTerms& arm_A, const ArmTerms& arm_B, RelativeData& data,
                        const Vector6& wrench, const Eigen::Ref<const VectorX>& tau0,
                        Eigen::Ref<VectorX> tau);

/// The paper's eq. (6) with the operational-space drift term: for a commanded relative
/// acceleration u, F = Λ (u − J̇ q̇) and τ as in task_wrench_torque. With the exact inertia
/// and a perfect model the closed loop gives ẍ_R = J q̈ + J̇ q̇ = u.
void relative_torque(const ArmTerms& arm_A, const ArmTerms& arm_B, RelativeData& data,
                     const Vector6& u, const Eigen::Ref<const VectorX>& tau0,
                     Eigen::Ref<VectorX> tau);

}  // namespace reldyn
