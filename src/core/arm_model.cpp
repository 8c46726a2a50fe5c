#include "reldyn/core/arm_model.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <sstream>

#include "reldyn/core/error.hpp"

namespace reldyn {

void ArmTerms::resize(int dof) {
  tip = Pose{};
  jacobian = Matrix6X::Zero(6, dof);
  jdot_qdot = Vector6::Zero();
  inertia = MatrixX::Zero(dof, dof);
  coriolis = VectorX::Zero(dof);
  gravity = VectorX::Zero(dof);
}

void check_tip_load(const TipLoad& load) {
  if (!(load.mass >= 0.0) || !std::isfinite(load.mass) || !all_finite(load.com) || !all_finite(load.inertia)) {
    throw Error("tip load: mass must be finite and >= 0, COM and inertia finite");
  }
}

void attach_tip_load(const TipLoad& load, const Vector3& gravity, const Eigen::Ref<const VectorX>& dq,
                     ArmTerms& terms) {
  check_tip_load(load);
  if (dq.size() != terms.dof()) throw Error("tip load: dq has the wrong size");
  const Matrix3& R = terms.tip.rotation;
  const Vector3 r = R * load.com;                                  // tip origin -> COM, base axes
  const Matrix3 inertia_com = R * load.inertia * R.transpose();    // about the COM, base axes
  const Matrix3 rx = skew(r);
  // Spatial inertia about the tip origin for twists [v; ω] of the tip: v_com = v − r × ω.
  Matrix6 M;
  M.topLeftCorner<3, 3>() = load.mass * Matrix3::Identity();
  M.topRightCorner<3, 3>() = -load.mass * rx;
  M.bottomLeftCorner<3, 3>() = load.mass * rx;
  M.bottomRightCorner<3, 3>() = inertia_com - load.mass * rx * rx;
  // A += Jᵀ M J, one column at a time (no temporary matrix: allocation-free).
  for (int j = 0; j < terms.dof(); ++j) {
    const Vector6 mj = M * terms.jacobian.col(j);
    terms.inertia.col(j).noalias() += terms.jacobian.transpose() * mj;
  }
  // Bias wrench about the tip origin at q̈ = 0: M J̇q̇ plus the velocity products
  // f = m ω × (ω × r), n = ω × (I ω) + r × f.
  Vector3 omega;
  omega.noalias() = terms.jacobian.bottomRows<3>() * dq;
  Vector6 bias;
  bias.noalias() = M * terms.jdot_qdot;
  const Vector3 f = load.mass * omega.cross(omega.cross(r));
  bias.head<3>() += f;
  bias.tail<3>() += omega.cross(inertia_com * omega) + r.cross(f);
  terms.coriolis.noalias() += terms.jacobian.transpose() * bias;
  Vector6 weight;
  weight.head<3>() = load.mass * gravity;
  weight.tail<3>() = r.cross(weight.head<3>());
  terms.gravity.noalias() -= terms.jacobian.transpose() * weight;
}

namespace {

void check_vector(const char* name, const Eigen::Ref<const VectorX>& v, const ArmInfo& info) {
  const auto dof = static_cast<Eigen::Index>(info.joint_names.size());
  if (v.size() != dof) {
    std::ostringstream msg;
    msg << name << " has " << v.size() << " entries, arm '" << info.base_link << " -> "
        << info.tip_link << "' has " << dof << " joints";
    throw Error(msg.str());
  }
  if (all_finite(v)) return;  // the per-cycle path; the loop below only names the entry
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      std::ostringstream msg;
      msg << name << "[" << i << "] is not finite (" << v[i] << ")";
      throw Error(msg.str());
    }
  }
}

}  // namespace

void ArmModel::compute_with(ArmModel& other, const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq,
                            ArmTerms& out, const Eigen::Ref<const VectorX>& q_other,
                            const Eigen::Ref<const VectorX>& dq_other, ArmTerms& out_other) {
  compute(q, dq, out);
  other.compute(q_other, dq_other, out_other);
}

void ArmModel::check_input(const Eigen::Ref<const VectorX>& q,
                           const Eigen::Ref<const VectorX>& dq) const {
  check_vector("q", q, info_);
  check_vector("dq", dq, info_);
}

}  // namespace reldyn
