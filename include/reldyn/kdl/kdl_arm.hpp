/// @file
/// Arm backend on orocos-kdl: the chain is built by kdl_parser from the URDF.
#pragma once

#include <memory>
#include <string>

#include "reldyn/core/arm_model.hpp"

namespace reldyn {

class KdlArm final : public ArmModel {
 public:
  /// Throws reldyn::Error on a missing/malformed URDF or unknown link.
  KdlArm(const std::string& urdf_path, const std::string& base_link, const std::string& tip_link);
  ~KdlArm() override;

  void compute(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq,
               ArmTerms& out) override;
  std::unique_ptr<ArmModel> clone() const override;
  void set_gravity(const Vector3& gravity_in_base) override;

 private:
  struct Impl;
  KdlArm(const KdlArm& other);
  std::unique_ptr<Impl> impl_;
};

}  // namespace reldyn
