/// @file
/// What `reldyn identify` (and `reldyn robot --identify`) writes: the identified setup file (the
/// scenario's setup with the identified drive blocks and payloads) and identification.json
/// (every value with its standard error, the fit's quality, the measured and predicted torques
/// for the plots). One writer per file format.
#pragma once

#include <string>

#include <vector>

#include "reldyn/identify/estimator.hpp"
#include "reldyn/identify/two_pass.hpp"
#include "reldyn/setup/dual_arm_setup.hpp"

namespace reldyn::identify {

/// Both arms' estimates and what they were measured with.
struct Identification {
  ArmEstimate A, B;
  std::string source;            ///< the scenario (or robot configuration) file
  unsigned seed = 0;
  double duration_s = 0.0;       ///< excitation, s
  double excitation_wall_s = 0.0, estimation_wall_s = 0.0;
  std::vector<PassRecord> passes;  ///< every pass played (PassSequence), the fitted one last
  double bandwidth_share = 1.0;    ///< of the tracker's bandwidths, the last attempt's (below 1 after a retry)
};

/// The rotor inertia the setup's `armature` means (B, before the torque loop's reduction):
/// apparent × (1 + K_T) of the arm's torque loop (1 without one).
double armature_factor(const ArmSetup& arm);

/// The fit's prior lower bound on each apparent rotor inertia: `share` × the setup's (issue #27's
/// plausible range starts at 0.25 × the nominal rotors, models/README.md). The lightest rotors are
/// the least resolved (A7 at 0.25 × nominal on MuJoCo's soft dry friction came out 78 % low or at
/// 0, and the controller with that model diverged at 125 Hz): below the range the fit does not go.
/// Empty for an arm without a drive block.
VectorX prior_armature_floor(const ArmSetup& arm, double share = 0.25);

/// Whether the estimate separates link- and motor-side friction (it was fitted with the torque sensors).
bool friction_separated(const ArmEstimate& e);

/// The motor-side friction as the setup gives it (at the link side, acting on the rotor inside
/// the torque loop): (total − link) × `torque_loop_factor` (armature_factor: the command sees
/// f_m / (1 + K_T)), bounded at 0; its standard error from both, taken as independent.
Estimate motor_friction(const Estimate& total, const Estimate& link, double torque_loop_factor);

/// Whether an arm's estimate is a payload worth writing: mass above 0.01 kg and three standard errors.
bool payload_found(const ArmEstimate& e);

/// The setup file `setup` (its file re-read, so that every other key stays as it was) with each
/// arm's drive armature (rotor inertia), viscous and coulomb replaced by the estimates (with the
/// torque sensors: viscous, coulomb the link side, motor_viscous, motor_coulomb the motor side;
/// without: the sum as the command sees it in viscous, coulomb) and, where
/// payload_found, a `payload` block; URDF paths made absolute so the file loads from anywhere.
/// Throws reldyn::Error if the setup file cannot be read.
std::string identified_setup_yaml(const DualArmSetup& setup, const Identification& id);

/// identification.json's text: arms.A|B.{armature, apparent_armature, viscous, coulomb (as in
/// identified.yaml), commanded_viscous, commanded_coulomb (the sum the command sees), and with the
/// torque sensors motor_viscous, motor_coulomb,
/// payload: {mass_kg, com_m, inertia_origin}} each {value, std_error}, residual_rms_Nm,
/// torque_rms_Nm, rows; the run's seed, duration and cost; excitation: {bandwidth_share, passes:
/// [{attempt, pass ("first" | "full"), bandwidth_share, duration_s, amplitude_rad, tracker: {A, B}
/// ("nominal" | "first pass"), outcome, message, max_tracking_error_rad}]}; the fitted samples (plots).
std::string identification_json(const DualArmSetup& setup, const Identification& id);

}  // namespace reldyn::identify
