// `reldyn robot --identify` (docs/identification.md, On the robot): the identification's passes
// (identify::PassSequence, as `reldyn identify` plays them on the plant) through FRI in joint
// torque mode. Per arm: hold where commanding began while the torques fade in, a minimum-jerk
// joint move to the excitation's centre, a rest, the pass (timed by the KRC's sequence counter,
// unwrapped, one row per FRI cycle), a rest at the centre; then, held at the centre, the pass is
// handed to between_passes() (the first pass's fit, the next pass's plan, off the real-time
// thread), and the next pass starts with a move back to the centre. A runaway (tracking error
// above 0.2 rad) ends its pass at once: both arms are brought to rest and back to the centre at
// the lowest bandwidth a retry would use, then the sequence says what follows (a retry, or the
// run stops: failure()). Each row records what the robot side sees: msrJntPos, q̇
// differentiated from it, the torque sent, FRI's gravity torques and msrJntTrq. Everything the
// real-time path touches is allocated in the constructor: start(), step() and record() do not
// allocate; between_passes() does (it fits). The two threads hand over through atomics only.
// Internal to reldyn_robot_loop.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "reldyn/identify/excitation.hpp"
#include "reldyn/identify/two_pass.hpp"
#include "reldyn/robot_io/fri_conversions.hpp"
#include "reldyn/robot_io/fri_packet.hpp"
#include "reldyn/robot_loop/robot_loop.hpp"

namespace reldyn::robot {

class ExcitationPlayer {
 public:
  // `setup`: the controller's model of the arms (nominal link model and drive values); `load_A`:
  // the load data the KRC has for A (the tracker's feed-forward); `krc_gravity`: the KRC adds
  // gravity (else the tracker sends it). Throws reldyn::Error for bad options.
  ExcitationPlayer(const DualArmSetup& setup, const TipLoad& load_A, bool krc_gravity, const RobotIdentificationOptions& options,
                   double cycle_s, double hold_s);

  // Commanding began with both arms at q (A's 7 joints first): the moves to the centres start.
  void start(const VectorX& q);
  // The torque for arm's newest measurement (KRC sequence `sequence`), t s after start().
  void step(int arm, double t, std::uint16_t sequence, const Joint7& q, const Joint7& dq, JointValues& tau);
  // After the watchdog: the torque sent in answer to that measurement, with what it carried.
  void record(int arm, std::uint16_t sequence, const FriMeasurement& m, const Joint7& dq, const JointValues& sent);
  // Off the real-time thread, called again and again: once a pass has ended, tells the sequence
  // how it went (fitting a first pass) and readies the next pass for step(). Returns the line
  // to tell the operator ("identify: ..."), if any. Never throws: a sequence that ends in failure sets failure().
  std::optional<std::string> between_passes();
  // The full pass was played, recorded and rested at the centre.
  bool done() const { return done_.load(std::memory_order_acquire); }
  // Non-null once the run must stop: the last share ran away (one line).
  const char* failure() const { return failed_.load(std::memory_order_acquire) ? failure_.c_str() : nullptr; }
  // The last pass's recordings (rows as below) and every pass's record: row k pairs msrJntPos of
  // cycle k with the torque that acted over cycle k (the answer to cycle k − 1, as a KRC applies
  // it, plus FRI's gravity torques when the KRC adds them).
  RobotIdentificationRecord result() const;

 private:
  struct ArmPlay {
    ArmPlay(const DualArmSetup& setup, const ArmSetup& arm, bool krc_gravity, const RobotIdentificationOptions& o, unsigned seed,
            long rows);
    identify::JointTracker tracker;
    std::optional<identify::Excitation> first_excitation;  // none without a first pass
    identify::Excitation full_excitation;
    const identify::Excitation* excitation = nullptr;      // the pass's
    identify::TrackerTuning next;                          // the next pass's tracker, readied by between_passes()
    VectorX q_d, dq_d, ddq_d, tau, q_start, q_last;
    std::int64_t sequence = -1;        // the KRC's 16-bit counter, unwrapped; -1: no measurement yet
    std::uint16_t raw_sequence = 0;    // its newest raw value
    std::int64_t first_sequence = -1;  // of the pass's first row; -1: not begun (or ended)
    std::int64_t newest_row = -1;
    MatrixX q, dq, sent, gravity, measured;  // rows x 7 (the longest pass's)
    std::vector<char> filled;                // rows recorded
  };
  // What the real-time side hands to between_passes().
  enum Event : int { kNone, kCompleted, kRanAway };
  enum class Phase { play, wait };  // play: moving, resting, exciting; wait: held for between_passes()

  static std::int64_t unwrap(ArmPlay& a, std::uint16_t sequence);  // the same for the same measurement
  void desired(ArmPlay& a, double t, std::int64_t sequence);
  void move_to_centre(double t, double min_s);  // both arms, from where they were last measured
  void begin_next_pass(double t);
  void end_pass(double t);
  void run_away(int arm, int joint, double t, double pass_t, double error);
  RobotIdentificationRecord assemble() const;
  long rows() const;

  identify::PassSequence sequence_;  // touched by between_passes() only
  bool krc_gravity_;
  double cycle_s_, hold_s_, move_s_ = 0.0, segment_s_ = 0.0, excite_at_s_ = 0.0;
  long rows_first_ = 0, rows_full_, rest_rows_;
  bool first_ = false;  // the pass playing is a first pass
  Phase phase_ = Phase::play;
  double max_tracking_error_ = 0.0;  // this pass's
  // A runaway: arm, joint, t of the pass, error
  int runaway_arm_ = 0, runaway_joint_ = 0;
  double runaway_t_ = 0.0, runaway_error_ = 0.0;
  identify::TrackerTuning recovery_[kArmCount];  // after a runaway: the nominal model at the lowest retry bandwidth
  std::atomic<int> event_{kNone};
  std::atomic<bool> next_ready_{false}, done_{false}, failed_{false};
  bool next_first_ = false;
  std::string failure_;
  std::array<ArmPlay, kArmCount> arms_;
};

}  // namespace reldyn::robot
