// The fast arm backend against KDL on the same URDF: every term of ArmTerms to 1e-10 over
// random states, on the project's models and on test arms that exercise what the LWR does not
// (tilted axes, rotated origins, prismatic joints, massive fixed links before the first joint
// and after the last, a side branch, and more joints than the fixed-size storage holds).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>

#include "reldyn/core/dual_arm.hpp"
#include "reldyn/core/error.hpp"
#include "reldyn/fast/fast_arm.hpp"
#include "reldyn/kdl/kdl_arm.hpp"
#include "test_support.hpp"

namespace reldyn::testing {
namespace {

namespace fs = std::filesystem;

// A chain of `joints` joints cycling through revolute/continuous/prismatic with tilted axes
// and rotated origins; a massive fixed link before the first joint, a fixed tool and TCP at the
// end, and a massive side branch off link 1 that is not on the chain.
std::string test_arm_urdf(int joints) {
  std::ostringstream u;
  u << R"(<?xml version="1.0"?><robot name="test_arm">
  <link name="base"/>
  <joint name="mount" type="fixed"><parent link="base"/><child link="pedestal"/><origin xyz="0.1 0 0.3" rpy="0.1 0 0.2"/></joint>
  <link name="pedestal"><inertial><mass value="7"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
)";
  std::string parent = "pedestal";
  const char* axes[] = {"0 0 1", "0 0.6 0.8", "1 0 0", "1 1 0", "0 -1 0", "0.3 -0.4 0.5"};
  for (int i = 1; i <= joints; ++i) {
    const std::string link = "l" + std::to_string(i);
    const int kind = i % 3;  // 1: revolute, 2: continuous, 0: prismatic
    u << "<joint name=\"j" << i << "\" type=\"" << (kind == 1 ? "revolute" : kind == 2 ? "continuous" : "prismatic")
      << "\"><parent link=\"" << parent << "\"/><child link=\"" << link << "\"/>"
      << "<origin xyz=\"0.02 " << 0.01 * i << " 0.15\" rpy=\"" << 0.3 * std::sin(i) << " " << 0.2 * std::cos(i)
      << " " << 0.1 * i << "\"/><axis xyz=\"" << axes[i % 6] << "\"/>";
    if (kind == 1) u << "<limit lower=\"-2\" upper=\"2\" velocity=\"2\" effort=\"50\"/>";
    if (kind == 2) u << "<limit velocity=\"3\" effort=\"40\"/>";
    if (kind == 0) u << "<limit lower=\"-0.1\" upper=\"0.2\" velocity=\"0.5\" effort=\"100\"/>";
    u << "</joint>\n<link name=\"" << link << "\"><inertial><origin xyz=\"0.01 " << -0.02 * i << " 0.05\" rpy=\"0.2 "
      << -0.1 * i << " 0.4\"/><mass value=\"" << 1.0 + 0.3 * i << "\"/><inertia ixx=\"0.05\" iyy=\"0.04\" izz=\"0.02\" "
      << "ixy=\"0.002\" ixz=\"-0.001\" iyz=\"0.003\"/></inertial></link>\n";
    parent = link;
  }
  u << R"(<joint name="branch_joint" type="fixed"><parent link="l1"/><child link="branch"/><origin xyz="0 0.2 0"/></joint>
  <link name="branch"><inertial><mass value="5"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="tool_joint" type="fixed"><parent link=")" << parent << R"("/><child link="tool"/><origin xyz="0 0.03 0.05" rpy="0.3 0 -0.2"/></joint>
  <link name="tool"><inertial><origin xyz="0 0 0.03" rpy="0 0.5 0"/><mass value="0.6"/><inertia ixx="0.002" iyy="0.002" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="tcp_joint" type="fixed"><parent link="tool"/><child link="tcp"/><origin xyz="0 0 0.08" rpy="0 0 0.25"/></joint>
  <link name="tcp"/>
</robot>
)";
  return u.str();
}

std::string write_temp(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("reldyn_test_fast_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

struct ArmCase {
  const char* label;
  int test_arm_joints;  // 0: models/<file>
  const char* file;
  const char* base;
  const char* tip;
};

const ArmCase kCases[] = {
    {"lwr4", 0, "lwr4.urdf", "lwr_base", "lwr_flange"},
    {"lwr4_gripper", 0, "lwr4_gripper.urdf", "lwr_base", "gripper_tcp"},
    {"lwr4_sponge", 0, "lwr4_sponge.urdf", "lwr_base", "sponge_tcp"},
    {"lwr4_link_6", 0, "lwr4_sponge.urdf", "lwr_base", "lwr_link_6"},
    {"ur5", 0, "ur5.urdf", "ur5_base", "ur5_tool0"},  // joint origins turned by π/2: signed permutations
    {"test_arm_4", 4, nullptr, "base", "tcp"},
    {"test_arm_7", 7, nullptr, "base", "tcp"},
    {"test_arm_9_dynamic", 9, nullptr, "base", "tcp"},
};

const ArmCase& case_named(const std::string& label) {
  return *std::find_if(std::begin(kCases), std::end(kCases), [&](const ArmCase& c) { return label == c.label; });
}

std::string urdf_path(const ArmCase& arm) {
  if (arm.test_arm_joints == 0) return source_path(std::string("models/") + arm.file);
  return write_temp(std::string(arm.label) + ".urdf", test_arm_urdf(arm.test_arm_joints));
}

// max |a − b| / max(1, max |b|), per term.
double deviation(const MatrixX& a, const MatrixX& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

class FastArmAgainstKdl : public ::testing::TestWithParam<ArmCase> {};

TEST_P(FastArmAgainstKdl, EveryTermAgreesTo1e10) {
  const std::string path = urdf_path(GetParam());
  KdlArm kdl(path, GetParam().base, GetParam().tip);
  FastArm fast(path, GetParam().base, GetParam().tip);
  ASSERT_EQ(fast.dof(), kdl.dof());
  EXPECT_EQ(fast.info().joint_names, kdl.info().joint_names);
  const Vector3 gravity(1.7, -2.9, -9.2);
  kdl.set_gravity(gravity);
  fast.set_gravity(gravity);

  std::mt19937 rng(2024);
  const JointLimits& lim = kdl.info().limits;
  ArmTerms a(kdl.dof()), b(fast.dof());
  double worst = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    VectorX q(kdl.dof()), dq(kdl.dof());
    for (int i = 0; i < kdl.dof(); ++i) {
      const double lo = std::isfinite(lim.lower[i]) ? lim.lower[i] : -3.0;
      const double hi = std::isfinite(lim.upper[i]) ? lim.upper[i] : 3.0;
      q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
      dq[i] = std::uniform_real_distribution<double>(-1.0, 1.0)(rng) * std::max(lim.velocity[i], 1.0);
    }
    kdl.compute(q, dq, a);
    fast.compute(q, dq, b);
    const double terms[] = {deviation(b.tip.rotation, a.tip.rotation), deviation(b.tip.position, a.tip.position),
                            deviation(b.jacobian, a.jacobian),         deviation(b.jdot_qdot, a.jdot_qdot),
                            deviation(b.inertia, a.inertia),           deviation(b.coriolis, a.coriolis),
                            deviation(b.gravity, a.gravity)};
    const char* names[] = {"R", "p", "J", "Jdot_qdot", "A", "h", "g"};
    for (int t = 0; t < 7; ++t) {
      EXPECT_LT(terms[t], 1e-10) << names[t] << " trial " << trial;
      worst = std::max(worst, terms[t]);
    }
  }
  RecordProperty("max_deviation", std::to_string(worst));
  std::cout << GetParam().label << ": max deviation from KDL " << worst << "\n";
}

TEST_P(FastArmAgainstKdl, CloneIsIndependent) {
  const std::string path = urdf_path(GetParam());
  FastArm fast(path, GetParam().base, GetParam().tip);
  fast.set_gravity(Vector3(0, 0, -9.81));
  const std::unique_ptr<ArmModel> copy = fast.clone();
  const VectorX q = VectorX::Constant(fast.dof(), 0.1), dq = VectorX::Constant(fast.dof(), 0.2);
  ArmTerms a(fast.dof()), b(fast.dof());
  fast.compute(q, dq, a);
  fast.set_gravity(Vector3::Zero());
  fast.compute(VectorX::Zero(fast.dof()), dq, b);
  copy->compute(q, dq, b);
  EXPECT_EQ(b.gravity, a.gravity);
  EXPECT_EQ(b.inertia, a.inertia);
  EXPECT_EQ(b.jacobian, a.jacobian);
}

INSTANTIATE_TEST_SUITE_P(Models, FastArmAgainstKdl, ::testing::ValuesIn(kCases),
                         [](const auto& test) { return std::string(test.param.label); });

TEST(FastArm, ResizesOutputAndRejectsBadInput) {
  FastArm fast(source_path("models/lwr4.urdf"), "lwr_base", "lwr_flange");
  ArmTerms out;  // zero-sized: compute() sizes it
  fast.compute(VectorX::Zero(7), VectorX::Zero(7), out);
  EXPECT_EQ(out.dof(), 7);
  EXPECT_THROW(fast.compute(VectorX::Zero(6), VectorX::Zero(7), out), Error);
  VectorX q = VectorX::Zero(7);
  q[2] = std::nan("");
  EXPECT_THROW(fast.compute(q, VectorX::Zero(7), out), Error);
  EXPECT_THROW(FastArm(source_path("models/lwr4.urdf"), "lwr_base", "no_such_link"), Error);
  EXPECT_THROW(FastArm(source_path("models/missing.urdf"), "lwr_base", "lwr_flange"), Error);
  // A chain without a moving joint has nothing to compute.
  const std::string fixed_only = write_temp("fixed_only.urdf", R"(<?xml version="1.0"?><robot name="f">
    <link name="a"/><joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint><link name="b"/></robot>)");
  EXPECT_THROW(FastArm(fixed_only, "a", "b"), Error);
}

// Two arms through compute_with() against each arm's own compute(), on random states with a
// different gravity per arm: lockstep or not, the terms must be the same to rounding.
double paired_deviation(ArmModel& a, ArmModel& b, int trials) {
  a.set_gravity(Vector3(1.7, -2.9, -9.2));
  b.set_gravity(Vector3(-3.1, 0.4, -8.8));
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  ArmTerms paired_a(a.dof()), paired_b(b.dof()), alone_a(a.dof()), alone_b(b.dof());
  double worst = 0.0;
  for (int trial = 0; trial < trials; ++trial) {
    const VectorX qa = 1.5 * VectorX::NullaryExpr(a.dof(), [&] { return unit(rng); });
    const VectorX dqa = VectorX::NullaryExpr(a.dof(), [&] { return unit(rng); });
    const VectorX qb = 1.5 * VectorX::NullaryExpr(b.dof(), [&] { return unit(rng); });
    const VectorX dqb = VectorX::NullaryExpr(b.dof(), [&] { return unit(rng); });
    a.compute_with(b, qa, dqa, paired_a, qb, dqb, paired_b);
    a.compute(qa, dqa, alone_a);
    b.compute(qb, dqb, alone_b);
    for (const auto& [p, s] : {std::pair{&paired_a, &alone_a}, std::pair{&paired_b, &alone_b}}) {
      for (const double d : {deviation(p->tip.rotation, s->tip.rotation), deviation(p->tip.position, s->tip.position),
                             deviation(p->jacobian, s->jacobian), deviation(p->jdot_qdot, s->jdot_qdot),
                             deviation(p->inertia, s->inertia), deviation(p->coriolis, s->coriolis),
                             deviation(p->gravity, s->gravity)}) {
        worst = std::max(worst, d);
      }
    }
  }
  return worst;
}

TEST(PairedFastArms, SameStructurePairsAndMatchesSeparateComputes) {
  // Fixed-size storage (the dual LWR: different tools, same joints) and dynamic storage with
  // prismatic joints (a 9-joint test arm paired with a copy of itself).
  FastArm gripper(source_path("models/lwr4_gripper.urdf"), "lwr_base", "gripper_tcp");
  FastArm sponge(source_path("models/lwr4_sponge.urdf"), "lwr_base", "sponge_tcp");
  gripper.pair_with(sponge);
  ASSERT_TRUE(gripper.paired_with(sponge));
  EXPECT_LT(paired_deviation(gripper, sponge, 100), 1e-13);

  const std::string path = urdf_path(case_named("test_arm_9_dynamic"));
  FastArm long_a(path, "base", "tcp"), long_b(path, "base", "tcp");
  long_a.pair_with(long_b);
  ASSERT_TRUE(long_a.paired_with(long_b));
  EXPECT_LT(paired_deviation(long_a, long_b, 100), 1e-13);
}

TEST(PairedFastArms, OtherArmsAreComputedOneByOne) {
  FastArm lwr(source_path("models/lwr4.urdf"), "lwr_base", "lwr_flange");
  FastArm short_arm(urdf_path(case_named("test_arm_4")), "base", "tcp");  // 4 joints
  FastArm lwr_6(source_path("models/lwr4_sponge.urdf"), "lwr_base", "lwr_link_6");  // 6 joints
  KdlArm kdl(source_path("models/lwr4.urdf"), "lwr_base", "lwr_flange");
  for (ArmModel* other : std::initializer_list<ArmModel*>{&short_arm, &lwr_6, &kdl}) {
    lwr.pair_with(*other);
    EXPECT_FALSE(lwr.paired_with(*other));
    EXPECT_EQ(paired_deviation(lwr, *other, 5), 0.0);  // the same calls: bit for bit
  }
  // Not paired with this one: compute_with() does not run a stale pairing.
  FastArm sponge(source_path("models/lwr4_sponge.urdf"), "lwr_base", "sponge_tcp");
  FastArm sponge_too(source_path("models/lwr4_sponge.urdf"), "lwr_base", "sponge_tcp");
  lwr.pair_with(sponge);
  EXPECT_FALSE(lwr.paired_with(sponge_too));
  EXPECT_EQ(paired_deviation(lwr, sponge_too, 5), 0.0);
}

TEST(PairedFastArms, DualArmPairsItsArmsAndItsCopyPairsItsOwn) {
  Pose mounting;
  mounting.position = Vector3(0.0, -0.22, 0.0);
  DualArm dual(std::make_unique<FastArm>(source_path("models/lwr4_gripper.urdf"), "lwr_base", "gripper_tcp"),
               std::make_unique<FastArm>(source_path("models/lwr4_sponge.urdf"), "lwr_base", "sponge_tcp"), mounting);
  const DualArm copy(dual);
  const auto& fast_A = dynamic_cast<const FastArm&>(dual.arm_A());
  const auto& copy_A = dynamic_cast<const FastArm&>(copy.arm_A());
  EXPECT_TRUE(fast_A.paired_with(dual.arm_B()));
  EXPECT_TRUE(copy_A.paired_with(copy.arm_B()));
  EXPECT_FALSE(copy_A.paired_with(dual.arm_B()));
  const std::unique_ptr<ArmModel> clone = dual.arm_A().clone();
  EXPECT_FALSE(dynamic_cast<const FastArm&>(*clone).paired_with(dual.arm_B()));

  DualArm moved(std::move(dual));  // the arms themselves do not move: still paired
  EXPECT_TRUE(dynamic_cast<const FastArm&>(moved.arm_A()).paired_with(moved.arm_B()));
}

TEST(PairedFastArms, RejectsBadInputOfEitherArm) {
  FastArm gripper(source_path("models/lwr4_gripper.urdf"), "lwr_base", "gripper_tcp");
  FastArm sponge(source_path("models/lwr4_sponge.urdf"), "lwr_base", "sponge_tcp");
  gripper.pair_with(sponge);
  ArmTerms a, b;  // zero-sized: compute_with() sizes both
  const VectorX zero = VectorX::Zero(7);
  gripper.compute_with(sponge, zero, zero, a, zero, zero, b);
  EXPECT_EQ(a.dof(), 7);
  EXPECT_EQ(b.dof(), 7);
  VectorX bad = zero;
  bad[4] = std::nan("");
  EXPECT_THROW(gripper.compute_with(sponge, zero, zero, a, zero, bad, b), Error);
  EXPECT_THROW(gripper.compute_with(sponge, zero, zero, a, VectorX::Zero(6), zero, b), Error);
  EXPECT_THROW(gripper.compute_with(sponge, bad, zero, a, zero, zero, b), Error);
}

}  // namespace
}  // namespace reldyn::testing
