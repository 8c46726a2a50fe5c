// The identification (docs/identification.md): the tip load's regressor against the arm model's
// own load, the excitation's bounds, the estimator on exact synthetic torques (no simulator), and
// on the MuJoCo plant drawn across the drive-train ranges of issue #27 (seeded; a few short
// plants here, RELDYN_IDENTIFY_PLANTS=N for a longer grid, printed as a table, RELDYN_IDENTIFY_ONLY=i,j
// for some of its plants, RELDYN_IDENTIFY_SETUP=stiffness,motor,... with those values the setup's;
// RELDYN_IDENTIFY_SOFT_FRICTION=1 on MuJoCo's default dry friction, RELDYN_IDENTIFY_TRACKER_SHARE=F
// with the excitation tracker's bandwidths × F, RELDYN_IDENTIFY_DETAILS=1 printing each arm's fitted
// gear stiffness B/(B/K) against the plant's and its torque lags).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <random>

#include "reldyn/backends/arm_backend.hpp"
#include "reldyn/core/error.hpp"
#include "reldyn/experiment/scenario.hpp"
#include "reldyn/identify/estimator.hpp"
#include "reldyn/identify/excitation.hpp"
#include "reldyn/identify/identification_files.hpp"
#include "reldyn/identify/two_pass.hpp"
#include "reldyn/sim/excitation_run.hpp"
#include "test_support.hpp"

namespace reldyn {
namespace {

using testing::random_configuration;
using testing::reference_setup;
using testing::source_path;

TEST(TipLoadRegressor, EqualsTheModelsOwnTipLoad) {
  const DualArmSetup setup = load_dual_arm_setup(reference_setup());
  auto model = make_arm_model(setup, setup.arm_A, ArmBackend::fast);
  std::mt19937 rng(5);
  TipLoad load;
  load.mass = 1.7;
  load.com = Vector3(0.03, -0.02, 0.21);
  load.inertia << 0.02, 0.001, -0.002, 0.001, 0.015, 0.003, -0.002, 0.003, 0.01;
  // φ_L: the inertia about the tip origin, I_O = I_C + m (|c|² I − c cᵀ).
  const Matrix3 I = load.inertia + load.mass * (load.com.squaredNorm() * Matrix3::Identity() - load.com * load.com.transpose());
  VectorX phi(10);
  phi << load.mass, load.mass * load.com, I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2);
  for (int k = 0; k < 5; ++k) {
    const VectorX q = random_configuration(*model, rng);
    const VectorX dq = testing::random_vector(7, rng, 1.5), ddq = testing::random_vector(7, rng, 5.0);
    ArmTerms bare(7), loaded(7);
    model->compute(q, dq, bare);
    loaded = bare;
    attach_tip_load(load, model->gravity(), dq, loaded);
    const VectorX expected = (loaded.inertia - bare.inertia) * ddq + (loaded.coriolis - bare.coriolis) + (loaded.gravity - bare.gravity);
    MatrixX Y(7, 10);
    identify::tip_load_regressor(bare, dq, ddq, model->gravity(), Y);
    EXPECT_LT((Y * phi - expected).norm(), 1e-9 * (1.0 + expected.norm())) << "sample " << k;
  }
}

TEST(Excitation, StaysInsideItsBoundsStartsAndEndsAtRestAndIsSeeded) {
  const DualArmSetup setup = load_dual_arm_setup(reference_setup());
  auto model = make_arm_model(setup, setup.arm_A, ArmBackend::fast);
  const JointLimits& limits = model->info().limits;
  identify::ExcitationOptions o;
  o.duration_s = 12.0;
  const identify::Excitation e(limits, identify::excitation_centre(limits), o, 3), same(limits, identify::excitation_centre(limits), o, 3),
      other(limits, identify::excitation_centre(limits), o, 4);
  VectorX p, v, a;
  e.extremes(p, v, a);
  for (int j = 0; j < 7; ++j) {
    EXPECT_LE(p(j), o.amplitude + 1e-9);
    EXPECT_LE(v(j), o.velocity_share * limits.velocity(j) + 1e-9);
    EXPECT_LE(a(j), o.acceleration_max + 1e-9);
    EXPECT_GT(std::max({p(j) / o.amplitude, v(j) / (o.velocity_share * limits.velocity(j)), a(j) / o.acceleration_max}), 0.99)
        << "joint " << j + 1 << " is not scaled up to its binding bound";
  }
  VectorX q(7), dq(7), ddq(7), q2(7), dq2(7), ddq2(7);
  for (double t : {0.0, o.duration_s}) {
    e.at(t, q, dq, ddq);
    EXPECT_LT((q - e.centre()).norm() + dq.norm() + ddq.norm(), 1e-12) << "t = " << t;
  }
  e.at(5.0, q, dq, ddq);
  same.at(5.0, q2, dq2, ddq2);
  EXPECT_EQ(q, q2);
  other.at(5.0, q2, dq2, ddq2);
  EXPECT_GT((q - q2).norm(), 1e-3);
  identify::ExcitationOptions bad = o;
  bad.velocity_share = 1.5;
  EXPECT_THROW(identify::Excitation(limits, identify::excitation_centre(limits), bad, 1), Error);
  VectorX off = limits.upper;  // at the limit: no room
  EXPECT_THROW(identify::Excitation(limits, off, o, 1), Error);
}

// The exact joint torques of a drive train (rotor inertia B, viscous Fv and Coulomb Fc friction)
// and an optional tip load on the excitation, sampled at 1 kHz for N samples.
identify::ArmRecording exact_recording(ArmModel& model, const identify::Excitation& e, long N, const VectorX& B,
                                       const VectorX& Fv, const VectorX& Fc, const TipLoad* load) {
  identify::ArmRecording rec;
  rec.q.resize(N, 7);
  rec.tau.resize(N, 7);
  VectorX q(7), dq(7), ddq(7);
  ArmTerms t(7);
  for (long k = 0; k < N; ++k) {
    // The torque held over [t_k, t_k+1) acts at its middle: sample the truth there.
    e.at((k + 0.5) * 1e-3, q, dq, ddq);
    model.compute(q, dq, t);
    if (load) attach_tip_load(*load, model.gravity(), dq, t);
    VectorX tau = t.inertia * ddq + t.coriolis + t.gravity + B.cwiseProduct(ddq) + Fv.cwiseProduct(dq);
    for (int j = 0; j < 7; ++j) tau(j) += Fc(j) * (dq(j) > 0 ? 1.0 : -1.0);
    rec.tau.row(k) = tau.transpose();
    e.at(k * 1e-3, q, dq, ddq);
    rec.q.row(k) = q.transpose();
  }
  return rec;
}

// The joint torque sensors' exact reading at t_k of the same motion: the link's dynamics, the
// load and the link-side friction only (the rotor and the motor side act before the sensor),
// plus each sensor's offset.
void add_exact_sensor(identify::ArmRecording& rec, ArmModel& model, const identify::Excitation& e, const VectorX& Fv,
                      const VectorX& Fc, const VectorX& offset, const TipLoad* load) {
  const long N = rec.q.rows();
  rec.tau_sensor.resize(N, 7);
  VectorX q(7), dq(7), ddq(7);
  ArmTerms t(7);
  for (long k = 0; k < N; ++k) {
    e.at(k * 1e-3, q, dq, ddq);
    model.compute(q, dq, t);
    if (load) attach_tip_load(*load, model.gravity(), dq, t);
    VectorX tau = t.inertia * ddq + t.coriolis + t.gravity + Fv.cwiseProduct(dq) + offset;
    for (int j = 0; j < 7; ++j) tau(j) += Fc(j) * (dq(j) > 0 ? 1.0 : -1.0);
    rec.tau_sensor.row(k) = tau.transpose();
  }
}

// A known drive train and tip load on arm A of the reference setup, and a 20 s excitation of
// it: the exact-torque tests' truth.
struct KnownDriveTrain {
  DualArmSetup setup = load_dual_arm_setup(reference_setup());
  std::unique_ptr<ArmModel> model = make_arm_model(setup, setup.arm_A, ArmBackend::fast);
  identify::Excitation excitation = twenty_seconds(model->info().limits);
  VectorX B = (VectorX(7) << 0.8, 0.7, 0.4, 0.3, 0.12, 0.05, 0.03).finished();
  VectorX Fv = (VectorX(7) << 0.5, 0.9, 0.3, 0.6, 0.4, 0.2, 0.25).finished();
  VectorX Fc = (VectorX(7) << 1.2, 0.4, 0.8, 0.0, 2.0, 0.5, 0.3).finished();
  TipLoad load = known_load();

  static identify::Excitation twenty_seconds(const JointLimits& limits) {
    identify::ExcitationOptions o;
    o.duration_s = 20.0;
    return identify::Excitation(limits, identify::excitation_centre(limits), o, 11);
  }
  static TipLoad known_load() {
    TipLoad load;
    load.mass = 0.8;
    load.com = Vector3(0.01, 0.0, 0.15);
    load.inertia = Vector3(0.004, 0.004, 0.001).asDiagonal();
    return load;
  }
};

// Link- and motor-side friction of known values, the command seeing the motor side through a
// torque loop of gain K_T = 3 (f_m / 4) and the sensors the link side only (with offsets): the
// torque sensors' fit recovers the link side, and (total − link) × (1 + K_T) the motor side.
TEST(Estimator, SeparatesLinkAndMotorSideFrictionWithTheTorqueSensors) {
  KnownDriveTrain k;
  const auto& model = k.model;
  const identify::Excitation& e = k.excitation;
  const TipLoad& load = k.load;
  const double factor = 4.0;
  const VectorX& B = k.B;
  const VectorX& FvL = k.Fv;  // the link side
  const VectorX& FcL = k.Fc;
  VectorX FvM(7), FcM(7);
  FvM << 0.2, 0.0, 1.0, 0.5, 0.8, 0.3, 0.6;
  FcM << 1.0, 0.6, 0.0, 1.0, 0.4, 1.0, 0.2;
  const VectorX Fv = FvL + FvM / factor, Fc = FcL + FcM / factor;
  identify::ArmRecording rec = exact_recording(*model, e, 20001, B, Fv, Fc, &load);
  const identify::ArmEstimate without = identify::estimate_arm(*model, rec, identify::EstimatorOptions{});
  EXPECT_FALSE(identify::friction_separated(without));
  VectorX offset(7);
  offset << 0.7, -0.4, 0.0, 1.5, -0.2, 0.1, 0.3;
  add_exact_sensor(rec, *model, e, FvL, FcL, offset, &load);
  // The exact torques' drive is rigid: with the gear's compliance free the exact fit's A1 took up
  // 3.2e-5 s² (1.7e-5 is the setup's A1) and its motor-side viscous friction 0.12 for 0.20.
  identify::EstimatorOptions rigid;
  rigid.elastic_drive = false;
  const identify::ArmEstimate est = identify::estimate_arm(*model, rec, rigid);
  ASSERT_TRUE(identify::friction_separated(est));
  const identify::Estimate mv = identify::motor_friction(est.viscous, est.link_viscous, factor);
  const identify::Estimate mc = identify::motor_friction(est.coulomb, est.link_coulomb, factor);
  for (int j = 0; j < 7; ++j) {
    EXPECT_NEAR(est.viscous.value(j), Fv(j), 0.03 * Fv(j)) << "joint " << j + 1;
    EXPECT_NEAR(est.coulomb.value(j), Fc(j), std::max(0.03 * Fc(j), 0.01)) << "joint " << j + 1;
    EXPECT_NEAR(est.link_viscous.value(j), FvL(j), 0.03 * FvL(j)) << "joint " << j + 1;
    EXPECT_NEAR(est.link_coulomb.value(j), FcL(j), std::max(0.03 * FcL(j), 0.01)) << "joint " << j + 1;
    EXPECT_NEAR(mv.value(j), FvM(j), std::max(0.1 * FvM(j), 0.05)) << "joint " << j + 1;
    EXPECT_NEAR(mc.value(j), FcM(j), std::max(0.1 * FcM(j), 0.05)) << "joint " << j + 1;
    EXPECT_GT(est.link_viscous.std_error(j), 0.0);
    EXPECT_GE(mv.value(j), 0.0);
    EXPECT_GT(mv.std_error(j), est.link_viscous.std_error(j));
  }
  // The sensors' recording of another length is named, not fitted.
  identify::ArmRecording wrong = rec;
  wrong.tau_sensor.conservativeResize(100, 7);
  EXPECT_THROW(identify::estimate_arm(*model, wrong, {}), Error);
}

// Lost measurements, filled in as the robot loop's recorder does (q interpolated, the torques
// held): the rows the filter mixes them into are left out when the recording marks them, and the
// fit is then as without the loss. Unmarked, the same fills move the friction (one link-side
// viscous friction to its bound 0 when written; the check that the fills matter at all).
TEST(Estimator, LeavesOutTheRowsAboutFilledInSamples) {
  KnownDriveTrain k;
  identify::ArmRecording rec = exact_recording(*k.model, k.excitation, 20001, k.B, k.Fv, k.Fc, &k.load);
  add_exact_sensor(rec, *k.model, k.excitation, k.Fv, k.Fc, VectorX::Zero(7), &k.load);
  identify::EstimatorOptions rigid;
  rigid.elastic_drive = false;
  const identify::ArmEstimate clean = identify::estimate_arm(*k.model, rec, rigid);
  // 24 gaps of 32 ms (a hold-up of four 8 ms FRI cycles), spread over the 18 s between the trims.
  rec.filled_in.assign(static_cast<std::size_t>(rec.q.rows()), 0);
  for (long g = 0; g < 24; ++g) {
    const long first = 1500 + 710 * g, next = first + 32;
    for (long s = first; s < next; ++s) {
      const double w = static_cast<double>(s - first + 1) / static_cast<double>(next - first + 1);
      rec.q.row(s) = (1 - w) * rec.q.row(first - 1) + w * rec.q.row(next);
      rec.tau.row(s) = rec.tau.row(first - 1);
      rec.tau_sensor.row(s) = rec.tau_sensor.row(first - 1);
      rec.filled_in[static_cast<std::size_t>(s)] = 1;
    }
  }
  const identify::ArmEstimate marked = identify::estimate_arm(*k.model, rec, rigid);
  identify::ArmRecording unmarked_rec = rec;
  unmarked_rec.filled_in.clear();
  const identify::ArmEstimate unmarked = identify::estimate_arm(*k.model, unmarked_rec, rigid);
  double worst_marked = 0.0, worst_unmarked = 0.0;
  for (int j = 0; j < 7; ++j) {
    EXPECT_NEAR(marked.armature.value(j), clean.armature.value(j), 0.02 * k.B(j)) << "joint " << j + 1;
    EXPECT_NEAR(marked.viscous.value(j), clean.viscous.value(j), 0.02 * k.Fv(j)) << "joint " << j + 1;
    EXPECT_NEAR(marked.link_viscous.value(j), clean.link_viscous.value(j), 0.02 * k.Fv(j)) << "joint " << j + 1;
    EXPECT_NEAR(marked.link_coulomb.value(j), clean.link_coulomb.value(j), std::max(0.02 * k.Fc(j), 0.01)) << "joint " << j + 1;
    worst_marked = std::max(worst_marked, std::abs(marked.link_viscous.value(j) / k.Fv(j) - 1));
    worst_unmarked = std::max(worst_unmarked, std::abs(unmarked.link_viscous.value(j) / k.Fv(j) - 1));
  }
  EXPECT_LT(marked.rows, clean.rows);
  EXPECT_GT(worst_unmarked, 2.0 * worst_marked) << "the fills did not matter: the test cannot tell the guard's work";
  // A mark per sample, or none: another length is named.
  rec.filled_in.resize(100);
  EXPECT_THROW(identify::estimate_arm(*k.model, rec, rigid), Error);
}

// The exact torques of an elastic drive train: the rotor leads the link by τ_J / K, so the
// command holds B (q̈ + τ̈_J / K) beside the link's torque τ_J (which the sensors read); gears
// 0.3 × the setup's stiffness, no link-side Coulomb friction (its steps would kick the rotor).
// With the compliance column the fit recovers the rotors, friction and A1–A4's stiffness; without
// it the rotors and friction are off.
TEST(Estimator, RecoversAnElasticDriveTrainWithTheTorqueSensors) {
  KnownDriveTrain k;
  ArmModel& model = *k.model;
  const identify::Excitation& e = k.excitation;
  const long N = 20001;
  const double h = 1e-4;  // s, for τ̇_J and τ̈_J by central differences of the exact link torque
  VectorX K(7), Fc(7);
  K << 4500, 4500, 3000, 3000, 1800, 900, 900;
  Fc << 0.3, 0.1, 0.2, 0.0, 0.25, 0.1, 0.05;  // the motor side's, seen through the loop
  const auto link_torque = [&](double t) {
    VectorX q(7), dq(7), ddq(7);
    ArmTerms terms(7);
    e.at(t, q, dq, ddq);
    model.compute(q, dq, terms);
    attach_tip_load(k.load, model.gravity(), dq, terms);
    return VectorX(terms.inertia * ddq + terms.coriolis + terms.gravity + k.Fv.cwiseProduct(dq));
  };
  identify::ArmRecording rec;
  rec.q.resize(N, 7), rec.tau.resize(N, 7), rec.tau_sensor.resize(N, 7);
  VectorX q(7), dq(7), ddq(7);
  for (long i = 0; i < N; ++i) {
    const double t = (i + 0.5) * 1e-3;  // the torque held over [t_k, t_k+1) acts at its middle
    const VectorX tJ = link_torque(t), before = link_torque(t - h), after = link_torque(t + h);
    e.at(t, q, dq, ddq);
    VectorX tau = tJ + k.B.cwiseProduct(ddq + (after - 2.0 * tJ + before).cwiseQuotient(K) / (h * h));
    for (int j = 0; j < 7; ++j) tau(j) += Fc(j) * (dq(j) > 0 ? 1.0 : -1.0);
    rec.tau.row(i) = tau.transpose();
    e.at(i * 1e-3, q, dq, ddq);
    rec.q.row(i) = q.transpose();
    rec.tau_sensor.row(i) = link_torque(i * 1e-3).transpose();
  }
  const identify::ArmEstimate est = identify::estimate_arm(model, rec, identify::EstimatorOptions{});
  ASSERT_EQ(est.compliance.value.size(), 7);
  for (int j = 0; j < 7; ++j) {
    EXPECT_NEAR(est.armature.value(j), k.B(j), 0.02 * k.B(j)) << "joint " << j + 1;
    EXPECT_NEAR(est.viscous.value(j), k.Fv(j), 0.03 * k.Fv(j)) << "joint " << j + 1;
    EXPECT_NEAR(est.coulomb.value(j), Fc(j), std::max(0.03 * Fc(j), 0.01)) << "joint " << j + 1;
    // The stiffness within 20 % (A1 −16 %: the column's bias of about +3e-5 s², as on a rigid drive).
    if (j < 4) {
      EXPECT_NEAR(est.armature.value(j) / est.compliance.value(j), K(j), 0.2 * K(j)) << "joint " << j + 1;
    }
  }
  identify::EstimatorOptions rigid;
  rigid.elastic_drive = false;
  const identify::ArmEstimate off = identify::estimate_arm(model, rec, rigid);
  EXPECT_EQ(off.compliance.value.size(), 0);
  double worst = 0.0;  // the rigid fit's largest relative error of a rotor or a viscous friction
  for (int j = 0; j < 7; ++j) {
    worst = std::max({worst, std::abs(off.armature.value(j) / k.B(j) - 1), std::abs(off.viscous.value(j) / k.Fv(j) - 1)});
  }
  EXPECT_GT(worst, 0.1);
  std::printf("elastic drive: the rigid fit's largest rotor or viscous error %.1f %%\n", 100 * worst);
}

// Exact torques of a known drive train and payload on the excitation, sampled at 1 kHz: the
// estimator recovers them (the filter's small bias only).
TEST(Estimator, RecoversAKnownDriveTrainAndPayloadFromExactTorques) {
  KnownDriveTrain k;
  const auto& model = k.model;
  const identify::Excitation& e = k.excitation;
  const VectorX &B = k.B, &Fv = k.Fv, &Fc = k.Fc;
  const TipLoad& load = k.load;
  const long N = 20001;
  const identify::ArmRecording rec = exact_recording(*model, e, N, B, Fv, Fc, &load);
  const identify::ArmEstimate est = identify::estimate_arm(*model, rec, identify::EstimatorOptions{});
  for (int j = 0; j < 7; ++j) {
    EXPECT_NEAR(est.armature.value(j), B(j), 0.01 * B(j)) << "joint " << j + 1;
    EXPECT_NEAR(est.viscous.value(j), Fv(j), 0.03 * Fv(j)) << "joint " << j + 1;
    EXPECT_NEAR(est.coulomb.value(j), Fc(j), std::max(0.03 * Fc(j), 0.01)) << "joint " << j + 1;
    // 0.25 ms, a 12th of the drive's 3 ms: without the rows about each reversal (slow_guard_s),
    // which hold the Coulomb steps, A1's came out 0.22 ms.
    EXPECT_NEAR(est.lag.value(j), 0.0, 2.5e-4) << "joint " << j + 1;
  }
  EXPECT_NEAR(est.mass.value(0), load.mass, 0.01 * load.mass);
  EXPECT_LT((est.com.value - load.com).norm(), 0.005);
  // Bad input: a recording of another arm's size, one too short, a NaN.
  identify::ArmRecording wrong = rec;
  wrong.q.conservativeResize(N, 6);
  EXPECT_THROW(identify::estimate_arm(*model, wrong, {}), Error);
  identify::ArmRecording shortened;
  shortened.q = rec.q.topRows(100), shortened.tau = rec.tau.topRows(100);
  EXPECT_THROW(identify::estimate_arm(*model, shortened, {}), Error);
  identify::ArmRecording nan = rec;
  nan.tau(50, 3) = std::nan("");
  EXPECT_THROW(identify::estimate_arm(*model, nan, {}), Error);
}

// The fit is bounded (a rotor has inertia, friction does not push, a load's mass is not
// negative): torques of a drive train that breaks those bounds (A7's rotor and A4's Coulomb
// friction negative) give estimates at the bounds, and the other joints keep their accuracy.
TEST(Estimator, KeepsRotorsFrictionAndMassPhysical) {
  const DualArmSetup setup = load_dual_arm_setup(reference_setup());
  auto model = make_arm_model(setup, setup.arm_A, ArmBackend::fast);
  const JointLimits& limits = model->info().limits;
  identify::ExcitationOptions o;
  o.duration_s = 12.0;
  const identify::Excitation e(limits, identify::excitation_centre(limits), o, 5);
  VectorX B(7), Fv(7), Fc(7);
  B << 0.8, 0.7, 0.4, 0.3, 0.12, 0.05, -0.01;
  Fv << 0.5, 0.9, 0.3, 0.6, 0.4, 0.2, 0.25;
  Fc << 1.2, 0.4, 0.8, -0.3, 2.0, 0.5, 0.3;
  const identify::ArmRecording rec = exact_recording(*model, e, 12001, B, Fv, Fc, nullptr);
  identify::EstimatorOptions fit;
  const identify::ArmEstimate est = identify::estimate_arm(*model, rec, fit);
  EXPECT_DOUBLE_EQ(est.armature.value(6), fit.min_armature);
  EXPECT_DOUBLE_EQ(est.coulomb.value(3), 0.0);
  EXPECT_GE(est.mass.value(0), 0.0);
  EXPECT_TRUE(est.armature.std_error.allFinite());
  // A4's and A7's other values take up what their bounded one cannot (A4's viscous friction does):
  // the joints whose values are inside the bounds are held to the exact fit's accuracy.
  for (int j : {0, 1, 2, 4, 5}) {
    EXPECT_NEAR(est.armature.value(j), B(j), 0.01 * B(j)) << "joint " << j + 1;
    EXPECT_NEAR(est.viscous.value(j), Fv(j), 0.03 * Fv(j)) << "joint " << j + 1;
    EXPECT_NEAR(est.coulomb.value(j), Fc(j), std::max(0.03 * Fc(j), 0.01)) << "joint " << j + 1;
  }
  identify::EstimatorOptions bad;
  bad.min_armature = 0.0;
  EXPECT_THROW(identify::estimate_arm(*model, rec, bad), Error);
}

// A joint its dry friction holds still (A7 here, under a holding torque of up to 1.5 N·m) fails
// the fit by default; with hold_unmoved_joints (the two-pass excitation's last resort) it is held
// — rotor at its bound, Coulomb friction the largest torque that held it — and the others are
// fitted as if it were not there.
identify::ArmRecording a7_held_still(KnownDriveTrain& k) {
  ArmModel& model = *k.model;
  const long N = 20001;
  identify::ArmRecording rec;
  rec.q.resize(N, 7);
  rec.tau.resize(N, 7);
  VectorX q(7), dq(7), ddq(7);
  ArmTerms t(7);
  const double still = identify::excitation_centre(model.info().limits)(6);
  for (long i = 0; i < N; ++i) {
    k.excitation.at(i * 1e-3, q, dq, ddq);
    q(6) = still;
    rec.q.row(i) = q.transpose();
    const double at = (i + 0.5) * 1e-3;  // the torque held over [t_k, t_k+1) acts at its middle
    k.excitation.at(at, q, dq, ddq);
    q(6) = still, dq(6) = 0.0, ddq(6) = 0.0;
    model.compute(q, dq, t);
    VectorX tau = t.inertia * ddq + t.coriolis + t.gravity + k.B.cwiseProduct(ddq) + k.Fv.cwiseProduct(dq);
    for (int j = 0; j < 6; ++j) tau(j) += k.Fc(j) * (dq(j) > 0 ? 1.0 : -1.0);
    tau(6) += 1.5 * std::sin(2.0 * M_PI * 0.3 * at);  // what the dry friction held
    rec.tau.row(i) = tau.transpose();
  }
  return rec;
}

TEST(Estimator, HoldsAJointItsDryFrictionKeptStill) {
  KnownDriveTrain k;
  ArmModel& model = *k.model;
  const identify::ArmRecording rec = a7_held_still(k);
  identify::EstimatorOptions fit;
  fit.payload = false;
  EXPECT_THROW(identify::estimate_arm(model, rec, fit), Error);
  fit.hold_unmoved_joints = true;
  const identify::ArmEstimate est = identify::estimate_arm(model, rec, fit);
  ASSERT_EQ(est.unmoved, std::vector<int>{6});
  EXPECT_DOUBLE_EQ(est.armature.value(6), fit.min_armature);
  EXPECT_NEAR(est.coulomb.value(6), 1.5, 0.05);
  for (int j = 0; j < 6; ++j) {
    EXPECT_NEAR(est.armature.value(j), k.B(j), 0.01 * k.B(j)) << "joint " << j + 1;
    EXPECT_NEAR(est.viscous.value(j), k.Fv(j), 0.03 * k.Fv(j)) << "joint " << j + 1;
    EXPECT_NEAR(est.coulomb.value(j), k.Fc(j), std::max(0.03 * k.Fc(j), 0.01)) << "joint " << j + 1;
  }
}

// The pass sequence's last resort: every share ran away and an arm's first fit failed (A7 held
// still by dry friction): once more at the full bandwidth, its first fit holding A7 (Coulomb
// feed-forward at least the 1.5 N·m that held it); that attempt's runaway ends the sequence. A
// sequence whose first fits succeeded ends at the last share, as before.
TEST(PassSequence, RetriesAtFullBandwidthHoldingJointsDryFrictionKeptStill) {
  KnownDriveTrain k;
  const identify::ArmRecording still = a7_held_still(k);
  identify::FirstPassOptions first;
  identify::PassSequence passes(k.setup, identify::ExcitationOptions{}, identify::TrackerBandwidth{}, first, {0.6});
  passes.completed(still, still, 0.01);  // both first fits fail: the nominal tracker
  EXPECT_FALSE(passes.current().fitted[0]);
  passes.failed("ran away", true, 0.3);
  EXPECT_DOUBLE_EQ(passes.current().attempt_share, 0.6);
  passes.completed(still, still, 0.01);
  const std::string line = passes.failed("ran away", true, 0.3);
  EXPECT_NE(line.find("holding the joints"), std::string::npos) << line;
  EXPECT_TRUE(passes.current().first);
  EXPECT_EQ(passes.current().attempt, 2);
  EXPECT_DOUBLE_EQ(passes.current().attempt_share, 1.0);
  EXPECT_NEAR(passes.current().omega_share, first.bandwidth_share, 1e-12);
  passes.completed(still, still, 0.01);
  ASSERT_TRUE(passes.current().fitted[0]);
  EXPECT_GE(passes.current().drive[0].coulomb(6), 1.45);
  EXPECT_DOUBLE_EQ(passes.current().drive[0].viscous(6), k.setup.arm_A.drive.viscous(6));
  EXPECT_THROW(passes.failed("ran away", true, 0.3), identify::ExcitationRanAway);

  const identify::ArmRecording moving = exact_recording(*k.model, k.excitation, 20001, k.B, k.Fv, k.Fc, nullptr);
  identify::PassSequence fitted(k.setup, identify::ExcitationOptions{}, identify::TrackerBandwidth{}, first, {0.6});
  for (int attempt = 0; attempt < 2; ++attempt) {
    fitted.completed(moving, moving, 0.01);
    ASSERT_TRUE(fitted.current().fitted[0]);
    if (attempt == 0) fitted.failed("ran away", true, 0.3);
  }
  EXPECT_THROW(fitted.failed("ran away", true, 0.3), identify::ExcitationRanAway);
}

// A plant's drive train per joint, for both arms, and A's payload (the chain in its gripper).
struct PlantDraw {
  // per joint, the setup's meaning (rotor inertia, link-side and motor-side friction, gear stiffness)
  VectorX armature, viscous, coulomb, motor_viscous, motor_coulomb, joint_stiffness;
  double payload_mass = 0.3;
};

// The plant options of a draw: plant.drive_values, every value per joint (issue #27 item 1).
experiment::PlantOptions plant_options(const experiment::Scenario& s, const PlantDraw& d) {
  experiment::PlantOptions o = s.plant;
  o.drive_values.armature = d.armature;
  o.drive_values.viscous = d.viscous;
  o.drive_values.coulomb = d.coulomb;
  o.drive_values.motor_viscous = d.motor_viscous;
  o.drive_values.motor_coulomb = d.motor_coulomb;
  o.drive_values.joint_stiffness = d.joint_stiffness;
  o.chain.mass = d.payload_mass;
  // Dry friction that sticks (MuJoCo's default is viscous below 2.5 rad/s at the wrist);
  // RELDYN_IDENTIFY_SOFT_FRICTION=1 measures on MuJoCo's default.
  o.friction_timeconst = std::getenv("RELDYN_IDENTIFY_SOFT_FRICTION") ? 0.0 : 0.001;
  return o;
}

// Issue #27's ranges (models/README.md), each value of each joint drawn on its own: rotor inertia
// from 0.25 × nominal to 1.25 × Drake's estimate (3.38 / 3.38 / 3.38 / 3.38 / 1.32 / 1.16 /
// 1.16 kg·m²), log-uniform (the range spans up to 58×); viscous 0.2–1.0 N·m·s/rad and Coulomb
// 0–2.4 N·m link side; motor-side viscous and Coulomb 0–1.0; gear stiffness 0.3–3 × the setup's
// (log-uniform); A's payload 0.2–2 kg.
PlantDraw plant_draw(const DualArmSetup& setup, std::mt19937& rng) {
  const DriveTrain& drive = setup.arm_A.drive;
  VectorX drake(7);
  drake << 3.38, 3.38, 3.38, 3.38, 1.32, 1.16, 1.16;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto between = [&](double lo, double hi) { return lo + (hi - lo) * u(rng); };
  const auto log_between = [&](double lo, double hi) { return lo * std::pow(hi / lo, u(rng)); };
  PlantDraw d;
  for (VectorX* v : {&d.armature, &d.viscous, &d.coulomb, &d.motor_viscous, &d.motor_coulomb, &d.joint_stiffness}) v->resize(7);
  for (int j = 0; j < 7; ++j) {
    d.armature(j) = log_between(0.25 * drive.armature(j), 1.25 * drake(j));
    d.viscous(j) = between(0.2, 1.0);
    d.coulomb(j) = between(0.0, 2.4);
    d.motor_viscous(j) = between(0.0, 1.0);
    d.motor_coulomb(j) = between(0.0, 1.0);
    d.joint_stiffness(j) = log_between(0.3, 3.0) * drive.joint_stiffness(j);
  }
  d.payload_mass = between(0.2, 2.0);
  return d;
}

// RELDYN_IDENTIFY_SETUP=stiffness,motor,coulomb,viscous,payload: those values of every draw set
// back to the setup's (the payload to 0.3 kg), to find which drawn value an error comes with.
void keep_setup_values(const DualArmSetup& setup, PlantDraw& d) {
  const char* env = std::getenv("RELDYN_IDENTIFY_SETUP");
  if (!env) return;
  const std::string which = env;
  const DriveTrain& drive = setup.arm_A.drive;
  const auto has = [&](const char* key) { return which.find(key) != std::string::npos; };
  if (has("stiffness")) d.joint_stiffness = drive.joint_stiffness;
  if (has("motor")) d.motor_viscous = drive.motor_viscous, d.motor_coulomb = drive.motor_coulomb;
  if (has("coulomb")) d.coulomb = drive.coulomb;
  if (has("viscous")) d.viscous = drive.viscous;
  if (has("payload")) d.payload_mass = 0.3;
}

std::string joined(const VectorX& v) {
  std::string out;
  char buf[32];
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    std::snprintf(buf, sizeof buf, i ? " %.2f" : "%.2f", v(i));
    out += buf;
  }
  return out;
}

struct Misses {
  int count = 0;
  std::string text;
  void check(bool ok, const std::string& what) {
    if (ok) return;
    ++count;
    text += what + "\n";
  }
};

// Issue #27's targets on one arm: 10 % rotor inertia (A1–A4), 20 % (A5–A7), 15 % viscous,
// 20 % or 0.1 N·m Coulomb, 5 % payload mass (an arm without payload: 0.02 kg).
void check_arm(const char* arm, const ArmSetup& setup, const identify::ArmEstimate& e, const PlantDraw& d, double mass,
               double wrist_rotor_tolerance, Misses& m,
               std::string& row) {
  const double k = identify::armature_factor(setup);
  // The commanded torque sees the link-side friction plus the rotor's, reduced by the torque
  // loop to 1/(1 + K_T) (docs/identification.md): that sum is the truth the estimate is held to.
  const double through_loop = 1.0 / (1.0 + setup.drive.torque_loop.gain);
  const VectorX viscous = d.viscous + through_loop * d.motor_viscous;
  const VectorX coulomb = d.coulomb + through_loop * d.motor_coulomb;
  char buf[200];
  for (int j = 0; j < 7; ++j) {
    const double B = k * e.armature.value(j), Fv = e.viscous.value(j), Fc = e.coulomb.value(j);
    const double eB = B / d.armature(j) - 1, eV = Fv / viscous(j) - 1, eC = Fc - coulomb(j);
    std::snprintf(buf, sizeof buf, " %+5.1f/%+5.1f/%+5.2f", 100 * eB, 100 * eV, eC);
    row += buf;
    const std::string where = std::string(arm) + "A" + std::to_string(j + 1);
    m.check(std::abs(eB) <= (j < 4 ? 0.10 : wrist_rotor_tolerance), where + " armature " + std::to_string(B) + " for " + std::to_string(d.armature(j)));
    m.check(std::abs(eV) <= 0.15, where + " viscous " + std::to_string(Fv) + " for " + std::to_string(viscous(j)));
    m.check(std::abs(eC) <= std::max(0.1, 0.2 * coulomb(j)), where + " Coulomb " + std::to_string(Fc) + " for " + std::to_string(coulomb(j)));
  }
  // The link side alone (from the torque sensors) held to the same targets; the motor side
  // (what is left, × (1 + K_T)) is reported: its errors are the sum's and the link's, × (1 + K_T).
  m.check(identify::friction_separated(e), std::string(arm) + ": the torque sensors' fit is missing");
  if (!identify::friction_separated(e)) return;
  const identify::Estimate mv = identify::motor_friction(e.viscous, e.link_viscous, k);
  const identify::Estimate mc = identify::motor_friction(e.coulomb, e.link_coulomb, k);
  row += " | link V%/C, motor V/C (truth)";
  for (int j = 0; j < 7; ++j) {
    const double Fv = e.link_viscous.value(j), Fc = e.link_coulomb.value(j);
    const double eV = Fv / d.viscous(j) - 1, eC = Fc - d.coulomb(j);
    std::snprintf(buf, sizeof buf, " %+5.1f/%+5.2f,%.2f(%.2f)/%.2f(%.2f)", 100 * eV, eC, mv.value(j), d.motor_viscous(j), mc.value(j),
                  d.motor_coulomb(j));
    row += buf;
    const std::string where = std::string(arm) + "A" + std::to_string(j + 1);
    m.check(std::abs(eV) <= 0.15, where + " link viscous " + std::to_string(Fv) + " for " + std::to_string(d.viscous(j)));
    m.check(std::abs(eC) <= std::max(0.1, 0.2 * d.coulomb(j)), where + " link Coulomb " + std::to_string(Fc) + " for " + std::to_string(d.coulomb(j)));
  }
  if (std::getenv("RELDYN_IDENTIFY_DETAILS") && e.compliance.value.size() == 7) {
    row += " | K fit/true";
    for (int j = 0; j < 7; ++j) {
      std::snprintf(buf, sizeof buf, " %.0f/%.0f", e.armature.value(j) / std::max(e.compliance.value(j), 1e-12), d.joint_stiffness(j));
      row += buf;
    }
    row += " | lag ms";
    for (int j = 0; j < 7; ++j) {
      std::snprintf(buf, sizeof buf, " %.2f", 1e3 * e.lag.value(j));
      row += buf;
    }
  }
  const double em = e.mass.value(0) - mass;
  std::snprintf(buf, sizeof buf, " | m %+.3f kg", em);
  row += buf;
  m.check(std::abs(em) <= (mass > 0 ? 0.05 * mass : 0.02), std::string(arm) + " payload " + std::to_string(e.mass.value(0)) + " kg for " + std::to_string(mass));
}

// As `reldyn identify` does it (run_two_pass_excitation, the fit's rotor floor), on plants drawn
// across issue #27's ranges; RELDYN_IDENTIFY_PLANTS=N for the grid of docs/identification.md.
TEST(Identification, MeetsIssue27sTargetsOnDrawnPlants) {
  experiment::Scenario s = experiment::load_scenario(source_path("scenarios/chain_cleaning.yaml"));
  const DualArmSetup setup = load_dual_arm_setup(s.setup_path);
  const char* env = std::getenv("RELDYN_IDENTIFY_PLANTS");
  const int plants = env ? std::max(1, std::atoi(env)) : 3;
  const double duration = env ? 30.0 : 20.0;
  // Issue #27's targets, the wrists' rotors (A5–A7) at 20 %.
  const double wrist_rotor_tolerance = 0.20;
  std::mt19937 rng(2027);
  Misses misses;
  std::printf("plant: payload | per joint A1..A7 of arm A then B: error of armature %%/viscous %%/Coulomb N·m | payload error\n");
  for (int p = 0; p < plants; ++p) {
    PlantDraw d = plant_draw(setup, rng);
    const char* only = std::getenv("RELDYN_IDENTIFY_ONLY");  // e.g. "0,1,6": the other draws are skipped
    if (only && std::string("," + std::string(only) + ",").find("," + std::to_string(p) + ",") == std::string::npos) continue;
    keep_setup_values(setup, d);
    s.plant = plant_options(s, d);
    const VectorX& nominal = setup.arm_A.drive.armature;
    const VectorX& stiffness = setup.arm_A.drive.joint_stiffness;
    std::printf("%d: rotors × nominal [%s], viscous [%s], Coulomb [%s], motor viscous [%s], motor Coulomb [%s], "
                "stiffness × setup [%s], payload %.2f kg\n",
                p, joined(d.armature.cwiseQuotient(nominal)).c_str(), joined(d.viscous).c_str(), joined(d.coulomb).c_str(),
                joined(d.motor_viscous).c_str(), joined(d.motor_coulomb).c_str(),
                joined(d.joint_stiffness.cwiseQuotient(stiffness)).c_str(), d.payload_mass);
    std::fflush(stdout);
    sim::ExcitationRunOptions o;
    o.excitation.duration_s = duration;
    o.seed = static_cast<unsigned>(p + 1);
    if (const char* share = std::getenv("RELDYN_IDENTIFY_TRACKER_SHARE")) {  // to see what the tracker's bandwidth does
      o.tracking_omega *= std::atof(share);
      o.wrist_omega *= std::atof(share);
    }
    sim::ExcitationRecord rec;
    try {
      rec = sim::run_two_pass_excitation(s, o);
    } catch (const sim::ExcitationRanAway& e) {  // every bandwidth tried: this plant is not identified
      misses.check(false, "plant " + std::to_string(p) + ": " + e.what());
      std::printf("%d: not identified: %s\n", p, e.what());
      continue;
    }
    std::string row;
    for (auto [arm, arm_setup, recording, mass] : {std::tuple{"A", &setup.arm_A, &rec.A, d.payload_mass},
                                                   std::tuple{"B", &setup.arm_B, &rec.B, 0.0}}) {
      auto model = make_arm_model(setup, *arm_setup, ArmBackend::fast);
      identify::EstimatorOptions fit;
      fit.armature_floor = identify::prior_armature_floor(*arm_setup);
      identify::ArmEstimate e;
      try {
        e = identify::estimate_arm(*model, *recording, fit);
      } catch (const Error& ex) {  // e.g. a joint dry friction held too still to fit: a miss, not the grid's end
        misses.check(false, "plant " + std::to_string(p) + " arm " + arm + ": " + ex.what());
        row += std::string(" | ") + arm + " not fitted: " + ex.what();
        continue;
      }
      check_arm(arm, *arm_setup, e, d, mass, wrist_rotor_tolerance, misses, row);
    }
    std::printf("%d: %.2f kg |%s\n", p, d.payload_mass, row.c_str());
  }
  EXPECT_EQ(misses.count, 0) << misses.text;
}

// Both ends of issue #27's rotor range (0.25 × nominal, 1.25 × Drake's estimate: A7 at 14.5 ×
// nominal) on the sweeps' plant (viscous 0.5, Coulomb 0.3 N·m, MuJoCo's default dry friction):
// the two-pass excitation (a small pass with the nominal tracker, then the full one tracked with
// what it found, bandwidths below each drive's rotor mode) runs, the identified setup loads, and
// the rotors meet the targets — but for A7 at 0.25 × nominal, which unbounded below the range is
// only kept physical (above min_armature; docs/identification.md: MuJoCo's soft dry friction at
// the lightest joint) and with the range's floor (prior_armature_floor) comes out at most at it.
TEST(Identification, IdentifiesBothEndsOfTheRotorRange) {
  experiment::Scenario s = experiment::load_scenario(source_path("scenarios/chain_cleaning.yaml"));
  const DualArmSetup setup = load_dual_arm_setup(s.setup_path);
  VectorX drake(7);
  drake << 3.38, 3.38, 3.38, 3.38, 1.32, 1.16, 1.16;
  for (const bool heavy : {false, true}) {
    experiment::Scenario plant = s;
    plant.plant.viscous = 0.5;
    plant.plant.coulomb = 0.3;
    const VectorX truth = heavy ? VectorX(1.25 * drake) : VectorX(0.25 * setup.arm_A.drive.armature);
    if (heavy) {
      plant.plant.drive_values.armature = truth;
    } else {
      plant.plant.drive_scale.armature = 0.25;
    }
    sim::ExcitationRunOptions o;
    o.excitation.duration_s = 15.0;
    sim::FirstPassOptions first;
    first.duration_s = 8.0;
    const sim::ExcitationRecord rec = sim::run_two_pass_excitation(plant, o, first);
    identify::Identification id;
    id.source = heavy ? "1.25 x Drake" : "0.25 x nominal";
    for (auto [estimate, arm, recording] : {std::tuple{&id.A, &setup.arm_A, &rec.A}, std::tuple{&id.B, &setup.arm_B, &rec.B}}) {
      auto model = make_arm_model(setup, *arm, ArmBackend::fast);
      identify::EstimatorOptions fit;
      const VectorX floor = identify::prior_armature_floor(*arm);
      // Unbounded below the range, A7's rotor on the light plant comes out below it: it is only
      // kept physical (above min_armature). With the range's floor, at most at the floor.
      const identify::ArmEstimate free = identify::estimate_arm(*model, *recording, fit);
      fit.armature_floor = floor;
      *estimate = identify::estimate_arm(*model, *recording, fit);
      const double k = identify::armature_factor(*arm);
      for (int j = 0; j < 7; ++j) {
        EXPECT_GE(free.armature.value(j), fit.min_armature);
        EXPECT_GE(estimate->armature.value(j), floor(j) - 1e-12);
        if (!heavy && j == 6) continue;
        EXPECT_NEAR(k * free.armature.value(j), truth(j), (j < 4 ? 0.10 : 0.20) * truth(j)) << id.source << ", joint " << j + 1;
        EXPECT_NEAR(k * estimate->armature.value(j), truth(j), (j < 4 ? 0.10 : 0.20) * truth(j)) << id.source << ", joint " << j + 1;
      }
    }
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("reldyn_range_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const std::string path = (dir / "identified.yaml").string();
    std::ofstream(path) << identify::identified_setup_yaml(setup, id);
    EXPECT_NO_THROW(load_dual_arm_setup(path)) << id.source;
    std::filesystem::remove_all(dir);
  }
}

// A tracker that runs away is run again at the retry's lower bandwidth, and that is said; once
// the last share runs away too, the error says so. Here the plant's rotors are 1.25 × Drake's
// estimate, known to the tracker, without the bound below the rotor modes: at 25 / 30 rad/s the
// tracker runs away at A6 (0.67 of its 45 rad/s mode), at 0.6 of that it tracks.
TEST(Identification, RetriesARunawayAtALowerBandwidth) {
  experiment::Scenario s = experiment::load_scenario(source_path("scenarios/chain_cleaning.yaml"));
  const DualArmSetup setup = load_dual_arm_setup(s.setup_path);
  VectorX drake(7);
  drake << 3.38, 3.38, 3.38, 3.38, 1.32, 1.16, 1.16;
  s.plant.drive_values.armature = 1.25 * drake;
  sim::ExcitationRunOptions o;
  o.excitation.duration_s = 6.0;
  o.excitation.fade_s = 1.0;
  o.resonance_share = 100.0;
  DriveTrain known = setup.arm_A.drive;
  known.armature = 1.25 * drake;
  o.tracker_drive_A = o.tracker_drive_B = known;
  o.retry_bandwidth_shares = {0.6};
  std::vector<std::string> notes;
  o.note = [&](const std::string& line) { notes.push_back(line); };
  sim::FirstPassOptions first;
  first.duration_s = 0.0;
  const sim::ExcitationRecord rec = sim::run_two_pass_excitation(s, o, first);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("ran away"), std::string::npos) << notes[0];
  EXPECT_NE(notes[0].find("again at 0.6 of the tracker's bandwidth"), std::string::npos) << notes[0];
  EXPECT_DOUBLE_EQ(rec.bandwidth_share, 0.6);
  EXPECT_LT(rec.max_tracking_error, 0.1);
  o.retry_bandwidth_shares = {};
  notes.clear();
  EXPECT_THROW(sim::run_two_pass_excitation(s, o, first), sim::ExcitationRanAway);
  EXPECT_TRUE(notes.empty());
  o.retry_bandwidth_shares = {1.5};
  EXPECT_THROW(sim::run_two_pass_excitation(s, o, first), Error);
}

// identified.yaml loads with the setup reader and carries the estimates; identification.json
// has every value with its standard error.
TEST(Identification, WritesASetupTheReaderLoads) {
  experiment::Scenario s = experiment::load_scenario(source_path("scenarios/chain_cleaning.yaml"));
  sim::ExcitationRunOptions o;
  o.excitation.duration_s = 10.0;
  const sim::ExcitationRecord rec = sim::run_excitation(s, o);
  const DualArmSetup setup = load_dual_arm_setup(s.setup_path);
  identify::Identification id;
  id.source = "chain_cleaning.yaml";
  id.duration_s = 10.0;
  for (auto [estimate, arm, recording] : {std::tuple{&id.A, &setup.arm_A, &rec.A}, std::tuple{&id.B, &setup.arm_B, &rec.B}}) {
    auto model = make_arm_model(setup, *arm, ArmBackend::fast);
    *estimate = identify::estimate_arm(*model, *recording, identify::EstimatorOptions{});
  }
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("reldyn_identify_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "identified.yaml").string();
  std::ofstream(path) << identify::identified_setup_yaml(setup, id);
  const DualArmSetup loaded = load_dual_arm_setup(path);
  const double k = identify::armature_factor(setup.arm_A);
  EXPECT_LT((loaded.arm_A.drive.armature - k * id.A.armature.value).norm(), 1e-4);
  // With the torque sensors recorded: the link side in viscous/coulomb, the motor side in motor_*.
  ASSERT_TRUE(identify::friction_separated(id.B));
  EXPECT_LT((loaded.arm_B.drive.viscous - id.B.link_viscous.value).norm(), 1e-4);
  EXPECT_LT((loaded.arm_B.drive.coulomb - id.B.link_coulomb.value).norm(), 1e-4);
  EXPECT_LT((loaded.arm_B.drive.motor_coulomb - identify::motor_friction(id.B.coulomb, id.B.link_coulomb, k).value).norm(), 1e-4);
  EXPECT_LT((loaded.arm_A.drive.motor_viscous - identify::motor_friction(id.A.viscous, id.A.link_viscous, k).value).norm(), 1e-4);
  // Without them: the sum into viscous/coulomb, the motor side the setup's.
  identify::Identification sum = id;
  sum.A.link_viscous = sum.A.link_coulomb = sum.B.link_viscous = sum.B.link_coulomb = identify::Estimate{};
  std::ofstream(path) << identify::identified_setup_yaml(setup, sum);
  const DualArmSetup summed = load_dual_arm_setup(path);
  EXPECT_LT((summed.arm_B.drive.viscous - id.B.viscous.value).norm(), 1e-4);
  EXPECT_EQ(summed.arm_B.drive.motor_coulomb, setup.arm_B.drive.motor_coulomb);
  EXPECT_EQ(identify::identification_json(setup, sum).find("\"motor_viscous\""), std::string::npos);
  EXPECT_EQ(loaded.arm_A.drive.joint_stiffness, setup.arm_A.drive.joint_stiffness);  // the rest stays
  EXPECT_TRUE(loaded.arm_A.has_payload);
  EXPECT_NEAR(loaded.arm_A.payload.mass, 0.3, 0.015);
  EXPECT_FALSE(loaded.arm_B.has_payload);  // B carries nothing beyond its URDF
  const std::string json = identify::identification_json(setup, id);
  for (const char* key : {"\"armature\"", "\"std_error\"", "\"mass_kg\"", "\"com_m\"", "\"residual_rms_Nm\"", "\"motor_viscous\"",
                          "\"motor_coulomb\"", "\"commanded_coulomb\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
  std::filesystem::remove_all(dir);
}

// The setup reader's payload key: its errors name it.
TEST(Identification, SetupPayloadErrorsNameTheKey) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("reldyn_payload_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::string text = testing::file_text(reference_setup());
  const std::string models = std::filesystem::path(reference_setup()).parent_path().string() + "/";
  for (const char* urdf : {"lwr4_gripper.urdf", "lwr4_sponge.urdf"}) {
    const std::size_t at = text.find(std::string("urdf: ") + urdf);
    text.replace(at, 6 + std::string(urdf).size(), std::string("urdf: ") + models + urdf);
  }
  for (const auto& [payload, key] : {std::pair{"{mass: -1}", "arms.A.payload.mass"}, std::pair{"{com: [0, 0, 1]}", "mass"},
                                     std::pair{"{mass: 1, com: [0, 1]}", "arms.A.payload.com"},
                                     std::pair{"{mass: 1, inertia: [1, 2]}", "arms.A.payload.inertia"}}) {
    std::string bad = text;
    const std::size_t at = bad.find("base_link: lwr_base");
    bad.insert(at, std::string("payload: ") + payload + ", ");
    const std::string path = (dir / "setup.yaml").string();
    std::ofstream(path) << bad;
    try {
      load_dual_arm_setup(path);
      ADD_FAILURE() << payload << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace reldyn
