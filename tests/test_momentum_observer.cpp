// The momentum observer on an LWR simulated with its own model (M q̈ + h + g = τ + τ_ext,
// integrated at 10 kHz, read at the control rate): τ_ext is recovered, free motion reads ~0, the
// contact estimates invert τ_ext = J_cᵀ f, and bad input is a clear error.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <functional>
#include <iostream>
#include <random>

#include "reldyn/backends/arm_backend.hpp"
#include "reldyn/control/collision_detector.hpp"
#include "reldyn/control/momentum_observer.hpp"
#include "reldyn/core/error.hpp"
#include "reldyn/experiment/external_force_estimate.hpp"
#include "test_support.hpp"

namespace reldyn::testing {
namespace {

// Arm A of the reference setup moved by a joint PD towards a moving posture (plus gravity
// compensation) and the external torque, integrated with semi-implicit Euler at 10 kHz; the
// observer reads (q̇, τ) at `rate_hz`.
struct ArmSimulation {
  explicit ArmSimulation(double rate_hz, double gain)
      : setup(load_dual_arm_setup(reference_setup())),
        arm(make_arm_model(setup, setup.arm_A, ArmBackend::fast)),
        terms(arm->dof()),
        model(arm->dof(), settings(rate_hz, gain)),
        data(model) {}

  static MomentumObserverSettings settings(double rate_hz, double gain) {
    MomentumObserverSettings s;
    s.rate_hz = rate_hz;
    if (gain > 0) s.gain = VectorX::Constant(7, gain);
    return s;
  }

  // Runs `seconds`; tau_ext(t) the external torque. Returns max |r − τ_ext(t)| after `settle` s.
  template <typename External>
  double run(double seconds, double settle, External tau_ext) {
    const int n = arm->dof();
    const double dt = 1e-4;
    const int every = static_cast<int>(std::lround(1.0 / (model.settings().rate_hz * dt)));
    VectorX q = VectorX::Constant(n, 0.4), dq = VectorX::Zero(n), tau(n);
    const VectorX q0 = q;
    double worst = 0.0;
    const long steps = std::lround(seconds / dt);
    for (long k = 0; k < steps; ++k) {
      const double t = k * dt;
      arm->compute(q, dq, terms);
      // The joint torque acting now (as a torque sensor reads it): a PD towards a moving posture.
      const VectorX target = q0 + 0.5 * std::sin(2.0 * t) * VectorX::Ones(n);  // ~1 rad/s joint motion
      tau = terms.gravity + 100.0 * (target - q) - 10.0 * dq;
      if (k % every == 0) {
        observe_external_torques(model, terms, dq, tau, data);
        if (on_reading) on_reading(t);
        // r_k describes the period before reading k: compare with τ_ext half a period earlier.
        if (t >= settle) worst = std::max(worst, (data.residual - tau_ext(t - 0.5 / model.settings().rate_hz)).cwiseAbs().maxCoeff());
      }
      const VectorX ddq = terms.inertia.lu().solve(tau + tau_ext(t) - terms.coriolis - terms.gravity);
      dq += dt * ddq;
      q += dt * dq;
    }
    return worst;
  }

  DualArmSetup setup;
  std::unique_ptr<ArmModel> arm;
  ArmTerms terms;
  MomentumObserverModel model;
  MomentumObserverData data;
  std::function<void(double)> on_reading;  // after each reading, with its time
};

TEST(MomentumObserver, FreeMotionReadsNearZero) {
  for (const double rate : {1000.0, 125.0}) {
    ArmSimulation sim(rate, 0.0);
    const double worst = sim.run(3.0, 0.2, [](double) { return VectorX::Zero(7); });
    // The torques moving the arm are ~10-60 N·m; the model explains them to < 0.02 N·m (0.003 measured).
    EXPECT_LT(worst, 0.02) << rate << " Hz";
  }
}

TEST(MomentumObserver, RecoversAConstantAndASlowExternalTorque) {
  VectorX constant(7);
  constant << 5.0, -8.0, 3.0, 4.0, -2.0, 1.0, 0.5;
  for (const double rate : {1000.0, 125.0}) {
    ArmSimulation sim(rate, 0.0);
    EXPECT_LT(sim.run(3.0, 0.3, [&](double) { return constant; }), 0.01 * constant.cwiseAbs().maxCoeff()) << rate;
    ArmSimulation slow(rate, 0.0);
    // A 0.5 Hz torque: the lag (1/K_O) costs 2π · 0.5 / K_O of its amplitude.
    EXPECT_LT(slow.run(3.0, 0.3, [&](double t) { return VectorX(constant * std::sin(M_PI * t)); }),
              0.1 * constant.cwiseAbs().maxCoeff())
        << rate;
  }
}

TEST(MomentumObserver, AStepSettlesWithTheConfiguredBandwidth) {
  // K_O = 200/s at 1 kHz: after 5 ms (one time constant) 63 % of a step, after 25 ms > 99 %.
  ArmSimulation sim(1000.0, 200.0);
  VectorX step = VectorX::Zero(7);
  step(1) = 20.0;
  double at_5ms = NAN;
  sim.run(0.5, 1.0, [&](double t) { return t >= 0.3 ? step : VectorX::Zero(7); });
  EXPECT_NEAR(sim.data.residual(1), 20.0, 0.3);
  ArmSimulation early(1000.0, 200.0);
  early.run(0.3055, 1.0, [&](double t) { return t >= 0.3 ? step : VectorX::Zero(7); });
  at_5ms = early.data.residual(1);
  EXPECT_NEAR(at_5ms, 20.0 * (1.0 - std::exp(-1.0)), 2.0);
}

TEST(MomentumObserver, AMeasuredContactLaggedAsTheResidualCancelsIt) {
  // A contact's torque measured elsewhere (an F/T sensor's Jᵀ f) steps to 20 N·m: taken out of r
  // raw it leaves most of the step for a few 1/K_O; lagged as r (lag_as_residual) only the
  // step's split within one period.
  for (const double rate : {1000.0, 125.0}) {
    ArmSimulation sim(rate, 0.0);
    ResidualLagData lag(sim.model);
    VectorX step = VectorX::Zero(7);
    step(3) = 20.0;
    const auto tau_ext = [&](double t) { return t >= 0.3 ? step : VectorX::Zero(7); };
    double raw = 0.0, lagged = 0.0;
    sim.on_reading = [&](double t) {
      lag_as_residual(sim.model, tau_ext(t), lag);
      raw = std::max(raw, (sim.data.residual - tau_ext(t)).cwiseAbs().maxCoeff());
      lagged = std::max(lagged, (sim.data.residual - lag.value).cwiseAbs().maxCoeff());
    };
    sim.run(0.6, 1.0, tau_ext);
    EXPECT_GT(raw, 10.0) << rate;
    EXPECT_LT(lagged, 0.1 * 20.0) << rate;
  }
  ArmSimulation sim(1000.0, 0.0);
  ResidualLagData lag(sim.model);
  EXPECT_THROW(lag_as_residual(sim.model, VectorX::Zero(6), lag), Error);
}

TEST(MomentumObserver, StableAtAnyGainAndRate) {
  // K_O T = 4 at 125 Hz: a forward-Euler observer diverges there; the exact lag settles at once.
  ArmSimulation sim(125.0, 500.0);
  VectorX constant = VectorX::Constant(7, 3.0);
  EXPECT_LT(sim.run(2.0, 0.3, [&](double) { return constant; }), 0.3);
}

// The detector on the observer's residual: a slow torque as large as a hand's or a push's raises
// no alarm; a collision-like one (20 N·m within 5 ms on joint 2) is detected within 10 ms at
// 1 kHz and within 3 cycles at 125 Hz.
TEST(CollisionDetector, FastTorquesAlarmSlowOnesDoNot) {
  for (const double rate : {1000.0, 125.0}) {
    ArmSimulation slow(rate, 0.0);
    const CollisionDetectorModel detector(7, CollisionDetectorSettings{rate, {}, 1.0});
    CollisionDetectorData quiet(detector);
    slow.on_reading = [&](double) { detect_collision(detector, slow.data.residual, quiet); };
    slow.run(3.0, 10.0, [](double t) {  // 15 N·m at 0.25 Hz on the shoulder, 5 N·m on the wrist
      VectorX tau = VectorX::Zero(7);
      tau(1) = 15.0 * std::sin(0.5 * M_PI * t);
      tau(5) = 5.0 * std::sin(0.5 * M_PI * t);
      return tau;
    });
    EXPECT_EQ(quiet.alarms, 0) << rate << " Hz, peak ratio " << quiet.peak_ratio;

    ArmSimulation hit(rate, 0.0);
    CollisionDetectorData alarm(detector);
    double detected = NAN;
    hit.on_reading = [&](double t) {
      detect_collision(detector, hit.data.residual, alarm);
      if (alarm.alarms > 0 && std::isnan(detected)) detected = t;
    };
    constexpr double kContact = 1.0;
    hit.run(1.2, 10.0, [](double t) {
      VectorX tau = VectorX::Zero(7);
      if (t >= kContact) tau(1) = 20.0 * std::min(1.0, (t - kContact) / 0.005);
      return tau;
    });
    ASSERT_FALSE(std::isnan(detected)) << rate << " Hz";
    EXPECT_LE(detected - kContact, rate > 500 ? 0.010 : 3.0 / rate + 1e-9) << rate << " Hz";
    EXPECT_GE(detected, kContact) << rate << " Hz";
    EXPECT_EQ(alarm.joint, 1);
  }
}

TEST(MomentumObserver, ContactForcesInvertTheJacobianTranspose) {
  std::mt19937 rng(5);
  const DualArmSetup setup = load_dual_arm_setup(reference_setup());
  auto arm = make_arm_model(setup, setup.arm_A, ArmBackend::fast);
  ArmTerms terms(arm->dof());
  arm->compute(random_configuration(*arm, rng, 0.6), VectorX::Zero(7), terms);
  const Vector6 wrench = (Vector6() << 10.0, -20.0, 5.0, 1.0, 0.5, -2.0).finished();
  const VectorX tau = terms.jacobian.transpose() * wrench;
  EXPECT_LT((external_wrench(terms.jacobian, tau, 1e-6) - wrench).norm(), 1e-6 * wrench.norm());
  // Two point forces: at the tip (all 7 joints) and at a point moved by the first 4 joints only.
  MatrixX stacked = MatrixX::Zero(6, 7);
  stacked.topRows(3) = terms.jacobian.topRows(3);
  stacked.bottomRows(3).leftCols(4) = random_vector(12, rng).reshaped(3, 4);
  const VectorX forces = (VectorX(6) << 15.0, 0.0, -10.0, 0.0, 0.0, 30.0).finished();
  VectorX estimate(6);
  contact_forces(stacked, stacked.transpose() * forces, 1e-6, estimate);
  EXPECT_LT((estimate - forces).norm(), 1e-5 * forces.norm());
  // A link before the tip: its first k columns only.
  Vector3 force(3.0, 4.0, 5.0);
  VectorX tau_link = VectorX::Zero(7);
  tau_link.head(4) = stacked.bottomRows(3).leftCols(4).transpose() * force;
  VectorX f3(3);
  contact_forces(stacked.bottomRows(3).leftCols(4), tau_link, 1e-6, f3);
  EXPECT_LT((f3 - force).norm(), 1e-5 * force.norm());
}

TEST(MomentumObserver, ATipFixturesForceIsLeftOutAndAForearmBlowIsNot) {
  // Experiment 2's door handle: a point force at A's TCP is explained away; a blow on A's forearm
  // (lwr_link_4) keeps part of its torque (what a tip force cannot produce): 18-70 % of its
  // largest joint torque at this pose, the price of an unmeasured fixture at the tip.
  const DualArmSetup setup = load_dual_arm_setup(reference_setup());
  const auto arm = make_arm_model(setup, setup.arm_A, ArmBackend::fast);
  ArmSetup chain = setup.arm_A;
  chain.tip_link = "lwr_link_4";
  const auto forearm = make_arm_model(setup, chain, ArmBackend::fast);
  const VectorX q = VectorX::Constant(7, 0.4), dq = VectorX::Zero(7);
  ArmTerms terms(7), forearm_terms(forearm->dof());
  arm->compute(q, dq, terms);
  forearm->compute(q.head(forearm->dof()), dq.head(forearm->dof()), forearm_terms);
  MatrixX scratch(3, 7);
  Vector3 fitted;
  const Vector3 handle(10.0, -20.0, 15.0);
  VectorX tau = terms.jacobian.topRows(3).transpose() * handle;
  const double before = tau.cwiseAbs().maxCoeff();
  experiment::remove_tip_point_force(terms, scratch, fitted, tau);
  std::cout << "tip force: " << before << " -> " << tau.cwiseAbs().maxCoeff() << " N·m\n";
  EXPECT_LT(tau.cwiseAbs().maxCoeff(), 0.02 * before);  // the damping λ's bias only
  EXPECT_LT((fitted - handle).norm(), 0.05 * handle.norm());
  for (int axis = 0; axis < 3; ++axis) {
    VectorX blow = VectorX::Zero(7);
    blow.head(forearm->dof()) = forearm_terms.jacobian.topRows(3).transpose() * (50.0 * Vector3::Unit(axis));
    VectorX left = blow;
    experiment::remove_tip_point_force(terms, scratch, fitted, left);
    std::cout << "forearm blow along " << axis << ": " << blow.cwiseAbs().maxCoeff() << " -> " << left.cwiseAbs().maxCoeff() << " N·m\n";
    EXPECT_GT(left.cwiseAbs().maxCoeff(), 0.15 * blow.cwiseAbs().maxCoeff()) << axis;
  }
}

TEST(MomentumObserver, FrictionTheModelCannotResolveIsNotAnExternalTorque) {
  // F_c tanh(q̇/v) (v = 0.02 rad/s) models Coulomb friction; the true friction is ±F_c in motion and
  // anything in [−F_c, F_c] at rest, so up to F_c (1 − |tanh(q̇/v)|) of a residual is the model's error.
  MomentumObserverSettings s;
  s.coulomb = VectorX::Zero(7);
  s.coulomb << 2.4, 2.4, 2.4, 2.4, 0.3, 0.3, 0.0;
  const MomentumObserverModel model(7, s);
  VectorX dq(7), tau(7);
  dq << 0.0, 0.0, 0.02, -1.0, 0.0, 0.0, 0.0;
  tau << 2.0, -3.0, 3.0, 3.0, 0.5, -0.1, 0.05;
  VectorX expected(7);
  const double band_at_v = 2.4 * (1.0 - std::tanh(1.0));
  expected << 0.0,                            // at rest, within the stiction band: no torque
      -0.6,                                   // beyond it: shrunk by F_c
      3.0 - band_at_v,                        // at q̇ = v the band is F_c (1 − tanh 1)
      3.0 - 2.4 * (1.0 - std::tanh(50.0)),    // fast: the model resolves the friction
      0.2, 0.0,                               // 0.3 N·m at rest
      0.05;                                   // no Coulomb friction modelled: untouched
  VectorX out = tau;
  remove_friction_uncertainty(model, dq, out);
  EXPECT_LT((out - expected).cwiseAbs().maxCoeff(), 1e-12) << out.transpose();
  EXPECT_NEAR(out(3), 3.0, 1e-12);
  VectorX wrong(6);
  EXPECT_THROW(remove_friction_uncertainty(model, dq, wrong), Error);
  EXPECT_THROW(remove_friction_uncertainty(model, VectorX::Zero(6), out), Error);
}

TEST(MomentumObserver, BadInputIsAClearError) {
  MomentumObserverSettings s;
  s.gain = VectorX::Constant(6, 50.0);
  EXPECT_THROW(MomentumObserverModel(7, s), Error);
  s.gain = VectorX::Constant(7, -1.0);
  EXPECT_THROW(MomentumObserverModel(7, s), Error);
  s.gain.resize(0);
  s.rate_hz = 0.0;
  EXPECT_THROW(MomentumObserverModel(7, s), Error);
  s.rate_hz = 1000.0;
  const MomentumObserverModel model(7, s);
  MomentumObserverData data(model);
  ArmTerms terms(6);
  EXPECT_THROW(observe_external_torques(model, terms, VectorX::Zero(7), VectorX::Zero(7), data), Error);
  VectorX forces(3);
  EXPECT_THROW(contact_forces(MatrixX::Zero(7, 7), VectorX::Zero(7), 0.01, forces), Error);
  EXPECT_THROW(contact_forces(MatrixX::Zero(3, 8), VectorX::Zero(7), 0.01, forces), Error);
  // A non-finite reading leaves the state as it was.
  ArmTerms good(7);
  good.inertia = MatrixX::Identity(7, 7);
  observe_external_torques(model, good, VectorX::Zero(7), VectorX::Zero(7), data);
  VectorX bad = VectorX::Zero(7);
  bad(2) = NAN;
  observe_external_torques(model, good, bad, VectorX::Zero(7), data);
  EXPECT_TRUE(all_finite(data.residual));
  EXPECT_EQ(data.updates, 1);
}

}  // namespace
}  // namespace reldyn::testing
