#include "task_statistics.hpp"

#include <cmath>

namespace reldyn::robot {

namespace {

// As the runner picks it: the last translation axis of {2} that is not position-controlled.
int force_axis(const experiment::Scenario& s) {
  int axis = -1;
  for (int i = 0; i < 3; ++i) {
    if (s.position_axes(i) == 0.0) axis = i;
  }
  return axis;
}

}  // namespace

TaskAccumulator::TaskAccumulator(const experiment::Scenario& s)
    : settle_s_(s.settle_s),
      force_axis_(force_axis(s)),
      force_desired_(force_axis_ >= 0 ? s.wrench(force_axis_) : 0.0),
      position_axes_(s.position_axes) {}

void TaskAccumulator::add(double task_t, const HybridControllerData& d) {
  if (task_t < settle_s_) return;
  const double f = force_axis_ >= 0 ? d.wrench_measured(force_axis_) : 0.0;
  sum_f_ += f;
  sum_f2_ += (f - force_desired_) * (f - force_desired_);
  sum_p2_ += d.error.head<3>().cwiseProduct(position_axes_).squaredNorm();  // e = 2p3 − p_d
  ++n_;
}

TaskStatistics TaskAccumulator::result() const {
  TaskStatistics t;
  t.samples = n_;
  if (n_ == 0) return t;
  const double n = static_cast<double>(n_);
  t.force_mean_N = sum_f_ / n;
  t.force_rms_error_N = std::sqrt(sum_f2_ / n);
  t.position_rms_error_m = std::sqrt(sum_p2_ / n);
  return t;
}

}  // namespace reldyn::robot
