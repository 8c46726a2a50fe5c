// Arm models that are unusual or wrong (docs/reliability.md): zero-mass links, links with
// mass but no rotational inertia, prismatic joints, massless chain ends and unphysical
// inertias, through every backend (KDL, MuJoCo, fast). Each case either works and the three
// backends agree, or fails at construction with one reldyn::Error line that names the link or
// joint.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <random>
#include <sstream>
#include <string>

#include "reldyn/core/error.hpp"
#include "reldyn/fast/fast_arm.hpp"
#include "reldyn/kdl/kdl_arm.hpp"
#include "reldyn/mujoco/mujoco_arm.hpp"
#include "reldyn/backends/arm_backend.hpp"
#include "reldyn/urdf/arm_description.hpp"
#include "test_support.hpp"

namespace reldyn::testing {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir() {
  static const fs::path dir = fs::temp_directory_path() / ("reldyn_bad_models_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

std::string write_temp(const std::string& name, const std::string& text) {
  const fs::path path = temp_dir() / name;
  std::ofstream(path) << text;
  return path.string();
}

constexpr const char* kNormalInertia = R"(<inertia ixx="0.02" iyy="0.025" izz="0.015" ixy="0.001" ixz="0" iyz="0.002"/>)";
constexpr const char* kNoRotationalInertia = R"(<inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/>)";

// Link l<i> of the test arm: an <inertial> block (or none) and, optionally, collision geometry.
struct LinkSpec {
  std::string inertial;  // "" = no <inertial> element
  bool geometry = true;
};

std::string inertial(double mass, const char* inertia, const char* com = "0.01 0.02 0.1") {
  std::ostringstream s;
  s << "<inertial><origin xyz=\"" << com << "\" rpy=\"0.2 0 0.1\"/><mass value=\"" << mass << "\"/>" << inertia
    << "</inertial>";
  return s.str();
}

// base -j1 (revolute z)-> l1 -j2 (prismatic, tilted)-> l2 -j3 (revolute)-> l3 -fixed-> tool -fixed-> tcp
std::string arm_urdf(const LinkSpec& l1, const LinkSpec& l2, const LinkSpec& l3, const LinkSpec& tool) {
  std::ostringstream u;
  const auto link = [&](const char* name, const LinkSpec& spec) {
    u << "<link name=\"" << name << "\">" << spec.inertial;
    if (spec.geometry) u << R"(<collision><origin xyz="0 0 0.05"/><geometry><box size="0.04 0.04 0.1"/></geometry></collision>)";
    u << "</link>\n";
  };
  u << R"(<?xml version="1.0"?>
<robot name="bad_arm">
<mujoco><compiler fusestatic="false"/></mujoco>
<link name="base"/>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
  <limit lower="-2.5" upper="2.5" velocity="2" effort="80"/></joint>
)";
  link("l1", l1);
  u << R"(<joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/><origin xyz="0.05 0 0.3" rpy="0 0.4 0"/><axis xyz="0 0.6 0.8"/>
  <limit lower="-0.2" upper="0.3" velocity="0.5" effort="200"/></joint>
)";
  link("l2", l2);
  u << R"(<joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0 0 0.25" rpy="0.3 0 0"/><axis xyz="0 1 0"/>
  <limit lower="-2" upper="2" velocity="2" effort="40"/></joint>
)";
  link("l3", l3);
  u << R"(<joint name="tool_joint" type="fixed"><parent link="l3"/><child link="tool"/><origin xyz="0 0 0.2"/></joint>
)";
  link("tool", tool);
  u << R"(<joint name="tcp_joint" type="fixed"><parent link="tool"/><child link="tcp"/><origin xyz="0 0.02 0.06"/></joint>
<link name="tcp"/>
</robot>
)";
  return u.str();
}

const LinkSpec kRegular{inertial(2.0, kNormalInertia), true};

std::unique_ptr<ArmModel> make_backend(ArmBackend backend, const std::string& path) {
  switch (backend) {
    case ArmBackend::kdl: return std::make_unique<KdlArm>(path, "base", "tcp");
    case ArmBackend::mujoco: return std::make_unique<MujocoArm>(path, "base", "tcp");
    case ArmBackend::fast: return std::make_unique<FastArm>(path, "base", "tcp");
  }
  return nullptr;
}

const char* name(ArmBackend b) { return b == ArmBackend::kdl ? "kdl" : b == ArmBackend::mujoco ? "mujoco" : "fast"; }

// Every term of the backends agrees (relative 1e-9) at random states. MuJoCo needs positive mass
// and rotational inertia on every moving body (its compiler's rule) and would give a link
// without <inertial> its geometry's mass: where `mujoco` is false it must refuse the model
// with one reldyn::Error line, and KDL and the fast backend must agree.
void expect_backends_agree(const std::string& path, bool mujoco = true) {
  if (!mujoco) {
    try {
      make_backend(ArmBackend::mujoco, path);
      ADD_FAILURE() << "MujocoArm accepted " << path;
    } catch (const Error& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
      EXPECT_NE(message.find(path), std::string::npos) << message;
      EXPECT_TRUE(message.find("mass and inertia of moving bodies") != std::string::npos ||
                  message.find("inertia must have positive eigenvalues") != std::string::npos ||
                  message.find("the geometry's mass") != std::string::npos)
          << message;
    }
  }
  const std::unique_ptr<ArmModel> reference = make_backend(ArmBackend::kdl, path);
  reference->set_gravity(Vector3(0.3, -1.0, -9.81));
  std::mt19937 rng(4);
  for (const ArmBackend b : {ArmBackend::mujoco, ArmBackend::fast}) {
    if (b == ArmBackend::mujoco && !mujoco) continue;
    SCOPED_TRACE(name(b));
    const std::unique_ptr<ArmModel> arm = make_backend(b, path);
    arm->set_gravity(reference->gravity());
    for (int trial = 0; trial < 10; ++trial) {
      const VectorX q = random_configuration(*reference, rng, 0.9);
      const VectorX dq = random_vector(q.size(), rng, 1.0);
      ArmTerms want(3), got(3);
      reference->compute(q, dq, want);
      arm->compute(q, dq, got);
      // MuJoCo stores each body's inertia diagonalised (its own eigen-decomposition of the
      // products of inertia): dynamics agree to ~1e-7 there, kinematics to 1e-9.
      const double tol = b == ArmBackend::mujoco ? 1e-6 : 1e-9;
      EXPECT_LT(relative_error(got.tip.position, want.tip.position), 1e-9);
      EXPECT_LT(relative_error(got.tip.rotation, want.tip.rotation), 1e-9);
      EXPECT_LT(relative_error(got.jacobian, want.jacobian), 1e-9);
      EXPECT_LT(relative_error(got.jdot_qdot, want.jdot_qdot), tol);
      EXPECT_LT(relative_error(got.inertia, want.inertia), tol);
      EXPECT_LT(relative_error(got.coriolis, want.coriolis, b == ArmBackend::mujoco ? 1e-3 : 1e-9), tol);
      EXPECT_LT(relative_error(got.gravity, want.gravity), tol);
    }
  }
}

void expect_error_everywhere(const std::string& path, const std::vector<std::string>& parts) {
  const std::vector<std::function<void()>> loaders = {
      [&] { load_arm_description(path, "base", "tcp"); },
      [&] { make_backend(ArmBackend::kdl, path); },
      [&] { make_backend(ArmBackend::mujoco, path); },
      [&] { make_backend(ArmBackend::fast, path); },
  };
  for (std::size_t i = 0; i < loaders.size(); ++i) {
    SCOPED_TRACE(i == 0 ? "description" : name(static_cast<ArmBackend>(i - 1)));
    try {
      loaders[i]();
      ADD_FAILURE() << "no reldyn::Error";
    } catch (const Error& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
      for (const std::string& part : parts) EXPECT_NE(message.find(part), std::string::npos) << message << " lacks " << part;
    }
  }
}

TEST(BadModels, PrismaticJointWorksInEveryBackend) {
  expect_backends_agree(write_temp("regular.urdf", arm_urdf(kRegular, kRegular, kRegular, kRegular)));
}

// A moving link without <inertial> (a "virtual" link, with or without collision geometry, which
// MuJoCo alone would turn into mass) is an error in every backend, naming the file and the link:
// KDL and the fast backend would otherwise move it as massless, and MuJoCo refuses it.
TEST(BadModels, MovingLinkWithoutInertialIsAnError) {
  for (const bool geometry : {true, false}) {
    const std::string file = geometry ? "no_inertial_with_geometry.urdf" : "no_inertial_no_geometry.urdf";
    expect_error_everywhere(write_temp(file, arm_urdf(kRegular, LinkSpec{"", geometry}, kRegular, kRegular)),
                            {file, "link 'l2' moves with joint 'j2' but has no <inertial>"});
  }
}

// A link declared massless (an <inertial> of mass 0) is a massless rigid body: fine as long as
// something further out carries mass (MuJoCo refuses it: a moving body needs mass).
TEST(BadModels, ZeroMassLinkInsideTheChainWorks) {
  expect_backends_agree(write_temp("explicit_zero_mass.urdf",
                                   arm_urdf(kRegular, LinkSpec{inertial(0.0, kNoRotationalInertia), true}, kRegular, kRegular)),
                        false);
  // A massless fixed link (here the tool) is fine everywhere, MuJoCo included.
  expect_backends_agree(write_temp("massless_tool.urdf", arm_urdf(kRegular, kRegular, kRegular, LinkSpec{"", false})));
}

// A point mass (mass, no rotational inertia) is a valid rigid body: the last moving link may
// be one when the tool carries inertia, or even alone.
TEST(BadModels, InertialessLinksWork) {
  const LinkSpec point{inertial(1.5, kNoRotationalInertia), true};
  expect_backends_agree(write_temp("point_mass_mid.urdf", arm_urdf(kRegular, point, kRegular, kRegular)), false);
  expect_backends_agree(write_temp("point_mass_end.urdf", arm_urdf(kRegular, kRegular, point, point)), false);
}

// Nothing moves with j3: A has a zero row and column at every q.
TEST(BadModels, MasslessChainEndIsAnError) {
  const LinkSpec massless{inertial(0.0, kNoRotationalInertia), true};
  const LinkSpec none{"", true};
  expect_error_everywhere(write_temp("massless_end.urdf", arm_urdf(kRegular, kRegular, massless, none)),
                          {"massless_end.urdf", "joint 'j3' moves no mass", "'l3'"});
  expect_error_everywhere(write_temp("massless_all.urdf", arm_urdf(massless, massless, massless, massless)),
                          {"joint 'j3' moves no mass"});
}

// urdfdom's reason (it prints it only through console_bridge) is the error's, naming the
// joint or link, on one line.
TEST(BadModels, UrdfdomRejectionSaysWhy) {
  std::string text = arm_urdf(kRegular, kRegular, kRegular, kRegular);
  std::string missing_child = text;
  missing_child.replace(missing_child.find("<child link=\"l2\"/>"), std::string("<child link=\"l2\"/>").size(), "");
  expect_error_everywhere(write_temp("no_child.urdf", missing_child), {"no_child.urdf", "is not a valid URDF", "j2"});
  std::string unknown_child = text;
  unknown_child.replace(unknown_child.find("<child link=\"l3\"/>"), std::string("<child link=\"l3\"/>").size(),
                        "<child link=\"l9\"/>");
  expect_error_everywhere(write_temp("unknown_child.urdf", unknown_child), {"unknown_child.urdf", "l9"});
  std::string bad_mass = text;
  bad_mass.replace(bad_mass.find("<mass value=\"2\"/>"), std::string("<mass value=\"2\"/>").size(),
                   "<mass value=\"heavy\"/>");
  expect_error_everywhere(write_temp("bad_mass.urdf", bad_mass), {"bad_mass.urdf", "is not a valid URDF", "l1"});
}

TEST(BadModels, UnphysicalInertiasAreErrors) {
  const auto with_l2 = [](const std::string& file, const std::string& l2_inertial) {
    return write_temp(file, arm_urdf(kRegular, LinkSpec{l2_inertial, true}, kRegular, kRegular));
  };
  expect_error_everywhere(with_l2("negative_mass.urdf", inertial(-1.0, kNormalInertia)),
                          {"link 'l2' has a negative mass (-1 kg)"});
  expect_error_everywhere(
      with_l2("not_psd.urdf", inertial(1.0, R"(<inertia ixx="0.02" iyy="-0.01" izz="0.015" ixy="0" ixz="0" iyz="0"/>)")),
      {"link 'l2'", "not positive semidefinite"});
  expect_error_everywhere(
      with_l2("triangle.urdf", inertial(1.0, R"(<inertia ixx="0.01" iyy="0.01" izz="0.05" ixy="0" ixz="0" iyz="0"/>)")),
      {"link 'l2'", "triangle inequality"});
  expect_error_everywhere(with_l2("inertia_no_mass.urdf", inertial(0.0, kNormalInertia)),
                          {"link 'l2' has rotational inertia but zero mass"});
}

// A dual arm whose tool arm has a prismatic joint: the relative model of all three backends
// agrees, and Λ_R is the operational-space inertia (J_R Λ_R⁻¹... checked through ẍ_R = u).
TEST(BadModels, DualArmWithPrismaticJoint) {
  write_temp("regular.urdf", arm_urdf(kRegular, kRegular, kRegular, kRegular));
  std::ostringstream yaml;
  yaml << "arms:\n"
       << "  A: {urdf: " << source_path("models/lwr4_gripper.urdf")
       << ", base_link: lwr_base, tip_link: gripper_tcp, base_in_world: {position: [0, 0.3, 0], rpy: [0, 0, 0]}}\n"
       << "  B: {urdf: regular.urdf, base_link: base, tip_link: tcp, base_in_world: {position: [0.2, -0.3, 0], rpy: [0, 0, 0.5]}}\n";
  const DualArmSetup setup = load_dual_arm_setup(write_temp("prismatic_dual.yaml", yaml.str()));
  DualArm kdl = make_dual_arm(setup, ArmBackend::kdl);
  VectorX q(10), dq(10);
  std::mt19937 rng(8);
  q << random_configuration(kdl.arm_A(), rng, 0.5), 0.3, 0.1, 0.7;
  dq = random_vector(10, rng, 0.5);
  DualArmData want = kdl.make_data();
  kdl.compute(q, dq, {}, want);
  const Vector6 u = (Vector6() << 0.2, -0.1, 0.3, 0.5, 0.1, -0.2).finished();
  VectorX tau_want(10);
  relative_torque(want.arm_A, want.arm_B, want.relative, u, VectorX(), tau_want);
  // Closed loop with a perfect model: q̈ = A_T⁻¹ (τ − h − g), ẍ_R = J_R q̈ + J̇_R q̇ = u.
  MatrixX A = MatrixX::Zero(10, 10);
  A.topLeftCorner(7, 7) = want.arm_A.inertia;
  A.bottomRightCorner(3, 3) = want.arm_B.inertia;
  VectorX bias(10);
  bias << want.arm_A.coriolis + want.arm_A.gravity, want.arm_B.coriolis + want.arm_B.gravity;
  const VectorX ddq = A.ldlt().solve(tau_want - bias);
  EXPECT_LT((want.relative.jacobian * ddq + want.relative.jdot_qdot - u).norm(), 1e-9);
  for (const ArmBackend b : {ArmBackend::mujoco, ArmBackend::fast}) {
    SCOPED_TRACE(name(b));
    DualArm other = make_dual_arm(setup, b);
    DualArmData got = other.make_data();
    other.compute(q, dq, {}, got);
    VectorX tau(10);
    relative_torque(got.arm_A, got.arm_B, got.relative, u, VectorX(), tau);
    const double tol = b == ArmBackend::mujoco ? 1e-6 : 1e-9;  // see expect_backends_agree
    EXPECT_LT(relative_error(got.relative.jacobian, want.relative.jacobian), 1e-9);
    EXPECT_LT(relative_error(got.relative.op.inertia, want.relative.op.inertia), tol);
    EXPECT_LT(relative_error(tau, tau_want), tol);
  }
}

}  // namespace
}  // namespace reldyn::testing
