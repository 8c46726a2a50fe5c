#include "excitation_player.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "reldyn/backends/arm_backend.hpp"
#include "reldyn/control/minimum_jerk.hpp"
#include "reldyn/core/error.hpp"

namespace reldyn::robot {

namespace {

constexpr double kRestS = 0.5;          // at the centre before each pass and after it
constexpr double kMoveSpeedShare = 0.2;  // of each joint's URDF velocity limit, a move's peak
constexpr double kMinMoveS = 2.0;        // the first move, and the move back after a runaway
constexpr double kMinReturnS = 1.0;      // back to the centre between passes (the arms are about there)

const identify::ExcitationOptions& checked(const identify::ExcitationOptions& o) {
  identify::check_excitation_options(o);
  return o;
}

long pass_rows(double duration_s, double cycle_s) { return static_cast<long>(std::floor(duration_s / cycle_s + 1e-9)) + 1; }

std::string number(const char* format, double value) {
  char text[32];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

std::string arms_text(const std::array<bool, 2>& fitted) {
  if (fitted[0] && fitted[1]) return "the first pass's fit of both arms";
  if (fitted[0] || fitted[1]) return std::string("the first pass's fit of arm ") + (fitted[0] ? "A" : "B") + ", the nominal model of the other";
  return "the nominal model (the first pass's fit failed)";
}

// The operator's line once a pass is recorded, and what comes next.
std::string recorded_line(const identify::PassRecord& r, const identify::PassSequence& s) {
  std::string line = std::string(r.first ? "identify: first pass" : "identify: full pass") + " recorded: " + number("%.3g", r.duration_s) + " s, amplitude " +
                     number("%.3g", r.amplitude_rad) + " rad, " + number("%.2g", r.bandwidth_share) +
                     " of the tracker's bandwidth, tracking error ≤ " + number("%.4f", r.max_tracking_error_rad) + " rad";
  if (!s.done()) line += "; the full pass is tracked with " + arms_text(s.current().fitted);
  return line;
}

}  // namespace

ExcitationPlayer::ArmPlay::ArmPlay(const DualArmSetup& setup, const ArmSetup& arm, bool krc_gravity,
                                   const RobotIdentificationOptions& o, unsigned seed, long rows)
    : tracker(make_arm_model(setup, arm, ArmBackend::fast), arm.drive, krc_gravity),
      full_excitation(tracker.model().info().limits, identify::excitation_centre(tracker.model().info().limits),
                      checked(o.excitation), seed),
      next(identify::tracker_tuning(arm.drive, VectorX::Ones(arm.dof))),
      q_d(VectorX::Zero(kFriJoints)), dq_d(VectorX::Zero(kFriJoints)), ddq_d(VectorX::Zero(kFriJoints)),
      tau(VectorX::Zero(kFriJoints)), q_start(VectorX::Zero(kFriJoints)), q_last(VectorX::Zero(kFriJoints)),
      q(MatrixX::Zero(rows, kFriJoints)), dq(MatrixX::Zero(rows, kFriJoints)), sent(MatrixX::Zero(rows, kFriJoints)),
      gravity(MatrixX::Zero(rows, kFriJoints)), measured(MatrixX::Zero(rows, kFriJoints)),
      filled(static_cast<std::size_t>(rows), 0) {
  if (tracker.model().dof() != kFriJoints) throw Error("identify: an LWR 4+ on FRI has 7 joints");
  if (o.first.duration_s > 0) {
    const JointLimits& limits = tracker.model().info().limits;
    first_excitation.emplace(limits, identify::excitation_centre(limits), checked(identify::first_pass_excitation(o.excitation, o.first)),
                             seed);
  }
}

ExcitationPlayer::ExcitationPlayer(const DualArmSetup& setup, const TipLoad& load_A, bool krc_gravity,
                                   const RobotIdentificationOptions& o, double cycle_s, double hold_s)
    : sequence_(setup, o.excitation, o.bandwidth, o.first, o.retry_bandwidth_shares),
      krc_gravity_(krc_gravity),
      cycle_s_(cycle_s),
      hold_s_(hold_s),
      rows_first_(o.first.duration_s > 0 && cycle_s > 0 ? pass_rows(o.first.duration_s, cycle_s) : 0),
      rows_full_(cycle_s > 0 ? pass_rows(o.excitation.duration_s, cycle_s) : 0),
      rest_rows_(cycle_s > 0 ? static_cast<long>(std::ceil(kRestS / cycle_s)) : 0),
      arms_{ArmPlay(setup, setup.arm_A, krc_gravity, o, o.seed, std::max(rows_first_, rows_full_)),
            ArmPlay(setup, setup.arm_B, krc_gravity, o, o.seed + 1, std::max(rows_first_, rows_full_))} {
  if (!(cycle_s > 0)) throw Error("identify: the FRI cycle must be > 0");
  arms_[0].tracker.set_load(load_A);
  // After a runaway: the nominal model at the lowest bandwidth any pass of a retry would use.
  double lowest = o.first.duration_s > 0 ? o.first.bandwidth_share : 1.0;
  if (!o.retry_bandwidth_shares.empty()) lowest *= std::min(1.0, *std::min_element(o.retry_bandwidth_shares.begin(), o.retry_bandwidth_shares.end()));
  const identify::PassPlan& plan = sequence_.current();
  first_ = plan.first;
  for (std::size_t a = 0; a < kArmCount; ++a) {
    const DriveTrain& nominal = (a == 0 ? setup.arm_A : setup.arm_B).drive;
    recovery_[a] = identify::tracker_tuning(nominal, identify::tracker_bandwidths(nominal, kFriJoints, lowest * o.bandwidth.omega,
                                                                                  lowest * o.bandwidth.wrist_omega,
                                                                                  o.bandwidth.resonance_share));
    ArmPlay& arm = arms_[a];
    arm.tracker.tune(identify::tracker_tuning(plan.drive[a], plan.omega[a]));
    arm.excitation = first_ ? &*arm.first_excitation : &arm.full_excitation;
  }
}

long ExcitationPlayer::rows() const { return first_ ? rows_first_ : rows_full_; }

void ExcitationPlayer::start(const VectorX& q) {
  for (std::size_t a = 0; a < kArmCount; ++a) {
    ArmPlay& arm = arms_[a];
    arm.q_last = q.segment<kFriJoints>(kFriJoints * static_cast<Eigen::Index>(a));
    arm.first_sequence = arm.newest_row = arm.sequence = -1;
  }
  phase_ = Phase::play;
  move_to_centre(hold_s_, kMinMoveS);  // while the torques fade in the arms stay where they are
}

// Both arms from where they were last measured to the centre, at kMoveSpeedShare of the velocity
// limits, from t on; then a rest; then (playing) the pass.
void ExcitationPlayer::move_to_centre(double t, double min_s) {
  move_s_ = min_s;
  for (ArmPlay& arm : arms_) {
    arm.q_start = arm.q_last;
    const JointLimits& limits = arm.tracker.model().info().limits;
    for (int j = 0; j < kFriJoints; ++j) {
      const double distance = std::abs(arm.full_excitation.centre()(j) - arm.q_start(j));
      move_s_ = std::max(move_s_, 1.875 * distance / (kMoveSpeedShare * limits.velocity(j)));  // min-jerk peak rate
    }
  }
  segment_s_ = t;
  excite_at_s_ = t + move_s_ + kRestS;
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

// q_d, q̇_d, q̈_d of an arm at t (and its pass's row from the sequence counter once begun).
void ExcitationPlayer::desired(ArmPlay& a, double t, std::int64_t sequence) {
  if (phase_ == Phase::play && a.first_sequence < 0 && t >= excite_at_s_) a.first_sequence = sequence;
  if (phase_ == Phase::play && a.first_sequence >= 0) {
    const std::int64_t row = sequence - a.first_sequence;
    a.excitation->at(static_cast<double>(std::clamp<std::int64_t>(row, 0, rows() - 1)) * cycle_s_, a.q_d, a.dq_d, a.ddq_d);
    return;
  }
  const MinimumJerk s = minimum_jerk(t - segment_s_, move_s_);  // 0 before the segment, 1 after the move
  const auto& centre = a.full_excitation.centre();
  a.q_d = a.q_start + s.s * (centre - a.q_start);
  a.dq_d = s.ds * (centre - a.q_start);
  a.ddq_d = s.dds * (centre - a.q_start);
}

void ExcitationPlayer::step(int arm, double t, std::uint16_t sequence, const Joint7& q, const Joint7& dq, JointValues& tau) {
  if (phase_ == Phase::wait && t >= segment_s_ + move_s_ && next_ready_.load(std::memory_order_acquire)) begin_next_pass(t);
  ArmPlay& a = arms_[static_cast<std::size_t>(arm)];
  a.q_last = q;
  const std::int64_t unwrapped = unwrap(a, sequence);
  desired(a, t, unwrapped);
  if (phase_ == Phase::play && a.first_sequence >= 0) {
    for (int j = 0; j < kFriJoints; ++j) {
      const double error = std::abs(a.q_d(j) - q(j));
      max_tracking_error_ = std::max(max_tracking_error_, error);
      if (identify::ran_away(error)) {
        run_away(arm, j, t, static_cast<double>(unwrapped - a.first_sequence) * cycle_s_, error);
        desired(a, t, unwrapped);
        break;
      }
    }
  }
  a.tracker.step(q, dq, a.q_d, a.dq_d, a.ddq_d, a.tau);
  for (int j = 0; j < kFriJoints; ++j) tau[static_cast<std::size_t>(j)] = a.tau(j);
}

// The pass stops: both arms back to the centre from where they are, tracked softly (the
// nominal model at the lowest bandwidth a retry would use), and the sequence told.
void ExcitationPlayer::run_away(int arm, int joint, double t, double pass_t, double error) {
  runaway_arm_ = arm;
  runaway_joint_ = joint;
  runaway_t_ = pass_t;
  runaway_error_ = error;
  for (std::size_t a = 0; a < kArmCount; ++a) {
    arms_[a].tracker.tune(recovery_[a]);
    arms_[a].first_sequence = -1;
  }
  phase_ = Phase::wait;
  move_to_centre(t, kMinMoveS);
  event_.store(kRanAway, std::memory_order_release);
}

// Both arms rested at the centre after the pass: held there while between_passes() works.
void ExcitationPlayer::end_pass(double t) {
  for (ArmPlay& arm : arms_) {
    arm.first_sequence = -1;
    arm.q_last = arm.full_excitation.centre();
  }
  phase_ = Phase::wait;
  move_to_centre(t, kRestS);  // from the centre: a hold
  event_.store(kCompleted, std::memory_order_release);
}

void ExcitationPlayer::begin_next_pass(double t) {
  next_ready_.store(false, std::memory_order_relaxed);
  first_ = next_first_;
  for (ArmPlay& arm : arms_) {
    arm.tracker.tune(arm.next);
    arm.excitation = first_ ? &*arm.first_excitation : &arm.full_excitation;
    arm.first_sequence = arm.newest_row = -1;
    std::fill(arm.filled.begin(), arm.filled.end(), 0);
  }
  max_tracking_error_ = 0.0;
  phase_ = Phase::play;
  move_to_centre(t, kMinReturnS);
}

void ExcitationPlayer::record(int arm, std::uint16_t sequence, const FriMeasurement& m, const Joint7& dq, const JointValues& sent) {
  ArmPlay& a = arms_[static_cast<std::size_t>(arm)];
  const std::int64_t unwrapped = unwrap(a, sequence);
  if (phase_ != Phase::play || a.first_sequence < 0) return;
  const std::int64_t row = unwrapped - a.first_sequence;
  a.newest_row = std::max(a.newest_row, row);
  if (row >= 0 && row < rows()) {
    const auto r = static_cast<Eigen::Index>(row);
    a.q.row(r) = joints_from_fri(m.data.measured_joint_position).transpose();
    a.dq.row(r) = dq.transpose();
    a.gravity.row(r) = joints_from_fri(m.data.gravity).transpose();
    a.measured.row(r) = joints_from_fri(m.data.measured_torque).transpose();
    for (int j = 0; j < kFriJoints; ++j) a.sent(r, j) = sent[static_cast<std::size_t>(j)];
    a.filled[static_cast<std::size_t>(row)] = 1;
  }
  const bool ended = std::all_of(arms_.begin(), arms_.end(), [&](const ArmPlay& p) { return p.newest_row >= rows() - 1 + rest_rows_; });
  if (ended) end_pass(static_cast<double>(row) * cycle_s_ + excite_at_s_);
}

std::optional<std::string> ExcitationPlayer::between_passes() {
  const int event = event_.load(std::memory_order_acquire);
  if (event == kNone || done() || failed_.load(std::memory_order_acquire)) return std::nullopt;
  std::string line;
  try {
    if (event == kCompleted) {
      const RobotIdentificationRecord r = assemble();
      sequence_.completed(r.arms[0], r.arms[1], max_tracking_error_);
      line = recorded_line(sequence_.passes().back(), sequence_);
    } else {
      const std::string joint = std::string(runaway_arm_ == 0 ? "A" : "B") + "'s " +
                                arms_[static_cast<std::size_t>(runaway_arm_)].tracker.model().info().joint_names[static_cast<std::size_t>(runaway_joint_)];
      line = sequence_.failed(identify::runaway_message(runaway_t_, joint, runaway_error_), true, runaway_error_);
    }
  } catch (const Error& e) {
    failure_ = e.what();
    event_.store(kNone, std::memory_order_relaxed);
    failed_.store(true, std::memory_order_release);
    return std::nullopt;  // the run stops with it as the reason
  }
  event_.store(kNone, std::memory_order_relaxed);
  if (sequence_.done()) {
    done_.store(true, std::memory_order_release);
    return line;
  }
  const identify::PassPlan& plan = sequence_.current();
  for (std::size_t a = 0; a < kArmCount; ++a) arms_[a].next = identify::tracker_tuning(plan.drive[a], plan.omega[a]);
  next_first_ = plan.first;
  next_ready_.store(true, std::memory_order_release);
  return line;
}

RobotIdentificationRecord ExcitationPlayer::result() const {
  RobotIdentificationRecord out = assemble();
  out.complete = done();
  out.passes = sequence_.passes();
  out.bandwidth_share = sequence_.bandwidth_share();
  return out;
}

RobotIdentificationRecord ExcitationPlayer::assemble() const {
  RobotIdentificationRecord out;
  out.max_tracking_error = max_tracking_error_;
  const long rows_ = rows();
  for (std::size_t i = 0; i < kArmCount; ++i) {
    const ArmPlay& a = arms_[i];
    // A lost measurement: q interpolated between its neighbours, the torque held (the KRC keeps
    // the last answer it had). Rows before the first and after the last recorded one stay out.
    long first = 0, last = rows_ - 1;
    while (first < rows_ && !a.filled[static_cast<std::size_t>(first)]) ++first;
    while (last >= first && !a.filled[static_cast<std::size_t>(last)]) --last;
    MatrixX q = a.q.topRows(rows_), dq = a.dq.topRows(rows_), sent = a.sent.topRows(rows_), gravity = a.gravity.topRows(rows_),
            measured = a.measured.topRows(rows_);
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
    rec.filled_in.resize(static_cast<std::size_t>(n));
    for (long k = 0; k < n; ++k) rec.filled_in[static_cast<std::size_t>(k)] = !a.filled[static_cast<std::size_t>(first + 1 + k)];
  }
  return out;
}

}  // namespace reldyn::robot
