#include "reldyn/experiment/external_force_estimate.hpp"

#include <Eigen/Geometry>

#include "reldyn/backends/arm_backend.hpp"

namespace reldyn::experiment {

namespace {

// The observer on the arm's own model: the controller's terms carry the armature the controller
// models (joint_armature), a link-side sensor needs the link inertia alone, the motor command the
// drives' apparent armature; and the setup's identified drive friction where it gives one.
MomentumObserverSettings observer_settings(const HybridControllerConfig& c, const ArmSetup& arm, int first, int dof,
                                           TorqueSignal signal) {
  MomentumObserverSettings s;
  s.rate_hz = c.rate_hz;
  s.armature = VectorX::Zero(dof);
  if (c.joint_armature.size() > 0) s.armature -= c.joint_armature.segment(first, dof);
  if (signal == TorqueSignal::motor_command && arm.has_drive) s.armature += arm.drive.apparent_armature();
  // The drive model's link-side friction (docs/drive-train.md) acts between the torque and the link.
  if (arm.has_drive) {
    s.viscous = arm.drive.viscous;
    s.coulomb = arm.drive.coulomb;
  }
  return s;
}

CollisionDetectorSettings collision_settings(const HybridControllerConfig& c, int first, int dof) {
  CollisionDetectorSettings s;
  s.rate_hz = c.rate_hz;
  if (c.collision.threshold.size() > 0) s.threshold = c.collision.threshold.segment(first, dof);
  return s;
}

}  // namespace

HandForceEstimate::HandForceEstimate(const DualArmSetup& setup, const std::string& push_link)
    : base_A_(setup.arm_A.base_in_world),
      inertia_A_(setup.arm_A.dof),
      solved_A_(VectorX::Zero(setup.arm_A.dof)),
      hand_A_(VectorX::Zero(setup.arm_A.dof)) {
  if (!push_link.empty()) {
    ArmSetup chain = setup.arm_A;
    chain.tip_link = push_link;
    push_arm_ = make_arm_model(setup, chain, ArmBackend::fast);
    push_terms_.resize(push_arm_->dof());
  }
  contact_jacobian_ = MatrixX::Zero(push_arm_ ? 6 : 3, setup.arm_A.dof);
  forces_ = VectorX::Zero(contact_jacobian_.rows());
}

HandForceEstimate::~HandForceEstimate() = default;

void HandForceEstimate::reset() {
  gripper_force_.setZero();
  relative_disturbance_.setZero();
}

void HandForceEstimate::update(const MomentumObserverModel& model_A, const ArmTerms& A, const HybridControllerData& controller,
                               const Eigen::Ref<const VectorX>& q_A, const Eigen::Ref<const VectorX>& dq_A,
                               const Eigen::Ref<const VectorX>& beyond_contact_A) {
  const Eigen::Index nA = hand_A_.size();
  contact_jacobian_.topRows(3) = A.jacobian.topRows(3);
  if (push_arm_) {
    const int k = push_arm_->dof();
    push_arm_->compute(q_A.head(k), dq_A.head(k), push_terms_);
    contact_jacobian_.bottomRows(3).leftCols(k) = push_terms_.jacobian.topRows(3);
  }
  // The hand's force and the compensated disturbance from what the contact leaves of r as it is
  // now (the detector's lagged and handle-free torques are its own), less the band the friction
  // model cannot resolve near rest: stick-slip there is not a hand.
  hand_A_ = beyond_contact_A;
  remove_friction_uncertainty(model_A, dq_A, hand_A_);
  contact_forces(contact_jacobian_, hand_A_, kContactDamping, forces_);
  gripper_force_ = forces_.head<3>();

  inertia_A_.compute(A.inertia);
  solved_A_ = hand_A_;
  inertia_A_.solveInPlace(solved_A_);
  relative_disturbance_.noalias() = controller.relative.jacobian.leftCols(nA) * solved_A_;
}

ExternalForceEstimate::ExternalForceEstimate(const DualArmSetup& setup, const HybridControllerConfig& config,
                                             TorqueSignal signal, const std::string& push_link, bool contact_on_A)
    : model_A_(setup.arm_A.dof, observer_settings(config, setup.arm_A, 0, setup.arm_A.dof, signal)),
      model_B_(setup.arm_B.dof, observer_settings(config, setup.arm_B, setup.arm_A.dof, setup.arm_B.dof, signal)),
      data_A_(model_A_),
      data_B_(model_B_),
      residual_A_(model_A_),
      residual_B_(model_B_),
      contact_on_A_(contact_on_A),
      tau_ext_(VectorX::Zero(setup.arm_A.dof + setup.arm_B.dof)),
      unexplained_(VectorX::Zero(setup.arm_A.dof + setup.arm_B.dof)),
      beyond_contact_(VectorX::Zero(setup.arm_A.dof + setup.arm_B.dof)),
      collision_A_(setup.arm_A.dof, collision_settings(config, 0, setup.arm_A.dof)),
      collision_B_(setup.arm_B.dof, collision_settings(config, setup.arm_A.dof, setup.arm_B.dof)),
      collision_data_A_(collision_A_),
      collision_data_B_(collision_B_),
      hand_(setup, push_link) {}

ExternalForceEstimate::~ExternalForceEstimate() = default;

void ExternalForceEstimate::reset() {
  reset_observer(data_A_);
  reset_observer(data_B_);
  reset_contact_residual(residual_A_);
  reset_contact_residual(residual_B_);
  tau_ext_.setZero();
  hand_.reset();
  reset_collision_detector(collision_data_A_);
  reset_collision_detector(collision_data_B_);
}

void ExternalForceEstimate::update(const HybridController& controller, const Eigen::Ref<const VectorX>& q,
                                   const Eigen::Ref<const VectorX>& dq, const Eigen::Ref<const VectorX>& tau) {
  const int nA = model_A_.dof(), nB = model_B_.dof();
  observe_external_torques(model_A_, controller.arm_A_terms(), dq.head(nA), tau.head(nA), data_A_);
  observe_external_torques(model_B_, controller.arm_B_terms(), dq.tail(nB), tau.tail(nB), data_B_);
  tau_ext_.head(nA) = data_A_.residual;
  tau_ext_.tail(nB) = data_B_.residual;

  // The measured tool contact's share of r on each arm (explain_residual: the same on the robot).
  const ArmTerms& A = controller.arm_A_terms();
  const HybridControllerData& cd = controller.data();
  explain_residual(model_A_, 0, A, cd, data_A_.residual, contact_on_A_, residual_A_);
  explain_residual(model_B_, 1, controller.arm_B_terms(), cd, data_B_.residual, contact_on_A_, residual_B_);
  beyond_contact_.head(nA) = residual_A_.beyond_contact;
  beyond_contact_.tail(nB) = residual_B_.beyond_contact;
  unexplained_.head(nA) = residual_A_.unexplained;
  unexplained_.tail(nB) = residual_B_.unexplained;
  detect_collision(collision_A_, residual_A_.unexplained, collision_data_A_);
  detect_collision(collision_B_, residual_B_.unexplained, collision_data_B_);

  hand_.update(model_A_, A, cd, q.head(nA), dq.head(nA), residual_A_.beyond_contact);
}

void respond_to_external_forces(bool compensate, double yield_damping, const HandForceEstimate& estimate, double dt,
                                Vector3& yield_offset, RelativeTarget& target, AbsoluteTarget& absolute) {
  if (compensate) target.acceleration -= estimate.relative_disturbance();
  if (yield_damping <= 0.0) return;
  const Vector3& f = estimate.gripper_force();
  const double magnitude = f.norm();
  if (magnitude > kYieldDeadbandN) yield_offset += (dt / yield_damping) * (1.0 - kYieldDeadbandN / magnitude) * f;
  absolute.pose.position += yield_offset;
}

}  // namespace reldyn::experiment
