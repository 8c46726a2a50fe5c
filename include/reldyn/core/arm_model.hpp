/// @file
/// One stand-alone serial arm: the interface every arm backend (KDL, the fast backend, ...)
/// implements, and the terms it computes. Nothing here knows about the other arm.
///
/// Frames: everything an arm computes is expressed in that arm's own base frame. The tip
/// (tool) frame is the URDF tip link's frame; fixed links between the last joint and the tip
/// (tools, sensors) are part of the arm's rigid bodies.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "reldyn/core/types.hpp"

namespace reldyn {

/// The terms one arm contributes to the relative model, for one (q, q̇).
struct ArmTerms {
  explicit ArmTerms(int dof = 0) { resize(dof); }
  void resize(int dof);
  int dof() const { return static_cast<int>(jacobian.cols()); }

  Pose tip;             ///< tip frame in the arm's base frame (R_i, p_i)
  Matrix6X jacobian;    ///< 6 x n geometric Jacobian, [linear; angular], base frame, point = tip origin
  Vector6 jdot_qdot;    ///< J̇ q̇: tip classical acceleration [linear; angular] at q̈ = 0, base frame
  MatrixX inertia;      ///< n x n joint-space inertia (A_i in the paper, M in the CLI's JSON)
  VectorX coriolis;     ///< h: Coriolis and centrifugal torques, such that τ = A q̈ + h + g
  VectorX gravity;      ///< g: gravity torques for the arm's gravity vector (see ArmModel::gravity)
};

/// Joint limits read from the URDF, in SI units (rad, rad/s, N·m).
struct JointLimits {
  VectorX lower, upper, velocity, effort;
};

/// Everything about an arm that does not depend on its configuration.
struct ArmInfo {
  std::string urdf_path;
  std::string base_link;
  std::string tip_link;
  std::vector<std::string> joint_names;  ///< in chain order, base to tip
  JointLimits limits;
};

/// A rigid body fixed to an arm's tip that the arm's own model does not contain: a held object
/// or a tool (the robot's "load data").
struct TipLoad {
  double mass = 0.0;                   ///< kg
  Vector3 com = Vector3::Zero();       ///< centre of mass in the tip frame (m)
  Matrix3 inertia = Matrix3::Zero();   ///< rotational inertia about the COM, tip frame axes (kg·m²)
};

/// Adds the load to terms computed for (q, dq) without it, as if it were one more rigid body of the
/// chain: A += Jᵀ M J, h += Jᵀ (M J̇q̇ + velocity products), g −= Jᵀ [m g; c × m g], with M the
/// load's spatial inertia about the tip origin and J the tip Jacobian. tip, jacobian and jdot_qdot
/// are unchanged (the tip frame stays the tool frame). gravity: in the arm's base frame.
/// Allocation-free. Throws reldyn::Error for a negative or non-finite load or a wrong dq size.
void attach_tip_load(const TipLoad& load, const Vector3& gravity, const Eigen::Ref<const VectorX>& dq,
                     ArmTerms& terms);

/// Throws reldyn::Error for a negative or non-finite mass, or a non-finite COM or inertia.
void check_tip_load(const TipLoad& load);

class ArmModel {
 public:
  virtual ~ArmModel() = default;

  int dof() const { return static_cast<int>(info_.joint_names.size()); }
  const ArmInfo& info() const { return info_; }

  /// Gravity acceleration expressed in this arm's base frame (m/s²); g = 0 without it.
  const Vector3& gravity() const { return gravity_; }
  virtual void set_gravity(const Vector3& gravity_in_base) { gravity_ = gravity_in_base; }

  /// Computes every term for (q, q̇). Throws reldyn::Error on a wrong size or a non-finite entry.
  /// Backends keep their scratch memory inside the model, so compute() is not const and one
  /// model must not be shared between threads.
  virtual void compute(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq,
                       ArmTerms& out) = 0;

  /// This arm's terms and `other`'s in one call, each equal to its own compute() to rounding.
  /// The default calls compute() for each; a backend that can evaluate two arms at once
  /// overrides it, for the arm it was paired with by pair_with().
  virtual void compute_with(ArmModel& other, const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq,
                            ArmTerms& out, const Eigen::Ref<const VectorX>& q_other,
                            const Eigen::Ref<const VectorX>& dq_other, ArmTerms& out_other);

  /// Prepares compute_with(other) where the backend can do better than two compute() calls;
  /// does nothing by default. May allocate: call it once (DualArm does, for its two arms), not
  /// per cycle. `other` must outlive the pairing.
  virtual void pair_with(const ArmModel& other) { (void)other; }

  /// An independent copy (same description, own scratch memory), e.g. for another thread.
  /// A copy is paired with nothing.
  virtual std::unique_ptr<ArmModel> clone() const = 0;

 protected:
  ArmModel() = default;
  ArmModel(const ArmModel&) = default;
  ArmModel& operator=(const ArmModel&) = default;

  /// Size and finiteness checks shared by every backend's compute().
  void check_input(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq) const;

  ArmInfo info_;
  Vector3 gravity_ = Vector3::Zero();
};

}  // namespace reldyn
