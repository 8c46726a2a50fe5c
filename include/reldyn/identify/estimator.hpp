/// @file
/// The drive-train and payload estimator: linear least squares on one arm's recorded excitation,
/// per joint i and sample k
///
///   τ_d,i − [M(q) q̈ + h(q, q̇) + g(q)]_i = B_i q̈_i + F_v,i q̇_i + F_c,i sign(q̇_i) + T_i τ̇_d,i + [Y_L(q, q̇, q̈) φ_L]_i
///
/// with τ_d the torque the drives were asked for (the PC's command plus the robot's own gravity
/// compensation), M, h, g the nominal link-only model, B the apparent (torque-loop-reduced)
/// rotor inertia, F_v, F_c the total viscous and Coulomb friction seen from the command, T the
/// drive's torque lag (the joint torque follows the desired one as τ_J + T τ̇_J ≈ τ_d − B q̈: the
/// torque loop's damping D_T / (1 + K_T), a sensor filter; it acts on the whole torque, gravity
/// included, and would otherwise read as a viscous friction of −T ∂g/∂q; a joint whose lag the
/// data cannot tell from its rotor takes the arm's median lag: lag_tie_correlation),
/// (with the torque sensors recorded, + C_i τ̈_J,i: the rotor on an elastic gear, C = B/K;
/// EstimatorOptions::elastic_drive), and
/// φ_L = [m, m c, I_O] the tip load's ten inertial parameters (mass, first moment, inertia about
/// the tip origin, tip frame) with Y_L its Newton–Euler regressor mapped through the tip
/// Jacobian. q̇ and q̈ come from zero-phase low-pass filtered positions by central differences;
/// the torque passes the same filter, and so does the sign(q̇) column (parallel filtering). Rows of a joint moving slower than min_velocity are left
/// out (sign(q̇) is undefined there, and dry friction sticks). Rows are weighted by each joint's
/// residual spread (three passes); bounded (rotor inertia ≥ min_armature, friction and mass ≥ 0:
/// an active-set solve on the normal equations); standard errors come from the weighted residual
/// covariance of the unbounded fit (samples are correlated after filtering: they are optimistic,
/// docs/identification.md).
/// No simulator: the robot side runs it on its own recordings.
#pragma once

#include <vector>

#include "reldyn/core/arm_model.hpp"
#include "reldyn/core/types.hpp"

namespace reldyn::identify {

/// One arm's recording at a fixed period: row k holds the measured joint positions at t_k and
/// the drives' desired torque held over [t_k, t_k+1) (already delayed by the command latency).
struct ArmRecording {
  double period_s = 0.001;
  MatrixX q;    ///< samples x dof, rad
  MatrixX tau;  ///< samples x dof, N·m
  /// samples x dof, N·m: the joint torque sensors (link side, FRI's msrJntTrq) at t_k, read with
  /// q; empty when not recorded (then only the sum of link- and motor-side friction is found).
  MatrixX tau_sensor;
  /// Per sample: 1 where it was not measured but filled in (a lost FRI measurement: q
  /// interpolated, the torques held); empty when every sample was measured.
  std::vector<char> filled_in;
};

struct EstimatorOptions {
  double cutoff_hz = 8.0;      ///< zero-phase 2nd-order Butterworth, applied forward and backward
  double min_velocity = 0.4;   ///< rad/s: slower rows are left out (MuJoCo's dry friction is soft below)
  /// s: a row is left out also when its joint was slower than min_velocity within this time of
  /// it. The filtered torque at a row averages the samples about it, and at a reversal those hold
  /// what the fit does not model: dry friction sticking (anywhere in ±F_c), the stuck link's
  /// spring winding up; with 2.1 N·m of it at B's A6 (issue #27's grid, plant 2) the rotor came
  /// out 31 % low without this, 5 % with it.
  double slow_guard_s = 0.05;
  /// s: a row is left out when a filled-in sample (ArmRecording::filled_in) lies within this
  /// time of it: the filter spreads a fill's missing acceleration and held torques over its
  /// neighbours (docs/identification.md).
  double filled_guard_s = 0.1;
  int decimation = 5;          ///< every n-th filtered sample enters the fit
  double trim_s = 1.0;         ///< left out at each end (filter transients; the fades' rest)
  bool payload = true;         ///< estimate the tip load (else φ_L = 0)
  /// kg·m²: the fit's lower bound on each apparent rotor inertia B/(1 + K_T). Rotors, friction
  /// and the payload's mass are bounded (≥ this, ≥ 0, ≥ 0): a poorly resolved light rotor comes
  /// out at this bound instead of negative. 1e-4 is 1/250 of the lightest rotor in issue #27's
  /// range (A7 at 0.25 × nominal, 0.025 kg·m², seen as 0.00625 through the loop).
  double min_armature = 1e-4;
  /// kg·m² per joint (apparent, as the fit's armature): a higher lower bound, the prior's
  /// (identify::prior_armature_floor: the low end of the plausible range); empty: min_armature.
  VectorX armature_floor;
  /// A joint whose torque lag correlates with its rotor inertia beyond this (|ρ| of the fit's
  /// covariance) takes the median lag of the arm's other joints (the same torque loop on every
  /// drive): on issue #27's grid A7's lag (no gravity torque to separate it) correlated at
  /// 0.93–0.999 and came out at −5 to +11 ms for 2.8, its rotor −22 % to +42 %; 1: never tied.
  double lag_tie_correlation = 0.9;
  /// With the torque sensors recorded, the command's fit has a column τ̈_J per joint (its
  /// coefficient B/K: the rotor leads the link by τ_J / K on an elastic gear, B θ̈ = B q̈ +
  /// (B/K) τ̈_J). Without it, a soft gear with a heavy rotor (A2 on issue #27's grid, plant 15:
  /// 4 × nominal rotor, 0.34 × stiffness) read the missing torque as viscous and Coulomb friction
  /// (−37 % and +0.55 N·m). False: the rigid rotor.
  bool elastic_drive = true;
  /// A joint with too few rows is held instead of failing the fit (ArmEstimate::unmoved): the
  /// two-pass excitation's last resort, where dry friction of 2 N·m held a light wrist still in
  /// the first, small pass (identify::PassSequence).
  bool hold_unmoved_joints = false;
};

/// Throws reldyn::Error naming an option that is out of range.
void check_estimator_options(const EstimatorOptions& o);

/// A value and its standard error, per entry.
struct Estimate {
  VectorX value, std_error;
};

struct ArmEstimate {
  Estimate armature;  ///< apparent rotor inertia B/(1 + K_T), kg·m², per joint
  Estimate viscous;   ///< N·m·s/rad, per joint
  Estimate coulomb;   ///< N·m, per joint
  Estimate lag;       ///< s, per joint: the drive's torque lag (the torque loop's damping, sensor filters)
  /// The link side alone, from the torque sensors (empty without tau_sensor): τ_J + T_J τ̇_J =
  /// link model + load + F_v,L q̇ + F_c,L sign(q̇) + offset, fitted as the command is (same
  /// filter, rows, bounds, load), with the sensor's own lag T_J (its filter, which would read as a
  /// viscous friction of −T_J ∂g/∂q) and offset in place of the rotor.
  /// viscous − link_viscous is the motor side seen through the torque loop, f_m / (1 + K_T).
  Estimate link_viscous, link_coulomb;
  /// s², per joint: the apparent rotor over the gear's stiffness, B/((1 + K_T) K) (empty without
  /// the torque sensors or with EstimatorOptions::elastic_drive off).
  Estimate compliance;
  Estimate mass;      ///< kg, one entry
  Estimate com;       ///< m, tip frame (from m c / m; its error to first order)
  Estimate inertia_origin;  ///< [Ixx, Ixy, Ixz, Iyy, Iyz, Izz] about the tip origin, kg·m²
  VectorX residual_rms;  ///< per joint, N·m, over the fitted rows
  VectorX torque_rms;    ///< per joint, N·m: RMS of the left-hand side (what was to explain)
  int rows = 0;          ///< fitted equations
  /// Joints (0-based) that moved too little to be fitted (only with hold_unmoved_joints): their
  /// rotor is at its bound, viscous friction and lag 0, Coulomb friction the largest torque that
  /// held them (a lower bound of their dry friction); their standard errors mean nothing.
  std::vector<int> unmoved;
  /// The fitted samples, for plots: time (s), τ_d − link model (measured) and the fit's
  /// prediction, samples x dof.
  VectorX time;
  MatrixX measured, predicted;
};

/// Fits one arm (and, with the recording's tau_sensor, its link-side friction in a second fit).
/// `model` is the nominal arm (link-only, its gravity set). Throws reldyn::Error
/// for a recording too short for the filter and the fit, non-finite samples, or a fit without
/// enough moving rows.
ArmEstimate estimate_arm(ArmModel& model, const ArmRecording& recording, const EstimatorOptions& options);

/// Zero-phase low-pass filter (2nd-order Butterworth forward and backward, ends padded by
/// reflection) of each column. Throws reldyn::Error for a cutoff at or above Nyquist.
MatrixX filtfilt_lowpass(const MatrixX& x, double period_s, double cutoff_hz);

/// The ten inertial parameters' regressor of a rigid load on the tip: τ = Y φ_L for the tip's
/// motion given by terms (J, J̇q̇, tip pose, base frame), q̇, q̈ and gravity (base frame).
/// Y is dof x 10. φ_L = [m, m cx, m cy, m cz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz] (tip frame, about its origin).
void tip_load_regressor(const ArmTerms& terms, const Eigen::Ref<const VectorX>& dq, const Eigen::Ref<const VectorX>& ddq,
                        const Vector3& gravity, Eigen::Ref<MatrixX> Y);

}  // namespace reldyn::identify
