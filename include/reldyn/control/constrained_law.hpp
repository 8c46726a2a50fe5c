/// @file
/// The constrained hybrid law (docs/constraints.md#the-constrained-law): each cycle the
/// unconstrained law's torques τ_u become the minimiser of a QP in the torque change δτ = τ − τ_u,
///
///   min ½ δτᵀ (A⁻¹ + (J A⁻¹)ᵀ S (J A⁻¹)) δτ,   S = D Λ D,   D = √(w_m − 1) Ω + √(w_f − 1) (I − Ω)
///
/// (the change of joint accelerations δq̈ = A⁻¹ δτ in the joint inertia's metric, its relative-task
/// part J δq̈ weighted by Λ_R and, on the hybrid frame's motion axes Ω, w_m = task_weight more, on
/// its force axes w_f = task_force_weight more: the relative task before the null-space posture
/// and absolute tasks; S = (w − 1) Λ_R for w_m = w_f = w), subject to the enabled limits:
///  - joint position: q stays inside [lower + margin, upper − margin] at the next sample and can
///    still stop before it at the deceleration the torque limits allow, and (approach_s) close on
///    it no faster than its room over approach_s;
///  - joint velocity: |q̇| ≤ fraction × the URDF velocity limit at the next sample;
///  - torque: |τ| ≤ torque_limit;
///  - the distance between the arms' capsules and to the torso (reldyn/control/arm_distance.hpp).
/// q̈ is predicted from the model: A⁻¹ (τ − h − g − friction compensated + τ_ext), torque held over one period
/// (1 / rate_hz); τ_ext (external_torque on, else 0): the tool's measured contact and the caller's estimate of the
/// rest (a momentum observer's). With no constraint violated by τ_u the solver takes no step: τ = τ_u.
/// Infeasible limits give the solver's least-violation torques and ConstraintData::infeasible.
/// Allocation-free.
#pragma once

#include <Eigen/Cholesky>
#include <string>

#include "reldyn/control/arm_distance.hpp"
#include "reldyn/core/arm_model.hpp"
#include "reldyn/core/relative_dynamics.hpp"
#include "reldyn/core/types.hpp"
#include "reldyn/qp/dense_qp.hpp"

namespace reldyn {

/// Which limits the law keeps, and the limits (settings "constraint_*", "joint_lower", ...; the nested form
/// `constraints: {joint_position: {margin_rad, approach_s}, ...}`: constraint_setting_key()).
struct ConstraintConfig {
  bool joint_position = false;
  double margin_rad = 0.05;         ///< kept from each position limit (rad)
  bool joint_velocity = false;
  double velocity_fraction = 0.9;   ///< of the velocity limit (0, 1]
  bool torque = false;              ///< |τ| ≤ torque_limit in the QP (else only clamped after)
  double task_weight = 10.0;        ///< w_m: the relative task's motion axes over the null-space tasks
  double task_force_weight = 1e4;   ///< w_f: its force axes over the null-space tasks
  /// Share of the torque limit left after gravity and Coriolis torques that the position limits
  /// count on to stop a joint (a_max = share × (τ_lim − |h + g|) × (A⁻¹)_ii).
  double deceleration_share = 0.5;
  /// Time constant (s) of a joint's approach to its limit minus the margin: q̇⁺ ≤ room / approach_s
  /// (a velocity damper), so that the room shrinks at most exponentially and the last cycles before
  /// the limit ask for small torque steps, which an elastic drive delivers in time and a model
  /// short of the rotor inertia gets nearly right. 0: off (the stop planned at the deceleration alone).
  double approach_s = 0.0;
  /// Control cycles between the command and its effect (FRI: 1): the bounds are taken from the
  /// state predicted that far ahead under the previous command.
  double latency_cycles = 0.0;
  /// Count the external joint torques in the predicted q̈ of every row: the tool's measured
  /// contact (−contact_torque) and the caller's estimate of the rest (ConstraintData::
  /// external_torque: a momentum observer's residual less the measured contact). A push the
  /// model does not know otherwise takes the joints past the bounds the QP planned for.
  bool external_torque = false;
  /// Per joint of both arms (arm A first): empty = the URDF's (HybridController fills them).
  VectorX joint_lower, joint_upper, joint_velocity_limit;
  /// The arms' capsules kept arm_distance_min_m apart (and from the torso): the pairs
  /// (capsule_pairs()) and the barrier's rate ω (1/s).
  bool arm_distance = false;
  double arm_distance_min_m = 0.05;
  std::string arm_distance_pairs = "auto";
  double arm_distance_omega = 10.0;
  /// Every pair a row every cycle, instead of only those whose barrier binds (the reference the
  /// law's pair selection is tested against).
  bool arm_distance_every_pair = false;
  /// Rule pairs out by a conservative bound before their closest points and rates
  /// (arm_distance_pairs()); false: every pair's computed (the reference the bound is tested against).
  bool arm_distance_bound = true;
  /// The chains and capsules (filled from the arms' URDFs: reldyn/experiment/arm_capsules.hpp).
  ArmGeometry geometry;

  bool any() const { return joint_position || joint_velocity || torque || arm_distance; }
};

/// The QP and its outputs, sized once.
struct ConstraintData {
  ConstraintData() = default;
  ConstraintData(const ConstraintConfig& config, int dof_A, int dof_B);

  /// The cycle's QP; its H is only H's diagonal when has_objective_factor (objective_matrix()).
  qp::Problem problem{qp::Sizes{1, 0, 0}};
  qp::Solver solver{qp::Sizes{1, 0, 0}};
  int first_extra_row = 0;      ///< the joint rows' count: rows appended from here on are other limits'
  MatrixX inverse_cholesky;     ///< blkdiag(L_A⁻¹, L_B⁻¹) of the arms' A_i = L_i L_iᵀ
  MatrixX inverse_inertia;      ///< A⁻¹ = blkdiag(A_A⁻¹, A_B⁻¹)
  Matrix6X task_map;            ///< J A⁻¹
  Matrix6 task_metric;          ///< S of H = A⁻¹ + (J A⁻¹)ᵀ S (J A⁻¹)
  MatrixX6 weighted_task;       ///< scratch: Jᵀ M of the factor, or (J A⁻¹)ᵀ S where H is formed whole
  MatrixX objective_factor;     ///< F with F Fᵀ = H⁻¹, from the arms' factors (the solver starts from it)
  bool has_objective_factor = false;  ///< false: J near rank loss, the solver factorises H
  VectorX drift;                ///< h + g + friction compensated
  VectorX free_acceleration;    ///< q̈ of τ_u
  VectorX tau_unconstrained;    ///< τ_u
  VectorX tau_previous;         ///< the last cycle's constrained torque (latency_cycles)
  VectorX previous_acceleration;  ///< scratch: q̈ under tau_previous
  VectorX q_ahead, dq_ahead;    ///< the state the bounds are taken from
  Eigen::ArrayXXd joint_scratch;  ///< dof x 6: the joint rows' bounds, computed for every joint at once
  ArmDistanceData arm_distance; ///< the distance rows (config.arm_distance)
  /// J_Rᵀ f_R of the measured contact, which the distance rows count (caller sets it each cycle;
  /// with config.external_torque the law moves it into drift and clears it).
  VectorX contact_torque;
  /// The joint torques of external forces other than the tool's measured contact (caller sets
  /// it; counted with config.external_torque).
  VectorX external_torque;

  /// Outputs of the last cycle.
  qp::Status status = qp::Status::optimal;
  bool infeasible = false;      ///< least-violation torques (or no QP solution: τ_u clamped)
  int active = 0;               ///< active limits
  int iterations = 0;
  /// Since reset.
  long infeasible_cycles = 0;
  int active_max = 0;
  int iterations_max = 0;
};

/// Replaces tau_requested (τ_u) by the constrained torques. relative: this cycle's operational space
/// of arm_A and arm_B (J_R, Λ_R and the arms' Cholesky factors, which the law reuses); motion_axes: the
/// law's selection Ω of the relative task's motion axes (HybridControllerModel::selection()); rate_hz: the
/// control rate; tau_friction: the friction compensation inside tau_requested; torque_limit: empty = none.
void constrain_torques(const ConstraintConfig& config, double rate_hz, const VectorX& torque_limit,
                       const ArmTerms& arm_A, const ArmTerms& arm_B, const RelativeData& relative,
                       const Matrix6& motion_axes, const Eigen::Ref<const VectorX>& q,
                       const Eigen::Ref<const VectorX>& dq, const VectorX& tau_friction, VectorX& tau_requested,
                       ConstraintData& data);

/// Throws reldyn::Error naming the setting if an enabled family lacks its limits (dof entries each;
/// torque: torque_limit) or a value is out of range.
void check_constraint_config(const ConstraintConfig& config, const VectorX& torque_limit, int dof);

/// Clears the counters.
void reset_constraints(ConstraintData& data);

/// The last cycle's objective H = A⁻¹ + (J A⁻¹)ᵀ S (J A⁻¹), whole. With the factor F given
/// (has_objective_factor) the cycle writes only H's diagonal into problem.H, the rest zero: the
/// solver reads no more of it; this forms the rest (allocating: not for the cycle).
MatrixX objective_matrix(const ConstraintData& data);

}  // namespace reldyn
