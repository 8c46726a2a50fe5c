/// @file
/// The identification's two passes, as the simulator (`reldyn identify`) and the robot
/// (`reldyn robot --identify`) both run them: a first small, short excitation tracked with the
/// nominal model, fitted, then the full excitation tracked with what the first fit found (its
/// rotors bound each joint's bandwidth below the rotor-on-spring mode); should the full pass run
/// away (a tracking error above 0.2 rad), both passes again at lower shares of the tracker's
/// bandwidth. PassSequence plans each pass and learns how it went; the caller plays it (on the
/// plant or through FRI). No simulator.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "reldyn/core/error.hpp"
#include "reldyn/identify/estimator.hpp"
#include "reldyn/identify/excitation.hpp"
#include "reldyn/setup/dual_arm_setup.hpp"

namespace reldyn::identify {

/// The first pass: short and small, with the nominal tracker.
struct FirstPassOptions {
  double duration_s = 10.0;       ///< 0: no first pass (the full excitation with the nominal tracker)
  double amplitude_share = 0.3;   ///< of the full excitation's amplitude, velocity share and acceleration bound
  double min_velocity = 0.1;      ///< rad/s, the first fit's (slower motion than the full one)
  /// Of the tracker's bandwidths: at 1.25 × Drake's rotors the nominal tracker at 25 rad/s let
  /// A2 run away even on the small excitation; at 0.6 of it, it tracked (docs/identification.md).
  double bandwidth_share = 0.6;
};

/// Throws reldyn::Error naming what is out of range.
void check_first_pass_options(const FirstPassOptions& first);

/// The excitation tracker's bandwidths before the caps and the retries' shares.
struct TrackerBandwidth {
  double omega = 25.0;        ///< rad/s, the joint tracker's bandwidth (JointTracker)
  double wrist_omega = 30.0;  ///< rad/s, the same for the last three joints
  /// Each joint's bandwidth at most this × sqrt(K/B) of its drive in the tracker's model
  /// (tracker_bandwidths): at 1.25 × Drake's rotors the tracker at 25/30 rad/s ran away at A6
  /// (0.67 of its 45 rad/s mode) with the rotors known, and tracked at 0.6 of it (0.4, A2 0.25).
  double resonance_share = 0.3;
};

/// Should the tracker run away, both passes again at these shares of the bandwidths, in turn, as
/// a lab would (the fit does not use the tracker's gains). One plant of issue #27's range ran
/// away at B's A6 at full bandwidth.
inline const std::vector<double> kRetryBandwidthShares = {0.6, 0.35};

/// rad: a tracking error above this on any joint is a runaway (the pass stops there).
constexpr double kRunawayErrorRad = 0.2;

/// Whether a tracking error (rad, any joint) is a runaway (NaN is).
inline bool ran_away(double tracking_error_rad) { return !(tracking_error_rad <= kRunawayErrorRad); }

/// The runaway's one line: when (s of the pass), which joint, how far.
std::string runaway_message(double t_s, const std::string& joint, double error_rad);

/// The tracker ran away (a tracking error above kRunawayErrorRad).
class ExcitationRanAway : public Error {
 public:
  using Error::Error;
};

/// The first pass's excitation: `first`'s shares of the full one's amplitude, velocity share and
/// acceleration bound, its duration, fades at most a fifth of it.
ExcitationOptions first_pass_excitation(const ExcitationOptions& full, const FirstPassOptions& first);

/// The drive train the full pass's tracker uses from the first pass's fit of an arm: the fitted
/// total friction (what the command sees, the feed-forward wants that) and rotors no lighter than
/// the nominal ones (a tracker whose model is heavier than the plant tracks stiffer, a lighter one
/// softer; the first fit's light rotors are its least certain).
DriveTrain first_fit_drive(const ArmSetup& nominal_arm, const ArmEstimate& first_fit);

/// One pass as PassSequence plans it.
struct PassPlan {
  int attempt = 0;              ///< 0: the first try; i: the retry at the i-th retry share; one more: the last resort (full bandwidth, unmoved joints held)
  bool first = false;           ///< the small first pass (else the full one)
  double attempt_share = 1.0;   ///< the attempt's share of the bandwidths (below 1 in a retry)
  double omega_share = 1.0;     ///< the tracker's: attempt_share, × FirstPassOptions::bandwidth_share in a first pass
  ExcitationOptions excitation;
  std::array<DriveTrain, 2> drive;  ///< arm A, B: the tracker's model of the drive train
  std::array<VectorX, 2> omega;     ///< arm A, B: per joint bandwidth (rad/s), capped by `drive`'s rotor modes
  std::array<bool, 2> fitted{};     ///< drive[a] is the first pass's fit (else the nominal one or the caller's)
};

/// How a pass went (identification.json's excitation.passes).
struct PassRecord {
  int attempt = 0;
  bool first = false;
  double bandwidth_share = 1.0;      ///< the tracker's (PassPlan::omega_share)
  double duration_s = 0.0, amplitude_rad = 0.0;
  std::array<bool, 2> fitted{};      ///< the tracker used the first pass's fit (A, B)
  std::string outcome;               ///< "completed", "ran away", "failed"
  std::string message;               ///< why it did not complete; empty when it did
  double max_tracking_error_rad = 0.0;
};

/// The sequence of passes (see the file's comment). Not real-time: it fits and allocates.
class PassSequence {
 public:
  /// `nominal`: the controller's model of the arms; `tracker_drive`: a drive train per arm in place
  /// of the nominal one for the nominal passes (empty: the setup's). Throws reldyn::Error for bad options.
  PassSequence(const DualArmSetup& nominal, const ExcitationOptions& full, const TrackerBandwidth& bandwidth,
               const FirstPassOptions& first, std::vector<double> retry_shares = kRetryBandwidthShares,
               std::array<std::optional<DriveTrain>, 2> tracker_drive = {});

  const PassPlan& current() const { return plan_; }
  /// The full pass completed: nothing more to play.
  bool done() const { return done_; }
  /// The current pass was played to its end; a first pass is fitted here (A, B) for the full one's tracker.
  void completed(const ArmRecording& A, const ArmRecording& B, double max_tracking_error_rad);
  /// The current pass stopped with `what`. A first pass gives way to the full one tracked with the
  /// nominal model; a full pass that ran away is retried at the next share. After the last share,
  /// should an arm's first fit of that attempt have failed (a joint dry friction held still), one
  /// more attempt at the full bandwidth whose first fit holds those joints (EstimatorOptions::
  /// hold_unmoved_joints: their Coulomb feed-forward at least the torque that held them). Returns the
  /// line to tell (what follows). Throws ExcitationRanAway once the last attempt ran away,
  /// reldyn::Error (`what`) for a full pass that failed otherwise.
  std::string failed(const std::string& what, bool ran_away, double max_tracking_error_rad);
  const std::vector<PassRecord>& passes() const { return passes_; }
  /// The options' share of the bandwidths the last attempt ran at (1 without a retry).
  double bandwidth_share() const { return plan_.attempt_share; }

 private:
  void plan(int attempt, bool first, const std::array<std::optional<DriveTrain>, 2>& fitted);
  void record(const std::string& outcome, const std::string& message, double max_tracking_error_rad);

  DualArmSetup nominal_;
  ExcitationOptions full_;
  TrackerBandwidth bandwidth_;
  FirstPassOptions first_;
  std::vector<double> retry_shares_;
  std::array<std::optional<DriveTrain>, 2> tracker_drive_;
  PassPlan plan_;
  std::vector<PassRecord> passes_;
  bool done_ = false;
  bool first_fit_failed_ = false;  ///< an arm's first fit of the current attempt failed
  bool hold_unmoved_ = false;      ///< the last resort: the first fit holds the joints that did not move
};

}  // namespace reldyn::identify
