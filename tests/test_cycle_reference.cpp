// The control cycle (HybridController::step, fast backend) against a straightforward
// implementation of the same equations written here from hybrid_controller.hpp and
// docs/relative-dynamics.md#one-control-cycle: dense matrices, the relative drift from its time derivative,
// Λ_R = (J A_T⁻¹ Jᵀ)⁻¹ by Eigen's LLT and inverse, the explicit projector Nᵀ = I − Jᵀ Λ J A_T⁻¹,
// the payload as one more rigid body. The library shares factorisations, fuses products and
// skips zeros; this reference does none of that, so the two agree only if the optimised cycle
// computes the same torques up to rounding (docs/performance.md: 1e-12 relative).
//
// The reference evaluates the equations in extended precision (long double) on the arm terms of
// the same backend (FastArm, itself checked against KDL in test_fast_arm.cpp): Λ_R amplifies any
// rounding by its condition number, so the deviation measured is the library's own rounding; in
// double precision the reference's rounding would be as large. The KDL-backed cycle is compared
// too, at the precision KDL's terms allow.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>

#include "cycle_bench.hpp"
#include "reldyn/backends/arm_backend.hpp"
#include "test_support.hpp"

namespace reldyn::testing {
namespace {

constexpr double kTolerance = 1e-12;  // ‖τ − τ_ref‖ / ‖τ_ref‖

using Real = long double;
using Vec3 = Eigen::Matrix<Real, 3, 1>;
using Vec6 = Eigen::Matrix<Real, 6, 1>;
using Mat3 = Eigen::Matrix<Real, 3, 3>;
using Mat6 = Eigen::Matrix<Real, 6, 6>;
using VecX = Eigen::Matrix<Real, Eigen::Dynamic, 1>;
using MatX = Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>;

template <typename T>
auto ext(const T& m) {
  return m.template cast<Real>().eval();
}

Mat3 skew_of(const Vec3& a) {
  Mat3 s;
  s << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return s;
}

Mat6 block_diagonal(const Mat3& R) {
  Mat6 T = Mat6::Zero();
  T.topLeftCorner<3, 3>() = R;
  T.bottomRightCorner<3, 3>() = R;
  return T;
}

// φ = R_d log(R_dᵀ R) through Eigen's angle-axis conversion.
Vec3 rotation_vector_error(const Mat3& R, const Mat3& R_d) {
  const Eigen::AngleAxis<Real> aa(Mat3(R_d.transpose() * R));
  return R_d * (aa.angle() * aa.axis());
}

// One arm's terms in extended precision.
struct Terms {
  Mat3 R;
  Vec3 p;
  MatX J;
  Vec6 jdot_qdot;
  MatX A;
  VecX h, g;
};

Terms extended(const ArmTerms& t) {
  return {ext(t.tip.rotation), ext(t.tip.position), ext(t.jacobian), ext(t.jdot_qdot), ext(t.inertia),
          ext(t.coriolis), ext(t.gravity)};
}

// The load as one more rigid body at the tip: A += J_cᵀ m J_c + J_ωᵀ I J_ω, with the COM's
// drift and velocity products in h and its weight in g.
void add_payload(const TipLoad& load, const Vector3& gravity, const VecX& dq, Terms& t) {
  if (load.mass == 0.0 && load.inertia.isZero(0.0)) return;
  const Real m = load.mass;
  const Vec3 r = t.R * ext(load.com);
  const Mat3 inertia = t.R * ext(load.inertia) * t.R.transpose();
  const MatX J_w = t.J.bottomRows(3);
  const MatX J_com = t.J.topRows(3) - skew_of(r) * J_w;  // v_c = v + ω × r
  const Vec3 omega = J_w * dq;
  const Vec3 alpha = t.jdot_qdot.tail<3>();
  const Vec3 a_com = t.jdot_qdot.head<3>() + alpha.cross(r) + omega.cross(omega.cross(r));
  t.A += m * J_com.transpose() * J_com + J_w.transpose() * inertia * J_w;
  t.h += J_com.transpose() * (m * a_com) + J_w.transpose() * (inertia * alpha + omega.cross(inertia * omega));
  t.g -= J_com.transpose() * (m * ext(gravity));
}

// HybridController::step, from the equations.
class ReferenceController {
 public:
  ReferenceController(const DualArmSetup& setup, const HybridControllerConfig& config)
      : dual_(make_dual_arm(setup, ArmBackend::fast)),
        model_(dual_.model(), config),
        c_(config),
        nA_(dual_.arm_A().dof()),
        nB_(dual_.arm_B().dof()) {}

  void reset(const VectorX& q) {
    posture_ = q;
    integral_.setZero();
    saturated_ = false;
    bias_taken_ = filter_started_ = false;
  }

  VectorX step(const bench::CycleInput& in) {
    ArmTerms terms_A(nA_), terms_B(nB_);
    dual_.arm_A().compute(in.q.head(nA_), in.dq.head(nA_), terms_A);
    dual_.arm_B().compute(in.q.tail(nB_), in.dq.tail(nB_), terms_B);
    Terms a = extended(terms_A), b = extended(terms_B);
    add_payload(c_.payload_A, dual_.arm_A().gravity(), ext(in.dq.head(nA_)), a);
    if (c_.joint_armature.size() == nA_ + nB_) {
      a.A.diagonal() += ext(c_.joint_armature.head(nA_));
      b.A.diagonal() += ext(c_.joint_armature.tail(nB_));
    }
    const Vec6 f_R = measured_wrench(in.ft, a, b);
    return torque(a, b, in, f_R).cast<double>();
  }

  // The torques of the last step before the clamp to the limits.
  const VectorX& requested() const { return requested_; }

 private:
  // The reading without the tool's weight and bias, low-pass filtered, as f_R in {2}.
  Vec6 measured_wrench(const FtReading& raw, const Terms& a, const Terms& b) {
    const Mat3 R_s = b.R * ext(c_.sensor_in_tool.rotation);  // {s} in B's base
    const Vec3 weight = R_s.transpose() * (Real(c_.tool_mass) * ext(dual_.arm_B().gravity()));
    Vec6 w;
    w << ext(raw.force) - weight, ext(raw.torque) - ext(c_.tool_com).cross(weight);
    if (c_.ft_bias && !bias_taken_) {
      bias_ = w;
      bias_taken_ = true;
    }
    if (c_.ft_bias) w -= bias_;
    if (c_.ft_lowpass_hz > 0.0) {
      if (!filter_started_) filtered_ = w;
      filter_started_ = true;
      filtered_ += (1.0L - std::exp(-2.0L * Real(M_PI) * c_.ft_lowpass_hz / c_.rate_hz)) * (w - filtered_);
      w = filtered_;
    }
    // X_3s: the reading's moment moved from the sensor origin to the tool tip, then −2R3.
    const Mat3 R_3s = ext(c_.sensor_in_tool.rotation);
    Mat6 X = block_diagonal(R_3s);
    X.bottomLeftCorner<3, 3>() = skew_of(ext(c_.sensor_in_tool.position)) * R_3s;
    return -block_diagonal(relative_rotation(a, b)) * X * w;
  }

  Mat3 relative_rotation(const Terms& a, const Terms& b) const {
    return a.R.transpose() * ext(dual_.model().mounting().rotation) * b.R;
  }

  VecX torque(const Terms& a, const Terms& b, const bench::CycleInput& in, const Vec6& f_R) {
    const int n = nA_ + nB_;
    const Mat3 R_14 = ext(dual_.model().mounting().rotation);
    const Mat3 RAt = a.R.transpose();
    const Mat3 R24 = RAt * R_14;
    const Vec3 p = RAt * (ext(dual_.model().mounting().position) + R_14 * b.p - a.p);
    const bool relative = c_.op.jacobian == RelativeJacobian::relative;
    const VecX dq = ext(in.dq), q = ext(in.q);

    // J = [Q_A J_A, Q_B J_B]: Q_A = −Ψ blkdiag(R_Aᵀ, R_Aᵀ), Ψ = [I, −[p]×; 0, I], Q_B = blkdiag(2R4, 2R4).
    Mat6 psi = Mat6::Identity();
    if (relative) psi.topRightCorner<3, 3>() = -skew_of(p);
    MatX J(6, n);
    J << -psi * block_diagonal(RAt) * a.J, block_diagonal(R24) * b.J;

    // Drift: d/dt of [R_24 v_B − R_Aᵀ v_A (+ p × ω); R_24 ω_B − R_Aᵀ ω_A] at q̈ = 0, ω = R_Aᵀ ω_A.
    const Vec6 twist_A = a.J * dq.head(nA_), twist_B = b.J * dq.tail(nB_);
    const Vec3 omega = RAt * twist_A.tail<3>();
    const Vec3 vA = RAt * twist_A.head<3>(), vB = R24 * twist_B.head<3>(), wB = R24 * twist_B.tail<3>();
    const Vec3 aA = RAt * a.jdot_qdot.head<3>(), alA = RAt * a.jdot_qdot.tail<3>();
    const Vec3 aB = R24 * b.jdot_qdot.head<3>(), alB = R24 * b.jdot_qdot.tail<3>();
    const Vec3 p_dot = vB - vA + p.cross(omega);
    Vec6 drift;
    drift << aB - omega.cross(vB) - aA + omega.cross(vA), alB - omega.cross(wB) - alA;
    if (relative) drift.head<3>() += p_dot.cross(omega) + p.cross(alA);

    MatX A_T = MatX::Zero(n, n);
    A_T.topLeftCorner(nA_, nA_) = a.A;
    A_T.bottomRightCorner(nB_, nB_) = b.A;
    const MatX A_inv = A_T.llt().solve(MatX::Identity(n, n));
    const Mat6 Lambda = (J * A_inv * J.transpose()).inverse();
    const VecX velocity = J * dq;

    // Hybrid law (hybrid_controller.hpp): PD on the pose, PI + damping on the wrench.
    Vec6 e;
    e << p - ext(in.target.position), rotation_vector_error(relative_rotation(a, b), ext(in.target.rotation));
    const Vec6 f_P = ext(in.target.acceleration) - ext(model_.kv_matrix()) * (velocity - ext(in.target.velocity)) -
                     ext(model_.kp_matrix()) * e;
    const Vec6 force_error = f_R - ext(in.target.wrench);
    const Mat6 T = ext(model_.task_rotation6());
    const Vec6 error_task = T * force_error;
    Vec6 integral_term = Vec6::Zero();
    for (int i = 0; i < 6; ++i) {
      const Real ki = c_.ki_force(i);
      if (ki <= 0.0) {
        integral_(i) = 0.0;
        continue;
      }
      if (!saturated_) integral_(i) += error_task(i) / c_.rate_hz;
      const Real bound = c_.integral_limit(i) / ki;
      integral_(i) = std::clamp(integral_(i), -bound, bound);
      integral_term(i) = ki * integral_(i);
    }
    const Vec6 force_part = ext(in.target.wrench) - ext(model_.kp_force_matrix()) * force_error - T.transpose() * integral_term;
    const Vec6 damping = ext(model_.kd_force_matrix()) * velocity;
    const Mat6 Om = ext(model_.selection()), Om_bar = Mat6::Identity() - Om;
    Vec6 F;
    switch (c_.force_law) {
      case ForceLaw::paper: F = Lambda * (Om * f_P + Om_bar * (force_part - damping) - drift); break;
      case ForceLaw::unified: F = Lambda * (Om * f_P - Om_bar * damping - drift) + Om_bar * force_part; break;
      case ForceLaw::unified_projected:
        F = Om * Lambda * (Om * f_P - drift) + Om_bar * (force_part - Lambda * Om_bar * damping);
        break;
    }

    // Null space: posture PD weighted by A_i, the absolute task of arm A, through Nᵀ.
    VecX tau0 = A_T * (ext(c_.posture_kp).cwiseProduct(ext(posture_) - q) - ext(c_.posture_kd).cwiseProduct(dq));
    if (c_.absolute_task) {
      Vec6 e_A;
      e_A << ext(in.absolute.pose.position) - a.p, -rotation_vector_error(a.R, ext(in.absolute.pose.rotation));
      tau0.head(nA_) += a.J.transpose() * (ext(c_.absolute_kp).cwiseProduct(e_A) +
                                          ext(c_.absolute_kd).cwiseProduct(ext(in.absolute.velocity) - twist_A));
    }
    const MatX N_t = MatX::Identity(n, n) - J.transpose() * Lambda * J * A_inv;
    VecX h(n), g(n);
    h << a.h, b.h;
    g << a.g, b.g;
    VecX tau = J.transpose() * F + N_t * tau0 + g;
    if (c_.coriolis) tau += h;
    if (c_.joint_viscous.size() == n) tau += ext(c_.joint_viscous).cwiseProduct(dq);
    if (c_.joint_coulomb.size() == n) {
      for (int i = 0; i < n; ++i) tau(i) += c_.joint_coulomb(i) * std::tanh(dq(i) / 0.02L);
    }
    const VecX limit = ext(c_.torque_limit);
    requested_ = tau.cast<double>();
    saturated_ = (tau.cwiseAbs().array() > limit.array()).any();
    tau = tau.cwiseMax(-limit).cwiseMin(limit);
    if (!c_.send_gravity) tau -= g;
    return tau;
  }

  DualArm dual_;
  HybridControllerModel model_;
  HybridControllerConfig c_;
  int nA_, nB_;
  VectorX posture_, requested_;
  Vec6 integral_ = Vec6::Zero();
  bool saturated_ = false;
  Vec6 bias_, filtered_;
  bool bias_taken_ = false, filter_started_ = false;
};

// The configurations compared: the bench's, and variants that exercise every branch of the law.
struct Variant {
  const char* name;
  void (*apply)(const DualArmSetup&, HybridControllerConfig&);
};

VectorX both(const VectorX& a, const VectorX& b) {
  VectorX v(a.size() + b.size());
  v << a, b;
  return v;
}

const Variant kVariants[] = {
    {"bench", [](const DualArmSetup&, HybridControllerConfig&) {}},
    {"drive_model", [](const DualArmSetup& s, HybridControllerConfig& c) {
       c.joint_armature = both(s.arm_A.drive.apparent_armature(), s.arm_B.drive.apparent_armature());
       c.joint_viscous = both(s.arm_A.drive.viscous, s.arm_B.drive.viscous);
       c.joint_coulomb = both(s.arm_A.drive.coulomb, s.arm_B.drive.coulomb);
       c.send_gravity = false;
     }},
    {"payload_and_ft_processing", [](const DualArmSetup&, HybridControllerConfig& c) {
       c.payload_A.mass = 0.3;
       c.payload_A.com = Vector3(0.01, -0.02, 0.28);
       c.payload_A.inertia = Vector3(0.00625, 0.00625, 4.5e-5).asDiagonal();
       c.sensor_in_tool.rotation = Eigen::AngleAxisd(0.4, Vector3(0.2, 1.0, -0.3).normalized()).toRotationMatrix();
       c.sensor_in_tool.position = Vector3(0.01, 0.0, -0.07);
       c.tool_mass = 0.18;
       c.tool_com = Vector3(0.0, 0.01, 0.035);
       c.ft_bias = true;
       c.ft_lowpass_hz = 80.0;
     }},
    {"paper_law_identity_wrench", [](const DualArmSetup&, HybridControllerConfig& c) {
       c.force_law = ForceLaw::paper;
       c.op.jacobian = RelativeJacobian::identity_wrench;
     }},
    {"projected_law_rotated_task_no_coriolis", [](const DualArmSetup&, HybridControllerConfig& c) {
       c.force_law = ForceLaw::unified_projected;
       c.task_rotation = Eigen::AngleAxisd(0.7, Vector3(1.0, -0.5, 0.2).normalized()).toRotationMatrix();
       c.orientation_axes = Vector3(1.0, 0.0, 1.0);
       c.coriolis = false;
     }},
    {"saturating", [](const DualArmSetup&, HybridControllerConfig& c) { c.torque_limit *= 0.05; }},
};

class CycleAgainstReference : public ::testing::TestWithParam<Variant> {
 protected:
  CycleAgainstReference() : setup_(load_dual_arm_setup(reference_setup())) {}
  DualArmSetup setup_;
};

// Three passes over the bench states, the controllers' state (force integral, saturation,
// F/T bias and filter) carried along. Both the requested torques and the applied ones, the
// latter against the size of the former: the clamp to the limits is exact and shrinks ‖τ‖, not
// the rounding of the law before it (with 5 % limits, 20 times less torque carries the same
// error; in the bench's states the worst case then sat at 1e-12 before and after the same change).
TEST_P(CycleAgainstReference, TorquesAgreeTo1e12) {
  DualArm arms = make_dual_arm(setup_, ArmBackend::fast);
  const std::vector<bench::CycleInput> inputs = bench::bench_inputs(arms, 64);
  HybridControllerConfig config = bench::bench_controller_config(arms);
  GetParam().apply(setup_, config);
  HybridController controller(make_dual_arm(setup_, ArmBackend::fast), config);
  ReferenceController reference(setup_, config);
  controller.reset(inputs.front().q);
  reference.reset(inputs.front().q);
  double worst = 0.0;
  int saturated = 0;
  for (int i = 0; i < 3 * static_cast<int>(inputs.size()); ++i) {
    const bench::CycleInput& in = inputs[static_cast<std::size_t>(i) % inputs.size()];
    const VectorX expected = reference.step(in);
    const VectorX& tau = controller.step(in.q, in.dq, in.ft, in.target, &in.absolute);
    const VectorX& requested = reference.requested();
    const double error = std::max(relative_error(controller.data().tau_requested, requested),
                                  (tau - expected).norm() / std::max(requested.norm(), expected.norm()));
    ASSERT_LT(error, kTolerance) << "state " << i << "\n tau " << tau.transpose() << "\n ref " << expected.transpose()
                                 << "\n requested " << controller.data().tau_requested.transpose()
                                 << "\n ref       " << requested.transpose();
    worst = std::max(worst, error);
    saturated += controller.data().saturated;
  }
  if (std::string(GetParam().name) == "saturating") {
    EXPECT_GT(saturated, 0);
  }
  std::cout << GetParam().name << ": max relative deviation from the reference " << worst << "\n";
  RecordProperty("max_relative_deviation", std::to_string(worst));
}

INSTANTIATE_TEST_SUITE_P(Variants, CycleAgainstReference, ::testing::ValuesIn(kVariants),
                         [](const auto& test) { return std::string(test.param.name); });

// The same cycle on KDL's arm terms: equal to the precision of KDL's own rounding, amplified by
// the condition of Λ_R.
TEST(CycleAcrossBackends, KdlBackedCycleAgreesWithFast) {
  const DualArmSetup setup = load_dual_arm_setup(reference_setup());
  DualArm arms = make_dual_arm(setup, ArmBackend::fast);
  const std::vector<bench::CycleInput> inputs = bench::bench_inputs(arms, 64);
  const HybridControllerConfig config = bench::bench_controller_config(arms);
  HybridController fast(make_dual_arm(setup, ArmBackend::fast), config);
  HybridController kdl(make_dual_arm(setup, ArmBackend::kdl), config);
  fast.reset(inputs.front().q);
  kdl.reset(inputs.front().q);
  double worst = 0.0;
  for (const bench::CycleInput& in : inputs) {
    const VectorX tau_fast = fast.step(in.q, in.dq, in.ft, in.target, &in.absolute);
    const VectorX& tau_kdl = kdl.step(in.q, in.dq, in.ft, in.target, &in.absolute);
    worst = std::max(worst, relative_error(tau_fast, tau_kdl));
  }
  EXPECT_LT(worst, 1e-9);
  std::cout << "fast vs KDL-backed cycle: max relative deviation " << worst << "\n";
}

}  // namespace
}  // namespace reldyn::testing
