// The task's metrics of a robot run, computed as the simulator's RunStatistics computes them
// (src/experiment/run_statistics.cpp) but from what the controller measured, since a robot has no
// ground truth. Sums only: add() is allocation-free. Internal to reldyn_robot_loop.
#pragma once

#include "reldyn/control/hybrid_controller.hpp"
#include "reldyn/robot_loop/robot_loop.hpp"
#include "reldyn/experiment/scenario.hpp"

namespace reldyn::robot {

class TaskAccumulator {
 public:
  explicit TaskAccumulator(const experiment::Scenario& scenario);
  // One controller step at task time `task_t` (s since commanding started); counted from settle_s on.
  void add(double task_t, const HybridControllerData& controller);
  TaskStatistics result() const;

 private:
  double settle_s_;
  int force_axis_;  // the force-controlled translation axis of {2}, or −1
  double force_desired_;
  Vector3 position_axes_;
  double sum_f_ = 0, sum_f2_ = 0, sum_p2_ = 0;
  std::uint64_t n_ = 0;
};

}  // namespace reldyn::robot
