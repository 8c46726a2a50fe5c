/// @file
/// What one arm's momentum-observer residual r means once the contacts the controller measures
/// are taken out, for the simulator's ExternalForceEstimate and the robot loop's collision
/// monitor alike (one function, so that the two cannot drift apart):
/// - beyond_contact = r − Jᵀ w, w the measured tool contact's wrench as it is now: what the
///   hand's force, the compensated disturbance and the constrained law's prediction use;
/// - unexplained = r − (Jᵀ w lagged as r): what the collision detector watches (an F/T step at a
///   contact's onset has no lag, r has 1/K_O, so without the lag the onset would read as a fast
///   unexplained torque); for arm A with its tip tied to a fixture no sensor measures
///   (contact_on_A false: Experiment 2's door handle) r less the tip point force that explains
///   most of it instead (remove_tip_point_force).
#pragma once

#include "reldyn/control/hybrid_controller.hpp"
#include "reldyn/control/momentum_observer.hpp"

namespace reldyn::experiment {

/// Takes out of one arm's unexplained torques the point force at its tip that explains most of
/// them (τ −= J_pᵀ f, f = contact_forces(J_p, τ) with J_p the tip Jacobian's linear rows): for a
/// tip tied to a fixture whose force no sensor measures (Experiment 2: A's gripper on door A's
/// handle, a point constraint at the TCP). A blow elsewhere on the arm still shows in the
/// directions a tip force cannot produce (4 of an LWR's 7). jacobian: 3 x dof scratch; force:
/// the fitted force (arm's base, N). Allocation-free.
void remove_tip_point_force(const ArmTerms& terms, MatrixX& jacobian, Vector3& force, Eigen::Ref<VectorX> torques);

/// The measured tool contact's wrench on one arm, in its base about its tip ([force; torque]):
/// for A (arm 0) f_R (the F/T reading as the controller took it, in {2} about {3}'s origin), for B
/// −f_R about {3}. Its joint torques Jᵀ w are the contact the observers' residuals should show
/// (through the observer's lag: lag_as_residual).
Vector6 measured_contact_wrench(int arm, const ArmTerms& terms, const HybridControllerData& controller);

/// One arm's split of its residual, sized once for the arm's observer.
struct ContactResidualData {
  explicit ContactResidualData(const MomentumObserverModel& model);
  VectorX contact;              ///< Jᵀ w of the measured tool contact (N·m)
  ResidualLagData contact_lag;  ///< the same, lagged as r
  VectorX beyond_contact;       ///< r − contact
  VectorX unexplained;          ///< r − the lagged contact, or r less A's tip point force
  MatrixX tip_jacobian;         ///< 3 x dof scratch of remove_tip_point_force
  Vector3 tip_force = Vector3::Zero();  ///< the fitted tip point force (contact_on_A false, arm A)
};

/// Forgets the contact's lag (with the observer's reset).
void reset_contact_residual(ContactResidualData& data);

/// The split of `arm`'s (0: A, 1: B) residual r this cycle, in step with the observer that gave
/// it (model: its rate and gains), from the controller's terms of that arm and its data (the
/// processed F/T reading). contact_on_A: as ExternalForceEstimate's. Allocation-free; sizes are
/// checked by the observer's functions.
void explain_residual(const MomentumObserverModel& model, int arm, const ArmTerms& terms,
                      const HybridControllerData& controller, const Eigen::Ref<const VectorX>& residual,
                      bool contact_on_A, ContactResidualData& data);

}  // namespace reldyn::experiment
