/// @file
/// External joint torques of one arm from its own model and its joint-torque readings: the
/// generalized-momentum observer (De Luca & Mattone, ICRA 2005; Haddadin, De Luca,
/// Albu-Schäffer, "Robot collisions: a survey on detection, isolation, and identification",
/// T-RO 2017, sec. IV).
///
/// With p = M q̇ and Ṁ = C + Cᵀ, the arm's dynamics M q̈ + C q̇ + g = τ + τ_ext give
///   ṗ = τ + Cᵀq̇ − g + τ_ext,
/// and the residual r = K_O (p − ∫(τ + Cᵀq̇ − g + r) dt − p(0)) obeys ṙ = K_O (τ_ext − r): per
/// joint, τ_ext through a first-order lag of bandwidth K_O, without joint accelerations.
///
/// Discrete time, period T between readings k−1 and k: the momentum's change over the period is
/// p_k − p_{k−1} exactly, and ∫Cᵀq̇ dt = ∫(Ṁq̇ − C q̇) dt with the trapezoid rule
/// ((M_k − M_{k−1}) q̄̇ − T h̄, x̄ the mean of the period's ends), so that the torque the period's
/// momentum change leaves unexplained is
///   ρ_k = [p_k − p_{k−1} − (M_k − M_{k−1}) q̄̇] / T + h̄ + ḡ + f̄ − τ̄ = M̄ (q̇_k − q̇_{k−1}) / T + h̄ + ḡ + f̄ − τ̄
/// (h = C q̇, f the modelled joint friction), and the lag is discretised exactly for τ_ext
/// constant over the period:
///   r_k = e^{−K_O T} r_{k−1} + (1 − e^{−K_O T}) ρ_k,
/// stable at any gain and rate (the forward-Euler form r_k = K_O(p_k − I_k) is unstable for
/// K_O T > 2). r = 0 at the first reading after reset.
///
/// Model/data split as in the controller: MomentumObserverModel is constant, MomentumObserverData
/// is sized once; observe_external_torques() does not allocate.
#pragma once

#include "reldyn/core/arm_model.hpp"

namespace reldyn {

/// What the observer is configured with (per joint vectors of the arm's size, or empty = zero).
struct MomentumObserverSettings {
  double rate_hz = 1000.0;  ///< the readings' rate (1/T)
  VectorX gain;             ///< K_O per joint (1/s); empty: kDefaultGain on every joint
  /// Added to the inertia's diagonal of the terms the observer is given (kg·m²): the drives'
  /// apparent armature for a motor-side torque signal, or (may be negative) the armature a
  /// controller added to its terms for a link-side sensor (joint_torque).
  VectorX armature;
  VectorX viscous;          ///< modelled joint friction, N·m·s/rad (τ_friction = viscous q̇ + ...)
  VectorX coulomb;          ///< N·m, with the controller's smooth sign (tanh(q̇ / 0.02 rad/s))
  /// Bandwidth of the residual's lag: a 6.7 ms time constant, so that a collision's torque shows
  /// within 10 ms (CollisionDetector's test) and a person's hand is followed without lag; a
  /// noisy torque signal passes into r up to this bandwidth.
  static constexpr double kDefaultGain = 150.0;
};

/// The constant part: settings checked, sizes and the per-joint lag factors e^{−K_O T}.
class MomentumObserverModel {
 public:
  /// Throws reldyn::Error for a non-positive rate, a negative or non-finite gain or friction, or
  /// a vector of the wrong size.
  MomentumObserverModel(int dof, const MomentumObserverSettings& settings);
  int dof() const { return dof_; }
  double dt() const { return 1.0 / settings_.rate_hz; }
  const MomentumObserverSettings& settings() const { return settings_; }
  const VectorX& gain() const { return gain_; }
  const VectorX& decay() const { return decay_; }  ///< e^{−K_O T} per joint

 private:
  int dof_;
  MomentumObserverSettings settings_;
  VectorX gain_, decay_;
};

/// The observer's state and buffers, sized once.
struct MomentumObserverData {
  explicit MomentumObserverData(const MomentumObserverModel& model);
  VectorX residual;      ///< r ≈ τ_ext, the torque the environment applies to each joint (N·m)
  VectorX momentum;      ///< p = M q̇ of the last reading
  bool started = false;  ///< false until the first reading after reset
  long updates = 0;      ///< readings since reset
  // The previous reading: M (with the armature), q̇ and h + g + f − τ.
  MatrixX inertia_previous;
  VectorX dq_previous, bias_previous;
  // Scratch.
  MatrixX inertia;
  VectorX bias, rho, delta;
};

/// Clears the state: the next reading starts the observer (r = 0).
void reset_observer(MomentumObserverData& data);

/// One reading: the arm's terms at (q, q̇) from its own model (A, h, g, with any payload the
/// robot was told about), the joint velocities and the joint torques acting on the links (the
/// torque sensors' reading, or the commanded motor torque with the armature configured). Result
/// in data.residual. Throws reldyn::Error on a wrong size; a non-finite reading leaves the state
/// as it was.
void observe_external_torques(const MomentumObserverModel& model, const ArmTerms& terms,
                              const Eigen::Ref<const VectorX>& dq, const Eigen::Ref<const VectorX>& tau,
                              MomentumObserverData& data);

/// The torques an observer's residual shows, less what its friction model cannot resolve: the
/// modelled Coulomb friction's smooth sign F_c tanh(q̇/v) is ±F_c (and anything between at rest)
/// on the joint, so up to F_c (1 − |tanh(q̇/v)|) of r is that model's error rather than an external
/// torque. Each joint's torque is shrunk towards 0 by that band (a dead zone), as collision
/// detection does with friction's uncertainty (Haddadin et al., T-RO 2017, sec. IV); joints
/// without modelled Coulomb friction are left as they are. dq: the joint velocities the observer
/// was given. Allocation-free; throws reldyn::Error on a wrong size.
void remove_friction_uncertainty(const MomentumObserverModel& model, const Eigen::Ref<const VectorX>& dq,
                                 Eigen::Ref<VectorX> torques);

/// A torque known from another sensor (e.g. a measured tool contact's Jᵀ f, from the F/T
/// reading) as the residual would show it: the observer's lag, discretised as r's (the mean of
/// the period's two readings, e^{−K_O T} per joint), 0 at its first reading after reset. Taking
/// this rather than the raw torque out of r leaves no transient when the contact changes fast
/// (a contact onset: the F/T steps, r follows within a few 1/K_O). Allocation-free.
struct ResidualLagData {
  explicit ResidualLagData(const MomentumObserverModel& model);
  VectorX value;         ///< the lagged torque (N·m)
  VectorX previous;      ///< the last reading
  bool started = false;
};

void reset_residual_lag(ResidualLagData& data);

/// One reading, in step with observe_external_torques() (the same model: rate and gains). Throws
/// reldyn::Error on a wrong size; a non-finite reading leaves the state as it was.
void lag_as_residual(const MomentumObserverModel& model, const Eigen::Ref<const VectorX>& torque, ResidualLagData& data);

/// Contact forces from external joint torques, by damped least squares of τ_ext = J_cᵀ f:
///   f = (J_c J_cᵀ + λ² I)⁻¹ J_c τ_ext.
/// contact_jacobian: m x k, m ≤ 6 rows (the contact directions: a link's wrench [linear; angular],
/// a point force's 3 linear rows, or two point forces stacked), k ≤ n columns: the joints before the
/// contact (τ_ext's first k entries; the others carry no torque of it). λ (damping, m): keeps the
/// estimate bounded where J_c loses rank. Allocation-free; throws reldyn::Error on bad sizes.
void contact_forces(const Eigen::Ref<const MatrixX>& contact_jacobian, const Eigen::Ref<const VectorX>& tau_ext,
                    double damping, Eigen::Ref<VectorX> forces);

/// The external wrench [force; moment about the Jacobian's point] at a link, from its 6 x k
/// geometric Jacobian (e.g. ArmTerms::jacobian for the tip, or that of a model of the chain up to
/// the link): contact_forces() with all six rows.
Vector6 external_wrench(const Eigen::Ref<const Matrix6X>& jacobian, const Eigen::Ref<const VectorX>& tau_ext,
                        double damping);

/// The default damping λ of the contact estimates (m): small against the LWR's Jacobian's
/// singular values away from singularities (0.1–1 m).
inline constexpr double kContactDamping = 0.02;

}  // namespace reldyn
