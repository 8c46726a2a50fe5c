#include "reldyn/experiment/contact_residual.hpp"

#include <Eigen/Geometry>

namespace reldyn::experiment {

void remove_tip_point_force(const ArmTerms& terms, MatrixX& jacobian, Vector3& force, Eigen::Ref<VectorX> torques) {
  jacobian = terms.jacobian.topRows(3);
  contact_forces(jacobian, torques, kContactDamping, force);
  torques.noalias() -= jacobian.transpose() * force;
}

Vector6 measured_contact_wrench(int arm, const ArmTerms& terms, const HybridControllerData& cd) {
  Vector6 wrench;
  if (arm == 0) {
    const Matrix3& R2 = terms.tip.rotation;
    wrench.head<3>() = R2 * cd.wrench_measured.head<3>();
    wrench.tail<3>() = R2 * cd.wrench_measured.tail<3>() + (R2 * cd.relative.position).cross(wrench.head<3>());
  } else {
    const Matrix3 R = terms.tip.rotation * cd.relative.rotation.transpose();
    wrench.head<3>() = -(R * cd.wrench_measured.head<3>());
    wrench.tail<3>() = -(R * cd.wrench_measured.tail<3>());
  }
  return wrench;
}

ContactResidualData::ContactResidualData(const MomentumObserverModel& model)
    : contact(VectorX::Zero(model.dof())),
      contact_lag(model),
      beyond_contact(VectorX::Zero(model.dof())),
      unexplained(VectorX::Zero(model.dof())),
      tip_jacobian(MatrixX::Zero(3, model.dof())) {}

void reset_contact_residual(ContactResidualData& data) { reset_residual_lag(data.contact_lag); }

void explain_residual(const MomentumObserverModel& model, int arm, const ArmTerms& terms,
                      const HybridControllerData& controller, const Eigen::Ref<const VectorX>& residual,
                      bool contact_on_A, ContactResidualData& d) {
  d.contact.noalias() = terms.jacobian.transpose() * measured_contact_wrench(arm, terms, controller);
  d.beyond_contact = residual - d.contact;
  lag_as_residual(model, d.contact, d.contact_lag);
  if (arm == 0 && !contact_on_A) {
    d.unexplained = residual;
    remove_tip_point_force(terms, d.tip_jacobian, d.tip_force, d.unexplained);
  } else {
    d.unexplained = residual - d.contact_lag.value;
  }
}

}  // namespace reldyn::experiment
