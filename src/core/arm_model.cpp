#include "reldyn/core/arm_model.hpp"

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

namespace {

void check_vector(const char* name, const Eigen::Ref<const VectorX>& v, const ArmInfo& info) {
  const auto dof = static_cast<Eigen::Index>(info.joint_names.size());
  if (v.size() != dof) {
    std::ostringstream msg;
    msg << name << " has " << v.size() << " entries, arm '" << info.base_link << " -> "
        << info.tip_link << "' has " << dof << " joints";
    throw Error(msg.str());
  }
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      std::ostringstream msg;
      msg << name << "[" << i << "] is not finite (" << v[i] << ")";
      throw Error(msg.str());
    }
  }
}

}  // namespace

void ArmModel::check_input(const Eigen::Ref<const VectorX>& q,
                           const Eigen::Ref<const VectorX>& dq) const {
  check_vector("q", q, info_);
  check_vector("dq", dq, info_);
}

}  // namespace reldyn
