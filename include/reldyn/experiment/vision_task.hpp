/// @file
/// Experiment 1 as the paper ran it (issue #15), the scenario's side: where the foam markers may
/// lie, the RGB-D camera (calibrated pose, field of view, resolution, rate, noise, calibration
/// error), the perception's settings and the task sequence (reldyn/control/task_sequencer.hpp).
/// load_scenario reads it from the sections `seed`, `plant.stand`, `markers`, `camera`,
/// `perception` and `sequence` (docs/vision.md); per run it becomes plant options, a perception
/// configuration and a sequence configuration (vision_plant_options() and friends).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "reldyn/control/controller_settings.hpp"
#include "reldyn/control/task_sequencer.hpp"
#include "reldyn/experiment/foam_marker.hpp"
#include "reldyn/experiment/plant_options.hpp"
#include "reldyn/experiment/camera_noise.hpp"
#include "reldyn/vision/foam_spots.hpp"

namespace reldyn::experiment {

/// Where one marker's spot may lie, drawn uniformly per run (m): along the chain from its gripped
/// end, across its top face.
struct MarkerRange {
  double along_min = 0.0, along_max = 0.0, across_min = 0.0, across_max = 0.0;
};

struct CameraSpec {
  Pose pose;               ///< the calibrated optical frame in the world: what perception uses
  double fovy_deg = 43.0;  ///< the MJCF camera's vertical field of view (with the resolution: the intrinsics)
  int width = 640, height = 480;
  double rate_hz = 30.0;
  StructuredLightNoise noise;
  /// The camera as mounted differs from `pose` by a seeded error of these sizes (a translation
  /// of calibration_error_m, a rotation of calibration_error_deg about a random axis).
  double calibration_error_m = 0.0, calibration_error_deg = 0.0;
};

struct VisionTaskSpec {
  bool enabled = false;  ///< the scenario has a `sequence`: the chain starts on its stand (plant.stand)
  std::uint64_t seed = 1;
  MarkerRange grip, clean;
  FoamMarkerOptions foam;
  CameraSpec camera;
  vision::FoamSpotConfig perception;  ///< thresholds; support plane, workspace and direction come from the stand
  double workspace_margin = 0.03;     ///< m around the chain's top face: the workspace box
  double max_spot_offset = 0.015, lift = 0.06;  ///< ChainFixture's
  Matrix3 tool_axes = Matrix3::Identity();      ///< {3} in {2} at contact
  SequenceConfig sequence;            ///< its numbers; the rest is set per run (sequence_config())
  /// Controller settings of the free-motion law, on top of free_motion_config() of the run's.
  std::vector<std::pair<std::string, SettingValue>> free_motion;
  /// m: the simulated operator attaches the chain only if the gripper's TCP is this close to the
  /// chain's axis under the gripping spot (ground truth; the robot's own check is
  /// SequenceConfig::grip_tolerance, on its own kinematics).
  double attach_tolerance = 0.01;
};

struct Scenario;
struct RunSpec;

/// The run's seed: the scenario's, mixed with the run's name (the same run always draws the same
/// markers, noise and calibration error; different runs draw different ones).
std::uint64_t run_seed(const Scenario& scenario, const RunSpec& run);

/// The plant of a run: the scenario's, with this run's markers and the camera as mounted.
PlantOptions vision_plant_options(const Scenario& scenario, const RunSpec& run);

/// The chain as the lab knows it, from the stand and the chain's options.
ChainFixture chain_fixture(const Scenario& scenario);

/// The perception's configuration: the scenario's thresholds, the chain's top face as the
/// support plane, a workspace box around it and the chain's direction as grip_to_clean.
vision::FoamSpotConfig perception_config(const Scenario& scenario);

/// The sequence of a run whose contact law is `contact_law`.
SequenceConfig sequence_config(const Scenario& scenario, const HybridControllerConfig& contact_law, const Pose& base_A_in_world,
                               int dof);

/// The true spot a marker marks (world, m), for the chain at rest at `chain_in_world`.
Vector3 marker_spot(const ChainStandOptions& stand, const ChainOptions& chain, int marker);

}  // namespace reldyn::experiment
