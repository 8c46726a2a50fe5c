#include "collision_monitor.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>


namespace reldyn::robot {

namespace {

// As the simulator's observer on a link-side sensor (ExternalForceEstimate, TorqueSignal::
// joint_sensor): the controller's terms carry the armature it models, which a link-side torque
// does not drive; the setup's link-side drive friction acts between the sensor and the link.
MomentumObserverSettings observer_settings(const HybridControllerConfig& c, const ArmSetup& arm, int first, double period_s) {
  MomentumObserverSettings s;
  s.rate_hz = 1.0 / period_s;
  s.armature = VectorX::Zero(arm.dof);
  if (c.joint_armature.size() > 0) s.armature -= c.joint_armature.segment(first, arm.dof);
  if (arm.has_drive) {
    s.viscous = arm.drive.viscous;
    s.coulomb = arm.drive.coulomb;
  }
  return s;
}

// The robot configuration's thresholds (the real arm's), else the scenario configuration's.
CollisionDetectorSettings detector_settings(const CollisionConfig& c, const HybridControllerConfig& controller, int arm,
                                            double cycle_s) {
  CollisionDetectorSettings s;
  s.rate_hz = 1.0 / cycle_s;
  s.slow_hz = c.slow_hz;
  if (c.threshold_given) {
    s.threshold = Eigen::Map<const Joint7>(c.threshold_Nm[static_cast<std::size_t>(arm)].data());
  } else if (controller.collision.threshold.size() == kArmCount * kFriJoints) {
    s.threshold = controller.collision.threshold.segment<kFriJoints>(kFriJoints * arm);
  }
  return s;
}

std::vector<MomentumObserverModel> observer_models(const HybridControllerConfig& c, const ArmSetup& arm, int first,
                                                   double cycle_s) {
  std::vector<MomentumObserverModel> models;
  for (int step = 1; step <= CollisionMonitor::kMaxStep; ++step) {
    models.emplace_back(arm.dof, observer_settings(c, arm, first, step * cycle_s));
  }
  return models;
}

}  // namespace

CollisionMonitor::CollisionMonitor(const DualArmSetup& setup, const HybridControllerConfig& controller, double cycle_s,
                                   const CollisionConfig& config, bool contact_on_A)
    : observer_models_{observer_models(controller, setup.arm_A, 0, cycle_s),
                       observer_models(controller, setup.arm_B, setup.arm_A.dof, cycle_s)},
      observers_{MomentumObserverData(observer_models_[0][0]), MomentumObserverData(observer_models_[1][0])},
      residuals_{experiment::ContactResidualData(observer_models_[0][0]),
                 experiment::ContactResidualData(observer_models_[1][0])},
      detector_models_{CollisionDetectorModel(setup.arm_A.dof, detector_settings(config, controller, 0, cycle_s)),
                       CollisionDetectorModel(setup.arm_B.dof, detector_settings(config, controller, 1, cycle_s))},
      detectors_{CollisionDetectorData(detector_models_[0]), CollisionDetectorData(detector_models_[1])},
      unexplained_both_(VectorX::Zero(kArmCount * kFriJoints)),
      beyond_contact_both_(VectorX::Zero(kArmCount * kFriJoints)),
      hand_(setup, ""),  // the robot knows no push on A's links: a push reads as the hand's force
      contact_on_A_(contact_on_A) {
  for (std::size_t a = 0; a < kArmCount; ++a) {
    const double lag_s = 1.0 / observer_models_[a][0].gain().minCoeff();
    settle_cycles_[a] = static_cast<long>(std::ceil(kSettleTimeConstants * lag_s / cycle_s));
  }
}

void CollisionMonitor::reset() {
  for (std::size_t a = 0; a < kArmCount; ++a) {
    reset_observer(observers_[a]);
    experiment::reset_contact_residual(residuals_[a]);
    reset_collision_detector(detectors_[a]);
    fast_max_[a].setZero();
    residual_max_[a].setZero();
    krc_max_[a].setZero();
    krc_difference_max_[a].setZero();
    seen_[a] = false;
  }
  unexplained_both_.setZero();
  beyond_contact_both_.setZero();
  hand_.reset();
  first_arm_ = first_joint_ = -1;
  first_s_ = 0.0;
  alarms_ = 0;
  peak_ratio_ = 0.0;
}

bool CollisionMonitor::update(int arm, const HybridController& controller, const Joint7& q, const Joint7& dq,
                              const Joint7& measured_torque,
                              std::uint16_t sequence, double t, const Joint7& krc_external) {
  const auto a = static_cast<std::size_t>(arm);
  const ArmTerms& terms = arm == 0 ? controller.arm_A_terms() : controller.arm_B_terms();
  MomentumObserverData& observer = observers_[a];
  const int step = seen_[a] ? static_cast<std::uint16_t>(sequence - sequence_[a]) : 1;
  sequence_[a] = sequence;
  seen_[a] = true;
  CollisionDetectorData& detector = detectors_[a];
  // A long gap restarts the observer at r = 0; the detector pauses until r has settled and then
  // goes on with its slow part from before the gap, so that a collision during the gap still shows.
  if (step < 1 || step > kMaxStep || observer.updates == 0) {
    reset_observer(observer);
    experiment::reset_contact_residual(residuals_[a]);
    since_start_[a] = 0;
    if (arm == 0) hand_.reset();
  } else {
    since_start_[a] += step;
  }
  const MomentumObserverModel& model = observer_models_[a][static_cast<std::size_t>(std::clamp(step, 1, kMaxStep) - 1)];
  observe_external_torques(model, terms, dq, measured_torque, observer);

  // The measured tool contact's share of r (explain_residual: the same in the simulator).
  experiment::ContactResidualData& residual = residuals_[a];
  experiment::explain_residual(model, arm, terms, controller.data(), observer.residual, contact_on_A_, residual);
  beyond_contact_both_.segment<kFriJoints>(kFriJoints * arm) = residual.beyond_contact;
  unexplained_both_.segment<kFriJoints>(kFriJoints * arm) = residual.unexplained;
  // The hand's force from r as it is (a restart's r rising from 0 only under-estimates it).
  if (arm == 0) hand_.update(model, terms, controller.data(), q, dq, residual.beyond_contact);
  residual_max_[a] = residual_max_[a].cwiseMax(observer.residual.cwiseAbs());
  if (since_start_[a] >= settle_cycles_[a]) {  // r starts at 0: compare once it has settled
    krc_max_[a] = krc_max_[a].cwiseMax(krc_external.cwiseAbs());
    krc_difference_max_[a] = krc_difference_max_[a].cwiseMax((observer.residual - krc_external).cwiseAbs());
  }
  if (since_start_[a] < settle_cycles_[a]) return false;
  const long before = detector.alarms;
  detect_collision(detector_models_[a], residual.unexplained, detector);
  if (detector.alarms > before) {
    ++alarms_;
    if (first_arm_ < 0) {
      first_arm_ = arm;
      first_joint_ = detector.joint;
      first_s_ = t;
    }
  }
  peak_ratio_ = std::max(peak_ratio_, detector.peak_ratio);
  fast_max_[a] = fast_max_[a].cwiseMax(detector.fast.cwiseAbs());
  return detector.alarm;
}

CollisionStatistics CollisionMonitor::statistics() const {
  CollisionStatistics s;
  s.alarms = alarms_;
  s.peak_threshold_ratio = peak_ratio_;
  if (first_arm_ >= 0) {
    s.detected_s = first_s_;
    s.arm = first_arm_;
    s.joint = first_joint_ + 1;
  }
  for (std::size_t a = 0; a < kArmCount; ++a) {
    for (std::size_t i = 0; i < kFriJoints; ++i) {
      s.fast_max_Nm[a][i] = fast_max_[a](static_cast<Eigen::Index>(i));
      s.residual_max_Nm[a][i] = residual_max_[a](static_cast<Eigen::Index>(i));
      s.krc_external_max_Nm[a][i] = krc_max_[a](static_cast<Eigen::Index>(i));
      s.krc_difference_max_Nm[a][i] = krc_difference_max_[a](static_cast<Eigen::Index>(i));
    }
  }
  return s;
}

}  // namespace reldyn::robot
