/// @file
/// Every modular term of a dual arm for one (q, q̇, u), as `reldyn terms` prints it and
/// `reldyn.DualArm.terms()` returns it: one computation, one table of names (visit_terms), so that
/// the CLI's JSON and the Python object cannot drift apart (docs/cli.md has the contract).
#pragma once

#include <optional>
#include <string>

#include "reldyn/backends/arm_backend.hpp"

namespace reldyn {

/// One arm's entry ("arms.A" / "arms.B"), in that arm's own base frame.
struct ArmTermsReport {
  std::string urdf, base_link, tip_link;
  Pose base_in_world;
  Vector3 gravity_base;
  Vector3 p;
  Matrix3 R;
  Matrix6X J;
  Vector6 Jdot_qdot;
  MatrixX M;
  VectorX h, g;
};

struct TermsReport {
  Vector3 p_rel;
  Matrix3 R_rel;
  Matrix6X J_R, J_R_identity_wrench;
  Vector6 Jdot_qdot_R, Jdot_qdot_R_identity_wrench;
  Matrix6 Lambda_R_paper;  ///< eq. 17 uses pseudoinverses: it exists everywhere
  /// Absent where J_R has lost rank (singular) and the singularity handling is none.
  std::optional<Matrix6> Lambda_R;
  std::optional<MatrixX6> Jbar_R;
  std::optional<MatrixX> null_space;
  std::optional<VectorX> tau;
  double condition_number = kMaxConditionNumber;  ///< of the unregularised Λ_R⁻¹ (1-norm)
  bool regularised = false;
  bool singular = false;
  ArmTermsReport A, B;
};

/// Computes the report with `data` as the workspace. Sizes of q, q̇ (dof) and u (6) are the
/// caller's to check; `options.dc_inverse` is forced on.
TermsReport terms_report(const DualArmSetup& setup, DualArm& dual_arm, DualArmData& data, const VectorX& q,
                         const VectorX& dq, const Vector6& u, OperationalSpaceOptions options);

/// Calls visit(name, value) for each arm entry's key, in the contract's order.
template <class Visit>
void visit_arm_terms(const ArmTermsReport& a, Visit&& visit) {
  visit("urdf", a.urdf);
  visit("base_link", a.base_link);
  visit("tip_link", a.tip_link);
  visit("base_in_world", a.base_in_world);
  visit("gravity_base", a.gravity_base);
  visit("p", a.p);
  visit("R", a.R);
  visit("J", a.J);
  visit("Jdot_qdot", a.Jdot_qdot);
  visit("M", a.M);
  visit("h", a.h);
  visit("g", a.g);
}

/// Calls visit(name, value) for each top-level key but "arms", in the contract's order; absent
/// optionals are visited as std::nullopt (null in JSON, None in Python).
template <class Visit>
void visit_terms(const TermsReport& t, Visit&& visit) {
  visit("p_rel", t.p_rel);
  visit("R_rel", t.R_rel);
  visit("J_R", t.J_R);
  visit("J_R_identity_wrench", t.J_R_identity_wrench);
  visit("Jdot_qdot_R", t.Jdot_qdot_R);
  visit("Jdot_qdot_R_identity_wrench", t.Jdot_qdot_R_identity_wrench);
  visit("Lambda_R", t.Lambda_R);
  visit("Lambda_R_paper", t.Lambda_R_paper);
  visit("Jbar_R", t.Jbar_R);
  visit("null_space", t.null_space);
  visit("tau", t.tau);
  visit("condition_number", t.condition_number);
  visit("singular", t.singular);
  visit("regularised", t.regularised);
}

}  // namespace reldyn
