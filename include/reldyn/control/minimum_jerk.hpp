/// @file
/// Minimum-jerk motion (Flash & Hogan 1985): the smooth point-to-point profile of the task
/// sequence's free motions (reldyn/control/task_sequencer.hpp). A path starts and ends at rest
/// with zero acceleration, so a controller tracking it needs no step in force.
#pragma once

#include "reldyn/core/types.hpp"

namespace reldyn {

/// The profile s(x) = 10x³ − 15x⁴ + 6x⁵ of x = t / duration, clamped to [0, 1], and its first two
/// time derivatives. Its peak rate is 1.875 / duration (at x = 1/2).
struct MinimumJerk {
  double s = 0.0, ds = 0.0, dds = 0.0;
};
MinimumJerk minimum_jerk(double t, double duration);

/// A frame's pose, twist and acceleration in some parent frame: [linear; angular], the angular
/// parts as rotation rates about the parent's axes.
struct CartesianSample {
  Pose pose;
  Vector6 velocity = Vector6::Zero();
  Vector6 acceleration = Vector6::Zero();
};

/// A straight Cartesian path of one frame from `start` to `end` (both in the same parent frame):
/// the origin moves along the segment, the orientation turns about the one fixed axis of
/// R_startᵀ R_end, both timed by minimum_jerk().
class MinimumJerkPath {
 public:
  MinimumJerkPath() = default;  ///< at rest at the identity
  /// Throws reldyn::Error for a non-finite pose or a duration that is not > 0 and finite.
  MinimumJerkPath(const Pose& start, const Pose& end, double duration);

  /// The shortest duration with a peak speed of at most max_speed (m/s) and a peak rotation rate
  /// of at most max_angular_speed (rad/s), and at least min_duration (s).
  static double duration(const Pose& start, const Pose& end, double max_speed, double max_angular_speed,
                         double min_duration);

  /// The path at time t from its start (before 0: the start, after the duration: the end, at rest).
  void sample(double t, CartesianSample& out) const;
  const Pose& start() const { return start_; }
  const Pose& end() const { return end_; }
  double duration() const { return duration_; }

 private:
  Pose start_, end_;
  Vector3 rotation_;  // R_startᵀ R_end as a rotation vector, in the start frame
  double duration_ = 1.0;
};

}  // namespace reldyn
