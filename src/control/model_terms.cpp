#include "reldyn/control/model_terms.hpp"

namespace reldyn {

void set_model_payload(const TipLoad& payload, ModelTerms& terms) {
  terms.payload_A = payload;
  terms.has_payload = payload.mass > 0.0 || !payload.inertia.isZero(0.0);
}

bool compute_model_terms(DualArm& arms, const ModelTerms& model, const Eigen::Ref<const VectorX>& q,
                         const Eigen::Ref<const VectorX>& dq, ArmTerms& arm_A, ArmTerms& arm_B) {
  if (!all_finite(q) || !all_finite(dq)) return false;
  const int nA = arm_A.dof(), nB = arm_B.dof();
  arms.compute_arm_terms(q, dq, arm_A, arm_B);
  if (model.has_payload) attach_tip_load(model.payload_A, arms.arm_A().gravity(), dq.head(nA), arm_A);
  for (int arm = 0; arm < 2; ++arm) {
    if (!model.robot[arm]) continue;
    ArmTerms& terms = arm == 0 ? arm_A : arm_B;
    terms.inertia = model.robot_inertia[arm];
    terms.gravity = model.robot_gravity[arm];
  }
  if (model.armature.size() == nA + nB) {
    arm_A.inertia.diagonal() += model.armature.head(nA);
    arm_B.inertia.diagonal() += model.armature.tail(nB);
  }
  return true;
}

}  // namespace reldyn
