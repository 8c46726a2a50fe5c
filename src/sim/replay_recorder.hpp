// A simulated run's browser replay (docs/replay.md), recorded once per control cycle: decimated
// frames (about 50 per second) of the moving bodies' poses and the overlays, every cycle's plot
// values; written by finish(). Storage is reserved up front, so recording allocates nothing.
// Internal to reldyn_sim (the runner uses it).
#pragma once

#include <string>

#include "reldyn/control/hybrid_controller.hpp"
#include "reldyn/experiment/run_result.hpp"
#include "reldyn/experiment/tick.hpp"
#include "reldyn/plant/operator.hpp"
#include "reldyn/sim/replay.hpp"

namespace reldyn::sim {

class ReplayRecorder {
 public:
  // Records nothing when `path` is empty.
  ReplayRecorder(std::string path, const Plant& plant, const experiment::Scenario& s, const experiment::RunSpec& run, int force_axis);
  // After a control cycle's tick is filled; `person` (may be null) at its task time.
  void at(const experiment::Tick& tick, const Plant& plant, const HybridControllerData& cd, const RelativeTarget& target,
          const Operator* person, double task_t);
  // Writes the replay with the run's outcome.
  void finish(const experiment::RunResult& result);

 private:
  void push_frame();
  std::string path_;
  const experiment::Scenario& scenario_;
  int force_axis_ = -1, stride_ = 1, moving_ = 0;
  long ticks_ = 0;
  bool stopped_ = false, pending_ = false, in_contact_ = false, contact_seen_ = false, all_contact_ = true;
  int last_phase_ = -2, contact_losses_ = 0;
  double last_t_ = 0.0, pending_t_ = 0.0;
  ReplayData data_;
  // The newest cycle not yet a frame: poses, desired {3}, F/T, contact, operator.
  std::vector<double> poses_, scratch_;
  double desired_[7] = {}, ft_[6] = {}, operator_[6] = {};
  bool contact_ = false;
};

}  // namespace reldyn::sim
