#include "reldyn/identify/excitation.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "reldyn/core/error.hpp"

namespace reldyn::identify {

namespace {

void require(bool ok, const char* option, const char* what) {
  if (!ok) throw Error(std::string("excitation: ") + option + " " + what);
}

// The fade window w(t) and its first two derivatives: a quintic smooth step up over [0, fade],
// down over [T − fade, T], so that q, q̇ and q̈ start and end at rest.
void window(double t, double T, double fade, double& w, double& dw, double& ddw) {
  const double from_end = std::min(t, T - t);
  const double sign = t <= T - t ? 1.0 : -1.0;
  if (fade <= 0.0 || from_end >= fade) {
    w = 1.0, dw = ddw = 0.0;
    return;
  }
  const double s = std::max(from_end, 0.0) / fade;
  w = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
  dw = sign * 30.0 * s * s * (1.0 - s) * (1.0 - s) / fade;
  ddw = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / (fade * fade);
}

}  // namespace

void check_excitation_options(const ExcitationOptions& o) {
  require(std::isfinite(o.duration_s) && o.duration_s > 0, "duration", "must be > 0 s");
  require(std::isfinite(o.fade_s) && o.fade_s >= 0 && 2 * o.fade_s < o.duration_s, "fade",
          "must be >= 0 s and shorter than half the duration");
  require(std::isfinite(o.base_period_s) && o.base_period_s > 0, "base period", "must be > 0 s");
  require(o.harmonics >= 1 && o.harmonics <= 200, "harmonics", "must be 1..200");
  require(std::isfinite(o.amplitude) && o.amplitude > 0, "amplitude", "must be > 0 rad");
  require(std::isfinite(o.position_margin) && o.position_margin >= 0, "position margin", "must be >= 0 rad");
  require(std::isfinite(o.velocity_share) && o.velocity_share > 0 && o.velocity_share <= 1, "velocity share", "must be in (0, 1]");
  require(std::isfinite(o.acceleration_max) && o.acceleration_max > 0, "acceleration bound", "must be > 0 rad/s²");
}

VectorX excitation_centre(const JointLimits& limits) { return 0.5 * (limits.lower + limits.upper); }

Excitation::Excitation(const JointLimits& limits, const VectorX& centre, const ExcitationOptions& options, unsigned seed)
    : options_(options), centre_(centre) {
  check_excitation_options(options);
  const Eigen::Index n = centre.size();
  if (limits.lower.size() != n || limits.upper.size() != n || limits.velocity.size() != n) {
    throw Error("excitation: the centre has " + std::to_string(n) + " joints, the limits " + std::to_string(limits.lower.size()));
  }
  VectorX room(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    room(j) = std::min({options.amplitude, centre(j) - limits.lower(j) - options.position_margin,
                        limits.upper(j) - options.position_margin - centre(j)});
    if (!(room(j) > 0.0)) {
      throw Error("excitation: joint " + std::to_string(j + 1) + "'s centre " + std::to_string(centre(j)) +
                  " rad leaves no room inside its limits less the " + std::to_string(options.position_margin) + " rad margin");
    }
  }
  // Random coefficients (the same on every platform: the values come from the engine's raw
  // integers), then one scale per joint so that every bound holds over the whole trajectory.
  std::mt19937 engine(seed);
  const auto uniform = [&engine] { return static_cast<double>(engine()) / 4294967296.0 * 2.0 - 1.0; };
  sin_.resize(n, options.harmonics);
  cos_.resize(n, options.harmonics);
  for (Eigen::Index j = 0; j < n; ++j) {
    for (int l = 0; l < options.harmonics; ++l) {
      sin_(j, l) = uniform();
      cos_(j, l) = uniform();
    }
  }
  VectorX p, v, a;
  extremes(p, v, a);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double scale = std::min({room(j) / p(j), options.velocity_share * limits.velocity(j) / v(j), options.acceleration_max / a(j)});
    sin_.row(j) *= scale;
    cos_.row(j) *= scale;
  }
}

void Excitation::at(double t, Eigen::Ref<VectorX> q, Eigen::Ref<VectorX> dq, Eigen::Ref<VectorX> ddq) const {
  if (q.size() != dof() || dq.size() != dof() || ddq.size() != dof()) throw Error("excitation: output sizes must be the arm's dof");
  const double T = options_.duration_s;
  t = std::clamp(t, 0.0, T);
  double w, dw, ddw;
  window(t, T, options_.fade_s, w, dw, ddw);
  const double omega = 2.0 * M_PI / options_.base_period_s;
  for (Eigen::Index j = 0; j < dof(); ++j) {
    double d = 0.0, dd = 0.0, ddd = 0.0;
    for (int l = 0; l < options_.harmonics; ++l) {
      const double wl = omega * (l + 1);
      const double s = std::sin(wl * t), c = std::cos(wl * t);
      d += sin_(j, l) * s + cos_(j, l) * c;
      dd += wl * (sin_(j, l) * c - cos_(j, l) * s);
      ddd -= wl * wl * (sin_(j, l) * s + cos_(j, l) * c);
    }
    q(j) = centre_(j) + w * d;
    dq(j) = w * dd + dw * d;
    ddq(j) = w * ddd + 2.0 * dw * dd + ddw * d;
  }
}

void Excitation::extremes(VectorX& position, VectorX& velocity, VectorX& acceleration) const {
  const Eigen::Index n = dof();
  position = velocity = acceleration = VectorX::Zero(n);
  VectorX q(n), dq(n), ddq(n);
  const long samples = static_cast<long>(std::ceil(options_.duration_s / 0.005));
  for (long k = 0; k <= samples; ++k) {
    at(std::min(k * 0.005, options_.duration_s), q, dq, ddq);
    position = position.cwiseMax((q - centre_).cwiseAbs());
    velocity = velocity.cwiseMax(dq.cwiseAbs());
    acceleration = acceleration.cwiseMax(ddq.cwiseAbs());
  }
}

VectorX tracker_bandwidths(const DriveTrain& drive, int dof, double omega, double wrist_omega, double resonance_share) {
  VectorX w = VectorX::Constant(dof, omega);
  w.tail(std::min(dof, 3)).setConstant(wrist_omega);
  if (!drive.elastic() || drive.joint_stiffness.size() != dof || drive.armature.size() != dof) return w;
  for (int i = 0; i < dof; ++i) {
    if (drive.armature(i) > 0) w(i) = std::min(w(i), resonance_share * std::sqrt(drive.joint_stiffness(i) / drive.armature(i)));
  }
  return w;
}

namespace {
VectorX two_bandwidths(int n, double omega, double wrist_omega) {
  VectorX w = VectorX::Constant(n, omega);
  w.tail(std::min(n, 3)).setConstant(wrist_omega);
  return w;
}
}  // namespace

JointTracker::JointTracker(std::unique_ptr<ArmModel> model, const DriveTrain& drive, bool robot_adds_gravity, double omega,
                           double wrist_omega, double zeta)
    : JointTracker(std::move(model), drive, robot_adds_gravity, VectorX(), zeta) {
  const VectorX w = two_bandwidths(model_->dof(), omega, wrist_omega);
  if (!(w.minCoeff() > 0) || !w.allFinite()) throw Error("joint tracker: the bandwidths and damping must be > 0");
  kp_ = w.cwiseProduct(w);
  kd_ = 2.0 * zeta * w;
}

JointTracker::JointTracker(std::unique_ptr<ArmModel> model, const DriveTrain& drive, bool robot_adds_gravity, const VectorX& omega,
                           double zeta)
    : model_(std::move(model)), terms_(model_->dof()), armature_(drive.apparent_armature()), viscous_(drive.viscous), coulomb_(drive.coulomb),
      acc_(model_->dof()), robot_gravity_(robot_adds_gravity), zeta_(zeta) {
  const int n = model_->dof();
  const VectorX w = omega.size() == 0 ? two_bandwidths(n, 25.0, 30.0) : omega;
  if (w.size() != n) throw Error("joint tracker: one bandwidth per joint is needed");
  if (!(w.minCoeff() > 0) || !w.allFinite() || !(zeta > 0)) throw Error("joint tracker: the bandwidths and damping must be > 0");
  kp_ = w.cwiseProduct(w);
  kd_ = 2.0 * zeta * w;
  if (armature_.size() != model_->dof() || viscous_.size() != model_->dof()) {
    throw Error("joint tracker: the drive train's size differs from the arm's dof");
  }
}

TrackerTuning tracker_tuning(const DriveTrain& drive, const VectorX& omega) {
  return {drive.apparent_armature(), drive.viscous, drive.coulomb, omega};
}

void JointTracker::tune(const TrackerTuning& t) {
  const Eigen::Index n = model_->dof();
  if (t.armature.size() != n || t.viscous.size() != n || t.coulomb.size() != n || t.omega.size() != n) {
    throw Error("joint tracker: the tuning's size differs from the arm's dof");
  }
  if (!(t.omega.minCoeff() > 0) || !t.omega.allFinite()) throw Error("joint tracker: the bandwidths must be > 0");
  armature_ = t.armature;
  viscous_ = t.viscous;
  coulomb_ = t.coulomb;
  kp_ = t.omega.cwiseProduct(t.omega);
  kd_ = 2.0 * zeta_ * t.omega;
}

void JointTracker::set_load(const TipLoad& load) {
  check_tip_load(load);
  load_ = load;
}

void JointTracker::step(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq, const Eigen::Ref<const VectorX>& q_d,
                        const Eigen::Ref<const VectorX>& dq_d, const Eigen::Ref<const VectorX>& ddq_d, Eigen::Ref<VectorX> tau) {
  const int n = model_->dof();
  if (q_d.size() != n || dq_d.size() != n || ddq_d.size() != n || tau.size() != n) {
    throw Error("joint tracker: every vector must have the arm's " + std::to_string(n) + " entries");
  }
  model_->compute(q, dq, terms_);
  if (load_.mass > 0) attach_tip_load(load_, model_->gravity(), dq, terms_);
  acc_ = kp_.cwiseProduct(q_d - q) + kd_.cwiseProduct(dq_d - dq);
  tau = armature_.cwiseProduct(acc_);  // the feedback through the rotors' inertia too: light wrists track
  acc_ += ddq_d;
  tau.noalias() += terms_.inertia * acc_;
  tau += terms_.coriolis + armature_.cwiseProduct(ddq_d) + viscous_.cwiseProduct(dq_d);
  for (int i = 0; i < n; ++i) tau(i) += dq_d(i) > 0 ? coulomb_(i) : (dq_d(i) < 0 ? -coulomb_(i) : 0.0);
  if (!robot_gravity_) tau += terms_.gravity;
}

}  // namespace reldyn::identify
