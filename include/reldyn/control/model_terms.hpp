/// @file
/// Each arm's terms as the controller models them: its arm model's, with the payload at A's tip,
/// the robot's own inertia and gravity where the robot gives them (FRI's mass matrix and gravity:
/// HybridController::set_robot_terms) and the modelled armature. One function for the law's
/// terms and for the state predictor's model (reldyn/control/state_predictor.hpp), so that a
/// prediction integrates the model the law is tuned for.
#pragma once

#include "reldyn/core/dual_arm.hpp"

namespace reldyn {

/// What the controller's model adds to its arm models' terms; arm 0 is A, 1 is B.
struct ModelTerms {
  TipLoad payload_A;          ///< the load A holds (attach_tip_load)
  bool has_payload = false;   ///< payload_A has a mass or an inertia
  VectorX armature;           ///< kg·m² per joint (both arms, A's first) added to each inertia's diagonal; empty = none
  bool robot[2] = {false, false};  ///< the robot's inertia and gravity replace the model's
  MatrixX robot_inertia[2];
  VectorX robot_gravity[2];
};

/// The payload and whether it has any mass or inertia, into terms.
void set_model_payload(const TipLoad& payload, ModelTerms& terms);

/// Each arm's terms at (q, q̇) (dof() entries, A's first) under the controller's model. A
/// non-finite state leaves arm_A, arm_B as they were and returns false. Allocation-free.
bool compute_model_terms(DualArm& arms, const ModelTerms& model, const Eigen::Ref<const VectorX>& q,
                         const Eigen::Ref<const VectorX>& dq, ArmTerms& arm_A, ArmTerms& arm_B);

}  // namespace reldyn
