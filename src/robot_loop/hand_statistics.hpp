// The hand's estimate at A's gripper and A's answer to it over a robot run (docs/robot.md, The
// hand): sums and extremes of A's commanded measurements only, add() is allocation-free.
// Internal to reldyn_robot_loop.
#pragma once

#include "reldyn/core/arm_model.hpp"
#include "reldyn/experiment/external_force_estimate.hpp"
#include "reldyn/robot_loop/robot_loop.hpp"

namespace reldyn::robot {

class HandAccumulator {
 public:
  // One commanded step on A's measurement: the estimate, the yield offset (A's base) and A's
  // terms (its gripper, from msrJntPos). The first one is where the gripper's travel starts.
  void add(const experiment::HandForceEstimate& hand, const Vector3& yield_offset, const ArmTerms& A);
  HandStatistics result(bool disturbance_compensation, double yield_damping) const;

 private:
  std::uint64_t n_ = 0;
  double sum_f2_ = 0.0, peak_f_ = 0.0, peak_yield_ = 0.0, peak_travel_ = 0.0;
  Vector3 start_ = Vector3::Zero(), displacement_ = Vector3::Zero(), yield_ = Vector3::Zero();
  Vector3 peak_force_ = Vector3::Zero();
};

}  // namespace reldyn::robot
