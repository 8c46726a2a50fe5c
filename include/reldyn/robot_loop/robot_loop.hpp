/// @file
/// `reldyn robot`'s loop: the hybrid controller of a scenario configuration on two FRI
/// connections and an RDT F/T stream (docs/robot.md).
///
/// One real-time thread waits on the three sockets at once. Each new measurement of an arm runs
/// one controller step with the newest state of both arms (the other arm's positions brought
/// forward to this measurement's arrival by its velocity estimate) and the newest F/T record,
/// passes the torques through the watchdog and answers that arm at once, so neither arm ever
/// waits for the other. The controller therefore steps twice per FRI cycle: its rate is 2/cycle.
/// Nothing on that path allocates, locks or writes files: log records go through a lock-free
/// ring to a writer thread.
#pragma once

#include <atomic>
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "reldyn/identify/estimator.hpp"
#include "reldyn/identify/excitation.hpp"
#include "reldyn/identify/two_pass.hpp"

#include "reldyn/robot_io/latency_histogram.hpp"
#include "reldyn/robot_loop/robot_config.hpp"
#include "reldyn/robot_io/sequence_tracker.hpp"
#include "reldyn/robot_io/udp_endpoint.hpp"

namespace reldyn::robot {

/// `reldyn robot --identify` (docs/identification.md): the identification's passes
/// (identify::PassSequence, as `reldyn identify` runs them) played through FRI in joint torque
/// mode in place of the task, both arms, the last one recorded for the estimator.
struct RobotIdentificationOptions {
  identify::ExcitationOptions excitation;  ///< the full pass's
  unsigned seed = 1;                       ///< arm A's trajectory; B's is seed + 1 (as `reldyn identify`)
  identify::TrackerBandwidth bandwidth;    ///< the joint tracker's, before the caps and retries
  identify::FirstPassOptions first;        ///< the first pass (duration 0: none)
  std::vector<double> retry_bandwidth_shares = identify::kRetryBandwidthShares;
};

/// What the excitation recorded, per arm (A first): the estimator's recording of the last pass
/// (msrJntPos, and the torque that acted over each cycle: the answer to the previous measurement,
/// plus FRI's gravity torques when the KRC adds them) and beside it q̇ (differentiated msrJntPos)
/// and msrJntTrq; and every pass played.
struct RobotIdentificationRecord {
  std::array<identify::ArmRecording, kArmCount> arms;
  std::array<MatrixX, kArmCount> velocity, measured_torque;  ///< rows as arms[i].q
  std::array<std::uint64_t, kArmCount> missing_rows{};       ///< lost measurements filled in
  double max_tracking_error = 0.0;  ///< rad, any joint during the last pass
  bool complete = false;            ///< the full pass was played and recorded
  std::vector<identify::PassRecord> passes;  ///< every pass played, the recorded one last
  double bandwidth_share = 1.0;     ///< of the tracker's bandwidths, the last attempt's (below 1 after a retry)
};

struct RobotRunOptions {
  /// > 0: stop after this long commanding (a dry run: this long after the start); 0: until a signal.
  double duration_s = 0.0;
  /// Never command: answer with zero torques, run the controller and log what it would send.
  bool dry_run = false;
  /// Set by the caller's signal handler to the signal's number (SIGINT, SIGTERM): stops the run
  /// as a stop request (torques ramped to zero). Null: no signals.
  const std::atomic<int>* signal = nullptr;
  /// Receives the start-up messages (real-time scheduling, locked memory; one line each).
  std::function<void(const std::string&)> say;
  /// Given: play the identification's excitation instead of the task; the run stops by itself
  /// once it is recorded (duration_s must be 0, dry_run false).
  std::optional<RobotIdentificationOptions> identify;
};

struct ArmRunStatistics {
  std::uint64_t cycles = 0;         ///< measurements answered
  LatencySummary answer_latency;    ///< ns, arrival of a measurement to its answer sent
  LatencySummary compute;           ///< ns, controller step and watchdog for one measurement
  FriSequenceCounters sequence;     ///< lost (gaps in the KRC's counter), late answers, ...
  EndpointCounters endpoint;        ///< datagrams received, dropped, malformed by reason
};

/// The task's metrics as the simulator computes them (src/experiment/run_statistics.cpp), from what the
/// controller measured: after the scenario's settle_s of commanding, the measured relative force
/// along the force axis, its RMS error to the scenario's wrench, and the RMS of the relative
/// position error on the position-controlled axes.
struct TaskStatistics {
  double force_mean_N = 0.0, force_rms_error_N = 0.0, position_rms_error_m = 0.0;
  std::uint64_t samples = 0;
};

/// The constrained law's counters over the run (docs/constraints.md; zeros without constraints).
struct ConstraintStatistics {
  bool enabled = false;          ///< the configuration has constraints
  int qp_active_max = 0;         ///< most limits active in one controller step
  int qp_iterations_max = 0;     ///< most solver iterations in one controller step
  long qp_infeasible_cycles = 0; ///< steps whose limits could not all hold (least-violation torques)
};

/// The collision detectors of both arms (docs/robot.md, Collisions).
struct CollisionStatistics {
  long alarms = 0;            ///< alarms raised on either arm (each from below the threshold)
  double detected_s = -1.0;   ///< the first alarm, s of the task (a dry run: since the start); -1: none
  int arm = -1;               ///< the first alarm's arm (0 = A, 1 = B), joint (1..7); -1: none
  int joint = -1;
  double peak_threshold_ratio = 0.0;  ///< the largest fast unexplained torque over its threshold
  /// Per arm and joint, the largest |fast unexplained torque| and |observer residual| (N·m): a
  /// free-motion run's noise floor, from which the thresholds are set.
  std::array<std::array<double, kFriJoints>, kArmCount> fast_max_Nm{}, residual_max_Nm{};
  /// Per arm and joint, the largest |KRC's estimate (FRI estExtJntTrq)| and |observer residual −
  /// that estimate| (N·m): a cross-check of the observer against the robot's own model.
  std::array<std::array<double, kFriJoints>, kArmCount> krc_external_max_Nm{}, krc_difference_max_Nm{};
  std::string reaction;       ///< the configured reaction to an alarm
  double reacted_s = -1.0;    ///< when the reaction took over (s of the task); -1: never
};

/// The hand's force at A's gripper as A's joint torques estimate it (the simulator's estimate,
/// experiment::HandForceEstimate) and A's answer to it, over A's measurements while commanding
/// (docs/robot.md, The hand). World frame; zeros without a commanded measurement.
struct HandStatistics {
  bool disturbance_compensation = false;  ///< the configuration's: the estimate kept out of the relative task
  double yield_damping_Ns_per_m = 0.0;    ///< the configuration's: A's pose gives way to it (0: held)
  std::uint64_t samples = 0;              ///< A's commanded measurements
  double force_rms_N = 0.0, force_peak_N = 0.0;  ///< |estimated gripper force|
  std::array<double, 3> force_peak_world_N{};    ///< the estimate at its peak
  double yield_offset_max_m = 0.0;               ///< the largest |yield offset| of A's absolute target
  std::array<double, 3> yield_offset_m{};        ///< the yield offset at the end
  /// A's gripper (the controller's kinematics of msrJntPos) from where commanding started: the
  /// largest distance and the displacement at the end.
  double gripper_travel_max_m = 0.0;
  std::array<double, 3> gripper_displacement_m{};
};

struct RobotRunStatistics {
  std::array<ArmRunStatistics, kArmCount> arms;
  ConstraintStatistics constraints;
  LatencySummary skew;  ///< ns, distance from a measurement to the other arm's nearest one
  std::uint64_t ft_samples = 0;
  double ft_max_age_s = 0.0;  ///< largest age of the newest F/T record at a controller step
  EndpointCounters ft_endpoint;
  TaskStatistics task;
  CollisionStatistics collision;
  HandStatistics hand;
  double commanded_s = 0.0;          ///< time in commanding (ramp up included)
  std::string stopped_by;            ///< empty: the duration ended the run; else the cause, one line
  int signal = 0;                    ///< the signal that stopped it, or 0
  bool fault = false;                ///< a safety stop (or not ready in time)
  /// Before commanding, a link that never answered stops the run at start_timeout_s, or at the
  /// duration when that is shorter: `no_answer`, not a fault (nothing was commanded).
  bool no_answer = false;
  std::vector<std::string> never_answered;  ///< "A", "B", "ft": no datagram came from these peers
  std::uint64_t log_rows = 0, log_overflows = 0;  ///< rows written; records dropped (ring full)
  bool log_failed = false;                        ///< a write to the log failed (disk full, ...)
  std::optional<RobotIdentificationRecord> identification;  ///< with RobotRunOptions::identify
};

/// Loads the scenario, builds the controller, opens the sockets, runs until the duration, a
/// fault or a signal, stops safely and returns the statistics. Throws reldyn::Error (one line)
/// for bad configurations and sockets that cannot be bound, before anything is sent.
RobotRunStatistics run_robot(const RobotConfig& config, const RobotRunOptions& options);

}  // namespace reldyn::robot
