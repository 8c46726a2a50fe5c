#include "reldyn/control/minimum_jerk.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "reldyn/control/hybrid_controller.hpp"
#include "reldyn/core/error.hpp"

namespace reldyn {

namespace {

constexpr double kPeakRate = 1.875;  // max of ds/dx

bool finite(const Pose& p) { return all_finite(p.rotation) && all_finite(p.position); }

}  // namespace

MinimumJerk minimum_jerk(double t, double duration) {
  MinimumJerk m;
  const double x = std::clamp(t / duration, 0.0, 1.0);
  if (x <= 0.0) return m;
  if (x >= 1.0) {
    m.s = 1.0;
    return m;
  }
  const double x2 = x * x, x3 = x2 * x;
  m.s = x3 * (10.0 - 15.0 * x + 6.0 * x2);
  m.ds = 30.0 * x2 * (1.0 - x) * (1.0 - x) / duration;
  m.dds = 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x) / (duration * duration);
  return m;
}

MinimumJerkPath::MinimumJerkPath(const Pose& start, const Pose& end, double duration)
    : start_(start), end_(end), duration_(duration) {
  if (!finite(start) || !finite(end)) throw Error("minimum-jerk path: start and end poses must be finite");
  if (!(duration > 0.0) || !std::isfinite(duration)) throw Error("minimum-jerk path: duration must be > 0 and finite");
  rotation_ = start.rotation.transpose() * orientation_error(end.rotation, start.rotation);
}

double MinimumJerkPath::duration(const Pose& start, const Pose& end, double max_speed, double max_angular_speed,
                                 double min_duration) {
  const double distance = (end.position - start.position).norm();
  const double angle = orientation_error(end.rotation, start.rotation).norm();
  return std::max({min_duration, kPeakRate * distance / max_speed, kPeakRate * angle / max_angular_speed});
}

void MinimumJerkPath::sample(double t, CartesianSample& out) const {
  const MinimumJerk m = minimum_jerk(t, duration_);
  const Vector3 delta = end_.position - start_.position;
  const Vector3 axis_angle = start_.rotation * rotation_;  // the fixed axis in the parent frame, times the angle
  out.pose.position = start_.position + m.s * delta;
  const double angle = rotation_.norm();
  out.pose.rotation = angle < 1e-12 ? start_.rotation
                                    : Matrix3(start_.rotation * Eigen::AngleAxisd(m.s * angle, rotation_ / angle).toRotationMatrix());
  out.velocity << m.ds * delta, m.ds * axis_angle;
  out.acceleration << m.dds * delta, m.dds * axis_angle;
}

}  // namespace reldyn
