/// @file
/// The run's targets: the relative task's desired pose, twist, acceleration and wrench over time,
/// and the reference arm's absolute target (its start pose, or Experiment 2's door path). Shared by
/// the simulator's runner and the robot loop, which computes its targets itself. Allocation-free.
#pragma once

#include "reldyn/experiment/scenario.hpp"

namespace reldyn::experiment {

class TaskTargets {
 public:
  /// relative_start: {3} in {2} at the start (controller's models); gripper_start: A's tip in A's
  /// base at the start; base_A: A's base in the world; gripper_world: A's tip in the world.
  TaskTargets(const Scenario& scenario, const Pose& relative_start, const Pose& gripper_start, const Pose& base_A,
              const Vector3& gripper_world);

  void relative(double t, RelativeTarget& target) const;
  void absolute(double t, AbsoluteTarget& target) const;
  const Pose& gripper_start() const { return gripper_start_; }

 private:
  Vector3 door_handle(double t) const;  ///< world position of door A's handle at t
  const Scenario& scenario_;
  Pose relative_start_, gripper_start_, base_A_;
  Vector3 gripper_world_, hinge_;
};

}  // namespace reldyn::experiment
