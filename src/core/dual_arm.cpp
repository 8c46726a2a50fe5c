#include "reldyn/core/dual_arm.hpp"

#include <utility>

#include <string>

#include "reldyn/core/error.hpp"

namespace reldyn {

DualArmData::DualArmData(int dof_A, int dof_B, const RelativeModel& model)
    : arm_A(dof_A), arm_B(dof_B), relative(model) {}

DualArm::DualArm(std::unique_ptr<ArmModel> arm_A, std::unique_ptr<ArmModel> arm_B,
                 const Pose& mounting)
    : arm_A_(std::move(arm_A)),
      arm_B_(std::move(arm_B)),
      model_(arm_A_ ? arm_A_->dof() : 0, arm_B_ ? arm_B_->dof() : 0, mounting) {
  if (arm_A_ && arm_B_) arm_A_->pair_with(*arm_B_);
}

DualArm::DualArm(const DualArm& other)
    : arm_A_(other.arm_A_->clone()), arm_B_(other.arm_B_->clone()), model_(other.model_) {
  arm_A_->pair_with(*arm_B_);
}

void DualArm::compute_arm_terms(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq,
                                ArmTerms& terms_A, ArmTerms& terms_B) {
  const int nA = arm_A_->dof();
  const int nB = arm_B_->dof();
  for (const auto& [name, v] : {std::pair<const char*, const Eigen::Ref<const VectorX>*>{"q", &q}, {"dq", &dq}}) {
    if (v->size() != dof()) {
      throw Error(std::string(name) + " has " + std::to_string(v->size()) + " entries, the dual arm has " +
                  std::to_string(dof()) + " joints (" + std::to_string(nA) + " + " + std::to_string(nB) + ")");
    }
  }
  arm_A_->compute_with(*arm_B_, q.head(nA), dq.head(nA), terms_A, q.tail(nB), dq.tail(nB), terms_B);
}

void DualArm::compute_kinematics(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq,
                                 DualArmData& data) {
  compute_arm_terms(q, dq, data.arm_A, data.arm_B);
  compute_relative_kinematics(model_, data.arm_A, data.arm_B, dq, data.relative);
}

void DualArm::compute(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq,
                      const OperationalSpaceOptions& options, DualArmData& data) {
  compute_kinematics(q, dq, data);
  compute_operational_space(model_, data.arm_A, data.arm_B, options, data.relative);
}

bool DualArm::compute_allowing_rank_loss(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq,
                                         const OperationalSpaceOptions& options, DualArmData& data) {
  compute_kinematics(q, dq, data);
  try {
    compute_operational_space(model_, data.arm_A, data.arm_B, options, data.relative);
  } catch (const SingularConfiguration&) {
    return true;
  }
  return !(data.relative.op.condition_number <= kSingularConditionNumber);
}

JointLimits joint_limits(const DualArm& dual_arm) {
  const JointLimits& a = dual_arm.arm_A().info().limits;
  const JointLimits& b = dual_arm.arm_B().info().limits;
  auto join = [](const VectorX& x, const VectorX& y) {
    VectorX v(x.size() + y.size());
    v << x, y;
    return v;
  };
  return {join(a.lower, b.lower), join(a.upper, b.upper), join(a.velocity, b.velocity), join(a.effort, b.effort)};
}

std::vector<std::string> joint_names(const DualArm& dual_arm, bool arm_prefix) {
  std::vector<std::string> names;
  for (const auto& [prefix, arm] : {std::pair{"A.", &dual_arm.arm_A()}, std::pair{"B.", &dual_arm.arm_B()}}) {
    for (const std::string& n : arm->info().joint_names) names.push_back(arm_prefix ? prefix + n : n);
  }
  return names;
}

}  // namespace reldyn
