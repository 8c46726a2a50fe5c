// Simulation scenarios (YAML, strict: unknown keys are errors) and their runner.
//
//   scenario: chain_cleaning            # name
//   setup: ../models/dual_lwr4.yaml     # relative to the scenario file
//   duration_s: 20
//   settle_s: 4                          # statistics are taken after this time
//   force_ramp_s: 1.0                    # f_d ramps up smoothly from 0 over this time
//   plant: {timestep, joint_damping, sponge_friction, chain: {...} | cabinet: {...}}
//   initial:                             # where the operator placed the end-effectors
//     gripper: {position: [x, y, z], axes: {x: [...], y: [...]}}   # world frame, {2}
//     relative: {position: [...], axes: {x: [...], y: [...]}}      # {3} in {2}
//   task:
//     position_axes: [1, 0, 1]            # diag Σ_t (in {2}; task_rotation is identity)
//     orientation_axes: [1, 1, 1]
//     wrench: [0, 10, 0, 0, 0, 0]         # f_d, tool on environment, in {2}
//     trajectory: {axis: 2, kind: sin | cos_difference, amplitude, omega, phase_deg}
//   sensor: {frame: ft_sensor_frame, tool_links: [sponge], noise_N: 0, noise_Nm: 0, delay_cycles: 0}
//   reference_task: {kind: door, amplitude_deg, period_s, start_s, kp: [6], kd: [6]}  # optional
//   configurations: {NAME: {jacobian, inertia, force_law, kp, kv, kp_force, ki_force, kd_force,
//                    integral_limit, orientation_axes, coriolis, posture_kp, posture_kd,
//                    singularity: none | clamp | damped, min_eigenvalue}}
//   disturbances: {NAME: {attractor: {stiffness, damping, start_s, components: [{axis, amplitude, period_s}]},
//                         push: {body, force: [..], start_s, period_s}}}
//   runs: [{configuration: NAME, rate_hz: 125 | [125, 1000], disturbance: NAME | [..], jacobian: ..., name: ...}]
#pragma once

#include <functional>
#include <map>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "reldyn/control/hybrid_controller.hpp"
#include "reldyn/sim/plant.hpp"

namespace reldyn::sim {

struct Trajectory {
  int axis = 2;                  // relative axis 0..5 the signal is added to
  std::string kind = "none";     // none | sin | cos_difference
  double amplitude = 0.0, omega = 0.0, phase_deg = 0.0;
  double value(double t) const;
  double velocity(double t) const;
  double acceleration(double t) const;
};

struct ConfigurationSpec {
  std::string name;
  HybridControllerConfig config;   // rate_hz and absolute task set per run
  std::string jacobian, inertia, force_law;
};

struct AttractorComponent {
  Vector3 axis = Vector3::UnitX();
  double amplitude = 0.0, period_s = 1.0;
};

struct DisturbanceSpec {
  std::string name;
  bool attractor = false;
  bool external = false;  // true: a spring-damper force on the gripper; false: the reference arm's
                          // commanded absolute pose (null-space task) follows the moving attractor
  double stiffness = 1500.0, damping = 120.0, start_s = 0.0;
  std::vector<AttractorComponent> components;
  bool push = false;
  std::string push_body = "lwr_link_4";
  Vector3 push_force = Vector3::Zero();
  double push_start_s = 0.0, push_period_s = 4.0;
};

struct ReferenceTask {  // the reference arm's own absolute task (Experiment 2: the door)
  bool enabled = false;
  double amplitude_deg = 25.0, period_s = 10.0, start_s = 1.0;
  Vector6 kp = Vector6::Zero(), kd = Vector6::Zero();
};

struct RunSpec {
  std::string name, configuration, disturbance, jacobian;  // jacobian: override or empty
  double rate_hz = 125.0;
};

struct Scenario {
  std::string path, name, setup_path;
  double duration_s = 10.0, settle_s = 3.0, force_ramp_s = 1.0;
  PlantOptions plant;
  Pose gripper_in_world;   // {2} in the world at the start
  Pose relative_initial;   // {3} in {2} at the start
  Vector3 position_axes = Vector3(1, 0, 1), orientation_axes = Vector3::Ones();
  Vector6 wrench = Vector6::Zero();
  Trajectory trajectory;
  std::string sensor_frame = "ft_sensor_frame";
  std::vector<std::string> tool_links{"sponge"};
  double noise_N = 0.0, noise_Nm = 0.0;
  int delay_cycles = 0;
  bool payload_known = true;  // the chain's mass is given to the controller as A's load data
  // Setup file of the controller's arm models; empty: the plant's (setup_path). `reldyn sweep`
  // points it at perturbed copies (mass, tool COM errors); the mounting must be the same.
  std::string controller_setup_path;
  ReferenceTask reference_task;
  std::map<std::string, ConfigurationSpec> configurations;
  std::map<std::string, DisturbanceSpec> disturbances;
  std::vector<RunSpec> runs;
};

Scenario load_scenario(const std::string& path);

struct Snapshot {
  double t;
  std::vector<double> qpos;
};

struct RunResult {
  RunSpec spec;
  std::string jacobian, inertia, force_law;
  double force_desired = 0, force_mean = 0, force_rms_error = 0, contact_fraction = 0;
  double position_rms_error = 0, orientation_rms_error = 0, reference_travel = 0;
  double max_torque_ratio = 0, max_torque_ratio_requested = 0, saturated_fraction = 0;
  double realtime_factor = 0, wall_s = 0;
  double force_sensor_mean = 0;  // the same mean from the F/T reading (controller's view)
  double max_position_error = 0;
  // Exact Λ_R: largest 1-norm condition number of the model's Λ_R⁻¹ over the run, and the
  // fraction of control cycles in which the singularity handling changed Λ_R.
  double max_condition_number = 0, regularised_fraction = 0;
  // Joint limits (URDF): fraction of control cycles with some joint within 1° of a limit (the
  // plant stops it there, the controller's model does not know), and the joint closest to one.
  double joint_limit_fraction = 0, min_joint_limit_margin_rad = 0;
  std::string closest_limit_joint;
  bool diverged = false;
  std::string failure;
  std::string operator_mode;  // none | commanded | external_force
  std::vector<Snapshot> snapshots;  // plant states for renders
  std::vector<Snapshot> frames;     // for --video
};

struct RunOptions {
  std::string log_csv;               // empty: no log
  int snapshots = 6;
  double video_fps = 0.0;            // 0: no frames kept
  std::function<void(double)> progress;  // fraction of this run
};

RunResult run_scenario_run(const Scenario& scenario, const RunSpec& run, const RunOptions& options);

// One run's metrics as (key, value) pairs: the run objects of `reldyn sim`'s metrics.json and the
// Python module's run_scenario() dict are both written from this one list.
using MetricValue = std::variant<double, bool, std::string>;
std::vector<std::pair<std::string, MetricValue>> run_metrics(const Scenario& scenario, const RunResult& result);

// Initial joint configuration (both arms) placing {2} and {3} as the scenario says, from the
// controller's own arm models (inverse kinematics, deterministic).
VectorX initial_configuration(const Scenario& scenario);

}  // namespace reldyn::sim
