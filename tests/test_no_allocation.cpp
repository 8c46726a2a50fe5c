// The control cycle with the fast backend (and the momentum observers after it) must not touch the heap: a counting hook
// (bench/allocation_counter.cpp, linked into this test) counts every malloc and operator new
// over 10,000 cycles after warm-up, on the states and controller `reldyn bench` runs.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "allocation_counter.hpp"
#include "cycle_bench.hpp"
#include "reldyn/backends/arm_backend.hpp"
#include "reldyn/qp/dense_qp.hpp"
#include "reldyn/control/collision_reaction.hpp"
#include "reldyn/control/momentum_observer.hpp"
#include "test_support.hpp"

namespace reldyn::testing {
namespace {

constexpr int kCycles = 10000;

// step(i) for 200 warm-up cycles, then for kCycles with the heap's allocations counted: none.
template <class Step>
void expect_no_allocation(Step step, const char* cycles) {
  double sink = 0.0;
  for (int i = 0; i < 200; ++i) sink += step(i);
  const std::uint64_t before = bench::allocation_count();
  for (int i = 0; i < kCycles; ++i) sink += step(i);
  EXPECT_EQ(bench::allocation_count() - before, 0u) << "heap allocations in " << kCycles << " " << cycles;
  EXPECT_TRUE(std::isfinite(sink));
}

class NoAllocation : public ::testing::Test {
 protected:
  NoAllocation()
      : setup_(load_dual_arm_setup(reference_setup())),
        dual_(make_dual_arm(setup_, ArmBackend::fast)),
        inputs_(bench::bench_inputs(dual_, 64)) {}

  const bench::CycleInput& input(int i) const { return inputs_[static_cast<std::size_t>(i) % inputs_.size()]; }

  DualArmSetup setup_;
  DualArm dual_;
  std::vector<bench::CycleInput> inputs_;
};

TEST_F(NoAllocation, CounterSeesAllocations) {
  const std::uint64_t before = bench::allocation_count();
  auto p = std::make_unique<double>(1.0);
  const VectorX v = VectorX::Zero(100);
  EXPECT_GE(bench::allocation_count() - before, 2u);
  EXPECT_EQ(*p + v.sum(), 1.0);
}

// The QP solver on problems with several active rows and bounds, feasible and infeasible (the
// elastic phase), warm-started and not.
TEST(NoAllocationQp, Solve) {
  constexpr int n = 14, m = 30;
  qp::Problem p(qp::Sizes{n, 1, m});
  std::srand(5);
  const MatrixX B = MatrixX::Random(n, n);
  p.H = B * B.transpose() + MatrixX::Identity(n, n);
  p.g = VectorX::Random(n) * 10.0;
  p.A = MatrixX::Random(m, n);
  p.lower.setConstant(-0.2);
  p.upper.setConstant(0.3);
  p.x_lower.setConstant(-0.5);
  p.x_upper.setConstant(0.5);
  p.A_eq = MatrixX::Random(1, n);
  qp::Solver solver(p.sizes());
  const qp::Result& first = solver.solve(p);
  ASSERT_EQ(first.status, qp::Status::optimal);
  ASSERT_GE(first.active, 3);
  qp::Problem infeasible = p;
  infeasible.lower(0) = 1.0;
  infeasible.upper(0) = 0.5;
  const std::uint64_t before = bench::allocation_count();
  int least_violation = 0;
  for (int i = 0; i < 200; ++i) {
    if (i % 3 == 0) solver.forget_active_set();
    least_violation += solver.solve(i % 2 ? infeasible : p).status == qp::Status::least_violation;
  }
  EXPECT_EQ(bench::allocation_count() - before, 0u) << "heap allocations in 200 QP solves";
  EXPECT_EQ(least_violation, 100);
}

TEST_F(NoAllocation, ConstrainedControlCycle) {
  HybridController controller(make_dual_arm(setup_, ArmBackend::fast), bench::bench_constrained_config(dual_, setup_));
  controller.reset(input(0).q);
  int active_cycles = 0;
  const auto step = [&](int i) {
    const bench::CycleInput& in = input(i);
    const double t = controller.step(in.q, in.dq, in.ft, in.target, &in.absolute)[0];
    active_cycles += controller.data().constraints.active >= 3;
    return t;
  };
  expect_no_allocation(step, "constrained cycles");
  EXPECT_GT(active_cycles, kCycles / 2) << "most cycles should have 3 or more active limits";
}

TEST_F(NoAllocation, ConstrainedControlCycleWithExternalTorques) {
  // constraint_external_torque: the observer's estimate handed over every cycle (sim, robot loop).
  HybridControllerConfig config = bench::bench_constrained_config(dual_, setup_);
  config.constraints.external_torque = true;
  HybridController controller(make_dual_arm(setup_, ArmBackend::fast), config);
  controller.reset(input(0).q);
  VectorX tau_ext = VectorX::LinSpaced(controller.dof(), -3.0, 3.0);
  const auto step = [&](int i) {
    const bench::CycleInput& in = input(i);
    tau_ext(i % controller.dof()) += 0.01;
    controller.set_external_torques(tau_ext);
    return controller.step(in.q, in.dq, in.ft, in.target, &in.absolute)[0];
  };
  expect_no_allocation(step, "constrained cycles");
}

TEST_F(NoAllocation, ControlCycle) {
  HybridControllerConfig config = bench::bench_controller_config(dual_);
  // With a known payload on A (Experiment 1's chain bar): attach_tip_load runs every cycle.
  config.payload_A.mass = 0.3;
  config.payload_A.com = Vector3(0.0, 0.0, 0.28);
  config.payload_A.inertia = Vector3(0.00625, 0.00625, 4.5e-5).asDiagonal();
  HybridController controller(make_dual_arm(setup_, ArmBackend::fast), config);
  controller.reset(input(0).q);
  const auto step = [&](int i) {
    const bench::CycleInput& in = input(i);
    return controller.step(in.q, in.dq, in.ft, in.target, &in.absolute)[0];
  };
  expect_no_allocation(step, "control cycles");
}

// The same cycle predicting the state over 2 cycles of measurement delay at 125 Hz (the 125 Hz
// configuration's rotors, send_gravity false as on the KRC).
TEST_F(NoAllocation, DelayCompensatedControlCycle) {
  HybridControllerConfig config = bench::bench_controller_config(dual_);
  config.rate_hz = 125.0;
  config.delay_compensation_cycles = 2;
  config.send_gravity = false;
  config.joint_armature = VectorX::Constant(dual_.dof(), 0.5);
  config.payload_A.mass = 0.3;
  HybridController controller(make_dual_arm(setup_, ArmBackend::fast), config);
  controller.reset(input(0).q);
  const auto step = [&](int i) {
    const bench::CycleInput& in = input(i);
    return controller.step(in.q, in.dq, in.ft, in.target, &in.absolute)[0];
  };
  expect_no_allocation(step, "predicting cycles");
  EXPECT_TRUE(controller.predicted());
}

TEST_F(NoAllocation, ObserverCycle) {
  // Both arms' momentum observers after the control cycle, and the contact estimates from the
  // residual: a wrench at A's tip and two point forces stacked (A's tip and a link before it).
  const HybridControllerConfig config = bench::bench_controller_config(dual_);
  HybridController controller(make_dual_arm(setup_, ArmBackend::fast), config);
  controller.reset(input(0).q);
  const int nA = dual_.arm_A().dof(), nB = dual_.arm_B().dof();
  MomentumObserverSettings settings;
  settings.rate_hz = config.rate_hz;
  settings.viscous = VectorX::Constant(nA, 0.5);
  settings.coulomb = VectorX::Constant(nA, 0.3);
  const MomentumObserverModel model_A(nA, settings);
  settings.viscous.resize(0);
  settings.coulomb.resize(0);
  const MomentumObserverModel model_B(nB, settings);
  MomentumObserverData data_A(model_A), data_B(model_B);
  MatrixX stacked = MatrixX::Zero(6, nA);
  VectorX forces(6), hand(nA);
  const auto step = [&](int i) {
    const bench::CycleInput& in = input(i);
    const VectorX& tau = controller.step(in.q, in.dq, in.ft, in.target, &in.absolute);
    observe_external_torques(model_A, controller.arm_A_terms(), in.dq.head(nA), tau.head(nA), data_A);
    observe_external_torques(model_B, controller.arm_B_terms(), in.dq.tail(nB), tau.tail(nB), data_B);
    const Vector6 wrench = external_wrench(controller.arm_A_terms().jacobian, data_A.residual, kContactDamping);
    stacked.topRows(3) = controller.arm_A_terms().jacobian.topRows(3);
    stacked.bottomRows(3).leftCols(4) = controller.arm_A_terms().jacobian.topLeftCorner(3, 4);
    contact_forces(stacked, data_A.residual, kContactDamping, forces);
    hand = data_A.residual;
    remove_friction_uncertainty(model_A, in.dq.head(nA), hand);
    return wrench(0) + forces(0) + data_B.residual(0) + hand(0);
  };
  expect_no_allocation(step, "observer cycles");
}

// The collision reaction of every kind after the control cycle: latching at an alarm (after a
// reset) and the latched cycles.
TEST_F(NoAllocation, CollisionReactionCycle) {
  const HybridControllerConfig config = bench::bench_controller_config(dual_);
  HybridController controller(make_dual_arm(setup_, ArmBackend::fast), config);
  controller.reset(input(0).q);
  const int nA = dual_.arm_A().dof(), nB = dual_.arm_B().dof();
  const VectorX tau_ext = VectorX::Constant(nA + nB, 3.0);
  for (CollisionReactionKind kind :
       {CollisionReactionKind::stop, CollisionReactionKind::compliant, CollisionReactionKind::retract}) {
    CollisionReactionSettings settings;
    settings.kind = kind;
    const CollisionReactionModel model(nA, nB, config.rate_hz, settings, true, VectorX::Constant(nA + nB, 100.0));
    CollisionReactionData data(model);
    const auto step = [&](int i) {
      const bench::CycleInput& in = input(i);
      controller.step(in.q, in.dq, in.ft, in.target, &in.absolute);
      if (i % 50 == 0) reset_collision_reaction(data);
      collision_reaction_step(model, false, i % 50 == 0, tau_ext, controller.arm_A_terms(), controller.arm_B_terms(),
                              in.q, in.dq, data);
      return data.tau(0);
    };
    expect_no_allocation(step, "reaction cycles");
  }
}

TEST_F(NoAllocation, ModelCycle) {
  DualArmData data = dual_.make_data();
  VectorX tau(dual_.dof());
  const VectorX tau0 = VectorX::Constant(dual_.dof(), 1.0);
  const Vector6 u = Vector6::Constant(0.5);
  for (const OperationalSpaceOptions options : {OperationalSpaceOptions{}, bench::bench_controller_config(dual_).op}) {
    const auto cycle = [&](int i) {
      dual_.compute(input(i).q, input(i).dq, options, data);
      relative_torque(data.arm_A, data.arm_B, data.relative, u, tau0, tau);
    };
    for (int i = 0; i < 200; ++i) cycle(i);
    const std::uint64_t before = bench::allocation_count();
    for (int i = 0; i < kCycles; ++i) cycle(i);
    EXPECT_EQ(bench::allocation_count() - before, 0u)
        << "heap allocations in " << kCycles << " model cycles (dc_inverse " << options.dc_inverse << ")";
  }
}

}  // namespace
}  // namespace reldyn::testing
