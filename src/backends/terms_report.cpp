#include "reldyn/backends/terms_report.hpp"

namespace reldyn {

namespace {

ArmTermsReport arm_report(const DualArmSetup& setup, const ArmSetup& arm, const ArmTerms& terms) {
  return {arm.urdf,           arm.base_link,       arm.tip_link,      arm.base_in_world,
          setup.gravity_in_base(arm), terms.tip.position, terms.tip.rotation, terms.jacobian,
          terms.jdot_qdot,    terms.inertia,       terms.coriolis,    terms.gravity};
}

}  // namespace

TermsReport terms_report(const DualArmSetup& setup, DualArm& dual_arm, DualArmData& data, const VectorX& q,
                         const VectorX& dq, const Vector6& u, OperationalSpaceOptions options) {
  options.dc_inverse = true;
  TermsReport out;
  out.singular = dual_arm.compute_allowing_rank_loss(q, dq, options, data);
  const RelativeData& rel = data.relative;
  out.p_rel = rel.position;
  out.R_rel = rel.rotation;
  out.J_R = rel.jacobian;
  out.J_R_identity_wrench = rel.jacobian_identity_wrench;
  out.Jdot_qdot_R = rel.jdot_qdot;
  out.Jdot_qdot_R_identity_wrench = rel.jdot_qdot_identity_wrench;
  paper_relative_inertia(dual_arm.model(), data.arm_A, data.arm_B, RelativeJacobian::relative, out.Lambda_R_paper);
  out.A = arm_report(setup, setup.arm_A, data.arm_A);
  out.B = arm_report(setup, setup.arm_B, data.arm_B);
  if (out.singular && options.singularity == SingularityHandling::none) return out;  // no Λ_R, J̄_R, N, τ
  out.condition_number = rel.op.condition_number;
  out.regularised = rel.op.regularised;
  out.Lambda_R = rel.op.inertia;
  out.Jbar_R = rel.op.dc_inverse;
  out.null_space = MatrixX(dual_arm.dof(), dual_arm.dof());
  null_space_projector(rel, *out.null_space);
  out.tau = VectorX(dual_arm.dof());
  relative_torque(data.arm_A, data.arm_B, data.relative, u, VectorX(), *out.tau);
  return out;
}

}  // namespace reldyn
