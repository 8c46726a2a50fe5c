// Plant::set_torque(Arm, tau): each arm's KRC applies its own commands, on its own cycle, through
// its own latency FIFO; the other arm's command stays.
#include <gtest/gtest.h>

#include "reldyn/core/error.hpp"
#include "reldyn/plant/plant.hpp"
#include "test_support.hpp"

namespace reldyn::testing {
namespace {

using sim::Arm;

experiment::PlantOptions drive_options(int latency_cycles) {
  experiment::PlantOptions o;
  o.timestep = 0.0005;  // the drives' torque loops run at 2 kHz
  o.drive = true;
  o.robot_controller.latency_cycles = latency_cycles;
  return o;
}

// Joint 1's velocity of each arm after `steps` plant steps.
std::pair<double, double> after(sim::Plant& plant, int steps) {
  for (int i = 0; i < steps; ++i) plant.step();
  VectorX q(plant.dof()), dq(plant.dof());
  plant.joint_state(q, dq);
  return {dq(0), dq(plant.dof_A())};
}

VectorX joint1(double torque) {
  VectorX tau = VectorX::Zero(7);
  tau(0) = torque;
  return tau;
}

class PlantArmCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    q0_ = VectorX::Zero(14);
    q0_(1) = q0_(8) = 0.3;
  }
  VectorX q0_;
};

TEST_F(PlantArmCommand, EachArmKeepsItsOwnCommand) {
  sim::Plant plant(load_dual_arm_setup(reference_setup()), drive_options(0));
  plant.set_state(q0_, VectorX::Zero(14));
  plant.hold_still();
  plant.set_torque(Arm::A, joint1(3.0));
  const auto [a1, b1] = after(plant, 40);
  EXPECT_GT(a1, 0.01);
  EXPECT_LT(std::abs(b1), 1e-3);  // B's added torque is still zero: the KRC holds its gravity only
  plant.set_torque(Arm::B, joint1(-3.0));
  const auto [a2, b2] = after(plant, 40);
  EXPECT_GT(a2, a1);   // A's command was not replaced by B's
  EXPECT_LT(b2, -0.01);
}

TEST_F(PlantArmCommand, EachArmHasItsOwnLatency) {
  sim::Plant plant(load_dual_arm_setup(reference_setup()), drive_options(1));
  plant.set_state(q0_, VectorX::Zero(14));
  plant.hold_still();
  plant.set_torque(Arm::A, joint1(3.0));  // acts from A's next command on
  plant.set_torque(Arm::B, joint1(-3.0));
  const auto [a1, b1] = after(plant, 40);
  EXPECT_LT(std::abs(a1), 1e-3);
  EXPECT_LT(std::abs(b1), 1e-3);
  plant.set_torque(Arm::A, joint1(3.0));  // A's second cycle: its first command acts now, B's still waits
  const auto [a2, b2] = after(plant, 40);
  EXPECT_GT(a2, 0.01);
  EXPECT_LT(std::abs(b2), 1e-3);
}

TEST_F(PlantArmCommand, SizesAreChecked) {
  sim::Plant plant(load_dual_arm_setup(reference_setup()), drive_options(0));
  try {
    plant.set_torque(Arm::B, VectorX::Zero(14));
    ADD_FAILURE() << "accepted 14 torques for one arm";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "plant: tau has 14 entries, expected 7");
  }
}

}  // namespace
}  // namespace reldyn::testing
