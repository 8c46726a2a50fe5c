/// @file
/// The identification's excitation: per joint a finite Fourier series about a centre
/// configuration, faded in and out by a smooth window so that it starts and ends at rest, scaled
/// to stay inside the joint position limits (less a margin) and below a share of the velocity
/// limits and an acceleration bound. Seeded: the same seed gives the same trajectory. And the
/// joint-space tracking law that plays it (PD on the tracking error plus the nominal model's
/// feed-forward). No simulator: the robot side plays the same excitation.
#pragma once

#include <memory>

#include "reldyn/core/arm_model.hpp"
#include "reldyn/core/types.hpp"
#include "reldyn/setup/dual_arm_setup.hpp"

namespace reldyn::identify {

struct ExcitationOptions {
  double duration_s = 30.0;       ///< whole excitation, fades included
  double fade_s = 2.0;            ///< window rising from rest (and back) at each end
  double base_period_s = 10.0;    ///< the series' fundamental period
  int harmonics = 15;             ///< frequencies 1..harmonics / base_period_s (1.5 Hz by default)
  double amplitude = 0.5;         ///< largest excursion from the centre, rad
  double position_margin = 0.2;   ///< kept from each position limit, rad
  double velocity_share = 0.5;    ///< of each joint's URDF velocity limit
  double acceleration_max = 15.0; ///< rad/s², every joint
};

/// Throws reldyn::Error naming an option that is out of range.
void check_excitation_options(const ExcitationOptions& o);

/// One arm's excitation (joints in chain order).
class Excitation {
 public:
  /// `centre` must lie inside the limits less the margin; throws reldyn::Error otherwise.
  Excitation(const JointLimits& limits, const VectorX& centre, const ExcitationOptions& options, unsigned seed);

  int dof() const { return static_cast<int>(centre_.size()); }
  double duration() const { return options_.duration_s; }
  const VectorX& centre() const { return centre_; }
  /// Desired q, q̇, q̈ at t (clamped to [0, duration]). Caller-sized, checked.
  void at(double t, Eigen::Ref<VectorX> q, Eigen::Ref<VectorX> dq, Eigen::Ref<VectorX> ddq) const;
  /// The largest |q − centre|, |q̇|, |q̈| per joint over the whole trajectory (sampled at 5 ms).
  void extremes(VectorX& position, VectorX& velocity, VectorX& acceleration) const;

 private:
  ExcitationOptions options_;
  VectorX centre_;
  MatrixX sin_, cos_;  ///< dof x harmonics coefficients (rad), scaled
};

/// The centre of an arm's excitation: the middle of its joint ranges.
VectorX excitation_centre(const JointLimits& limits);

/// Per joint the tracker's bandwidth: `omega` (`wrist_omega` for the last three joints), but at
/// most `resonance_share` × sqrt(K/B) of an elastic drive (its stiffness K and rotor inertia B
/// before the torque loop's reduction: the rotor-on-spring mode, which heavy rotors and soft gears
/// bring down to the tracker's band: 45 rad/s at A6 with 1.25 × Drake's rotor, 122 rad/s at the
/// nominal A1).
VectorX tracker_bandwidths(const DriveTrain& drive, int dof, double omega, double wrist_omega, double resonance_share);

/// A joint tracker's model of the drives and its bandwidths, made ahead to be swapped in
/// (JointTracker::tune) between passes without allocating.
struct TrackerTuning {
  VectorX armature, viscous, coulomb;  ///< apparent rotor inertia B/(1 + K_T), friction (the arm's size)
  VectorX omega;                       ///< rad/s per joint
};

/// The tuning of `drive` (its apparent armature) at the bandwidths `omega`.
TrackerTuning tracker_tuning(const DriveTrain& drive, const VectorX& omega);

/// Joint-space tracking of an excitation on one arm:
/// τ = (M̂(q) + B̂) (q̈_d + K_p e + K_d ė) + ĥ(q, q̇) + ĝ(q) [unless the robot adds gravity itself]
///     + F̂_v q̇_d + F̂_c sign(q̇_d), with M̂, ĥ, ĝ the nominal link model and B̂, F̂_v, F̂_c the
/// setup's apparent armature, viscous and Coulomb friction, the model with the load data
/// (set_load). ω = 25 rad/s (30 at the wrist) by default, measured on the LWR plant across issue
/// #27's ranges: 30 rad/s made A2 with 4 times the nominal rotor inertia oscillate, 40 rad/s a
/// wrist with 3 times; 25 rad/s at a wrist with 2 N·m of unmodelled dry friction left it moving too
/// little to identify its rotor (tracking error up to 0.12 rad). Preallocated: step() does not allocate.
class JointTracker {
 public:
  /// `model` is the nominal arm (with its gravity); omega (rad/s) and zeta set K_p = ω², K_d = 2ζω
  /// per joint: `omega` for every joint but the last three (the wrist), `wrist_omega` for those.
  JointTracker(std::unique_ptr<ArmModel> model, const DriveTrain& drive, bool robot_adds_gravity,
               double omega = 25.0, double wrist_omega = 30.0, double zeta = 1.0);
  /// The same with one bandwidth per joint (rad/s, the arm's size).
  JointTracker(std::unique_ptr<ArmModel> model, const DriveTrain& drive, bool robot_adds_gravity, const VectorX& omega,
               double zeta = 1.0);
  /// The load the robot was told it carries (its load data), in the feed-forward from now on.
  void set_load(const TipLoad& load);
  /// The drive model and bandwidths from now on (damping ratio as constructed). Does not allocate;
  /// throws reldyn::Error for sizes other than the arm's or bandwidths that are not > 0.
  void tune(const TrackerTuning& tuning);
  /// The torque command for measured q, q̇ and desired q_d, q̇_d, q̈_d (all of the arm's size).
  void step(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq, const Eigen::Ref<const VectorX>& q_d,
            const Eigen::Ref<const VectorX>& dq_d, const Eigen::Ref<const VectorX>& ddq_d, Eigen::Ref<VectorX> tau);
  ArmModel& model() { return *model_; }

 private:
  std::unique_ptr<ArmModel> model_;
  ArmTerms terms_;
  VectorX armature_, viscous_, coulomb_, acc_;
  TipLoad load_;
  bool robot_gravity_;
  double zeta_;
  VectorX kp_, kd_;
};

}  // namespace reldyn::identify
