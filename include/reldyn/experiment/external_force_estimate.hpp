/// @file
/// What the arms' joint torques say about the world, per control cycle: a momentum observer per
/// arm (reldyn/control/momentum_observer.hpp) on the controller's own arm models, and from arm A's
/// residual the force of a person's hand on A's gripper. The contacts the controller already
/// measures are taken out first: the sponge's wrench on the chain in A's gripper is −(the F/T
/// reading's wrench on the tool), f_R of the hybrid controller, at {3}'s origin. When the
/// operator also pushes a link of A (the disturbance's push), the hand's and the push's forces
/// are estimated together (two point forces, 6 unknowns from A's 7 joint torques), so that the
/// push does not read as the hand.
#pragma once

#include <memory>
#include <string>

#include <Eigen/Cholesky>

#include "reldyn/control/collision_detector.hpp"
#include "reldyn/control/hybrid_controller.hpp"
#include "reldyn/control/momentum_observer.hpp"
#include "reldyn/experiment/contact_residual.hpp"
#include "reldyn/setup/dual_arm_setup.hpp"

namespace reldyn::experiment {

/// Which joint torque the observers are given (the one the plant or the robot reports).
enum class TorqueSignal {
  joint_sensor,   ///< the gear's output torque on the link (an LWR's joint torque sensors): link model
  motor_command,  ///< the commanded motor torque: link model + the drives' apparent armature
};

/// The hand's force at A's gripper and the relative acceleration A's unexplained torques cause,
/// from A's torques beyond the measured tool contact (ContactResidualData::beyond_contact): the
/// one implementation of the simulator (ExternalForceEstimate) and the robot loop (its
/// CollisionMonitor, on A's own measurements). Sized once; nothing allocates in update().
class HandForceEstimate {
 public:
  /// setup: the controller's; push_link: as ExternalForceEstimate's. Throws reldyn::Error for an
  /// unknown link.
  HandForceEstimate(const DualArmSetup& setup, const std::string& push_link);
  ~HandForceEstimate();

  void reset();
  /// After A's observer and explain_residual of this cycle: model_A the observer's model (its
  /// friction band), A the controller's terms of A, controller its data (the relative
  /// Jacobian), q_A, dq_A A's joints, beyond_contact_A A's torques beyond the measured contact.
  void update(const MomentumObserverModel& model_A, const ArmTerms& A, const HybridControllerData& controller,
              const Eigen::Ref<const VectorX>& q_A, const Eigen::Ref<const VectorX>& dq_A,
              const Eigen::Ref<const VectorX>& beyond_contact_A);

  /// The force at A's gripper not explained by the measured tool contact, in A's base (N).
  const Vector3& gripper_force() const { return gripper_force_; }
  /// The same in the world frame.
  Vector3 gripper_force_world() const { return base_A_.rotation * gripper_force_; }
  /// J_R,A A_A⁻¹ τ (in {2}, as RelativeTarget::acceleration), τ A's torques beyond the contact.
  const Vector6& relative_disturbance() const { return relative_disturbance_; }
  /// A's base in the world.
  const Pose& base_A() const { return base_A_; }

 private:
  Pose base_A_;
  std::unique_ptr<ArmModel> push_arm_;  // A's chain up to the pushed link (its Jacobian), or null
  ArmTerms push_terms_;
  MatrixX contact_jacobian_;
  VectorX forces_;
  Vector3 gripper_force_ = Vector3::Zero();
  Eigen::LLT<MatrixX> inertia_A_;
  VectorX solved_A_;
  VectorX hand_A_;  // A's torques beyond the contact less the friction model's band
  Vector6 relative_disturbance_ = Vector6::Zero();
};

/// A configuration's answer to the estimated external forces (ConfigurationSpec's
/// disturbance_compensation and yield_damping), for this cycle's targets, from the previous
/// cycle's estimate: target.acceleration −= the estimated relative disturbance; with a yield
/// damping, yield_offset (A's base, m) integrates the gripper force beyond kYieldDeadbandN and
/// moves the absolute target by it. dt: the control period (the robot's controller steps twice
/// per FRI cycle on an estimate that changes once: two half steps are the cycle's one).
void respond_to_external_forces(bool compensate, double yield_damping, const HandForceEstimate& estimate, double dt,
                                Vector3& yield_offset, RelativeTarget& target, AbsoluteTarget& absolute);

/// Estimated forces at A's gripper below this do not move it (N): above the estimate's error
/// without a hand on Experiment 1's runs (0.9 N at most, 0.4 N RMS; docs/control.md).
inline constexpr double kYieldDeadbandN = 2.0;

class ExternalForceEstimate {
 public:
  /// setup, config: the controller's (its arm models, rate and modelled drive); push_link: a
  /// link of arm A the operator may push ("" = none); contact_on_A: the tool's contact is with
  /// something A holds (Experiment 1's chain: the F/T-measured wrench acts on A too); false for
  /// Experiment 2: the sponge's contact is with door B, not A, and A's tip is tied to door A's
  /// handle, whose force A's unexplained torques leave out (remove_tip_point_force). Throws
  /// reldyn::Error for an unknown link.
  ExternalForceEstimate(const DualArmSetup& setup, const HybridControllerConfig& config, TorqueSignal signal,
                        const std::string& push_link, bool contact_on_A = true);
  ~ExternalForceEstimate();

  void reset();
  /// After controller.step(q, dq, ...): both arms' observers from the controller's terms of this
  /// cycle and the joint torques tau (q order), then the hand's force. Allocation-free.
  void update(const HybridController& controller, const Eigen::Ref<const VectorX>& q,
              const Eigen::Ref<const VectorX>& dq, const Eigen::Ref<const VectorX>& tau);

  /// τ_ext of both arms (q order), N·m.
  const VectorX& external_torques() const { return tau_ext_; }
  /// The hand's force and the relative disturbance (HandForceEstimate).
  const HandForceEstimate& hand() const { return hand_; }
  const Vector3& gripper_force() const { return hand_.gripper_force(); }
  Vector3 gripper_force_world() const { return hand_.gripper_force_world(); }
  /// The torques of both arms (q order) that the measured tool contact does not explain, and the
  /// collision detectors on them (reldyn/control/collision_detector.hpp).
  const VectorX& unexplained_torques() const { return unexplained_; }
  /// τ_ext of both arms (q order) less the measured tool contact's Jᵀ w on each arm as the
  /// controller's law counts it, the door handle's force kept: what the hand's force and the
  /// relative disturbance are estimated from, and what the constrained law's prediction adds
  /// (constraint_external_torque).
  const VectorX& torques_beyond_contact() const { return beyond_contact_; }
  const CollisionDetectorData& collision_A() const { return collision_data_A_; }
  const CollisionDetectorData& collision_B() const { return collision_data_B_; }
  bool collision_alarm() const { return collision_data_A_.alarm || collision_data_B_.alarm; }
  long collision_alarms() const { return collision_data_A_.alarms + collision_data_B_.alarms; }
  /// The relative acceleration A's unexplained external torques cause through the controller's
  /// model this cycle: J_R,A A_A⁻¹ τ_unexplained (in {2}, as RelativeTarget::acceleration).
  const Vector6& relative_disturbance() const { return hand_.relative_disturbance(); }

 private:
  MomentumObserverModel model_A_, model_B_;
  MomentumObserverData data_A_, data_B_;
  ContactResidualData residual_A_, residual_B_;  // r less the measured contact (explain_residual)
  bool contact_on_A_;
  VectorX tau_ext_, unexplained_, beyond_contact_;
  CollisionDetectorModel collision_A_, collision_B_;
  CollisionDetectorData collision_data_A_, collision_data_B_;
  HandForceEstimate hand_;
};

}  // namespace reldyn::experiment
