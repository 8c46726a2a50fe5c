// The constrained hybrid law (reldyn/control/constrained_law.hpp): the paper's law where no limit
// is active, and joint position, velocity and torque limits kept in a closed loop under a perfect
// model where the unconstrained law breaks them.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "cycle_bench.hpp"
#include "reldyn/backends/arm_backend.hpp"
#include "reldyn/control/controller_settings.hpp"
#include "reldyn/core/error.hpp"
#include "test_support.hpp"

namespace reldyn {
namespace {

using testing::reference_setup;

// A controller of this configuration is refused with an error naming `key`.
void expect_refused(const DualArm& arms, const HybridControllerConfig& c, const std::string& key, const char* what) {
  try {
    HybridController refused(arms, c);
    FAIL() << what << " is accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
  }
}

HybridControllerConfig all_families(HybridControllerConfig c) {
  c.constraints.joint_position = true;
  c.constraints.joint_velocity = true;
  c.constraints.torque = true;
  return c;
}

TEST(ConstrainedLaw, EqualsTheUnconstrainedLawWhenNothingIsActive) {
  DualArm arms = make_dual_arm(load_dual_arm_setup(reference_setup()), ArmBackend::fast);
  const std::vector<bench::CycleInput> inputs = bench::bench_inputs(arms, 64);
  const HybridControllerConfig plain = bench::bench_controller_config(arms);
  HybridController free_law(arms, plain), constrained(arms, all_families(plain));
  free_law.reset(inputs[0].q);
  constrained.reset(inputs[0].q);
  int inactive = 0;
  for (const bench::CycleInput& in : inputs) {
    // Each state from the same controller state: an active limit changes the next cycle's
    // integral (frozen while saturated).
    free_law.reset(in.q);
    constrained.reset(in.q);
    const VectorX tau = free_law.step(in.q, in.dq, in.ft, in.target, &in.absolute);
    const VectorX tau_c = constrained.step(in.q, in.dq, in.ft, in.target, &in.absolute);
    const ConstraintData& k = constrained.data().constraints;
    EXPECT_EQ(k.status, qp::Status::optimal);
    if (k.active > 0) continue;
    ++inactive;
    EXPECT_LE((tau - tau_c).cwiseAbs().maxCoeff(), 1e-9);
  }
  std::printf("%d of %zu bench states with no active limit\n", inactive, inputs.size());
  EXPECT_GE(inactive, 48) << "the bench states are meant to be mostly inside every limit";
}

// The factor of H⁻¹ the law builds from the operational space's blocks (F Fᵀ = H⁻¹, so the solver
// factorises nothing) inverts the H it hands the solver, for the exact Λ and a damped one (another S
// than (w − 1) (J A⁻¹ Jᵀ)⁻¹), at several task weights, on the bench's near-limit states (every
// family on); and the torques equal those the solver gets by factorising H itself.
TEST(ConstrainedLaw, ObjectiveFactorInvertsTheObjective) {
  const DualArmSetup setup = load_dual_arm_setup(reference_setup());
  DualArm arms = make_dual_arm(setup, ArmBackend::fast);
  const HybridControllerConfig base = bench::bench_constrained_config(arms, setup);
  HybridController drawing(arms, base);
  drawing.reset(bench::bench_inputs(arms, 1)[0].q);
  int drawn = 0;
  const std::vector<bench::CycleInput> inputs = bench::near_limit_inputs(arms, drawing, 16, &drawn);
  for (const SingularityHandling handling : {SingularityHandling::none, SingularityHandling::damped}) {
    for (const double weight : {1.0, 100.0, 1e4}) {
      HybridControllerConfig config = base;
      config.op.singularity = handling;
      config.op.min_eigenvalue = 0.05;  // damped: Λ = (Λ⁻¹ + 0.05 I)⁻¹, far from the exact one
      config.constraints.task_weight = weight;
      HybridController law(arms, config);
      int compared = 0, regularised = 0;
      for (const bench::CycleInput& in : inputs) {
        law.reset(in.q);
        if (in.posture.size() > 0) law.set_posture(in.posture);
        const VectorX tau = law.step(in.q, in.dq, in.ft, in.target, &in.absolute);
        const ConstraintData& k = law.data().constraints;
        ASSERT_TRUE(k.has_objective_factor) << "regular states: the factor is always there";
        const MatrixX& F = k.objective_factor;
        // Fᵀ H F = I is F Fᵀ = H⁻¹ in H's own metric (H's condition number is up to 4e7 here).
        // The cycle writes only H's diagonal (the solver reads no more with F given).
        const MatrixX H = objective_matrix(k);
        EXPECT_LE((k.problem.H.diagonal() - H.diagonal()).cwiseAbs().maxCoeff(), 1e-12 * H.diagonal().cwiseAbs().maxCoeff());
        EXPECT_EQ((k.problem.H - MatrixX(k.problem.H.diagonal().asDiagonal())).cwiseAbs().maxCoeff(), 0.0);
        qp::Problem whole = k.problem;
        whole.H = H;
        const MatrixX identity = F.transpose() * H * F;
        EXPECT_LE((identity - MatrixX::Identity(14, 14)).cwiseAbs().maxCoeff(), 1e-9)
            << "weight " << weight << ", handling " << static_cast<int>(handling);
        regularised += law.data().relative.op.regularised;
        if (k.active == 0) continue;
        // The last QP of the cycle solved from the solver's own factorisation of H: the same
        // torques, objective and feasibility.
        qp::Solver own(whole.sizes());
        const qp::Result& r = own.solve(whole);
        const qp::Result& ours = k.solver.result();
        ASSERT_EQ(r.status, k.status);
        EXPECT_TRUE(std::isnan(ours.objective)) << "the law's solver does not evaluate";
        EXPECT_NEAR(qp::objective(whole, ours.x), r.objective, 1e-9 * (1.0 + std::abs(r.objective)));
        // A least-violation solution's violation is defined to the solver's tolerance, which is
        // relative to the bounds (qp::Settings::tolerance).
        EXPECT_LE(qp::violation(whole, ours.x), r.violation + 1e-9 * (1.0 + r.violation));
        const VectorX tau_own = k.tau_unconstrained + r.x;
        EXPECT_LE((tau_own - tau).cwiseAbs().maxCoeff(), 1e-7 * (1.0 + tau.cwiseAbs().maxCoeff()))
            << "weight " << weight << ", " << qp::status_name(r.status);
        ++compared;
      }
      std::printf("weight %g, singularity handling %d: %zu states (%d with Λ regularised), %d with active limits "
                  "compared\n", weight, static_cast<int>(handling), inputs.size(), regularised, compared);
      EXPECT_GE(compared, 8);
      if (handling == SingularityHandling::damped) {
        EXPECT_EQ(regularised, static_cast<int>(inputs.size()));
      }
    }
  }
}

// Perfect-model closed loop: q̈ = A⁻¹ (τ − h − g) held over each period, as the law predicts it;
// `rotor` adds an inertia the model does not hold to the diagonal of A's (a drive's rotor).
struct Loop {
  DualArm arms = make_dual_arm(load_dual_arm_setup(reference_setup()), ArmBackend::fast);
  ArmTerms A{7}, B{7};
  VectorX q, dq;
  VectorX rotor = VectorX::Zero(7);
  Loop() {
    q = VectorX::Zero(14);
    q << 0.3, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0, -0.3, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0;
    dq = VectorX::Zero(14);
  }
  void advance(const VectorX& tau, double dt) {
    arms.arm_A().compute(q.head(7), dq.head(7), A);
    arms.arm_B().compute(q.tail(7), dq.tail(7), B);
    VectorX ddq(14);
    const MatrixX inertia_A = A.inertia + MatrixX(rotor.asDiagonal());
    ddq.head(7) = inertia_A.llt().solve(tau.head(7) - A.coriolis - A.gravity);
    ddq.tail(7) = B.inertia.llt().solve(tau.tail(7) - B.coriolis - B.gravity);
    q += dq * dt + 0.5 * ddq * dt * dt;
    dq += ddq * dt;
  }
};

HybridControllerConfig posture_config(const DualArm& arms, double rate_hz) {
  HybridControllerConfig c = bench::bench_controller_config(arms);
  c.rate_hz = rate_hz;
  c.absolute_task = false;
  c.posture_kp = VectorX::Constant(14, 60.0);
  c.posture_kd = VectorX::Constant(14, 4.0);
  c.position_axes = Vector3::Ones();
  return c;
}

struct Extremes {
  double max_position_over = -1e9;  // max over joints and time of q − (upper − margin)
  double max_velocity_ratio = 0.0;
  double max_torque_ratio = 0.0;
  long infeasible = 0;
  int active_max = 0;
};

// The posture pulls joint 4 of A (index 3) 0.6 rad past an upper limit set 0.15 rad above it.
// delay: the plant applies each command one cycle late (FRI), and the law predicts over it or not.
// push: an external joint torque on the plant, given to the law (counted) or not.
struct Push {
  VectorX torque;
  bool counted = false;
};

// rotor: the plant's joint 4 of A has this much inertia more than the model's (kg·m²);
// approach_s: the law's constraint_position_approach_s.
struct Drive {
  double rotor = 0.0;
  double approach_s = 0.0;
};

Extremes run_towards_limit(bool constrained, double rate_hz, bool delay = false, bool predict_delay = false,
                           const Push* push = nullptr, const Drive& drive = Drive{}) {
  Loop loop;
  loop.rotor(3) = drive.rotor;
  HybridControllerConfig c = posture_config(loop.arms, rate_hz);
  c.constraints.approach_s = drive.approach_s;
  c.constraints.joint_upper = joint_limits(loop.arms).upper;
  c.constraints.joint_upper(3) = loop.q(3) + 0.15;
  c.constraints.joint_position = constrained;
  c.constraints.joint_velocity = constrained;
  c.constraints.torque = constrained;
  c.constraints.latency_cycles = predict_delay ? 1.0 : 0.0;
  c.constraints.external_torque = push && push->counted;
  HybridController controller(loop.arms, c);
  controller.reset(loop.q);
  VectorX posture = loop.q;
  posture(3) += 0.75;
  controller.set_posture(posture);
  DualArmData d = loop.arms.make_data();
  loop.arms.compute(loop.q, loop.dq, OperationalSpaceOptions{}, d);
  RelativeTarget target;
  target.position = d.relative.position;
  target.rotation = d.relative.rotation;
  const JointLimits limits = joint_limits(loop.arms);
  const double margin = c.constraints.margin_rad;
  Extremes e;
  const double dt = 1.0 / rate_hz;
  VectorX applied;
  for (int k = 0; k < static_cast<int>(2.0 * rate_hz); ++k) {
    if (push) controller.set_external_torques(push->torque);
    const VectorX tau_now = controller.step(loop.q, loop.dq, FtReading{}, target);
    if (k == 0) applied = tau_now;
    VectorX tau = delay ? applied : tau_now;
    applied = tau_now;
    if (push) tau += push->torque;
    e.max_torque_ratio = std::max(e.max_torque_ratio, (controller.data().tau_requested.cwiseAbs().array() / c.torque_limit.array()).maxCoeff());
    e.infeasible = controller.data().constraints.infeasible_cycles;
    e.active_max = controller.data().constraints.active_max;
    loop.advance(tau, dt);
    e.max_position_over = std::max(e.max_position_over, loop.q(3) - (c.constraints.joint_upper(3) - margin));
    e.max_velocity_ratio = std::max(e.max_velocity_ratio, (loop.dq.cwiseAbs().array() / limits.velocity.array()).maxCoeff());
  }
  return e;
}

// The pair rounds' solver call: rows given sides after a solve (the others unchanged) continue
// from its solution; the result must be a fresh solver's on the whole problem, feasible
// (optimal) and infeasible (least violation) alike, with and without a given factor.
TEST(QpAddedRows, GoOnToTheSolutionOfTheWholeProblem) {
  std::mt19937 rng(29);
  std::normal_distribution<double> normal;
  const int n = 8, m = 12;
  int optimal = 0, least_violation = 0;
  for (int trial = 0; trial < 60; ++trial) {
    qp::Problem p(qp::Sizes{n, 0, m});
    const MatrixX M = MatrixX::NullaryExpr(n, n, [&] { return normal(rng); });
    p.H = M * M.transpose() + MatrixX::Identity(n, n);
    p.g = VectorX::NullaryExpr(n, [&] { return normal(rng); });
    const MatrixX A = MatrixX::NullaryExpr(m, n, [&] { return normal(rng); });
    // Rows 0..5 first; rows 6..11 added after. Half the trials tight enough to be infeasible.
    const double width = trial % 2 ? 0.05 : 2.0;
    VectorX lower(m), upper(m);
    for (int i = 0; i < m; ++i) {
      const double centre = normal(rng);
      lower(i) = i % 3 == 2 ? -std::numeric_limits<double>::infinity() : centre - width;
      upper(i) = i % 3 == 1 ? std::numeric_limits<double>::infinity() : centre + width;
    }
    p.x_lower.setConstant(-3.0);
    p.x_upper.setConstant(3.0);
    for (int i = 0; i < m / 2; ++i) {
      p.A.row(i) = A.row(i);
      p.lower(i) = lower(i);
      p.upper(i) = upper(i);
    }
    const Eigen::LLT<MatrixX> llt(p.H);
    const MatrixX factor = MatrixX(llt.matrixL()).inverse().transpose();  // F Fᵀ = H⁻¹
    const bool given = trial % 4 < 2;
    qp::Solver going_on(p.sizes());
    const qp::Result& first = given ? going_on.solve(p, factor) : going_on.solve(p);
    ASSERT_TRUE(first.status == qp::Status::optimal || first.status == qp::Status::least_violation);
    for (int i = m / 2; i < m; ++i) {
      p.A.row(i) = A.row(i);
      p.lower(i) = lower(i);
      p.upper(i) = upper(i);
    }
    const qp::Result& more = going_on.solve_with_added_rows(p, given ? &factor : nullptr);
    qp::Solver fresh(p.sizes());
    const qp::Result& whole = fresh.solve(p);
    ASSERT_EQ(more.status, whole.status) << "trial " << trial;
    EXPECT_LT((more.x - whole.x).cwiseAbs().maxCoeff(), 1e-8 * (1.0 + whole.x.cwiseAbs().maxCoeff())) << "trial " << trial;
    EXPECT_NEAR(more.objective, whole.objective, 1e-8 * (1.0 + std::abs(whole.objective))) << "trial " << trial;
    optimal += whole.status == qp::Status::optimal;
    least_violation += whole.status == qp::Status::least_violation;
  }
  EXPECT_GE(optimal, 10);  // both kinds were tried
  EXPECT_GE(least_violation, 10);
}

TEST(ConstrainedLaw, KeepsAJointPositionLimitTheUnconstrainedLawCrosses) {
  for (double rate : {125.0, 1000.0}) {
    SCOPED_TRACE(rate);
    const Extremes free_run = run_towards_limit(false, rate);
    const Extremes kept = run_towards_limit(true, rate);
    std::printf("%.0f Hz: past the limit - margin by %.4f rad unconstrained, %.2e constrained; velocity ratio %.3f; torque "
                "ratio %.3f; active max %d\n", rate, free_run.max_position_over, kept.max_position_over,
                kept.max_velocity_ratio, kept.max_torque_ratio, kept.active_max);
    EXPECT_GT(free_run.max_position_over, 0.1) << "the baseline must cross the limit for the test to mean anything";
    EXPECT_LE(kept.max_position_over, 1e-6);
    EXPECT_LE(kept.max_velocity_ratio, 0.9 + 1e-6);
    EXPECT_LE(kept.max_torque_ratio, 1.0 + 1e-9);
    EXPECT_GE(kept.active_max, 1);
    EXPECT_EQ(kept.infeasible, 0);
  }
}

TEST(ConstrainedLaw, PredictsOverTheCommandLatency) {
  const Extremes late = run_towards_limit(true, 125.0, true, false);
  const Extremes predicted = run_towards_limit(true, 125.0, true, true);
  std::printf("one cycle late at 125 Hz: past the limit - margin by %.2e rad not predicted, %.2e predicted\n",
              late.max_position_over, predicted.max_position_over);
  // The prediction takes the previous torque through this cycle's inertia and drift: µrad off.
  EXPECT_LE(predicted.max_position_over, 1e-4);
  EXPECT_GT(late.max_position_over, 1e-2);
}

TEST(ConstrainedLaw, CountsTheExternalTorqueItIsGiven) {
  // A push on A's joints 2 and 4 (indices 1, 3) towards joint 4's limit, which the model does not
  // know: the bounds hold only if the law counts it (constraint_external_torque).
  Push push;
  push.torque = VectorX::Zero(14);
  push.torque(1) = 8.0;
  push.torque(3) = 12.0;
  for (double rate : {125.0, 1000.0}) {
    SCOPED_TRACE(rate);
    const Extremes unknown = run_towards_limit(true, rate, false, false, &push);
    push.counted = true;
    const Extremes counted = run_towards_limit(true, rate, false, false, &push);
    push.counted = false;
    std::printf("%.0f Hz, pushed: past the limit - margin by %.2e rad not counted, %.2e counted; velocity ratio %.3f, "
                "%.3f\n", rate, unknown.max_position_over, counted.max_position_over, unknown.max_velocity_ratio,
                counted.max_velocity_ratio);
    // (at 125 Hz it breaks both bounds, at 1 kHz the velocity bound: 0.94)
    EXPECT_TRUE(unknown.max_position_over > 1e-3 || unknown.max_velocity_ratio > 0.92)
        << "the push must break a bound the law plans without it";
    EXPECT_LE(counted.max_position_over, 1e-6);
    EXPECT_LE(counted.max_velocity_ratio, 0.9 + 1e-6);
    EXPECT_EQ(counted.infeasible, 0);
  }
  // A wrong size is refused; a non-finite estimate counts as none.
  Loop loop;
  HybridController controller(loop.arms, all_families(posture_config(loop.arms, 125.0)));
  EXPECT_THROW(controller.set_external_torques(VectorX::Zero(13)), Error);
  controller.set_external_torques(push.torque);
  EXPECT_EQ(controller.data().constraints.external_torque, push.torque);
  controller.set_external_torques(VectorX::Constant(14, std::nan("")));
  EXPECT_TRUE(controller.data().constraints.external_torque.isZero(0.0));
}

TEST(ConstrainedLaw, ApproachesALimitNoFasterThanItsTimeConstant) {
  // The plant's joint 4 has a rotor inertia the model does not hold: the joint brakes less than
  // the law plans and ends past the limit minus the margin when the law plans the stop at the
  // torque's deceleration alone; closing on the limit exponentially (constraint_position_approach_s)
  // leaves the last cycles little to brake.
  for (double rate : {125.0, 1000.0}) {
    SCOPED_TRACE(rate);
    Drive drive;
    drive.rotor = 1.0;
    const Extremes stopped = run_towards_limit(true, rate, false, false, nullptr, drive);
    drive.approach_s = 0.1;
    const Extremes approached = run_towards_limit(true, rate, false, false, nullptr, drive);
    std::printf("%.0f Hz, 1 kg m2 unmodelled: past the limit - margin by %.2e rad, %.2e approaching in 0.1 s\n", rate,
                stopped.max_position_over, approached.max_position_over);
    EXPECT_GT(stopped.max_position_over, 1e-3) << "the unmodelled inertia must matter for the test to mean anything";
    // measured: 125 Hz 10.9 -> 0.98 mrad, 1 kHz 2.3 -> 0
    EXPECT_LT(approached.max_position_over, rate < 500.0 ? 0.15 * stopped.max_position_over : 1e-6);
    EXPECT_EQ(approached.infeasible, 0);
  }
  // With the model right the approach keeps the limit too (it only slows the joint down earlier).
  Drive approach_alone;
  approach_alone.approach_s = 0.1;
  EXPECT_LE(run_towards_limit(true, 125.0, false, false, nullptr, approach_alone).max_position_over, 1e-6);
}

// The task's metric S (H = A⁻¹ + (J A⁻¹)ᵀ S J A⁻¹) per hybrid axis: (w − 1) Λ_R for equal
// weights, positive semidefinite, and with weight 1 on the motion axes nothing there; then the
// QP's change of the task acceleration on the force axes is the smaller the heavier they weigh.
TEST(ConstrainedLaw, TaskMetricWeighsTheHybridAxesApart) {
  const DualArmSetup setup = load_dual_arm_setup(reference_setup());
  DualArm arms = make_dual_arm(setup, ArmBackend::fast);
  const HybridControllerConfig base = bench::bench_constrained_config(arms, setup);
  const auto weighted = [&](double motion, double force) {
    HybridControllerConfig c = base;
    c.constraints.task_weight = motion;
    c.constraints.task_force_weight = force;
    return c;
  };
  HybridController probe(arms, base);
  int drawn = 0;
  const std::vector<bench::CycleInput> inputs = bench::near_limit_inputs(arms, probe, 12, &drawn);
  HybridController equal(arms, weighted(1e4, 1e4)), light(arms, weighted(1.0, 1.0)), heavy(arms, weighted(1.0, 1e4));
  const Matrix6 force_axes = Matrix6::Identity() - heavy.model().selection();
  const auto force_cost = [&](const HybridController& k) {  // ‖Ω̄ J δq̈‖²_Λ
    const ConstraintData& d = k.data().constraints;
    const Vector6 change = force_axes * (d.task_map * (k.data().tau_requested - d.tau_unconstrained));
    return change.dot(k.data().relative.op.inertia * change);
  };
  int compared = 0;
  for (const bench::CycleInput& in : inputs) {
    for (HybridController* k : {&equal, &light, &heavy}) {
      k->reset(in.q);
      if (in.posture.size() > 0) k->set_posture(in.posture);
      k->step(in.q, in.dq, in.ft, in.target, &in.absolute);
    }
    const Matrix6& inertia = equal.data().relative.op.inertia;
    EXPECT_LE((equal.data().constraints.task_metric - (1e4 - 1.0) * inertia).norm(), 1e-9 * 1e4 * inertia.norm());
    EXPECT_LE(light.data().constraints.task_metric.norm(), 0.0);
    const Matrix6& S = heavy.data().constraints.task_metric;
    EXPECT_LE((S * heavy.model().selection()).norm(), 1e-9 * S.norm()) << "the motion axes weigh 1";
    EXPECT_GE(Eigen::SelfAdjointEigenSolver<Matrix6>(0.5 * (S + S.transpose())).eigenvalues().minCoeff(),
              -1e-9 * S.norm());
    const ConstraintData& h = heavy.data().constraints;
    const MatrixX H = objective_matrix(h);
    const Eigen::Index n = H.rows();
    EXPECT_GE(Eigen::SelfAdjointEigenSolver<MatrixX>(H - h.inverse_inertia).eigenvalues().minCoeff(), -1e-9 * H.norm())
        << "H >= A^-1";
    if (light.data().constraints.status != qp::Status::optimal || h.status != qp::Status::optimal || n == 0) continue;
    ++compared;
    EXPECT_LE(force_cost(heavy), force_cost(light) * (1.0 + 1e-6) + 1e-12);
  }
  std::printf("compared the force axes' change at %d of %zu near-limit states\n", compared, inputs.size());
  EXPECT_GE(compared, 6);
}

TEST(ConstrainedLaw, SettingsAndErrors) {
  DualArm arms = make_dual_arm(load_dual_arm_setup(reference_setup()), ArmBackend::fast);
  HybridControllerConfig c = bench::bench_controller_config(arms);
  set_controller_setting(c, *find_controller_setting("constraint_joint_position"), true, 14);
  set_controller_setting(c, *find_controller_setting("constraint_position_margin_rad"), 0.1, 14);
  EXPECT_TRUE(c.constraints.joint_position);
  EXPECT_EQ(c.constraints.margin_rad, 0.1);
  // Without limits the model refuses; HybridController takes the URDF's.
  EXPECT_THROW(HybridControllerModel(arms.model(), c), Error);
  HybridController controller(arms, c);
  EXPECT_EQ(controller.model().config().constraints.joint_upper.size(), 14);
  c.constraints.margin_rad = 10.0;
  expect_refused(arms, c, "constraint_position_margin_rad", "a margin wider than the joint range");
  c.constraints.margin_rad = 0.1;
  c.constraints.task_force_weight = 0.5;
  expect_refused(arms, c, "constraint_task_force_weight", "a force axes' weight below 1");
  c.constraints.task_force_weight = 1e4;
  set_controller_setting(c, *find_controller_setting("constraint_position_approach_s"), 0.2, 14);
  EXPECT_EQ(c.constraints.approach_s, 0.2);
  EXPECT_THROW(set_controller_setting(c, *find_controller_setting("constraint_position_approach_s"), -1.0, 14), Error);
  c.constraints.approach_s = std::nan("");
  expect_refused(arms, c, "constraint_position_approach_s", "a non-finite approach time");
}

}  // namespace
}  // namespace reldyn
