#include "reldyn/identify/two_pass.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "reldyn/backends/arm_backend.hpp"
#include "reldyn/identify/identification_files.hpp"

namespace reldyn::identify {

namespace {

std::string fmt(const char* format, double value) {
  char buf[48];
  std::snprintf(buf, sizeof buf, format, value);
  return buf;
}

std::string share_text(double share) { return fmt("%.2g", share); }

// The first fit's estimator options: slower motion than the full pass, and the payload: the
// recorded torque holds the KRC's gravity with its load data, the fit's link model has no load.
// Without the payload's columns a 0.5 kg chain in A's gripper read as A2's rotor 6 × the truth and
// A4's viscous friction 14 × (the plant of tests/robot/test_emulated_identify.py at 125 Hz), and
// the full pass tracked with that reached 134 % of the velocity limits (through FRI: a safety stop).
EstimatorOptions first_fit_options(const FirstPassOptions& first, double period_s, bool hold_unmoved) {
  EstimatorOptions fit;
  fit.hold_unmoved_joints = hold_unmoved;
  fit.min_velocity = first.min_velocity;
  fit.payload = true;
  fit.decimation = std::max(1, static_cast<int>(std::lround(0.005 / period_s)));
  return fit;
}

}  // namespace

void check_first_pass_options(const FirstPassOptions& first) {
  if (!(std::isfinite(first.duration_s) && first.duration_s >= 0) || !(first.amplitude_share > 0 && first.amplitude_share <= 1) ||
      !(first.bandwidth_share > 0 && first.bandwidth_share <= 1) ||
      !(std::isfinite(first.min_velocity) && first.min_velocity >= 0)) {
    throw Error("identify: the first pass needs a duration >= 0 s, amplitude and bandwidth shares in (0, 1] and a minimum velocity >= 0 rad/s");
  }
}

std::string runaway_message(double t_s, const std::string& joint, double error_rad) {
  return "identify: the excitation ran away at t = " + fmt("%.3f", t_s) + " s (joint " + joint + "'s tracking error " +
         fmt("%.4g", error_rad) + " rad, above " + fmt("%.2g", kRunawayErrorRad) + " rad)";
}

ExcitationOptions first_pass_excitation(const ExcitationOptions& full, const FirstPassOptions& first) {
  ExcitationOptions small = full;
  small.duration_s = first.duration_s;
  small.fade_s = std::min(full.fade_s, 0.2 * first.duration_s);
  small.amplitude *= first.amplitude_share;
  small.velocity_share *= first.amplitude_share;
  small.acceleration_max *= first.amplitude_share;
  return small;
}

DriveTrain first_fit_drive(const ArmSetup& nominal_arm, const ArmEstimate& e) {
  DriveTrain d = nominal_arm.drive;
  d.armature = d.armature.cwiseMax(armature_factor(nominal_arm) * e.armature.value);
  d.viscous = e.viscous.value;
  d.coulomb = e.coulomb.value;
  // A joint its dry friction held still keeps the setup's viscous friction, and as Coulomb
  // friction at least the torque that held it.
  for (int i : e.unmoved) {
    d.viscous(i) = nominal_arm.drive.viscous(i);
    d.coulomb(i) = std::max(nominal_arm.drive.coulomb(i), e.coulomb.value(i));
  }
  return d;
}

PassSequence::PassSequence(const DualArmSetup& nominal, const ExcitationOptions& full, const TrackerBandwidth& bandwidth,
                           const FirstPassOptions& first, std::vector<double> retry_shares,
                           std::array<std::optional<DriveTrain>, 2> tracker_drive)
    : nominal_(nominal), full_(full), bandwidth_(bandwidth), first_(first), retry_shares_(std::move(retry_shares)),
      tracker_drive_(std::move(tracker_drive)) {
  check_excitation_options(full);
  check_first_pass_options(first);
  for (double share : retry_shares_) {
    if (!(share > 0 && share < 1)) throw Error("identify: a retry's share of the tracker's bandwidth must be in (0, 1)");
  }
  if (!(bandwidth.omega > 0) || !(bandwidth.wrist_omega > 0) || !(bandwidth.resonance_share > 0)) {
    throw Error("identify: the tracker's bandwidths and resonance share must be > 0");
  }
  plan(0, first.duration_s > 0, {});
  if (plan_.first) check_excitation_options(plan_.excitation);
}

void PassSequence::plan(int attempt, bool first, const std::array<std::optional<DriveTrain>, 2>& fitted) {
  plan_.attempt = attempt;
  plan_.first = first;
  // The last resort (hold_unmoved_) runs at the full bandwidth: the joints it is for are held by friction.
  const bool retry = attempt > 0 && !hold_unmoved_;
  plan_.attempt_share = retry ? retry_shares_[static_cast<std::size_t>(attempt - 1)] : 1.0;
  if (first) first_fit_failed_ = false;
  plan_.omega_share = plan_.attempt_share * (first ? first_.bandwidth_share : 1.0);
  plan_.excitation = first ? first_pass_excitation(full_, first_) : full_;
  for (std::size_t a = 0; a < 2; ++a) {
    const ArmSetup& arm = a == 0 ? nominal_.arm_A : nominal_.arm_B;
    plan_.fitted[a] = fitted[a].has_value();
    plan_.drive[a] = fitted[a] ? *fitted[a] : tracker_drive_[a] ? *tracker_drive_[a] : arm.drive;
    plan_.omega[a] = tracker_bandwidths(plan_.drive[a], arm.dof, plan_.omega_share * bandwidth_.omega,
                                        plan_.omega_share * bandwidth_.wrist_omega, bandwidth_.resonance_share);
  }
}

void PassSequence::record(const std::string& outcome, const std::string& message, double max_tracking_error_rad) {
  PassRecord r;
  r.attempt = plan_.attempt;
  r.first = plan_.first;
  r.bandwidth_share = plan_.omega_share;
  r.duration_s = plan_.excitation.duration_s;
  r.amplitude_rad = plan_.excitation.amplitude;
  r.fitted = plan_.fitted;
  r.outcome = outcome;
  r.message = message;
  r.max_tracking_error_rad = max_tracking_error_rad;
  passes_.push_back(r);
}

void PassSequence::completed(const ArmRecording& A, const ArmRecording& B, double max_tracking_error_rad) {
  if (done_) throw Error("identify: the passes are done already");
  record("completed", "", max_tracking_error_rad);
  if (!plan_.first) {
    done_ = true;
    return;
  }
  std::array<std::optional<DriveTrain>, 2> fitted;
  for (auto [arm, recording, drive] : {std::tuple{&nominal_.arm_A, &A, &fitted[0]}, std::tuple{&nominal_.arm_B, &B, &fitted[1]}}) {
    const auto model = make_arm_model(nominal_, *arm, ArmBackend::fast);
    try {
      *drive = first_fit_drive(*arm, estimate_arm(*model, *recording, first_fit_options(first_, recording->period_s, hold_unmoved_)));
    } catch (const Error&) {
      // this arm's tracker keeps the nominal model (a joint held by strong dry friction moved too little)
      first_fit_failed_ = true;
    }
  }
  plan(plan_.attempt, false, fitted);
}

std::string PassSequence::failed(const std::string& what, bool ran_away, double max_tracking_error_rad) {
  if (done_) throw Error("identify: the passes are done already");
  record(ran_away ? "ran away" : "failed", what, max_tracking_error_rad);
  if (plan_.first) {
    plan(plan_.attempt, false, {});
    return what + ": the full pass is tracked with the nominal model";
  }
  if (!ran_away) throw Error(what);
  const double share = plan_.attempt_share;
  if (static_cast<std::size_t>(plan_.attempt) >= retry_shares_.size()) {
    // The last resort: every share ran away with an arm tracked by the nominal model because its
    // first fit failed (plant 6 of docs/identification.md: light wrists that 2 N·m of dry friction
    // held still in the small pass, then lagged 0.2 rad behind the nominal feed-forward at every
    // share). Once more at full bandwidth, the first fit holding those joints.
    if (hold_unmoved_ || !first_fit_failed_ || first_.duration_s <= 0) {
      throw ExcitationRanAway(what + (share < 1 ? " at " + share_text(share) + " of the tracker's bandwidth" : std::string()));
    }
    hold_unmoved_ = true;
    plan(plan_.attempt + 1, true, {});
    return what + ": again at the full bandwidth, the first fit holding the joints dry friction kept still";
  }
  plan(plan_.attempt + 1, first_.duration_s > 0, {});
  return what + ": again at " + share_text(plan_.attempt_share) + " of the tracker's bandwidth";
}

}  // namespace reldyn::identify
