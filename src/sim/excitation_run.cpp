#include "reldyn/sim/excitation_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <string>

#include "reldyn/backends/arm_backend.hpp"
#include "reldyn/core/error.hpp"
#include "reldyn/experiment/controller_configuration.hpp"
#include "reldyn/identify/identification_files.hpp"
#include "reldyn/plant/plant.hpp"
#include "reldyn/plant/sensors.hpp"

namespace reldyn::sim {

using namespace reldyn::experiment;

namespace {

std::string fmt_share(double share) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2g", share);
  return buf;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// One arm's side of the run: its trajectory, tracker and the KRC's gravity model.
struct ArmPlay {
  ArmPlay(const DualArmSetup& nominal, const ArmSetup& nominal_arm, const DriveTrain& drive, const DualArmSetup& truth,
          const ArmSetup& true_arm, bool krc_gravity, const identify::ExcitationOptions& o, unsigned seed, const VectorX& omega)
      : tracker(make_arm_model(nominal, nominal_arm, ArmBackend::fast), drive, krc_gravity, omega),
        krc(make_arm_model(truth, true_arm, ArmBackend::fast)),
        excitation(krc->info().limits, identify::excitation_centre(krc->info().limits), o, seed),
        terms(krc->dof()), q_d(krc->dof()), dq_d(krc->dof()), ddq_d(krc->dof()), tau(krc->dof()) {}
  identify::JointTracker tracker;
  std::unique_ptr<ArmModel> krc;  // the robot controller's link model (FRI's gravity torques)
  identify::Excitation excitation;
  ArmTerms terms;
  VectorX q_d, dq_d, ddq_d, tau;
};

}  // namespace

PlantOptions excitation_plant(const Scenario& s) {
  PlantOptions o = s.plant;
  o.cabinet.enabled = false;
  if (o.stand.enabled) o.chain.enabled = o.stand.enabled = false;  // the chain lies on its stand: not carried
  o.robot_controller.stiffness = 0.0;  // torque control
  return o;
}

ExcitationRecord run_excitation(const Scenario& s, const ExcitationRunOptions& options) {
  identify::check_excitation_options(options.excitation);
  const PlantOptions po = excitation_plant(s);
  const DualArmSetup truth = load_dual_arm_setup(s.setup_path);
  const DualArmSetup nominal = controller_setup(s);
  Plant plant(truth, po);
  const bool krc = po.drive;
  const bool krc_gravity = krc && po.robot_controller.gravity;
  const int latency = krc ? po.robot_controller.latency_cycles : 0;
  const double rate = krc ? po.robot_controller.rate_hz : 1000.0;
  const double steps_per_cycle = 1.0 / (rate * po.timestep);
  if (std::abs(steps_per_cycle - std::round(steps_per_cycle)) > 1e-9 || steps_per_cycle < 1) {
    throw Error("identify: the control rate " + std::to_string(rate) + " Hz is not the plant rate divided by a whole number");
  }
  const int decimation = static_cast<int>(std::lround(steps_per_cycle));
  const DriveTrain& drive_A = options.tracker_drive_A ? *options.tracker_drive_A : nominal.arm_A.drive;
  const DriveTrain& drive_B = options.tracker_drive_B ? *options.tracker_drive_B : nominal.arm_B.drive;
  const auto bandwidths = [&](const DriveTrain& d, const ArmSetup& arm) {
    return identify::tracker_bandwidths(d, arm.dof, options.tracking_omega, options.wrist_omega, options.resonance_share);
  };
  ArmPlay A(nominal, nominal.arm_A, drive_A, truth, truth.arm_A, krc_gravity, options.excitation, options.seed,
            bandwidths(drive_A, nominal.arm_A));
  ArmPlay B(nominal, nominal.arm_B, drive_B, truth, truth.arm_B, krc_gravity, options.excitation, options.seed + 1,
            bandwidths(drive_B, nominal.arm_B));
  const TipLoad load_data = po.chain.enabled ? po.chain.load() : TipLoad{};  // the KRC's load data
  A.tracker.set_load(load_data);
  const int nA = A.krc->dof(), nB = B.krc->dof(), n = nA + nB;
  VectorX q0(n);
  q0 << A.excitation.centre(), B.excitation.centre();
  plant.set_state(q0, VectorX::Zero(n));
  plant.hold_still();
  JointLimits limits;
  limits.lower.resize(n), limits.upper.resize(n), limits.velocity.resize(n), limits.effort.resize(n);
  for (auto [arm, first, size] : {std::tuple{&A, 0, nA}, std::tuple{&B, nA, nB}}) {
    const JointLimits& l = arm->krc->info().limits;
    limits.lower.segment(first, size) = l.lower;
    limits.upper.segment(first, size) = l.upper;
    limits.velocity.segment(first, size) = l.velocity;
    limits.effort.segment(first, size) = l.effort;
  }
  SensorSpec sensor_spec = s.sensor;
  const int delay = sensor_spec.delay_cycles;
  const double dt = rate > 0 ? 1.0 / rate : 0.001;
  SimulatedSensors sensors(sensor_spec, n, dt);
  const long cycles = static_cast<long>(std::floor(options.excitation.duration_s * rate + 1e-9)) + 1;
  ExcitationRecord rec;
  rec.min_limit_distance = INFINITY;
  std::deque<VectorX> commands(static_cast<std::size_t>(latency), VectorX::Zero(n));  // the KRC's latency FIFO
  std::deque<VectorX> applied;  // the desired torques held over each cycle, for the measurement delay
  MatrixX q_rec(cycles, n), tau_rec(cycles, n), sensor_rec(cycles, n);
  VectorX command(n), desired(n), q_true(n), dq_true(n);
  const auto start = std::chrono::steady_clock::now();
  for (long k = 0; k < cycles; ++k) {
    const double t = k * dt;
    const Measurement& m = sensors.measure(plant);
    for (auto [arm, first] : {std::pair{&A, 0}, std::pair{&B, nA}}) {
      const int len = arm->krc->dof();
      arm->excitation.at(t, arm->q_d, arm->dq_d, arm->ddq_d);
      arm->tracker.step(m.q.segment(first, len), m.dq.segment(first, len), arm->q_d, arm->dq_d, arm->ddq_d, arm->tau);
      command.segment(first, len) = arm->tau;
    }
    plant.set_torque(command);
    // What the drives are asked for over this cycle: the command of `latency` cycles ago plus the
    // KRC's gravity at the true q now (the KRC reads its own encoders, undelayed).
    commands.push_back(command);
    const VectorX active = commands.front();
    commands.pop_front();
    plant.joint_state(q_true, dq_true);
    desired = active;
    if (krc_gravity) {
      for (auto [arm, first] : {std::pair{&A, 0}, std::pair{&B, nA}}) {
        const int len = arm->krc->dof();
        arm->krc->compute(q_true.segment(first, len), dq_true.segment(first, len), arm->terms);
        if (arm == &A && load_data.mass > 0) attach_tip_load(load_data, arm->krc->gravity(), dq_true.head(len), arm->terms);
        desired.segment(first, len) += arm->terms.gravity;
      }
    }
    applied.push_back(desired);
    if (static_cast<int>(applied.size()) > delay + 1) applied.pop_front();
    q_rec.row(k) = m.q.transpose();
    sensor_rec.row(k) = m.tau.transpose();  // msrJntTrq, read (and delayed) with q
    tau_rec.row(k) = applied.front().transpose();  // held while the measured q (delay cycles old) was true
    for (Eigen::Index j = 0; j < n; ++j) {
      const VectorX& qd = j < nA ? A.q_d : B.q_d;
      const Eigen::Index jj = j < nA ? j : j - nA;
      const double error = std::abs(qd(jj) - q_true(j));
      if (!(error <= 0.2)) {
        throw ExcitationRanAway("identify: the excitation ran away at t = " + std::to_string(t) + " s (joint " + plant.joint_names()[j] +
                    "'s tracking error " + std::to_string(error) + " rad, above 0.2 rad)");
      }
      rec.max_tracking_error = std::max(rec.max_tracking_error, error);
      rec.min_limit_distance = std::min({rec.min_limit_distance, q_true(j) - limits.lower(j), limits.upper(j) - q_true(j)});
      rec.max_velocity_ratio = std::max(rec.max_velocity_ratio, std::abs(dq_true(j)) / limits.velocity(j));
      rec.max_torque_ratio = std::max(rec.max_torque_ratio, std::abs(desired(j)) / limits.effort(j));
    }
    for (int step = 0; step < decimation; ++step) {
      plant.step();
      if (plant.tool_contact().in_contact) {
        throw Error("identify: the excitation touched something with the tool at t = " + std::to_string(plant.time()) +
                    " s: choose a smaller --amplitude");
      }
    }
    if (options.progress && k % 500 == 0) options.progress(static_cast<double>(k) / cycles);
  }
  rec.wall_s = seconds_since(start);
  if (options.progress) options.progress(1.0);
  // The first `delay` rows pair a measurement with a torque not yet applied: dropped.
  const long first = delay;
  for (auto [out, col, size] : {std::tuple{&rec.A, 0, nA}, std::tuple{&rec.B, nA, nB}}) {
    out->period_s = dt;
    out->q = q_rec.block(first, col, cycles - first, size);
    out->tau = tau_rec.block(first, col, cycles - first, size);
    out->tau_sensor = sensor_rec.block(first, col, cycles - first, size);
  }
  return rec;
}

namespace {

ExcitationRecord two_passes(const Scenario& s, const ExcitationRunOptions& options, const FirstPassOptions& first) {
  if (!(std::isfinite(first.duration_s) && first.duration_s >= 0) || !(first.amplitude_share > 0 && first.amplitude_share <= 1) ||
      !(first.bandwidth_share > 0 && first.bandwidth_share <= 1) ||
      !(std::isfinite(first.min_velocity) && first.min_velocity >= 0)) {
    throw Error("identify: the first pass needs a duration >= 0 s, amplitude and bandwidth shares in (0, 1] and a minimum velocity >= 0 rad/s");
  }
  if (first.duration_s == 0.0) return run_excitation(s, options);
  ExcitationRunOptions small = options;
  small.excitation.duration_s = first.duration_s;
  small.excitation.fade_s = std::min(options.excitation.fade_s, 0.2 * first.duration_s);
  small.excitation.amplitude *= first.amplitude_share;
  small.excitation.velocity_share *= first.amplitude_share;
  small.excitation.acceleration_max *= first.amplitude_share;
  small.tracking_omega *= first.bandwidth_share;
  small.wrist_omega *= first.bandwidth_share;
  small.progress = nullptr;
  // The first pass only informs the tracker: should it fail (a joint held by strong dry friction
  // moves too little at this size: Coulomb 2.4 N·m at A1), the full one is tracked with the nominal model.
  std::optional<ExcitationRecord> tried;
  try {
    tried = run_excitation(s, small);
  } catch (const Error&) {
    return run_excitation(s, options);
  }
  const ExcitationRecord& pass = *tried;
  const DualArmSetup nominal = controller_setup(s);
  identify::EstimatorOptions fit;
  fit.min_velocity = first.min_velocity;
  // The tip load too: without it A's recorded torque holds the load's gravity (the KRC's load
  // data), which the first fit read as friction (A2's Coulomb friction 16 N·m for 1.8).
  fit.payload = true;
  ExcitationRunOptions full = options;
  for (auto [arm, recording, drive] : {std::tuple{&nominal.arm_A, &pass.A, &full.tracker_drive_A},
                                       std::tuple{&nominal.arm_B, &pass.B, &full.tracker_drive_B}}) {
    const auto model = make_arm_model(nominal, *arm, ArmBackend::fast);
    fit.decimation = std::max(1, static_cast<int>(std::lround(0.005 / recording->period_s)));
    identify::ArmEstimate e;
    try {
      e = identify::estimate_arm(*model, *recording, fit);
    } catch (const Error&) {
      continue;  // this arm's tracker keeps the nominal model
    }
    // A tracker whose model is heavier than the plant tracks stiffer (rotors × 0.25 with the
    // nominal model: 0.02 rad), a lighter one softer (A7 with 14.5 × the nominal rotor lagged
    // 0.2 rad); the first fit's light rotors are its least certain (A7 on MuJoCo's soft dry
    // friction, docs/identification.md): the larger of the two.
    DriveTrain d = arm->drive;
    d.armature = d.armature.cwiseMax(identify::armature_factor(*arm) * e.armature.value);
    // The fitted friction is the total the command sees: the tracker's feed-forward wants that.
    d.viscous = e.viscous.value;
    d.coulomb = e.coulomb.value;
    *drive = d;
  }
  return run_excitation(s, full);
}

}  // namespace

ExcitationRecord run_two_pass_excitation(const Scenario& s, const ExcitationRunOptions& options, const FirstPassOptions& first) {
  for (double share : options.retry_bandwidth_shares) {
    if (!(share > 0 && share < 1)) throw Error("identify: a retry's share of the tracker's bandwidth must be in (0, 1)");
  }
  double share = 1.0;
  for (std::size_t attempt = 0;; ++attempt) {
    ExcitationRunOptions o = options;
    o.tracking_omega *= share;
    o.wrist_omega *= share;
    try {
      ExcitationRecord rec = two_passes(s, o, first);
      rec.bandwidth_share = share;
      return rec;
    } catch (const ExcitationRanAway& e) {
      if (attempt == options.retry_bandwidth_shares.size()) {
        throw ExcitationRanAway(e.what() + std::string(share < 1 ? " at " + fmt_share(share) + " of the tracker's bandwidth" : ""));
      }
      share = options.retry_bandwidth_shares[attempt];
      const std::string line = e.what() + std::string(": again at ") + fmt_share(share) + " of the tracker's bandwidth";
      if (options.note) {
        options.note(line);
      } else {
        std::fprintf(stderr, "reldyn: %s\n", line.c_str());
      }
    }
  }
}

}  // namespace reldyn::sim
