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
#include "reldyn/identify/two_pass.hpp"

namespace reldyn::sim {

struct ExcitationRunOptions {
  identify::ExcitationOptions excitation;
  unsigned seed = 1;                       ///< arm A's trajectory; B's is seed + 1
  double tracking_omega = identify::TrackerBandwidth{}.omega;          ///< rad/s (identify::TrackerBandwidth)
  double wrist_omega = identify::TrackerBandwidth{}.wrist_omega;       ///< rad/s, the last three joints
  double resonance_share = identify::TrackerBandwidth{}.resonance_share;  ///< of each drive's rotor mode
  std::function<void(double)> progress;   ///< fraction of the excitation done
  /// The drive trains the joint tracker's feed-forward uses (rotors, friction), per arm; empty:
  /// the controller setup's (the nominal ones). run_two_pass_excitation sets them from its first pass.
  std::optional<DriveTrain> tracker_drive_A, tracker_drive_B;
  /// run_two_pass_excitation: should the tracker run away, both passes again at these shares of
  /// the bandwidths above, in turn (identify::kRetryBandwidthShares).
  std::vector<double> retry_bandwidth_shares = identify::kRetryBandwidthShares;
  /// Told of each retry and of a first pass that failed (one line); empty: the line goes to stderr.
  std::function<void(const std::string&)> note;
};

using identify::ExcitationRanAway;
using identify::FirstPassOptions;

struct ExcitationRecord {
  identify::ArmRecording A, B;
  double wall_s = 0.0;                 ///< the excitation's wall time
  double max_tracking_error = 0.0;     ///< rad, any joint
  double max_torque_ratio = 0.0;       ///< largest |desired torque| over the effort limit
  double min_limit_distance = 0.0;     ///< rad, smallest distance of any joint to its position limit
  double max_velocity_ratio = 0.0;     ///< largest |q̇| over the velocity limit
  double bandwidth_share = 1.0;        ///< of the options' tracker bandwidths, the run's (below 1 after a retry)
  std::vector<identify::PassRecord> passes;  ///< run_two_pass_excitation: every pass played, the returned one last
};

/// The scenario's plant as the identification runs it (task objects removed, KRC in torque mode).
experiment::PlantOptions excitation_plant(const experiment::Scenario& scenario);

/// Runs the excitation. Throws reldyn::Error for an excitation that touches anything with the
/// tool, a tracking error above 0.2 rad (the plant ran away) or bad options.
ExcitationRecord run_excitation(const experiment::Scenario& scenario, const ExcitationRunOptions& options);

/// The identification's passes (identify::PassSequence: a first small pass tracked with the
/// nominal model, fitted, the full pass tracked with what it found; a runaway retried at lower
/// bandwidths, each retry and a failed first pass told to options.note or stderr) on the plant.
/// Only the last pass's recording is returned, with every pass's record. Throws as run_excitation
/// (ExcitationRanAway once the last share ran away too).
ExcitationRecord run_two_pass_excitation(const experiment::Scenario& scenario, const ExcitationRunOptions& options,
                                         const FirstPassOptions& first = {});

}  // namespace reldyn::sim
