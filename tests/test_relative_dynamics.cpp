// The modular relative model against its own definitions: finite differences of the
// relative pose and Jacobian, the closed loop ẍ_R = u, the null space, and a 7 + 6 dual arm.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <iostream>
#include <limits>

#include "reldyn/core/error.hpp"
#include "reldyn/kdl/kdl_arm.hpp"
#include "reldyn/backends/arm_backend.hpp"
#include "test_support.hpp"

namespace reldyn::testing {
namespace {

// Rotation vector of R (axis * angle).
Vector3 log_so3(const Matrix3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

class RelativeDynamics : public ::testing::TestWithParam<RelativeJacobian> {
 protected:
  RelativeDynamics() : setup_(load_dual_arm_setup(reference_setup())), dual_(make_dual_arm(setup_)) {}

  VectorX random_q() {
    VectorX q(dual_.dof());
    q << random_configuration(dual_.arm_A(), rng_), random_configuration(dual_.arm_B(), rng_);
    return q;
  }

  DualArmData compute(const VectorX& q, const VectorX& dq, OperationalSpaceOptions options = {}) {
    DualArmData data = dual_.make_data();
    dual_.compute(q, dq, options, data);
    return data;
  }

  // The Jacobian the parameter selects.
  const Matrix6X& jacobian(const DualArmData& d) const {
    return GetParam() == RelativeJacobian::relative ? d.relative.jacobian : d.relative.jacobian_identity_wrench;
  }

  DualArmSetup setup_;
  DualArm dual_;
  std::mt19937 rng_{7};
};

// J_R q̇ is the derivative of (2p3, 2R3) along q(t) = q + t q̇; J'_R is not (unless 2p3 = 0).
TEST_F(RelativeDynamics, JacobianMatchesFiniteDifferenceOfPose) {
  const double h = 1e-6;
  for (int trial = 0; trial < 50; ++trial) {
    const VectorX q = random_q();
    const VectorX dq = random_vector(q.size(), rng_);
    const DualArmData d = compute(q, dq);
    const DualArmData plus = compute(q + h * dq, dq), minus = compute(q - h * dq, dq);
    Vector6 fd;
    fd.head<3>() = (plus.relative.position - minus.relative.position) / (2 * h);
    fd.tail<3>() = log_so3(plus.relative.rotation * minus.relative.rotation.transpose()) / (2 * h);
    EXPECT_LT((d.relative.jacobian * dq - fd).norm(), 1e-7 * std::max(1.0, fd.norm())) << trial;
    EXPECT_LT((d.relative.velocity - d.relative.jacobian * dq).norm(), 1e-12);
  }
  // J'_R misses the lever arm 2p3 × ω_A: its linear velocity is wrong for arm A's rotations.
  const VectorX q = random_q();
  VectorX dq = VectorX::Zero(q.size());
  dq(6) = 1.0;  // arm A's wrist
  const DualArmData d = compute(q, dq);
  EXPECT_GT((d.relative.jacobian_identity_wrench * dq - d.relative.jacobian * dq).norm(), 1e-3);
}

TEST_P(RelativeDynamics, DriftMatchesFiniteDifferenceOfJacobian) {
  const double h = 1e-6;
  for (int trial = 0; trial < 50; ++trial) {
    const VectorX q = random_q();
    const VectorX dq = random_vector(q.size(), rng_);
    const DualArmData d = compute(q, dq);
    const Vector6 fd = (jacobian(compute(q + h * dq, dq)) - jacobian(compute(q - h * dq, dq))) * dq / (2 * h);
    const Vector6& drift = GetParam() == RelativeJacobian::relative ? d.relative.jdot_qdot : d.relative.jdot_qdot_identity_wrench;
    EXPECT_LT((drift - fd).norm(), 1e-6 * std::max(1.0, fd.norm())) << trial;
  }
}

// Forward dynamics q̈ = A_T⁻¹ (τ − h − g) of the torque law gives ẍ = J q̈ + J̇ q̇ = u exactly,
// whatever the null-space torque; the paper's inertia does not.
TEST_P(RelativeDynamics, ClosedLoopTracksCommandedAcceleration) {
  const int nA = dual_.arm_A().dof();
  for (int trial = 0; trial < 50; ++trial) {
    const VectorX q = random_q();
    const VectorX dq = random_vector(q.size(), rng_);
    const Vector6 u = random_vector(6, rng_, 2.0);
    const VectorX tau0 = random_vector(q.size(), rng_, 20.0);
    for (InertiaFormula formula : {InertiaFormula::exact, InertiaFormula::paper}) {
      DualArmData d = compute(q, dq, {GetParam(), formula});
      VectorX tau(q.size());
      relative_torque(d.arm_A, d.arm_B, d.relative, u, tau0, tau);
      VectorX ddq(q.size());
      ddq.head(nA) = d.arm_A.inertia.llt().solve(tau.head(nA) - d.arm_A.coriolis - d.arm_A.gravity);
      ddq.tail(q.size() - nA) = d.arm_B.inertia.llt().solve(tau.tail(q.size() - nA) - d.arm_B.coriolis - d.arm_B.gravity);
      const Vector6 acceleration = d.relative.op.jacobian * ddq + d.relative.op.jdot_qdot;
      // Round-off scales with the size of the terms that cancel in J q̈.
      const double scale = std::max({1.0, u.norm(), (d.relative.op.jacobian.cwiseAbs() * ddq.cwiseAbs()).norm()});
      if (formula == InertiaFormula::exact) {
        EXPECT_LT((acceleration - u).norm(), 1e-10 * scale) << trial;
      } else {
        EXPECT_GT((acceleration - u).norm(), 1e-3 * u.norm()) << trial;
      }
    }
  }
}

TEST_P(RelativeDynamics, NullSpaceTorquesCauseNoRelativeAcceleration) {
  const int n = dual_.dof();
  const int nA = dual_.arm_A().dof();
  for (int trial = 0; trial < 50; ++trial) {
    const DualArmData d = compute(random_q(), VectorX::Zero(n), {GetParam(), InertiaFormula::exact});
    MatrixX projector(n, n);
    null_space_projector(d.relative, projector);
    MatrixX minv = MatrixX::Zero(n, n);
    minv.topLeftCorner(nA, nA) = d.arm_A.inertia.inverse();
    minv.bottomRightCorner(n - nA, n - nA) = d.arm_B.inertia.inverse();
    EXPECT_LT((d.relative.op.jacobian * minv * projector).norm(), 1e-9 * d.relative.op.jacobian.norm() * minv.norm());
    // The projector is idempotent and J̄ is a generalised inverse of J.
    EXPECT_LT((projector * projector - projector).norm(), 1e-9 * projector.norm());
    EXPECT_LT((d.relative.op.jacobian * d.relative.op.dc_inverse - Matrix6::Identity()).norm(), 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(BothJacobians, RelativeDynamics,
                         ::testing::Values(RelativeJacobian::relative, RelativeJacobian::identity_wrench),
                         [](const auto& test) { return test.param == RelativeJacobian::relative ? "J_R" : "J_R_identity_wrench"; });

// Exact inertia is symmetric positive definite; the paper's differs from it, by the factors
// docs/inertia-formula.md reports.
TEST_F(RelativeDynamics, PaperInertiaDiffersFromExact) {
  for (int trial = 0; trial < 20; ++trial) {
    const DualArmData d = compute(random_q(), VectorX::Zero(dual_.dof()));
    const Matrix6& exact = d.relative.op.inertia;
    EXPECT_LT((exact - exact.transpose()).norm(), 1e-9 * exact.norm());
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix6>(exact).eigenvalues().minCoeff(), 0.0);
    Matrix6 paper;
    paper_relative_inertia(dual_.model(), d.arm_A, d.arm_B, RelativeJacobian::relative, paper);
    const Eigen::EigenSolver<Matrix6> ratio(exact.llt().solve(paper));
    EXPECT_GT(ratio.eigenvalues().real().maxCoeff(), 1.5);
  }
}

// Λ by 3x3 blocks (angular block first) is the inverse of J A_T⁻¹ Jᵀ to its rounding: against an
// extended-precision inverse formed here from the arm terms, exactly symmetric, and the
// condition number it reports is ‖Λ⁻¹‖₁ ‖Λ‖₁ of that inverse.
TEST_F(RelativeDynamics, InertiaIsTheInverseOfTheInverseInertia) {
  using Real = long double;
  using MatR = Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>;
  double worst = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const DualArmData d = compute(random_q(), VectorX::Zero(dual_.dof()));
    const int nA = dual_.arm_A().dof(), nB = dual_.arm_B().dof();
    MatR A_T = MatR::Zero(nA + nB, nA + nB);
    A_T.topLeftCorner(nA, nA) = d.arm_A.inertia.cast<Real>();
    A_T.bottomRightCorner(nB, nB) = d.arm_B.inertia.cast<Real>();
    const MatR J = d.relative.op.jacobian.cast<Real>();
    const MatR inverse_inertia = J * A_T.inverse() * J.transpose();
    const MatR reference = inverse_inertia.inverse();
    const Matrix6& inertia = d.relative.op.inertia;
    EXPECT_EQ(inertia, inertia.transpose());
    const double deviation =
        static_cast<double>((inertia.cast<Real>() - reference).norm() / reference.norm());
    const double condition = static_cast<double>(inverse_inertia.cwiseAbs().colwise().sum().maxCoeff() *
                                                 reference.cwiseAbs().colwise().sum().maxCoeff());
    EXPECT_LT(deviation, 1e-16 * condition) << "trial " << trial;
    EXPECT_NEAR(d.relative.op.condition_number, condition, 1e-9 * condition);
    worst = std::max(worst, deviation);
  }
  std::cout << "Λ against the extended-precision inverse: max relative deviation " << worst << "\n";
}

TEST(CoreTypes, AllFiniteFindsInfinityAndNaNAnywhere) {
  Matrix6X m = Matrix6X::Constant(6, 7, -2.5);
  EXPECT_TRUE(all_finite(m));
  EXPECT_TRUE(all_finite(VectorX()));
  EXPECT_TRUE(all_finite(Vector3(0.0, -0.0, 1e308)));
  for (const double bad : {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::quiet_NaN()}) {
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
      for (Eigen::Index c = 0; c < m.cols(); ++c) {
        Matrix6X with_bad = m;
        with_bad(r, c) = bad;
        EXPECT_FALSE(all_finite(with_bad)) << r << ", " << c;
        EXPECT_FALSE(all_finite(with_bad.col(c))) << r << ", " << c;
      }
    }
  }
}

TEST_F(RelativeDynamics, RejectsWrongSizes) {
  DualArmData d = dual_.make_data();
  EXPECT_THROW(dual_.compute(VectorX::Zero(13), VectorX::Zero(14), {}, d), Error);
  EXPECT_THROW(dual_.compute(VectorX::Zero(14), VectorX::Zero(15), {}, d), Error);
  VectorX q = VectorX::Zero(14);
  q(3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(dual_.compute(q, VectorX::Zero(14), {}, d), Error);
  dual_.compute(random_q(), VectorX::Zero(14), {}, d);
  VectorX tau(13);
  EXPECT_THROW(relative_torque(d.arm_A, d.arm_B, d.relative, Vector6::Zero(), VectorX(), tau), Error);
}

// An arm inertia that is not positive definite is named, whichever arm it is, both where the two
// arms are factorised in lockstep (7 + 7) and where they are not (7 + 6).
TEST(RelativeDynamicsErrors, NamesTheArmWhoseInertiaIsNotPositiveDefinite) {
  const DualArmSetup setup = load_dual_arm_setup(reference_setup());
  DualArm seven_seven = make_dual_arm(setup);
  auto link_6 = std::make_unique<KdlArm>(setup.arm_B.urdf, "lwr_base", "lwr_link_6");
  DualArm seven_six(make_arm_model(setup, setup.arm_A, ArmBackend::kdl), std::move(link_6), setup.mounting());
  for (DualArm* dual : {&seven_seven, &seven_six}) {
    DualArmData d = dual->make_data();
    const VectorX q = VectorX::Constant(dual->dof(), 0.3);
    dual->compute_kinematics(q, VectorX::Zero(dual->dof()), d);
    const ArmTerms good_A = d.arm_A, good_B = d.arm_B;
    const auto message = [&](bool break_A, bool break_B) -> std::string {
      d.arm_A = good_A;
      d.arm_B = good_B;
      if (break_A) d.arm_A.inertia(2, 2) = -1.0;
      if (break_B) d.arm_B.inertia(4, 4) = -1.0;
      try {
        compute_operational_space(dual->model(), d.arm_A, d.arm_B, {}, d.relative);
      } catch (const Error& e) {
        return e.what();
      }
      return "no error";
    };
    EXPECT_EQ(message(true, false), "joint inertia of arm A is not positive definite") << dual->dof();
    EXPECT_EQ(message(false, true), "joint inertia of arm B is not positive definite") << dual->dof();
    EXPECT_EQ(message(true, true), "joint inertia of arm A is not positive definite") << dual->dof();
    EXPECT_EQ(message(false, false), "no error") << dual->dof();
  }
}

// Arms of different sizes: the LWR (7) with the same LWR cut at link 6 (6 joints).
TEST(RelativeDynamicsMixed, SevenPlusSixArms) {
  const DualArmSetup setup = load_dual_arm_setup(reference_setup());
  auto arm_B = std::make_unique<KdlArm>(setup.arm_B.urdf, "lwr_base", "lwr_link_6");
  arm_B->set_gravity(setup.gravity_in_base(setup.arm_B));
  DualArm dual(make_arm_model(setup, setup.arm_A, ArmBackend::kdl), std::move(arm_B), setup.mounting());
  ASSERT_EQ(dual.dof(), 13);
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    VectorX q(13);
    q << random_configuration(dual.arm_A(), rng), random_configuration(dual.arm_B(), rng);
    const VectorX dq = random_vector(13, rng);
    const Vector6 u = random_vector(6, rng);
    DualArmData d = dual.make_data();
    dual.compute(q, dq, {}, d);
    VectorX tau(13);
    relative_torque(d.arm_A, d.arm_B, d.relative, u, VectorX(), tau);
    VectorX ddq(13);
    ddq.head(7) = d.arm_A.inertia.llt().solve(tau.head(7) - d.arm_A.coriolis - d.arm_A.gravity);
    ddq.tail(6) = d.arm_B.inertia.llt().solve(tau.tail(6) - d.arm_B.coriolis - d.arm_B.gravity);
    EXPECT_LT((d.relative.jacobian * ddq + d.relative.jdot_qdot - u).norm(), 1e-9);
  }
}

}  // namespace
}  // namespace reldyn::testing
