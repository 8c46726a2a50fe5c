#include "excitation_player.hpp"

#include <algorithm>
#include <cmath>

#include "reldyn/backends/arm_backend.hpp"
#include "reldyn/control/minimum_jerk.hpp"
#include "reldyn/core/error.hpp"

namespace reldyn::robot {

namespace {

constexpr double kRestS = 0.5;          // at the centre before the excitation and after it
constexpr double kMoveSpeedShare = 0.2;  // of each joint's URDF velocity limit, the move's peak
constexpr double kMinMoveS = 2.0;

const identify::ExcitationOptions& checked(const identify::ExcitationOptions& o) {
  identify::check_excitation_options(o);
  return o;
}

}  // namespace

ExcitationPlayer::ArmPlay::ArmPlay(const DualArmSetup& setup, const ArmSetup& arm, bool krc_gravity,
                                   const RobotIdentificationOptions& o, unsigned seed, long rows)
    : tracker(make_arm_model(setup, arm, ArmBackend::fast), arm.drive, krc_gravity, o.tracking_omega, o.wrist_omega),
      excitation(tracker.model().info().limits, identify::excitation_centre(tracker.model().info().limits), checked(o.excitation),
                 seed),
      q_d(VectorX::Zero(kFriJoints)), dq_d(VectorX::Zero(kFriJoints)), ddq_d(VectorX::Zero(kFriJoints)),
      tau(VectorX::Zero(kFriJoints)), q_start(VectorX::Zero(kFriJoints)),
      q(MatrixX::Zero(rows, kFriJoints)), dq(MatrixX::Zero(rows, kFriJoints)), sent(MatrixX::Zero(rows, kFriJoints)),
      gravity(MatrixX::Zero(rows, kFriJoints)), measured(MatrixX::Zero(rows, kFriJoints)),
      filled(static_cast<std::size_t>(rows), 0) {
  if (tracker.model().dof() != kFriJoints) throw Error("identify: an LWR 4+ on FRI has 7 joints");
}

ExcitationPlayer::ExcitationPlayer(const DualArmSetup& setup, const TipLoad& load_A, bool krc_gravity,
                                   const RobotIdentificationOptions& o, double cycle_s, double hold_s)
    : krc_gravity_(krc_gravity),
      cycle_s_(cycle_s),
      hold_s_(hold_s),
      rows_(static_cast<long>(std::floor(o.excitation.duration_s / cycle_s + 1e-9)) + 1),
      rest_rows_(static_cast<long>(std::ceil(kRestS / cycle_s))),
      arms_{ArmPlay(setup, setup.arm_A, krc_gravity, o, o.seed, rows_), ArmPlay(setup, setup.arm_B, krc_gravity, o, o.seed + 1, rows_)} {
  if (!(cycle_s > 0)) throw Error("identify: the FRI cycle must be > 0");
  arms_[0].tracker.set_load(load_A);
}

void ExcitationPlayer::start(const VectorX& q) {
  move_s_ = kMinMoveS;
  for (std::size_t a = 0; a < kArmCount; ++a) {
    ArmPlay& arm = arms_[a];
    arm.q_start = q.segment<kFriJoints>(kFriJoints * static_cast<Eigen::Index>(a));
    const JointLimits& limits = arm.tracker.model().info().limits;
    for (int j = 0; j < kFriJoints; ++j) {
      const double distance = std::abs(arm.excitation.centre()(j) - arm.q_start(j));
      move_s_ = std::max(move_s_, 1.875 * distance / (kMoveSpeedShare * limits.velocity(j)));  // min-jerk peak rate
    }
    arm.first_sequence = arm.newest_row = arm.sequence = -1;
  }
  excite_at_s_ = hold_s_ + move_s_ + kRestS;
}

// The link rejects duplicate and stale measurements: each new one steps the counter forward.
std::int64_t ExcitationPlayer::unwrap(ArmPlay& a, std::uint16_t sequence) {
  if (a.sequence < 0) {
    a.sequence = sequence;
  } else {
    a.sequence += static_cast<std::uint16_t>(sequence - a.raw_sequence);
  }
  a.raw_sequence = sequence;
  return a.sequence;
}

// q_d, q̇_d, q̈_d of an arm at t (and its excitation row from the sequence counter once begun).
void ExcitationPlayer::desired(ArmPlay& a, double t, std::int64_t sequence) {
  if (a.first_sequence < 0 && t >= excite_at_s_) a.first_sequence = sequence;
  if (a.first_sequence >= 0) {
    const std::int64_t row = sequence - a.first_sequence;
    a.excitation.at(static_cast<double>(std::clamp<std::int64_t>(row, 0, rows_ - 1)) * cycle_s_, a.q_d, a.dq_d, a.ddq_d);
    return;
  }
  const MinimumJerk s = minimum_jerk(t - hold_s_, move_s_);  // 0 before the hold ends, 1 after the move
  const auto& centre = a.excitation.centre();
  a.q_d = a.q_start + s.s * (centre - a.q_start);
  a.dq_d = s.ds * (centre - a.q_start);
  a.ddq_d = s.dds * (centre - a.q_start);
}

void ExcitationPlayer::step(int arm, double t, std::uint16_t sequence, const Joint7& q, const Joint7& dq, JointValues& tau) {
  ArmPlay& a = arms_[static_cast<std::size_t>(arm)];
  desired(a, t, unwrap(a, sequence));
  a.tracker.step(q, dq, a.q_d, a.dq_d, a.ddq_d, a.tau);
  for (int j = 0; j < kFriJoints; ++j) tau[static_cast<std::size_t>(j)] = a.tau(j);
  if (a.first_sequence >= 0) max_tracking_error_ = std::max(max_tracking_error_, (a.q_d - q).cwiseAbs().maxCoeff());
}

void ExcitationPlayer::record(int arm, std::uint16_t sequence, const FriMeasurement& m, const Joint7& dq, const JointValues& sent) {
  ArmPlay& a = arms_[static_cast<std::size_t>(arm)];
  const std::int64_t unwrapped = unwrap(a, sequence);
  if (a.first_sequence < 0) return;
  const std::int64_t row = unwrapped - a.first_sequence;
  a.newest_row = std::max(a.newest_row, row);
  if (row < 0 || row >= rows_) return;
  const auto r = static_cast<Eigen::Index>(row);
  a.q.row(r) = joints_from_fri(m.data.measured_joint_position).transpose();
  a.dq.row(r) = dq.transpose();
  a.gravity.row(r) = joints_from_fri(m.data.gravity).transpose();
  a.measured.row(r) = joints_from_fri(m.data.measured_torque).transpose();
  for (int j = 0; j < kFriJoints; ++j) a.sent(r, j) = sent[static_cast<std::size_t>(j)];
  a.filled[static_cast<std::size_t>(row)] = 1;
}

bool ExcitationPlayer::done() const {
  return std::all_of(arms_.begin(), arms_.end(), [&](const ArmPlay& a) { return a.newest_row >= rows_ - 1 + rest_rows_; });
}

RobotIdentificationRecord ExcitationPlayer::result() const {
  RobotIdentificationRecord out;
  out.max_tracking_error = max_tracking_error_;
  out.complete = done();
  for (std::size_t i = 0; i < kArmCount; ++i) {
    const ArmPlay& a = arms_[i];
    // A lost measurement: q interpolated between its neighbours, the torque held (the KRC keeps
    // the last answer it had). Rows before the first and after the last recorded one stay out.
    long first = 0, last = rows_ - 1;
    while (first < rows_ && !a.filled[static_cast<std::size_t>(first)]) ++first;
    while (last >= first && !a.filled[static_cast<std::size_t>(last)]) --last;
    MatrixX q = a.q, dq = a.dq, sent = a.sent, gravity = a.gravity, measured = a.measured;
    std::uint64_t missing = 0;
    for (long k = first + 1; k < last; ++k) {
      if (a.filled[static_cast<std::size_t>(k)]) continue;
      long next = k + 1;
      while (!a.filled[static_cast<std::size_t>(next)]) ++next;
      const double w = 1.0 / static_cast<double>(next - k + 1);
      q.row(k) = (1 - w) * q.row(k - 1) + w * q.row(next);
      dq.row(k) = (1 - w) * dq.row(k - 1) + w * dq.row(next);
      gravity.row(k) = (1 - w) * gravity.row(k - 1) + w * gravity.row(next);
      measured.row(k) = measured.row(k - 1);
      sent.row(k) = sent.row(k - 1);
      ++missing;
    }
    out.missing_rows[i] = missing;
    const long n = std::max(0L, last - first);  // row first + 1 .. last: each has the previous row's answer
    identify::ArmRecording& rec = out.arms[i];
    rec.period_s = cycle_s_;
    if (n == 0) continue;
    rec.q = q.middleRows(first + 1, n);
    rec.tau = sent.middleRows(first, n);
    if (krc_gravity_) rec.tau += gravity.middleRows(first + 1, n);
    out.velocity[i] = dq.middleRows(first + 1, n);
    out.measured_torque[i] = measured.middleRows(first + 1, n);
    rec.tau_sensor = out.measured_torque[i];  // msrJntTrq, read with q
  }
  return out;
}

}  // namespace reldyn::robot
