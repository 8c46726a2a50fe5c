/// @file
/// Arm backend written for the control cycle: a drop-in for KdlArm, built from the same URDF
/// through the neutral ArmDescription. One forward pass gives the tip pose, the Jacobian and
/// J̇q̇; one backward pass gives A (composite rigid bodies), h (recursive Newton–Euler at q̈ = 0)
/// and g (from the same composite bodies). Everything is computed in the base frame, with
/// motion subspaces and composite inertias about the base origin, so no frame changes of
/// spatial vectors are needed between bodies.
///
/// Fixed joints are folded into the moving body before them at construction, and each joint
/// frame is rotated so that its axis is z: the per-cycle joint transform is a plane rotation.
/// Arms of up to kMaxFixedDof joints keep their per-body state in fixed-size storage; longer
/// chains fall back to storage sized at construction. compute() never allocates once `out`
/// has the arm's size.
#pragma once

#include <memory>
#include <string>

#include "reldyn/core/arm_model.hpp"

namespace reldyn {

struct ArmDescription;

class FastArm final : public ArmModel {
 public:
  static constexpr int kMaxFixedDof = 7;

  /// Throws reldyn::Error on a missing/malformed URDF, unknown link, or a chain without a
  /// moving joint.
  FastArm(const std::string& urdf_path, const std::string& base_link, const std::string& tip_link);
  explicit FastArm(const ArmDescription& description);
  ~FastArm() override;

  void compute(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq,
               ArmTerms& out) override;
  std::unique_ptr<ArmModel> clone() const override;

  /// Pairs this arm with another FastArm of the same joint structure (same number of joints,
  /// same types), whatever its links and inertias: compute_with() then runs both arms' recursions
  /// in lockstep, one lane of a two-double scalar each (src/core/two_lanes.hpp), with the same
  /// arithmetic as two compute() calls. Any other arm is not paired.
  void pair_with(const ArmModel& other) override;
  void compute_with(ArmModel& other, const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq,
                    ArmTerms& out, const Eigen::Ref<const VectorX>& q_other,
                    const Eigen::Ref<const VectorX>& dq_other, ArmTerms& out_other) override;
  /// Whether compute_with(other) runs both arms in lockstep.
  bool paired_with(const ArmModel& other) const { return &other == partner_; }

  /// The algorithms behind compute() and compute_with(), per storage size (fast_arm.cpp).
  class Kernel;
  class PairKernel;

 private:
  FastArm(const FastArm& other);
  std::unique_ptr<Kernel> kernel_;
  std::unique_ptr<PairKernel> pair_kernel_;
  const FastArm* partner_ = nullptr;
};

}  // namespace reldyn
