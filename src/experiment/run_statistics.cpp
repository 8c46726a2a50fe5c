#include "reldyn/experiment/run_statistics.hpp"

#include <cmath>

namespace reldyn::experiment {

RunStatistics::RunStatistics(const Scenario& s, int force_axis, const JointLimits& limits,
                             const std::vector<std::string>& joint_names, const Vector3& reference_start)
    : scenario_(s), force_axis_(force_axis), limits_(limits), joint_names_(joint_names), reference_start_(reference_start),
      task_start_(s.vision.enabled ? INFINITY : 0.0) {
  partial_.min_joint_limit_margin_rad = INFINITY;
}

void RunStatistics::begin_task(double t, const Vector3& reference) {
  task_start_ = t;
  reference_start_ = reference;
}

void RunStatistics::add(const Tick& tick, const HybridControllerData& cd, const VectorX& torque_limit) {
  RunResult& r = partial_;
  if (tick.t >= task_start_) r.reference_travel = std::max(r.reference_travel, (tick.reference - reference_start_).norm());
  r.max_torque_ratio_requested = std::max(r.max_torque_ratio_requested, cd.max_torque_ratio);
  // The applied joint torque (with gravity, whoever adds it) is the clamped requested torque.
  r.max_torque_ratio = std::max(r.max_torque_ratio, (cd.tau_requested.cwiseAbs().array() / torque_limit.array()).min(1.0).maxCoeff());
  r.max_condition_number = std::max(r.max_condition_number, cd.relative.op.condition_number);
  ++n_ticks_;
  n_saturated_ += cd.saturated;
  n_regularised_ += cd.relative.op.regularised;
  Eigen::Index closest = 0;
  const double margin = (tick.q_true - limits_.lower).cwiseMin(limits_.upper - tick.q_true).minCoeff(&closest);
  if (margin < M_PI / 180.0) ++n_at_limit_;
  if (margin < r.min_joint_limit_margin_rad) {
    r.min_joint_limit_margin_rad = margin;
    r.closest_limit_joint = joint_names_[static_cast<std::size_t>(closest)];
  }
  if (tick.t < task_start_ + scenario_.settle_s) return;
  const double force_desired = force_axis_ >= 0 ? scenario_.wrench(force_axis_) : 0.0;
  const double fe = tick.f_contact_axis - force_desired;
  sum_f_ += tick.f_contact_axis;
  sum_f2_ += fe * fe;
  sum_fs_ += force_axis_ >= 0 ? tick.f_rel(force_axis_) : 0.0;
  const Vector3 selected = (tick.p_rel - tick.p_rel_d).cwiseProduct(scenario_.position_axes);
  sum_p2_ += selected.squaredNorm();
  r.max_position_error = std::max(r.max_position_error, selected.norm());
  sum_o2_ += tick.rot_err.squaredNorm();
  n_contact_ += tick.contact;
  ++n_stats_;
}

void RunStatistics::finish(RunResult& r) const {
  const RunResult& p = partial_;
  r.force_desired = force_axis_ >= 0 ? scenario_.wrench(force_axis_) : 0.0;
  r.reference_travel = p.reference_travel;
  r.max_torque_ratio = p.max_torque_ratio;
  r.max_torque_ratio_requested = p.max_torque_ratio_requested;
  r.max_condition_number = p.max_condition_number;
  r.max_position_error = p.max_position_error;
  r.min_joint_limit_margin_rad = p.min_joint_limit_margin_rad;
  r.closest_limit_joint = p.closest_limit_joint;
  if (n_stats_ > 0) {
    r.force_mean = sum_f_ / n_stats_;
    r.force_sensor_mean = sum_fs_ / n_stats_;
    r.force_rms_error = std::sqrt(sum_f2_ / n_stats_);
    r.contact_fraction = static_cast<double>(n_contact_) / n_stats_;
    r.position_rms_error = std::sqrt(sum_p2_ / n_stats_);
    r.orientation_rms_error = std::sqrt(sum_o2_ / n_stats_);
  }
  const double ticks = std::max<long>(n_ticks_, 1);
  r.saturated_fraction = n_saturated_ / ticks;
  r.regularised_fraction = n_regularised_ / ticks;
  r.joint_limit_fraction = n_at_limit_ / ticks;
}

}  // namespace reldyn::experiment
