/// @file
/// A dual arm as one manipulator: a small composition of two stand-alone arm models and their
/// mounting (cf. dqrobotics' DQ_CooperativeDualTaskSpace). Arm A is the reference arm, arm B
/// the tool arm; q = [q_A; q_B].
#pragma once

#include <string>
#include <vector>

#include <memory>

#include "reldyn/core/relative_dynamics.hpp"

namespace reldyn {

/// Everything computed for one (q, q̇): both arms' terms and the relative quantities.
struct DualArmData {
  DualArmData(int dof_A, int dof_B, const RelativeModel& model);
  ArmTerms arm_A;
  ArmTerms arm_B;
  RelativeData relative;
};

class DualArm {
 public:
  /// mounting: pose of B's base {4} in A's base {1}.
  DualArm(std::unique_ptr<ArmModel> arm_A, std::unique_ptr<ArmModel> arm_B, const Pose& mounting);
  DualArm(const DualArm& other);  ///< clones both arm models
  DualArm(DualArm&&) noexcept = default;

  ArmModel& arm_A() { return *arm_A_; }
  ArmModel& arm_B() { return *arm_B_; }
  const ArmModel& arm_A() const { return *arm_A_; }
  const ArmModel& arm_B() const { return *arm_B_; }
  const RelativeModel& model() const { return model_; }
  int dof() const { return model_.dof(); }

  /// A workspace sized for this dual arm.
  DualArmData make_data() const { return DualArmData(arm_A_->dof(), arm_B_->dof(), model_); }

  /// Both arms' terms for (q, q̇), each of length dof(): ArmModel::compute_with, so that a
  /// backend that evaluates two arms at once does (FastArm). Throws reldyn::Error on a wrong size
  /// or a non-finite value.
  void compute_arm_terms(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq,
                         ArmTerms& terms_A, ArmTerms& terms_B);

  /// Both arms' terms, relative kinematics and the operational space for (q, q̇), each of
  /// length dof(). Throws reldyn::Error on a wrong size or a non-finite value, and
  /// SingularConfiguration where J_R has lost rank and options.singularity is none.
  void compute(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq,
               const OperationalSpaceOptions& options, DualArmData& data);

  /// Both arms' terms and the relative kinematics only: what exists at every configuration.
  void compute_kinematics(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq, DualArmData& data);

  /// compute(), but returns whether J_R has lost rank here (the exact Λ_R does not exist: its
  /// inverse is numerically singular, condition number above kSingularConditionNumber) instead
  /// of throwing. With SingularityHandling::none data.relative.op is then not computed; with
  /// clamp or damped it holds the regularised operational space.
  bool compute_allowing_rank_loss(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq,
                                  const OperationalSpaceOptions& options, DualArmData& data);

 private:
  std::unique_ptr<ArmModel> arm_A_;
  std::unique_ptr<ArmModel> arm_B_;
  RelativeModel model_;
};

/// Both arms' joint limits in q order (A's joints, then B's): the one place they are joined.
JointLimits joint_limits(const DualArm& dual_arm);

/// Both arms' joint names in q order; with `arm_prefix`, as "A.<joint>" / "B.<joint>".
std::vector<std::string> joint_names(const DualArm& dual_arm, bool arm_prefix);

}  // namespace reldyn
