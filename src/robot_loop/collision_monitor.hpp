// Collision detection on the robot (docs/robot.md, Collisions): per arm the momentum observer
// (reldyn/control/momentum_observer.hpp) on the controller's model of that arm and its joint
// torque sensors (FRI msrJntTrq, the torque on the link), at the FRI cycle, and the collision
// detector (reldyn/control/collision_detector.hpp) on the torques the measured tool contact does
// not explain — as the simulator's ExternalForceEstimate does, but each arm updated once per its
// own measurement (the controller steps twice per FRI cycle, once per arm). On A's measurements
// also the hand's force at A's gripper (experiment::HandForceEstimate, the simulator's code), for
// the configuration's disturbance_compensation and yield_damping. Nothing allocates after
// construction. Internal to reldyn_robot_loop.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "reldyn/control/collision_detector.hpp"
#include "reldyn/control/hybrid_controller.hpp"
#include "reldyn/control/momentum_observer.hpp"
#include "reldyn/experiment/contact_residual.hpp"
#include "reldyn/experiment/external_force_estimate.hpp"
#include "reldyn/robot_io/fri_conversions.hpp"
#include "reldyn/robot_loop/robot_loop.hpp"
#include "reldyn/setup/dual_arm_setup.hpp"

namespace reldyn::robot {

class CollisionMonitor {
 public:
  // setup, controller: the controller's models (its armature and drive friction); cycle_s: the
  // FRI cycle; config: the robot configuration's collision block; contact_on_A: as
  // ExternalForceEstimate's (false: the tool's contact is with the environment, not with A, and
  // A's tip is tied to a fixture whose point force is left out).
  CollisionMonitor(const DualArmSetup& setup, const HybridControllerConfig& controller, double cycle_s,
                   const CollisionConfig& config, bool contact_on_A = true);

  void reset();
  // After controller.step() for a new measurement of `arm` (its q, q̇, msrJntTrq and FRI counter);
  // t: the time the statistics report (s of the task); krc_external: the KRC's own estimate
  // (estExtJntTrq), compared with the residual only. True while that arm's alarm is raised.
  // Lost measurements widen the observer's period to the counter's step (up to kMaxStep; a
  // longer gap restarts the observer), as the velocity estimate's does. After a (re)start the
  // detector pauses for kSettleTimeConstants of the observer's lag: r starts at 0, and a static
  // unexplained torque (a sensor offset, a payload the model lacks) rising to its value is not a
  // collision.
  // A's measurement also updates the hand's estimate.
  bool update(int arm, const HybridController& controller, const Joint7& q, const Joint7& dq, const Joint7& measured_torque,
              std::uint16_t sequence, double t, const Joint7& krc_external);
  static constexpr int kMaxStep = 16;
  static constexpr double kSettleTimeConstants = 5.0;

  const MomentumObserverData& observer(int arm) const { return observers_[static_cast<std::size_t>(arm)]; }
  const CollisionDetectorData& detector(int arm) const { return detectors_[static_cast<std::size_t>(arm)]; }
  bool alarm() const { return detectors_[0].alarm || detectors_[1].alarm; }
  // Both arms' newest unexplained torques (A's joints first): the reaction's contact direction.
  const VectorX& unexplained() const { return unexplained_both_; }
  // Both arms' residuals less the measured tool contact as the law counts it on each (A's door
  // handle kept): the constrained law's prediction (constraint_external_torque).
  const VectorX& beyond_contact() const { return beyond_contact_both_; }
  // The hand's force at A's gripper and the relative disturbance, from A's newest measurement.
  const experiment::HandForceEstimate& hand() const { return hand_; }
  // The first alarm's arm (-1: none yet).
  int first_arm() const { return first_arm_; }
  CollisionStatistics statistics() const;

 private:
  // Per arm, the observer at periods of 1..kMaxStep cycles (they share the arm's data).
  std::array<std::vector<MomentumObserverModel>, kArmCount> observer_models_;
  std::array<MomentumObserverData, kArmCount> observers_;
  std::array<experiment::ContactResidualData, kArmCount> residuals_;  // r less the measured contact (explain_residual)
  std::array<CollisionDetectorModel, kArmCount> detector_models_;
  std::array<CollisionDetectorData, kArmCount> detectors_;
  std::array<Joint7, kArmCount> fast_max_{}, residual_max_{}, krc_max_{}, krc_difference_max_{};
  std::array<long, kArmCount> settle_cycles_{};  // FRI cycles after an observer start before detecting
  std::array<long, kArmCount> since_start_{};    // FRI cycles since the observer's start
  long alarms_ = 0;
  double peak_ratio_ = 0.0;
  VectorX unexplained_both_, beyond_contact_both_;
  experiment::HandForceEstimate hand_;
  std::array<std::uint16_t, kArmCount> sequence_{};
  std::array<bool, kArmCount> seen_{};
  bool contact_on_A_;
  int first_arm_ = -1, first_joint_ = -1;
  double first_s_ = 0.0;
};

}  // namespace reldyn::robot
