#include "hand_statistics.hpp"

#include <cmath>

namespace reldyn::robot {

namespace {

std::array<double, 3> array_of(const Vector3& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

void HandAccumulator::add(const experiment::HandForceEstimate& hand, const Vector3& yield_offset, const ArmTerms& A) {
  const Matrix3& R = hand.base_A().rotation;
  if (n_ == 0) start_ = A.tip.position;
  ++n_;
  const Vector3 f = hand.gripper_force_world();
  sum_f2_ += f.squaredNorm();
  if (f.norm() > peak_f_) {
    peak_f_ = f.norm();
    peak_force_ = f;
  }
  yield_ = R * yield_offset;
  peak_yield_ = std::max(peak_yield_, yield_.norm());
  displacement_ = R * (A.tip.position - start_);
  peak_travel_ = std::max(peak_travel_, displacement_.norm());
}

HandStatistics HandAccumulator::result(bool disturbance_compensation, double yield_damping) const {
  HandStatistics s;
  s.disturbance_compensation = disturbance_compensation;
  s.yield_damping_Ns_per_m = yield_damping;
  s.samples = n_;
  if (n_ == 0) return s;
  s.force_rms_N = std::sqrt(sum_f2_ / static_cast<double>(n_));
  s.force_peak_N = peak_f_;
  s.force_peak_world_N = array_of(peak_force_);
  s.yield_offset_max_m = peak_yield_;
  s.yield_offset_m = array_of(yield_);
  s.gripper_travel_max_m = peak_travel_;
  s.gripper_displacement_m = array_of(displacement_);
  return s;
}

}  // namespace reldyn::robot
