/// @file
/// One run of a scenario: the MuJoCo plant, the controller with its own stand-alone arm models,
/// simulated sensors, targets, operator disturbances, metrics, a log and renders.
///
/// Data flows one way: scenario → controller configuration → HybridController (which owns the
/// robot-side signal path) → torques → plant; the plant's ground truth goes only to the metrics,
/// the log and the renders.
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "reldyn/sim/scenario.hpp"

namespace reldyn::sim {

/// What a run of Experiment 1 from the stand measured (issue #15, docs/vision.md); NaN (and an
/// empty phase) for runs that start in contact.
struct SequenceResult {
  static constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  std::string phase;                   ///< the phase the run ended in
  double perception_frames = kNone;    ///< frames processed until the detection was confirmed (or it failed)
  double grip_error = kNone, clean_error = kNone;  ///< each confirmed spot's distance from its marker (m)
  double grip_offset = kNone;          ///< the gripper's TCP from the chain's axis under the gripping spot, when attached (m)
  double approach_s = kNone;           ///< from the start to steady contact (the wiping's start)
  double contact_onset_peak = kNone;   ///< largest contact force in the first second of contact (N), every plant step
  double contact_detection_delay_s = kNone;  ///< from the sponge's first touch to the controller's detection
  double chain_moved_before_grip = kNone;    ///< largest displacement of the chain from its rest pose before the grip (m)
  double early_contact = kNone;        ///< largest sponge contact force before its guarded move (N; 0: it touched nothing)
};

/// What a run measured (docs/control.md defines each metric; metrics.hpp names them).
struct RunResult {
  RunSpec spec;
  RelativeJacobian jacobian = RelativeJacobian::relative;  ///< as run (the run's override applied)
  InertiaFormula inertia = InertiaFormula::exact;
  ForceLaw force_law = ForceLaw::unified;
  OperatorMode operator_mode = OperatorMode::none;
  /// The plant the run ran on and what the controller knew of it.
  bool plant_drive = false;
  DriveScale plant_scale;
  double plant_viscous = -1.0, plant_coulomb = -1.0;  ///< absolute values on every joint, or < 0: the setup's
  int command_latency_cycles = 0;                     ///< 0 on the ideal plant
  double model_drive_inertia = 0.0;  ///< the share of the nominal apparent armature the controller models
  DriveModel model_friction = DriveModel::none;
  double force_desired = 0, force_mean = 0, force_rms_error = 0, contact_fraction = 0;
  double position_rms_error = 0, orientation_rms_error = 0, reference_travel = 0;
  double max_torque_ratio = 0, max_torque_ratio_requested = 0, saturated_fraction = 0;
  double realtime_factor = 0, wall_s = 0;
  double force_sensor_mean = 0;  ///< the same mean from the F/T reading (controller's view)
  double max_position_error = 0;
  /// Exact Λ_R: largest 1-norm condition number of the model's Λ_R⁻¹ over the run, and the
  /// fraction of control cycles in which the singularity handling changed Λ_R.
  double max_condition_number = 0, regularised_fraction = 0;
  /// Joint limits (URDF): fraction of control cycles with some joint within 1° of a limit (the
  /// plant stops it there, the controller's model does not know), and the joint closest to one.
  double joint_limit_fraction = 0, min_joint_limit_margin_rad = 0;
  std::string closest_limit_joint;
  SequenceResult sequence;
  bool diverged = false;
  std::string failure;
};

/// Receives the run's log: one row of numbers per control cycle (run_log.hpp has two sinks).
class LogSink {
 public:
  virtual ~LogSink() = default;
  virtual void begin(const std::vector<std::string>& columns) = 0;
  virtual void row(const std::vector<double>& values) = 0;
  virtual void end() {}
};

struct RunOptions {
  LogSink* log = nullptr;            ///< null: no log
  std::string render_dir;            ///< empty: no renders
  int snapshots = 6;                 ///< rendered PNG snapshots (and one strip) per run
  double video_fps = 0.0;            ///< > 0: also an MP4 at this frame rate
  std::function<void(double)> progress;  ///< fraction of this run done
};

/// Runs one run; a divergence ends the run and is reported (diverged, failure), not thrown.
/// Throws reldyn::Error for bad input (unreachable initial pose, unknown link, ...).
RunResult run_scenario_run(const Scenario& scenario, const RunSpec& run, const RunOptions& options);

/// Initial joint configuration (both arms) placing {2} and {3} as the scenario says, from the
/// controller's own arm models (inverse kinematics, deterministic).
VectorX initial_configuration(const Scenario& scenario);

}  // namespace reldyn::sim
