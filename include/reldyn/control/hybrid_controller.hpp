/// @file
/// Hybrid force/position control of the relative task of a dual arm (the paper's eq. 23-27,
/// docs/relative-dynamics.md#hybrid-control), on the modular operational space of reldyn_core.
///
/// Model/data split: HybridControllerModel is the constant part (configuration, gains, limits,
/// the relative model); HybridControllerData holds every buffer and the controller's state,
/// sized once. hybrid_control_step() does not allocate (with InertiaFormula::exact; the core's
/// paper_relative_inertia() builds its pseudoinverses on the heap).
///
/// Frames: {1} base of A (reference arm), {2} tip of A, {3} tip of B (tool arm), {4} base of B.
/// The relative pose is that of {3} in {2}; twists and wrenches are [linear; angular] in {2}.
///
/// Sign conventions
///  - f_R, the relative wrench, is the wrench the TOOL APPLIES TO THE ENVIRONMENT, expressed in
///    {2}, moment about the origin of {3}. Pressing on a surface with +10 N along relative y gives
///    f_R.y = +10. Desired wrenches (RelativeTarget::wrench) use the same convention.
///  - An F/T reading (FtReading) is the wrench the environment applies to the tool (the sensor's
///    own convention), expressed in the sensor frame {s}, moment about the origin of {s}. The
///    control law takes it with the tool's own weight and the sensor's bias removed; at the tool
///    tip, f_R = −blkdiag(2R3, 2R3) · X_3s · reading. HybridController::step() takes the sensor's
///    raw reading and does that processing itself (process_ft_reading()).
///  - Position error e = [2p3 − p_d; φ], φ = R_d · log(R_dᵀ 2R3) (axis-angle, expressed in {2}):
///    a proper SO(3) error, φ ≈ ω-integral for small errors.
///
/// Task axes: R_R (task_rotation) rotates {2} coordinates into task coordinates; the selection
/// and the per-axis gains are diagonal in task coordinates:
///   Ω = blkdiag(R_Rᵀ Σ_t R_R, R_Rᵀ Σ_r R_R),  Ω̄ = I − Ω,  K = blkdiag(R_Rᵀ diag(k_t) R_R, ...).
/// Σ = 1 marks a position-controlled axis, 0 a force-controlled axis.
///
/// Control law, with f*_P = ẍ_d − K_v (ẋ_R − ẋ_d) − K_p e  (eq. 24) and
///   f*_F = f_d − K_pF (f_R − f_d) − K_iF ∫(f_R − f_d) dt − K_dF ẋ_R  (eq. 25 + optional damping),
///  - ForceLaw::paper   (eq. 23 into eq. 6): u = Ω f*_P + Ω̄ f*_F,
///       τ = Jᵀ Λ (u − J̇q̇) + Nᵀ τ0 + h + g   (the force command is multiplied by Λ);
///  - ForceLaw::unified (operational space): F = Λ (Ω f*_P − J̇q̇) + Ω̄ f*_F,
///       τ = Jᵀ F + Nᵀ τ0 + h + g   (the force command is a wrench, K_dF ẋ is scaled by Λ).
///  - ForceLaw::unified_projected: F = Ω Λ (Ω f*_P − J̇q̇) + Ω̄ (f_d − K_pF (f_R − f_d)
///       − K_iF ∫ − Λ Ω̄ K_dF ẋ): the motion wrench (and the drift compensation) is projected off
///       the force axes, so the task wrench along a force axis is exactly the force command.
///       Only for force axes in persistent contact: while a force axis is free, the motion axes
///       accelerate with (Λ⁻¹)_ΩΩ Λ_ΩΩ f*_P, gains multiplied by up to its largest eigenvalue
///       (5.3–5.9 in Experiment 1), which a measurement delay turns into divergence
///       (docs/reliability.md). `unified` has gain 1 both in free motion and in rigid contact.
/// The integral of the force error is clamped per axis (anti-windup) and is frozen while the
/// joint torques saturate.
///
/// Null space: τ0 = A_i (K_q (q_d − q) − D_q q̇) per arm (joint posture PD weighted by each arm's
/// own joint inertia, so that the gains are rates (1/s², 1/s) and stay stable at 125 Hz on the
/// light wrist joints; q_d = the posture at reset()) plus,
/// optionally, an absolute pose task of the reference arm A,
///   τ0_A += J_Aᵀ [K_a (p_a − p_A) + D_a (v_a − v_A); K_o φ_a + D_o (ω_a − ω_A)]  (A's base frame),
/// all of it projected with Nᵀ into the null space of the relative task. Finally every joint
/// torque is clamped to ±torque_limit.
#pragma once

#include <optional>

#include "reldyn/control/collision_reaction.hpp"
#include "reldyn/control/constrained_law.hpp"
#include "reldyn/control/state_predictor.hpp"
#include "reldyn/core/dual_arm.hpp"
#include "reldyn/core/relative_dynamics.hpp"

namespace reldyn {

/// How the position and force commands combine into the task wrench (see above).
enum class ForceLaw {
  paper,              ///< u = Ω f*_P + Ω̄ f*_F inside Λ_R (eq. 23 into eq. 6)
  unified,            ///< F = Λ_R Ω f*_P + Ω̄ f*_F: force command outside Λ_R
  unified_projected,  ///< F = Ω Λ_R (Ω f*_P − J̇q̇) + Ω̄ (f*_F − Λ_R K_dF ẋ): no motion wrench on force axes
};

template <>
struct EnumNames<ForceLaw> {
  static constexpr const char* what = "force_law";
  static constexpr std::array<std::pair<ForceLaw, const char*>, 3> table{
      {{ForceLaw::paper, "paper"}, {ForceLaw::unified, "unified"}, {ForceLaw::unified_projected, "unified_projected"}}};
};

/// Where the controller's joint velocity comes from (HybridController::step).
enum class VelocityEstimate {
  measured,      ///< the q̇ it is given (FRI: the backward difference of q, half a cycle late)
  second_order,  ///< (3 q_k − 4 q_{k−1} + q_{k−2}) / 2T of the positions it is given: no lag to first order
};

template <>
struct EnumNames<VelocityEstimate> {
  static constexpr const char* what = "velocity_estimate";
  static constexpr std::array<std::pair<VelocityEstimate, const char*>, 2> table{
      {{VelocityEstimate::measured, "measured"}, {VelocityEstimate::second_order, "second_order"}}};
};

/// rad/s: where the modelled Coulomb friction's smooth sign tanh(q̇ / v) reaches tanh(1).
inline constexpr double kCoulombSmoothingVelocity = 0.02;

/// Everything the controller is configured with. Every field is also a named setting of
/// reldyn/control/controller_settings.hpp (the keys of scenario files and of the Python
/// Controller); units and task-axis conventions are given there and above.
struct HybridControllerConfig {
  OperationalSpaceOptions op;                               ///< J_R or J'_R; exact or paper Λ
  ForceLaw force_law = ForceLaw::unified;
  double rate_hz = 1000.0;                                  ///< control rate (integral and filter time step)

  Matrix3 task_rotation = Matrix3::Identity();              ///< R_R
  Vector3 position_axes = Vector3::Ones();                  ///< diag Σ_t (1 = position control)
  Vector3 orientation_axes = Vector3::Ones();               ///< diag Σ_r
  Vector6 kp = Vector6::Zero();                             ///< K_p (1/s²), task axes
  Vector6 kv = Vector6::Zero();                             ///< K_v (1/s), task axes
  Vector6 kp_force = Vector6::Zero();                       ///< K_pF (−), task axes
  Vector6 ki_force = Vector6::Zero();                       ///< K_iF (1/s), task axes
  Vector6 kd_force = Vector6::Zero();                       ///< K_dF: damping on force axes
  Vector6 integral_limit = Vector6::Constant(50.0);         ///< |K_iF ∫| clamp (N, N·m)
  bool coriolis = true;                                     ///< add h (the paper's robot had none)
  VelocityEstimate velocity_estimate = VelocityEstimate::measured;  ///< q̇ given or from the positions
  /// The measurement delay (control cycles) HybridController predicts the state over, from the
  /// commands still in flight and its model (reldyn/control/state_predictor.hpp); 0 = off.
  int delay_compensation_cycles = 0;
  /// Cycles between a sent command and its effect, for that prediction (FRI: 1).
  int delay_compensation_latency_cycles = 1;

  /// Null-space torque τ0 (size dof_A + dof_B, or empty = 0).
  VectorX posture_kp;                                       ///< 1/s² per joint (× A_i)
  VectorX posture_kd;                                       ///< 1/s per joint (× A_i)
  bool absolute_task = false;                               ///< pose task of the reference arm A
  Vector6 absolute_kp = Vector6::Zero();                    ///< N/m, N·m/rad (A's base frame)
  Vector6 absolute_kd = Vector6::Zero();                    ///< N·s/m, N·m·s/rad

  VectorX torque_limit;                                     ///< per joint, N·m (empty = none)
  /// false: the robot's own controller compensates gravity (the KRC in FRI joint-impedance mode),
  /// so τ goes out without g (after saturation of the whole torque).
  bool send_gravity = true;

  /// What the controller models of the drives (HybridController::step; per joint, empty = none).
  VectorX joint_armature;                                   ///< kg·m² added to each arm's A diagonal
  VectorX joint_viscous;                                    ///< N·m·s/rad friction compensated
  VectorX joint_coulomb;                                    ///< N·m friction compensated (smooth sign)

  /// Known payload held by the reference arm (the robot's "load data": mass, COM and inertia in
  /// {2}). HybridController attaches it to A's terms (attach_tip_load: inertia, Coriolis and
  /// gravity); callers of hybrid_control_step() pass terms that already include it.
  TipLoad payload_A;

  /// The F/T sensor and its signal path (process_ft_reading()).
  Pose sensor_in_tool;                                      ///< sensor frame {s} in the tool tip frame {3}
  double tool_mass = 0.0;                                   ///< kg of the tool beyond the sensor
  Vector3 tool_com = Vector3::Zero();                       ///< its centre of mass in {s} (m)
  bool ft_bias = false;                                     ///< take the sensor's bias from the first reading after reset
  double ft_lowpass_hz = 0.0;                               ///< first-order low-pass cutoff (Hz), 0 = none

  /// Joint position, velocity and torque limits kept by a QP (reldyn/control/constrained_law.hpp).
  ConstraintConfig constraints;

  /// What the dual arm does once a collision detector alarms (reldyn/control/collision_reaction.hpp).
  CollisionReactionSettings collision;
};

/// The constant part: configuration and the relative model (sizes and mounting).
class HybridControllerModel {
 public:
  /// Validates every setting (controller_settings.hpp); throws reldyn::Error naming the first bad one.
  HybridControllerModel(const RelativeModel& relative, const HybridControllerConfig& config);

  const RelativeModel& relative() const { return relative_; }
  const HybridControllerConfig& config() const { return config_; }
  double dt() const { return 1.0 / config_.rate_hz; }

  /// Derived, in {2} coordinates: Ω and the gain matrices K = blkdiag(R_Rᵀ diag(k) R_R).
  const Matrix6& selection() const { return selection_; }
  const Matrix6& kp_matrix() const { return kp_; }
  const Matrix6& kv_matrix() const { return kv_; }
  const Matrix6& kp_force_matrix() const { return kp_force_; }
  const Matrix6& kd_force_matrix() const { return kd_force_; }
  /// blkdiag(R_R, R_R): {2} coordinates to task coordinates.
  const Matrix6& task_rotation6() const { return task_rotation6_; }

 private:
  RelativeModel relative_;
  HybridControllerConfig config_;
  Matrix6 selection_, kp_, kv_, kp_force_, ki_force_, kd_force_, task_rotation6_;
};

/// Desired relative motion and wrench, in {2} (see the sign conventions above).
struct RelativeTarget {
  Vector3 position = Vector3::Zero();
  Matrix3 rotation = Matrix3::Identity();
  Vector6 velocity = Vector6::Zero();      ///< [ṗ_d; ω_d]
  Vector6 acceleration = Vector6::Zero();  ///< [p̈_d; ω̇_d]
  Vector6 wrench = Vector6::Zero();        ///< f_d
};

/// Desired pose of A's tip in A's base frame {1} (the optional absolute task).
struct AbsoluteTarget {
  Pose pose;
  Vector6 velocity = Vector6::Zero();
};

/// An F/T reading: wrench of the environment on the tool, in the sensor frame {s}, moment about
/// the origin of {s} (N, N·m).
struct FtReading {
  Vector3 force = Vector3::Zero();
  Vector3 torque = Vector3::Zero();
};

/// The F/T signal path's state (process_ft_reading()).
struct FtProcessingState {
  FtReading bias;              ///< the sensor's offset, taken at the first reading after reset
  bool bias_taken = false;
  FtReading filtered;          ///< the low-pass filter's output
  bool filter_started = false;
};

/// Buffers and state of the controller, sized once (no allocation in hybrid_control_step()).
struct HybridControllerData {
  explicit HybridControllerData(const HybridControllerModel& model);

  RelativeData relative;

  /// State.
  Vector6 force_integral;      ///< ∫(f_R − f_d) dt in task-independent {2} coordinates
  VectorX posture;             ///< q_d of the posture PD (set by reset())
  bool saturated = false;      ///< torques clamped in the last step
  FtProcessingState ft_state;  ///< HybridController::step()'s F/T processing

  /// Outputs of the last step (for logging).
  FtReading ft;                ///< the processed reading the law used (weight and bias removed, filtered)
  Vector6 error;               ///< e = [2p3 − p_d; φ] in {2}
  Vector6 wrench_measured;     ///< f_R in {2}
  Vector6 position_command;    ///< f*_P
  Vector6 force_command;       ///< f*_F
  Vector6 task_wrench;         ///< F applied through Jᵀ
  VectorX tau0;                ///< null-space torque before projection
  VectorX posture_acceleration;  ///< scratch: K_q (q_d − q) − D_q q̇
  VectorX tau_requested;       ///< before saturation
  VectorX tau;                 ///< applied (saturated)
  double max_torque_ratio = 0; ///< max |τ_requested| / limit of the last step
  VectorX tau_friction;        ///< the friction compensation inside tau_requested
  ConstraintData constraints;  ///< the constrained law's QP and its outputs (config.constraints)

  /// Sensor faults (docs/reliability.md). A non-finite F/T reading is replaced by the last finite
  /// one (zero before any); a non-finite joint state, or a non-finite torque however it arose,
  /// makes the step output the hold torque: the gravity torques (and known payload) of the arm
  /// terms it was given, saturated — for HybridController the terms of the last finite state.
  /// No NaN ever reaches tau.
  FtReading last_ft;              ///< last finite F/T reading
  const char* fault = nullptr;    ///< what went wrong in the last step (static text), or null
  long faults = 0;                ///< steps with a fault since reset
};

/// Resets the integral, the F/T processing and sets the posture of the null-space PD to q.
void reset_controller(const HybridControllerModel& model, const Eigen::Ref<const VectorX>& q,
                      HybridControllerData& data);

/// The robot-side F/T signal path: from the sensor's raw reading (environment on tool + the
/// tool's weight + the sensor's offset) to what the law uses. Removes the weight of the tool
/// beyond the sensor (tool_mass at tool_com) for the sensor's orientation in B's base this cycle
/// (sensor_in_B_base = R_B · R_3s), then the bias (ft_bias: the first reading after reset minus
/// the tool's weight there), then low-pass filters (ft_lowpass_hz, first order at rate_hz).
/// gravity_B: in B's base frame. A non-finite reading passes through unchanged (the law holds the
/// last finite one) and leaves the state untouched. Allocation-free.
void process_ft_reading(const HybridControllerConfig& config, const Matrix3& sensor_in_B_base,
                        const Vector3& gravity_B, const FtReading& raw, FtProcessingState& state, FtReading& out);

/// One control cycle. arm_A/arm_B: each arm's terms for its part of (q, dq), from its own
/// stand-alone model; ft: the processed reading; absolute may be null (no absolute task).
/// Result in data.tau.
void hybrid_control_step(const HybridControllerModel& model, const ArmTerms& arm_A,
                         const ArmTerms& arm_B, const Eigen::Ref<const VectorX>& q,
                         const Eigen::Ref<const VectorX>& dq, const FtReading& ft,
                         const RelativeTarget& target, const AbsoluteTarget* absolute,
                         HybridControllerData& data);

/// The configuration with the dual arm's URDF joint limits (and effort limits for
/// constraint_torque) where its constraints need them and it has none (HybridController does this).
HybridControllerConfig with_joint_limits(HybridControllerConfig config, const DualArm& dual_arm);

/// SO(3) error φ = R_d log(R_dᵀ R) (rotation vector, in the frame R and R_d are expressed in).
Vector3 orientation_error(const Matrix3& rotation, const Matrix3& desired);

/// f_R (tool on environment, in {2}, about the origin of {3}) from a reading and 2R3.
Vector6 relative_wrench_from_reading(const FtReading& ft, const Pose& sensor_in_tool,
                                     const Matrix3& rotation_23);

/// A controller with its own stand-alone arm models and mounting (what a real controller has):
/// everything a robot loop needs between the raw sensors and the joint torques. step() computes
/// each arm's terms (with the payload), processes the raw F/T reading and runs
/// hybrid_control_step(). Allocation-free after construction (exact inertia).
class HybridController {
 public:
  HybridController(DualArm dual_arm, const HybridControllerConfig& config);

  /// Clears the force integral and the F/T processing (the bias is taken again), posture := q.
  void reset(const Eigen::Ref<const VectorX>& q);
  /// The robot's own joint-space model of arm A (`arm` 0) or B (1) at its newest state: FRI's mass
  /// matrix (link inertia, with the load data the robot was given) and gravity torques. Every
  /// later step() uses them for that arm in place of its model's inertia (joint_armature still
  /// added) and gravity, and keeps the model's kinematics, Jacobian and Coriolis terms. Call it
  /// again with each new measurement. Sizes are checked; allocation-free.
  void set_robot_terms(int arm, const Eigen::Ref<const MatrixX>& inertia, const Eigen::Ref<const VectorX>& gravity);
  /// One control cycle from the measured joint state and the sensor's raw F/T reading; returns
  /// the joint torques (data().tau). q, dq: dof() entries, arm A's joints first.
  const VectorX& step(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq,
                      const FtReading& raw_ft, const RelativeTarget& target,
                      const AbsoluteTarget* absolute = nullptr);
  /// The same cycle under another law for this dual arm (another configuration's selection,
  /// gains and null-space tasks: a task sequence's free-motion law, reldyn/control/task_sequencer.hpp).
  /// This controller's arm models, payload, drive model, F/T processing and state are used and
  /// kept, so the laws can take turns without a jump. Throws reldyn::Error for a law of another size.
  const VectorX& step(const HybridControllerModel& law, const Eigen::Ref<const VectorX>& q,
                      const Eigen::Ref<const VectorX>& dq, const FtReading& raw_ft, const RelativeTarget& target,
                      const AbsoluteTarget* absolute = nullptr);
  /// The joint torques of external forces other than the tool's contact the F/T sensor measures
  /// (dof() entries, arm A's first: a momentum observer's residual less that contact,
  /// reldyn/control/momentum_observer.hpp), which the constrained law counts in its predicted q̈,
  /// with the measured contact, from the next step() on with constraint_external_torque (else
  /// they are kept unused). Throws reldyn::Error for the wrong size; a non-finite entry counts
  /// as none (zeros). Allocation-free.
  void set_external_torques(const Eigen::Ref<const VectorX>& tau_ext);
  /// The reference arm's payload from now on, as a robot's load data changes when its gripper
  /// takes or releases an object (the configuration's payload_A is the one at construction).
  /// Throws reldyn::Error for a bad load.
  void set_payload(const TipLoad& payload);
  /// The null-space posture task holds q from now on (reset() sets it too).
  void set_posture(const Eigen::Ref<const VectorX>& q);

  const HybridControllerModel& model() const { return model_; }
  const HybridControllerData& data() const { return data_; }
  /// The joint velocity the last step used (velocity_estimate: the given q̇ or its own;
  /// delay_compensation_cycles: the predicted one).
  const VectorX& velocity() const { return dq_estimate_; }
  /// With delay_compensation_cycles: the joint positions the last step used (the predicted ones,
  /// or the given ones where it could not predict). Without, the given q is the law's and this
  /// is not kept.
  const VectorX& predicted_position() const { return predictor_data_.q; }
  /// Whether the last step ran on a predicted state (delay_compensation_cycles > 0, enough
  /// commands sent since reset, finite measurements).
  bool predicted() const { return predicted_; }
  /// Each arm's terms of the last step's state (A's with the payload).
  const ArmTerms& arm_A_terms() const { return terms_A_; }
  const ArmTerms& arm_B_terms() const { return terms_B_; }
  const DualArm& dual_arm() const { return dual_arm_; }
  int dof() const { return dual_arm_.dof(); }

 private:
  DualArm dual_arm_;
  HybridControllerModel model_;
  HybridControllerData data_;
  ArmTerms terms_A_, terms_B_;
  ModelTerms model_terms_;  // the payload, the robot's terms (set_robot_terms), the armature
  // velocity_estimate second_order: the last two finite positions (how many so far) and the estimate.
  VectorX q_previous_[2], dq_estimate_;
  int positions_seen_ = 0;
  std::optional<Eigen::Ref<const VectorX>> dq_estimate_ref_;
  const Eigen::Ref<const VectorX>& joint_velocity(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq);
  // delay_compensation_cycles: the state predicted over the measurement delay.
  StatePredictorSettings predictor_;
  StatePredictorData predictor_data_;
  bool predicted_ = false;
  std::optional<Eigen::Ref<const VectorX>> q_law_ref_;
  void compute_terms(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq);
  void predict(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq);
};

}  // namespace reldyn
