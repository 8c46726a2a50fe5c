/// @file
/// Arm backend on MuJoCo 2.2: the stand-alone arm's URDF is loaded into its own mjModel
/// (fixed links kept, not fused) and the terms come from mj_kinematics, mj_comPos, mj_crb,
/// mj_fullM, mj_jacBody, one velocity pass (mj_comVel + mj_rne for h, the bias acceleration
/// cdof_dot q̇ for J̇q̇) and the subtree masses and COMs (g). An independent path to check the
/// other backends, and a baseline for `reldyn bench`.
#pragma once

#include <memory>
#include <string>

#include "reldyn/core/arm_model.hpp"

namespace reldyn {

class MujocoArm final : public ArmModel {
 public:
  /// Throws reldyn::Error on a missing/malformed URDF or unknown link.
  MujocoArm(const std::string& urdf_path, const std::string& base_link, const std::string& tip_link);
  ~MujocoArm() override;

  void compute(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq,
               ArmTerms& out) override;
  std::unique_ptr<ArmModel> clone() const override;
  void set_gravity(const Vector3& gravity_in_base) override;

 private:
  struct Impl;
  MujocoArm(const MujocoArm& other);  ///< for clone(): copies the mjModel, new mjData
  std::unique_ptr<Impl> impl_;
};

}  // namespace reldyn
