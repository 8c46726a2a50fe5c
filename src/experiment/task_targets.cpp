#include "reldyn/experiment/task_targets.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace reldyn::experiment {

namespace {

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

}  // namespace

TaskTargets::TaskTargets(const Scenario& s, const Pose& relative_start, const Pose& gripper_start, const Pose& base_A,
                         const Vector3& gripper_world)
    : scenario_(s),
      relative_start_(relative_start),
      gripper_start_(gripper_start),
      base_A_(base_A),
      gripper_world_(gripper_world),
      hinge_(s.plant.cabinet.door_plane_point + Vector3(0, s.plant.cabinet.door_width, 0)) {}

void TaskTargets::relative(double t, RelativeTarget& target) const {
  const Trajectory& tr = scenario_.trajectory;
  target.position = relative_start_.position;
  target.rotation = relative_start_.rotation;
  target.velocity.setZero();
  target.acceleration.setZero();
  if (tr.axis < 3) {
    target.position(tr.axis) += tr.value(t);
  } else {
    target.rotation = relative_start_.rotation * Eigen::AngleAxisd(tr.value(t), Vector3::Unit(tr.axis - 3)).toRotationMatrix();
  }
  target.velocity(tr.axis) = tr.velocity(t);
  target.acceleration(tr.axis) = tr.acceleration(t);
  target.wrench = scenario_.wrench * (scenario_.force_ramp_s > 0 ? smoothstep(t / scenario_.force_ramp_s) : 1.0);
}

Vector3 TaskTargets::door_handle(double t) const {
  const ReferenceTask& rt = scenario_.reference_task;
  const double angle = t < rt.start_s ? 0.0
                                      : -rt.amplitude_deg * M_PI / 180.0 * 0.5 *
                                            (1 - std::cos(2 * M_PI * (t - rt.start_s) / rt.period_s));
  return hinge_ + Eigen::AngleAxisd(angle, Vector3::UnitZ()) * (gripper_world_ - hinge_);
}

void TaskTargets::absolute(double t, AbsoluteTarget& target) const {
  target.pose = gripper_start_;
  target.velocity.setZero();
  if (!scenario_.reference_task.enabled) return;
  const double h = 1e-4;
  target.pose.position = base_A_.rotation.transpose() * (door_handle(t) - base_A_.position);
  target.velocity.head<3>() = base_A_.rotation.transpose() * (door_handle(t + h) - door_handle(t - h)) / (2 * h);
}

}  // namespace reldyn::experiment
