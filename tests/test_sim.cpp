// The MuJoCo plant and the scenario runner: one source of truth for the arms, sensor sign,
// strict scenario files, and a short closed-loop run (a few simulated seconds).
#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "reldyn/experiment/scenario.hpp"

#include "reldyn/backends/arm_backend.hpp"
#include "reldyn/core/error.hpp"
#include "reldyn/sim/runner.hpp"
#include "reldyn/plant/plant.hpp"
#include "reldyn/experiment/run_log.hpp"
#include "test_support.hpp"

namespace reldyn {
namespace {

using testing::random_configuration;
using testing::reference_setup;
using testing::source_path;

TEST(Plant, PerArmInertiaAndGravityEqualTheControllersModels) {
  const DualArmSetup setup = load_dual_arm_setup(reference_setup());
  sim::Plant plant(setup, experiment::PlantOptions{});  // no task objects: no mismatch
  DualArm arm = make_dual_arm(setup);
  std::mt19937 rng(3);
  for (int k = 0; k < 5; ++k) {
    VectorX q(14);
    q << random_configuration(arm.arm_A(), rng), random_configuration(arm.arm_B(), rng);
    const VectorX dq = VectorX::Zero(14);
    plant.set_state(q, dq);
    ArmTerms A(7), B(7);
    arm.arm_A().compute(q.head(7), dq.head(7), A);
    arm.arm_B().compute(q.tail(7), dq.tail(7), B);
    const MatrixX M = plant.joint_inertia();
    EXPECT_LT(testing::relative_error(M.topLeftCorner(7, 7), A.inertia), 1e-8);
    EXPECT_LT(testing::relative_error(M.bottomRightCorner(7, 7), B.inertia), 1e-8);
    EXPECT_LT(M.topRightCorner(7, 7).norm(), 1e-12);  // the arms are not coupled
    const VectorX bias = plant.bias_forces();
    EXPECT_LT((bias.head(7) - A.gravity).norm(), 1e-3);
    EXPECT_LT((bias.tail(7) - B.gravity).norm(), 1e-3);
    // Tip frames agree with the models and the mounting.
    const Pose tcp = plant.tool_pose();
    const Pose& base = setup.arm_B.base_in_world;
    // mj_saveLastXML rounds the mount quaternion (~1e-7 m at the tip).
    EXPECT_LT((tcp.position - (base.position + base.rotation * B.tip.position)).norm(), 2e-6);
  }
}

TEST(Plant, SensorReadsTheToolWeightAtRest) {
  const DualArmSetup setup = load_dual_arm_setup(reference_setup());
  sim::Plant plant(setup, experiment::PlantOptions{});
  VectorX q(14);
  q << 0.3, 0.5, 0.1, -1.2, 0.2, 0.7, 0.1, -0.3, 0.6, -0.1, -1.0, 0.1, 0.5, 0.2;
  plant.set_state(q, VectorX::Zero(14));
  plant.hold_still();  // q̈ = 0
  Vector3 f, t;
  plant.ft_reading(f, t);
  const Pose s = plant.sensor_pose();
  const Vector3 weight = s.rotation.transpose() * (0.18 * setup.gravity_world);  // the sponge link
  EXPECT_LT((f - weight).norm(), 1e-6);
}

TEST(Scenario, UnknownKeysAreErrors) {
  const std::string good = source_path("scenarios/chain_cleaning.yaml");
  EXPECT_NO_THROW(experiment::load_scenario(good));
  std::ifstream in(good);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find("settle_s:"), 9, "settle_x:");
  const std::string bad = ::testing::TempDir() + "bad_scenario.yaml";
  std::ofstream(bad) << text;
  // The copy's relative setup path does not resolve from TempDir, but the key error comes first.
  try {
    experiment::load_scenario(bad);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("settle_x"), std::string::npos) << e.what();
  }
}

TEST(Runner, ShortChainCleaningRunHoldsTheForce) {
  experiment::Scenario s = experiment::load_scenario(source_path("scenarios/chain_cleaning.yaml"));
  s.duration_s = 3.0;
  s.settle_s = 1.5;
  experiment::RunSpec run = s.runs.front();  // default, 125 Hz, no disturbance
  ASSERT_EQ(run.rate_hz, 125.0);
  sim::RunOptions o;
  o.snapshots = 0;
  const experiment::RunResult r = sim::run_scenario_run(s, run, o);
  EXPECT_FALSE(r.diverged) << r.failure;
  EXPECT_NEAR(r.force_mean, 10.0, 0.5);
  EXPECT_GT(r.contact_fraction, 0.99);
  EXPECT_LT(r.position_rms_error, 0.01);
  EXPECT_LE(r.max_torque_ratio, 1.0);
}

TEST(Runner, ShortCabinetDoorsRunStaysInContact) {  // Experiment 2 smoke test (~0.1 s of CPU)
  experiment::Scenario s = experiment::load_scenario(source_path("scenarios/cabinet_doors.yaml"));
  s.duration_s = 2.0;
  s.settle_s = 1.2;
  experiment::RunSpec run = s.runs.front();  // default, J_R, 125 Hz
  ASSERT_EQ(run.rate_hz, 125.0);
  sim::RunOptions o;
  o.snapshots = 0;
  const experiment::RunResult r = sim::run_scenario_run(s, run, o);
  EXPECT_FALSE(r.diverged) << r.failure;
  EXPECT_GT(r.contact_fraction, 0.98);
  EXPECT_LT(r.force_mean, -10.0);  // pressing on door B (tool on door: −y of {2})
  EXPECT_LE(r.max_torque_ratio, 1.0);
}

}  // namespace
}  // namespace reldyn

namespace reldyn {
namespace {

// Any pair of arms: the plant is sized from the setup (LWR 4+ 7 joints + UR5 6 joints), takes the
// joint names and limits from the arm descriptions, and its per-arm dynamics are the models'.
TEST(Plant, SizedFromTheSetupForDifferentArms) {
  const DualArmSetup setup = load_dual_arm_setup(testing::source_path("models/lwr4_ur5_sponge.yaml"));
  sim::Plant plant(setup, experiment::PlantOptions{});
  DualArm arm = make_dual_arm(setup);
  ASSERT_EQ(plant.dof(), 13);
  ASSERT_EQ(plant.dof_A(), 7);
  EXPECT_EQ(plant.joint_names().front(), "A.lwr_joint_1");
  EXPECT_EQ(plant.joint_names().back(), "B.ur5_joint_6");
  std::mt19937 rng(5);
  VectorX q(13);
  q << testing::random_configuration(arm.arm_A(), rng), testing::random_configuration(arm.arm_B(), rng);
  plant.set_state(q, VectorX::Zero(13));
  ArmTerms B(6);
  arm.arm_B().compute(q.tail(6), VectorX::Zero(6), B);
  // The UR5's link inertias are not diagonal in the link frames: MuJoCo diagonalises them and
  // mj_saveLastXML rounds the principal axes (≈1e-7).
  EXPECT_LT(testing::relative_error(plant.joint_inertia().bottomRightCorner(6, 6), B.inertia), 1e-6);
  const Pose& base = setup.arm_B.base_in_world;
  EXPECT_LT((plant.tool_pose().position - (base.position + base.rotation * B.tip.position)).norm(), 2e-6);
  EXPECT_THROW(plant.set_state(VectorX::Zero(14), VectorX::Zero(14)), Error);
}

// Experiment 1 with the UR5 wiping (scenarios/chain_cleaning_lwr4_ur5.yaml), 1 kHz: the task's
// targets after a short run (the full runs are in make run).
TEST(Runner, ChainCleaningWithAUr5HoldsTheForce) {
  experiment::Scenario s = experiment::load_scenario(testing::source_path("scenarios/chain_cleaning_lwr4_ur5.yaml"));
  experiment::set_duration(s, 2.5);
  s.settle_s = 1.5;
  sim::RunOptions o;
  o.snapshots = 0;
  const experiment::RunResult r = sim::run_scenario_run(s, experiment::find_run(s, "default_1khz_1000hz_none"), o);
  EXPECT_FALSE(r.diverged) << r.failure;
  EXPECT_NEAR(r.force_mean, 10.0, 0.5);
  EXPECT_LT(r.force_rms_error, 1.0);
  EXPECT_GE(r.contact_fraction, 0.99);
  EXPECT_LT(r.position_rms_error, 0.005);
}

}  // namespace
}  // namespace reldyn
