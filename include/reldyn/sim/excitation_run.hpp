/// @file
/// Playing the identification's excitation (reldyn/identify/excitation.hpp) on a scenario's
/// plant: both arms at once, each tracking its own seeded trajectory about the middle of its
/// joint ranges, with the scenario's drive train, robot controller (switched to torque control,
/// as for an identification on the robot) and sensors, but without its task objects: the cabinet
/// and the chain's stand are removed, a chain held in A's gripper stays (it is A's payload). The
/// recording is what the robot side records over FRI: measured positions and the drives' desired
/// torque (the command plus the KRC's gravity torques), aligned for the command latency and the
/// measurement delay.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "reldyn/core/error.hpp"

#include "reldyn/experiment/scenario.hpp"
#include "reldyn/identify/estimator.hpp"
#include "reldyn/identify/excitation.hpp"

namespace reldyn::sim {

struct ExcitationRunOptions {
  identify::ExcitationOptions excitation;
  unsigned seed = 1;                       ///< arm A's trajectory; B's is seed + 1
  double tracking_omega = 25.0;            ///< rad/s, the joint tracker's bandwidth (JointTracker)
  double wrist_omega = 30.0;               ///< rad/s, the same for the last three joints
  /// Each joint's bandwidth at most this × sqrt(K/B) of its drive in the tracker's model
  /// (identify::tracker_bandwidths): at 1.25 × Drake's rotors the tracker at 25/30 rad/s ran away
  /// at A6 (0.67 of its 45 rad/s mode) with the rotors known, and tracked at 0.6 of it (0.4, A2 0.25).
  double resonance_share = 0.3;
  std::function<void(double)> progress;   ///< fraction of the excitation done
  /// The drive trains the joint tracker's feed-forward uses (rotors, friction), per arm; empty:
  /// the controller setup's (the nominal ones). run_two_pass_excitation sets them from its first pass.
  std::optional<DriveTrain> tracker_drive_A, tracker_drive_B;
  /// run_two_pass_excitation: should the tracker run away, both passes again at these shares of
  /// the bandwidths above, in turn, as a lab would (the fit does not use the tracker's gains).
  /// One plant of issue #27's range ran away at B's A6 at full bandwidth.
  std::vector<double> retry_bandwidth_shares = {0.6, 0.35};
  /// Told of each retry (one line); empty: the line goes to stderr.
  std::function<void(const std::string&)> note;
};

/// The tracker ran away (a tracking error above 0.2 rad).
class ExcitationRanAway : public Error {
 public:
  using Error::Error;
};

/// The first pass of run_two_pass_excitation: short and small, with the nominal tracker.
struct FirstPassOptions {
  double duration_s = 10.0;       ///< 0: no first pass (the full excitation with the nominal tracker)
  double amplitude_share = 0.3;   ///< of the full excitation's amplitude, velocity share and acceleration bound
  double min_velocity = 0.1;      ///< rad/s, the first fit's (slower motion than the full one)
  /// Of the tracker's bandwidths: at 1.25 × Drake's rotors the nominal tracker at 25 rad/s let
  /// A2 run away even on the small excitation; at 0.6 of it, it tracked (docs/identification.md).
  double bandwidth_share = 0.6;
};

struct ExcitationRecord {
  identify::ArmRecording A, B;
  double wall_s = 0.0;                 ///< the excitation's wall time
  double max_tracking_error = 0.0;     ///< rad, any joint
  double max_torque_ratio = 0.0;       ///< largest |desired torque| over the effort limit
  double min_limit_distance = 0.0;     ///< rad, smallest distance of any joint to its position limit
  double max_velocity_ratio = 0.0;     ///< largest |q̇| over the velocity limit
  double bandwidth_share = 1.0;        ///< of the options' tracker bandwidths, the run's (below 1 after a retry)
};

/// The scenario's plant as the identification runs it (task objects removed, KRC in torque mode).
experiment::PlantOptions excitation_plant(const experiment::Scenario& scenario);

/// Runs the excitation. Throws reldyn::Error for an excitation that touches anything with the
/// tool, a tracking error above 0.2 rad (the plant ran away) or bad options.
ExcitationRecord run_excitation(const experiment::Scenario& scenario, const ExcitationRunOptions& options);

/// What a lab does with a drive train it does not know (issue #27's rotors span 0.25 × nominal to
/// 14.5 × nominal at A7): a first small, short excitation tracked with the nominal model, fitted
/// (identify::estimate_arm, bounded), then the full excitation tracked with the drive trains the
/// first fit found (rotors and friction in the feed-forward and in the feedback's inertia), so
/// that the tracker's bandwidth is what it was designed for on every plant of the range. Only
/// the second pass is returned. A first pass that fails (runs away, or a joint moves too little
/// for its fit) leaves the nominal model in that arm's tracker (both arms' if the pass itself
/// failed). Should the tracker run away, both passes are run again at the options'
/// retry_bandwidth_shares of the bandwidths, in turn (each retry told to options.note or stderr).
/// Throws as run_excitation (ExcitationRanAway once the last share ran away too).
ExcitationRecord run_two_pass_excitation(const experiment::Scenario& scenario, const ExcitationRunOptions& options,
                                         const FirstPassOptions& first = {});

}  // namespace reldyn::sim
