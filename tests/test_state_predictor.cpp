// The delay compensation's state predictor (reldyn/control/state_predictor.hpp) inside the
// controller: on an exactly modelled free dual arm, fed its own state d cycles late and answering
// its commands L cycles late, the state the law runs on is the true present state.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <iostream>
#include <vector>

#include "reldyn/backends/arm_backend.hpp"
#include "reldyn/control/controller_settings.hpp"
#include "reldyn/control/hybrid_controller.hpp"
#include "reldyn/core/error.hpp"
#include "test_support.hpp"

namespace reldyn {
namespace {

using testing::reference_setup;

// The true arm: the controller's own model, integrated finely (RK4 at 1/40 of a cycle).
struct TrueArm {
  DualArm arm = make_dual_arm(load_dual_arm_setup(reference_setup()), ArmBackend::fast);
  ArmTerms A{7}, B{7};
  VectorX armature;
  VectorX ddq(const VectorX& q, const VectorX& dq, const VectorX& tau) {
    arm.compute_arm_terms(q, dq, A, B);
    A.inertia.diagonal() += armature.head(7);
    B.inertia.diagonal() += armature.tail(7);
    VectorX a(14);
    a.head(7) = A.inertia.llt().solve(tau.head(7) - A.coriolis - A.gravity);
    a.tail(7) = B.inertia.llt().solve(tau.tail(7) - B.coriolis - B.gravity);
    return a;
  }
  void advance(VectorX& q, VectorX& dq, const VectorX& tau, double period) {
    constexpr int kSteps = 40;
    const double h = period / kSteps;
    for (int s = 0; s < kSteps; ++s) {
      const VectorX a1 = ddq(q, dq, tau);
      const VectorX v2 = dq + 0.5 * h * a1, a2 = ddq(q + 0.5 * h * dq, v2, tau);
      const VectorX v3 = dq + 0.5 * h * a2, a3 = ddq(q + 0.5 * h * v2, v3, tau);
      const VectorX v4 = dq + h * a3, a4 = ddq(q + h * v3, v4, tau);
      q += h / 6.0 * (dq + 2 * v2 + 2 * v3 + v4);
      dq += h / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4);
    }
  }
};

struct Errors {
  double q = 0.0, dq = 0.0;       // largest |law's state − true state| over the run
  double delay_q = 0.0;           // largest |measured − true| (what the law would use without it)
};

// 1.5 s at 125 Hz of a position law tracking a moving relative target: the controller is given
// the state of `delay` cycles ago, and the torque it sends at cycle j acts during cycle
// j + `latency`; it compensates `compensate` cycles and is told `told_latency`.
// robot_inertia > 0: each step first gives the controller the robot's terms (set_robot_terms) at
// the measured state, the link inertia × robot_inertia and the true gravity.
Errors run(int compensate, int told_latency, int delay, int latency, bool second_order = false, double robot_inertia = 0.0) {
  TrueArm truth;
  truth.armature = VectorX::LinSpaced(14, 0.2, 0.05);
  HybridControllerConfig c;
  c.rate_hz = 125.0;
  c.kp = Vector6::Constant(400.0);
  c.kv = Vector6::Constant(30.0);
  c.posture_kp = VectorX::Constant(14, 25.0);
  c.posture_kd = VectorX::Constant(14, 10.0);
  c.joint_armature = truth.armature;
  c.delay_compensation_cycles = compensate;
  c.delay_compensation_latency_cycles = told_latency;
  if (second_order) c.velocity_estimate = VelocityEstimate::second_order;
  HybridController controller(make_dual_arm(load_dual_arm_setup(reference_setup()), ArmBackend::fast), c);

  VectorX q(14), dq = VectorX::Zero(14);
  q << 0.1, 0.5, -0.1, -1.2, 0.2, 0.6, 0.0, -0.1, 0.5, 0.1, -1.2, -0.2, 0.6, 0.0;
  controller.reset(q);
  ArmTerms A(7), B(7);
  truth.arm.compute_arm_terms(q, dq, A, B);
  RelativeData rel(truth.arm.model());
  compute_relative_kinematics(truth.arm.model(), A, B, dq, rel);
  const Vector3 start = rel.position;
  const Matrix3 rotation = rel.rotation;
  VectorX hold(14);
  hold << A.gravity, B.gravity;  // what holds the arms before the first command acts

  std::vector<VectorX> q_past, dq_past, sent;  // per cycle: the true state, the sent torque
  Errors e;
  const double T = 1.0 / c.rate_hz;
  for (int k = 0; k < 190; ++k) {
    q_past.push_back(q);
    dq_past.push_back(dq);
    const int measured = std::max(0, k - delay);
    RelativeTarget target;
    const double t = k * T;
    target.position = start + Vector3(0.05 * std::sin(3.0 * t), 0.03 * (1 - std::cos(4.0 * t)), 0.0);
    target.velocity.head<3>() = Vector3(0.15 * std::cos(3.0 * t), 0.12 * std::sin(4.0 * t), 0.0);
    target.rotation = rotation;
    if (robot_inertia > 0.0) {
      ArmTerms RA(7), RB(7);
      truth.arm.compute_arm_terms(q_past[measured], dq_past[measured], RA, RB);
      controller.set_robot_terms(0, robot_inertia * RA.inertia, RA.gravity);
      controller.set_robot_terms(1, robot_inertia * RB.inertia, RB.gravity);
    }
    sent.push_back(controller.step(q_past[measured], dq_past[measured], FtReading{}, target));
    EXPECT_EQ(controller.predicted(), compensate > 0 && k >= compensate + told_latency) << k;
    if (k > 10) {  // every history full (d + L commands, two positions for the second-order difference)
      const VectorX& used = compensate > 0 ? controller.predicted_position() : q_past[measured];
      e.q = std::max(e.q, (used - q).cwiseAbs().maxCoeff());
      e.dq = std::max(e.dq, (controller.velocity() - dq).cwiseAbs().maxCoeff());
      e.delay_q = std::max(e.delay_q, (q_past[measured] - q).cwiseAbs().maxCoeff());
    }
    truth.advance(q, dq, k >= latency ? sent[k - latency] : hold, T);
  }
  return e;
}

TEST(StatePredictor, PredictsTheTrueStateOfAnExactlyModelledArm) {
  for (int latency : {0, 1}) {
    for (int delay : {1, 2, 3}) {
      const Errors e = run(delay, latency, delay, latency);
      EXPECT_GT(e.delay_q, 1e-3) << "the delay must matter: delay " << delay;
      EXPECT_LT(e.q, 1e-7) << "delay " << delay << ", latency " << latency;
      EXPECT_LT(e.dq, 1e-5) << "delay " << delay << ", latency " << latency;
    }
  }
}

// The robot's own inertia (FRI's mass matrix) is the model the prediction integrates, as the law's:
// the true one (held over the delay) predicts nearly as well as the model, one 1.3 × too heavy does not.
TEST(StatePredictor, IntegratesTheRobotsTermsWhereTheRobotGivesThem) {
  const Errors model = run(2, 1, 2, 1);
  const Errors robot = run(2, 1, 2, 1, false, 1.0);
  const Errors heavy = run(2, 1, 2, 1, false, 1.3);
  std::cout << "prediction error: model " << model.q << ", robot's inertia " << robot.q << ", 1.3 x heavier " << heavy.q << " rad\n";
  EXPECT_LT(robot.q, 1e-5);
  EXPECT_GT(heavy.q, 5.0 * robot.q);  // 16 x here; without the robot's terms in the prediction, both ~1e-11
}

TEST(StatePredictor, OffTheLawRunsOnTheMeasuredState) {
  const Errors e = run(0, 1, 2, 1);
  EXPECT_NEAR(e.q, e.delay_q, 1e-12);
}

// Told the wrong command latency, the predictor integrates the wrong torques.
TEST(StatePredictor, TheCommandLatencyMatters) {
  const Errors right = run(2, 1, 2, 1), wrong = run(2, 0, 2, 1);
  EXPECT_GT(wrong.q, 1000 * right.q);
}

// With q̇ from the delayed positions (the 125 Hz defaults' second-order difference), the
// prediction starts from an estimate exact only for a constant acceleration: close, not exact.
TEST(StatePredictor, SecondOrderVelocityStartsItCloseToTheTruth) {
  const Errors e = run(2, 1, 2, 1, true);
  EXPECT_LT(e.q, 0.05 * e.delay_q);
}

TEST(StatePredictor, SettingsAreWholeCycles) {
  HybridControllerConfig c;
  const ControllerSetting& s = *find_controller_setting("delay_compensation_cycles");
  set_controller_setting(c, s, 2.0, 14);
  EXPECT_EQ(c.delay_compensation_cycles, 2);
  EXPECT_THROW(set_controller_setting(c, s, 1.5, 14), Error);
  EXPECT_THROW(set_controller_setting(c, s, -1.0, 14), Error);
  EXPECT_THROW(set_controller_setting(c, *find_controller_setting("delay_compensation_latency_cycles"), 0.5, 14), Error);
}

}  // namespace
}  // namespace reldyn
