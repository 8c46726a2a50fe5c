// The simulator's ExternalForceEstimate and the robot loop's CollisionMonitor take the measured
// tool contact out of the observers' residuals with one function (explain_residual): given the
// same controller, joint velocities and torque readings, both must report the same torques, for
// the detector (lagged contact, A's tip fit) and for the law (the contact as it is now).
#include <gtest/gtest.h>

#include <cmath>

#include "collision_monitor.hpp"
#include "reldyn/backends/arm_backend.hpp"
#include "reldyn/experiment/external_force_estimate.hpp"
#include "test_support.hpp"

namespace reldyn::testing {
namespace {

void expect_same_torques(bool contact_on_A) {
  const DualArmSetup setup = load_dual_arm_setup(reference_setup());
  HybridControllerConfig config;
  config.rate_hz = 1000.0;
  HybridController controller(make_dual_arm(setup, ArmBackend::fast), config);
  const int n = controller.dof();
  experiment::ExternalForceEstimate simulator(setup, config, experiment::TorqueSignal::joint_sensor, "", contact_on_A);
  robot::CollisionMonitor robot(setup, config, 1.0 / config.rate_hz, robot::CollisionConfig{}, contact_on_A);
  VectorX q(n), dq(n), tau(n);
  controller.reset(VectorX::Constant(n, 0.4));
  double largest_contact = 0.0, largest_unexplained = 0.0, largest_hand = 0.0;
  for (int k = 0; k < 200; ++k) {
    const double t = 1e-3 * k;
    for (int i = 0; i < n; ++i) {
      q(i) = 0.4 + 0.1 * std::sin(1.3 * t + i);
      dq(i) = 0.13 * std::cos(1.3 * t + i);
      tau(i) = 5.0 * std::sin(0.7 * i + 3.0 * t);
    }
    // A contact that steps on at 50 ms: the lagged and the present contact differ.
    FtReading ft;
    if (k >= 50) ft.force = Vector3(2.0, 12.0 + std::sin(20.0 * t), -3.0), ft.torque = Vector3(0.3, -0.2, 0.1);
    controller.step(q, dq, ft, RelativeTarget{});
    simulator.update(controller, q, dq, tau);
    for (int arm = 0; arm < 2; ++arm) {
      robot::Joint7 p = q.segment<7>(7 * arm), v = dq.segment<7>(7 * arm), torque = tau.segment<7>(7 * arm);
      robot.update(arm, controller, p, v, torque, static_cast<std::uint16_t>(k), t, robot::Joint7::Zero());
    }
    ASSERT_LT((robot.unexplained() - simulator.unexplained_torques()).cwiseAbs().maxCoeff(), 1e-9) << k;
    ASSERT_LT((robot.beyond_contact() - simulator.torques_beyond_contact()).cwiseAbs().maxCoeff(), 1e-9) << k;
    ASSERT_LT((robot.hand().gripper_force() - simulator.gripper_force()).cwiseAbs().maxCoeff(), 1e-9) << k;
    ASSERT_LT((robot.hand().relative_disturbance() - simulator.relative_disturbance()).cwiseAbs().maxCoeff(), 1e-9) << k;
    largest_hand = std::max(largest_hand, simulator.gripper_force().norm());
    largest_contact = std::max(largest_contact, (simulator.torques_beyond_contact() - simulator.external_torques()).norm());
    largest_unexplained = std::max(largest_unexplained, simulator.unexplained_torques().norm());
  }
  // Not a vacuous match: the contact's share and the unexplained torques were large.
  EXPECT_GT(largest_contact, 1.0);
  EXPECT_GT(largest_unexplained, 1.0);
  EXPECT_GT(largest_hand, 1.0);
}

TEST(ContactResidual, SimulatorAndRobotAgreeWithTheContactOnA) { expect_same_torques(true); }
TEST(ContactResidual, SimulatorAndRobotAgreeWithAsTipTied) { expect_same_torques(false); }

}  // namespace
}  // namespace reldyn::testing
