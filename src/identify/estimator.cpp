#include "reldyn/identify/estimator.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "reldyn/core/error.hpp"

namespace reldyn::identify {

namespace {

constexpr int kLoadParameters = 10;

// I α as L(α) [Ixx, Ixy, Ixz, Iyy, Iyz, Izz].
Eigen::Matrix<double, 3, 6> inertia_map(const Vector3& v) {
  Eigen::Matrix<double, 3, 6> L;
  L << v.x(), v.y(), v.z(), 0, 0, 0,
       0, v.x(), 0, v.y(), v.z(), 0,
       0, 0, v.x(), 0, v.y(), v.z();
  return L;
}

// One 2nd-order Butterworth pass over x, starting at rest at x's first value.
VectorX biquad(const VectorX& x, double b0, double b1, double b2, double a1, double a2) {
  VectorX y(x.size());
  double x1 = x(0), x2 = x(0), y1 = x(0), y2 = x(0);
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    y(k) = b0 * x(k) + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
    x2 = x1, x1 = x(k), y2 = y1, y1 = y(k);
  }
  return y;
}

// The fit's parameter indices: armature, viscous, Coulomb, lag per joint, then the load's ten.
// The torque sensors' fit has no rotor (the sensor sits between the gear and the link): its
// first column is the sensor's offset instead; its lag is the sensor's filter.
// The command's fit with the torque sensors has the gear's compliance too (B/K per joint, the
// rotor's lead θ − q = τ_J / K).
struct Columns {
  int n = 0;
  bool drive = true;
  bool elastic = false;
  int armature(int i) const { return i; }
  int offset(int i) const { return i; }
  int viscous(int i) const { return n + i; }
  int coulomb(int i) const { return 2 * n + i; }
  int lag(int i) const { return 3 * n + i; }
  int compliance(int i) const { return 4 * n + i; }
  int load(int k) const { return (elastic ? 5 : 4) * n + k; }
  int count(bool payload) const { return (elastic ? 5 : 4) * n + (payload ? kLoadParameters : 0); }
};

// min ½ xᵀ N x − bᵀ x subject to x_j ≥ lower_j (lower_j = −∞: free), by a primal active set
// from the clipped unconstrained solution: each step solves the free variables with the bound
// ones held at their bounds, moves as far towards that solution as the bounds allow, and frees a
// bound variable whose multiplier says the objective falls off its bound. N positive definite
// (checked by the caller); finite in at most 4·size steps (each adds or drops one bound).
VectorX bounded_least_squares(const MatrixX& N, const VectorX& b, const VectorX& lower) {
  const Eigen::Index p = N.rows();
  VectorX x = Eigen::LDLT<MatrixX>(N).solve(b);
  std::vector<char> held(static_cast<std::size_t>(p), 0);
  for (Eigen::Index j = 0; j < p; ++j) {
    if (x(j) < lower(j)) x(j) = lower(j), held[j] = 1;
  }
  for (Eigen::Index iteration = 0; iteration < 4 * p + 4; ++iteration) {
    std::vector<Eigen::Index> free;
    for (Eigen::Index j = 0; j < p; ++j) {
      if (!held[j]) free.push_back(j);
    }
    const Eigen::Index f = static_cast<Eigen::Index>(free.size());
    MatrixX Nff(f, f);
    VectorX rhs(f);
    for (Eigen::Index a = 0; a < f; ++a) {
      rhs(a) = b(free[a]);
      for (Eigen::Index j = 0; j < p; ++j) {
        if (held[j]) rhs(a) -= N(free[a], j) * lower(j);
      }
      for (Eigen::Index c = 0; c < f; ++c) Nff(a, c) = N(free[a], free[c]);
    }
    const VectorX z = f > 0 ? VectorX(Eigen::LDLT<MatrixX>(Nff).solve(rhs)) : VectorX();
    double step = 1.0;
    Eigen::Index blocking = -1;
    for (Eigen::Index a = 0; a < f; ++a) {
      const Eigen::Index j = free[a];
      if (z(a) < lower(j) && x(j) - z(a) > 0) {
        const double s = (x(j) - lower(j)) / (x(j) - z(a));
        if (s < step) step = s, blocking = j;
      }
    }
    for (Eigen::Index a = 0; a < f; ++a) x(free[a]) += step * (z(a) - x(free[a]));
    if (blocking >= 0) {
      x(blocking) = lower(blocking), held[blocking] = 1;
      continue;
    }
    // Multipliers of the held bounds: the gradient N x − b; a negative one frees its variable.
    const VectorX gradient = N * x - b;
    Eigen::Index release = -1;
    double most = 0.0;
    for (Eigen::Index j = 0; j < p; ++j) {
      if (held[j] && gradient(j) < most) most = gradient(j), release = j;
    }
    if (release < 0) return x;
    held[release] = 0;
  }
  throw Error("identification: the bounded fit did not converge");
}

Estimate slice(const VectorX& x, const MatrixX& cov, int first, int size) {
  Estimate e;
  e.value = x.segment(first, size);
  e.std_error = cov.diagonal().segment(first, size).cwiseMax(0.0).cwiseSqrt();
  return e;
}

// Joint i's velocity at sample k by central differences of the filtered positions.
double velocity_at(const MatrixX& qf, Eigen::Index k, int i, double T) {
  const Eigen::Index N = qf.rows();
  const Eigen::Index a = std::max<Eigen::Index>(k - 1, 0), b = std::min(k + 1, N - 1);
  return b > a ? (qf(b, i) - qf(a, i)) / ((b - a) * T) : 0.0;
}

// Per sample: a filled-in sample lies within `guard` samples of it.
std::vector<char> near_filled_in(const ArmRecording& rec, Eigen::Index guard) {
  const auto N = static_cast<Eigen::Index>(rec.q.rows());
  std::vector<char> near(static_cast<std::size_t>(N), 0);
  if (rec.filled_in.empty()) return near;
  if (static_cast<Eigen::Index>(rec.filled_in.size()) != N) {
    throw Error("identification: the recording marks " + std::to_string(rec.filled_in.size()) +
                " samples as measured or filled in, it has " + std::to_string(N));
  }
  for (Eigen::Index k = 0; k < N; ++k) {
    if (!rec.filled_in[static_cast<std::size_t>(k)]) continue;
    const Eigen::Index from = std::max<Eigen::Index>(k - guard, 0), to = std::min(k + guard, N - 1);
    std::fill(near.begin() + from, near.begin() + to + 1, 1);
  }
  return near;
}

// Holds x_j = fixed_j (where finite) in the normal equations N x = b: the other rows see it as
// known, its own row says x_j = fixed_j.
void hold_fixed(const VectorX& fixed, MatrixX& N, VectorX& b) {
  for (Eigen::Index j = 0; j < fixed.size(); ++j) {
    if (!std::isfinite(fixed(j))) continue;
    b -= N.col(j) * fixed(j);
    N.row(j).setZero();
    N.col(j).setZero();
    N(j, j) = 1.0;
    b(j) = fixed(j);
  }
}

// Joints whose lag correlates with their rotor beyond `limit` (|ρ| of the fit's covariance) get
// the median of the other joints' lags, held in `fixed`; `spread` is those lags' standard
// deviation. False when none is tied (or no joint's lag is resolved to take it from).
bool tie_lags(const Columns& col, const VectorX& x, const MatrixX& correlation, double limit, VectorX& fixed, double& spread) {
  std::vector<int> tied;
  std::vector<double> resolved;
  for (int i = 0; i < col.n; ++i) {
    if (std::isfinite(fixed(col.lag(i)))) continue;  // held already (a joint that did not move)
    if (std::abs(correlation(col.armature(i), col.lag(i))) > limit) {
      tied.push_back(i);
    } else {
      resolved.push_back(x(col.lag(i)));
    }
  }
  if (tied.empty() || resolved.empty()) return false;
  std::vector<double> sorted = resolved;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t m = sorted.size();
  const double median = m % 2 ? sorted[m / 2] : 0.5 * (sorted[m / 2 - 1] + sorted[m / 2]);
  double mean = 0.0, ss = 0.0;
  for (double v : resolved) mean += v / static_cast<double>(m);
  for (double v : resolved) ss += (v - mean) * (v - mean);
  spread = m > 1 ? std::sqrt(ss / static_cast<double>(m - 1)) : 0.0;
  for (int i : tied) fixed(col.lag(i)) = median;
  return true;
}

// A joint that moved too little to be fitted (hold_unmoved_joints): its rotor at its bound (the
// sensors' fit: its offset at 0), no viscous friction, lag or compliance, and as Coulomb friction
// the largest torque that held it while it was slower than min_velocity (a lower bound of its dry
// friction: the tracker's feed-forward).
void hold_unmoved_joint(const Columns& col, int i, const VectorX& lower, const VectorX& y, const MatrixX& A,
                        const std::vector<int>& joint_of, double min_velocity, VectorX& fixed) {
  double held = 0.0;
  for (Eigen::Index r = 0; r < y.size(); ++r) {
    if (joint_of[static_cast<std::size_t>(r)] == i && std::abs(A(r, col.viscous(i))) < min_velocity) held = std::max(held, std::abs(y(r)));
  }
  fixed(col.armature(i)) = col.drive ? lower(col.armature(i)) : 0.0;
  fixed(col.viscous(i)) = 0.0;
  fixed(col.coulomb(i)) = held;
  fixed(col.lag(i)) = 0.0;
  if (col.elastic) fixed(col.compliance(i)) = 0.0;
}

}  // namespace

void check_estimator_options(const EstimatorOptions& o) {
  const auto fail = [](const std::string& m) { throw Error("identification: " + m); };
  if (!(std::isfinite(o.cutoff_hz) && o.cutoff_hz > 0)) fail("the filter cutoff must be > 0 Hz");
  if (!(std::isfinite(o.min_velocity) && o.min_velocity >= 0)) fail("the minimum velocity must be >= 0 rad/s");
  if (o.decimation < 1) fail("the decimation must be >= 1");
  if (!(std::isfinite(o.slow_guard_s) && o.slow_guard_s >= 0)) fail("the guard about slow samples must be >= 0 s");
  if (!(std::isfinite(o.filled_guard_s) && o.filled_guard_s >= 0)) fail("the guard about filled-in samples must be >= 0 s");
  if (!(std::isfinite(o.trim_s) && o.trim_s >= 0)) fail("the trimmed time must be >= 0 s");
  if (!(std::isfinite(o.min_armature) && o.min_armature > 0)) fail("the smallest rotor inertia must be > 0 kg·m²");
  if (!(o.lag_tie_correlation > 0 && o.lag_tie_correlation <= 1)) fail("the lag's tie correlation must be in (0, 1]");
}

MatrixX filtfilt_lowpass(const MatrixX& x, double period_s, double cutoff_hz) {
  if (!(cutoff_hz * period_s < 0.5)) {
    throw Error("identification: the filter cutoff " + std::to_string(cutoff_hz) + " Hz is not below the Nyquist frequency " +
                std::to_string(0.5 / period_s) + " Hz");
  }
  const double K = std::tan(M_PI * cutoff_hz * period_s);
  const double norm = 1.0 / (1.0 + std::sqrt(2.0) * K + K * K);
  const double b0 = K * K * norm, b1 = 2.0 * b0, b2 = b0;
  const double a1 = 2.0 * (K * K - 1.0) * norm, a2 = (1.0 - std::sqrt(2.0) * K + K * K) * norm;
  const Eigen::Index N = x.rows();
  // Padding by odd reflection of about three time constants damps the start transients.
  const Eigen::Index pad = std::min<Eigen::Index>(N - 1, static_cast<Eigen::Index>(std::ceil(3.0 / (cutoff_hz * period_s))));
  MatrixX y(N, x.cols());
  VectorX padded(N + 2 * pad);
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    const VectorX col = x.col(c);
    for (Eigen::Index k = 0; k < pad; ++k) {
      padded(k) = 2.0 * col(0) - col(pad - k);
      padded(N + pad + k) = 2.0 * col(N - 1) - col(N - 2 - k);
    }
    padded.segment(pad, N) = col;
    VectorX f = biquad(padded, b0, b1, b2, a1, a2);
    f.reverseInPlace();
    f = biquad(f, b0, b1, b2, a1, a2);
    f.reverseInPlace();
    y.col(c) = f.segment(pad, N);
  }
  return y;
}

void tip_load_regressor(const ArmTerms& terms, const Eigen::Ref<const VectorX>& dq, const Eigen::Ref<const VectorX>& ddq,
                        const Vector3& gravity, Eigen::Ref<MatrixX> Y) {
  const int n = terms.dof();
  if (dq.size() != n || ddq.size() != n || Y.rows() != n || Y.cols() != kLoadParameters) {
    throw Error("tip load regressor: q̇, q̈ must have the arm's dof, Y be dof x 10");
  }
  const Matrix3& R = terms.tip.rotation;
  const Vector6 acc = terms.jacobian * ddq + terms.jdot_qdot;
  const Vector3 w = R.transpose() * (terms.jacobian.bottomRows<3>() * dq);
  const Vector3 alpha = R.transpose() * acc.tail<3>();
  const Vector3 a = R.transpose() * (acc.head<3>() - gravity);
  // The wrench [f; n] (tip frame, about the tip origin) the tip applies to the load:
  // f = m a + α × mc + ω × (ω × mc), n = mc × a + I_O α + ω × (I_O ω).
  Eigen::Matrix<double, 6, kLoadParameters> W = Eigen::Matrix<double, 6, kLoadParameters>::Zero();
  W.block<3, 1>(0, 0) = a;
  W.block<3, 3>(0, 1) = skew(alpha) + skew(w) * skew(w);
  W.block<3, 3>(3, 1) = -skew(a);
  W.block<3, 6>(3, 4) = inertia_map(alpha) + skew(w) * inertia_map(w);
  Eigen::Matrix<double, 6, 6> to_base = Eigen::Matrix<double, 6, 6>::Zero();
  to_base.topLeftCorner<3, 3>() = R;
  to_base.bottomRightCorner<3, 3>() = R;
  Y.noalias() = terms.jacobian.transpose() * (to_base * W);
}

namespace {
// link_side: fit rec.tau_sensor with the sensor's offset in the rotor's place, else rec.tau.
ArmEstimate fit_arm(ArmModel& model, const ArmRecording& rec, const EstimatorOptions& o, bool link_side);
}  // namespace

ArmEstimate estimate_arm(ArmModel& model, const ArmRecording& rec, const EstimatorOptions& o) {
  check_estimator_options(o);
  ArmEstimate e = fit_arm(model, rec, o, false);
  EstimatorOptions used = o;
  // A load without mass has no first moment and no inertia either (a physically consistent load):
  // when the mass is not found (≤ 0.01 kg or within three standard errors), the fit is repeated
  // without the load, whose free inertia about A7's axis would otherwise take part of A7's rotor
  // (B's A7 rotor came out at 0 instead of 0.0063 kg·m² on rotors × 0.25).
  if (o.payload && !(e.mass.value(0) > 0.01 && e.mass.value(0) > 3.0 * e.mass.std_error(0))) {
    used.payload = false;
    e = fit_arm(model, rec, used, false);
  }
  if (rec.tau_sensor.size() != 0) {
    const ArmEstimate link = fit_arm(model, rec, used, true);
    e.link_viscous = link.viscous;
    e.link_coulomb = link.coulomb;
  }
  return e;
}

namespace {

ArmEstimate fit_arm(ArmModel& model, const ArmRecording& rec, const EstimatorOptions& o, bool link_side) {
  const int n = model.dof();
  const Eigen::Index N = rec.q.rows();
  const MatrixX& tau = link_side ? rec.tau_sensor : rec.tau;
  if (rec.q.cols() != n || tau.cols() != n || tau.rows() != N) {
    throw Error(std::string("identification: the recording") + (link_side ? "'s torque sensors have " : " has ") +
                std::to_string(tau.cols()) + " joints x " + std::to_string(tau.rows()) + " samples, the arm " + std::to_string(n) +
                " joints x " + std::to_string(N) + " samples of q");
  }
  if (!(rec.period_s > 0) || !rec.q.allFinite() || !tau.allFinite()) {
    throw Error("identification: the recording has a non-finite sample or period");
  }
  const Eigen::Index trim = static_cast<Eigen::Index>(std::lround(o.trim_s / rec.period_s));
  if (N < 2 * trim + 10 * o.decimation + 2) throw Error("identification: the recording (" + std::to_string(N) + " samples) is too short");
  // The torque held over [t_k−1, t_k) and [t_k, t_k+1) acts around t_k on average (the sensors
  // read at t_k, as q).
  MatrixX tau_at = tau;
  if (!link_side) {
    for (Eigen::Index k = 1; k < N; ++k) tau_at.row(k) = 0.5 * (tau.row(k) + tau.row(k - 1));
  }
  const MatrixX qf = filtfilt_lowpass(rec.q, rec.period_s, o.cutoff_hz);
  const MatrixX tf = filtfilt_lowpass(tau_at, rec.period_s, o.cutoff_hz);
  const double T = rec.period_s;
  // sign(q̇) through the same filter as the torque: the filtered torque's Coulomb part is a
  // smoothed step at each reversal, and so is this column.
  MatrixX sign(N, n);
  for (Eigen::Index k = 0; k < N; ++k) {
    for (int i = 0; i < n; ++i) {
      const double v = qf(std::min(k + 1, N - 1), i) - qf(std::max<Eigen::Index>(k - 1, 0), i);
      sign(k, i) = v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0);
    }
  }
  sign = filtfilt_lowpass(sign, T, o.cutoff_hz);
  // Per joint and sample: slower than min_velocity within slow_guard_s (a dilation of the slow samples).
  const Eigen::Index guard = static_cast<Eigen::Index>(std::lround(o.slow_guard_s / T));
  Eigen::Matrix<char, Eigen::Dynamic, Eigen::Dynamic> near_slow(N, n);
  for (int i = 0; i < n; ++i) {
    Eigen::Index last = -guard - 1;  // the latest slow sample so far
    for (Eigen::Index k = 0; k < N; ++k) {
      if (std::abs(velocity_at(qf, k, i, T)) < o.min_velocity) last = k;
      near_slow(k, i) = k - last <= guard;
    }
    last = N + guard + 1;
    for (Eigen::Index k = N - 1; k >= 0; --k) {
      if (std::abs(velocity_at(qf, k, i, T)) < o.min_velocity) last = k;
      near_slow(k, i) = near_slow(k, i) || last - k <= guard;
    }
  }

  const std::vector<char> near_fill = near_filled_in(rec, static_cast<Eigen::Index>(std::lround(o.filled_guard_s / T)));

  // The rotor moves as θ = q + τ_J / K: B θ̈ = B q̈ + (B/K) τ̈_J, from the sensors' torque.
  const bool elastic = !link_side && o.elastic_drive && rec.tau_sensor.size() != 0;
  const MatrixX sf = elastic ? filtfilt_lowpass(rec.tau_sensor, rec.period_s, o.cutoff_hz) : MatrixX();
  const Columns col{n, !link_side, elastic};
  const int p = col.count(o.payload);
  std::vector<Eigen::Index> samples;
  for (Eigen::Index k = std::max<Eigen::Index>(trim, 1); k < N - std::max<Eigen::Index>(trim, 1); k += o.decimation) samples.push_back(k);
  const Eigen::Index S = static_cast<Eigen::Index>(samples.size());
  MatrixX A = MatrixX::Zero(S * n, p);
  VectorX y(S * n);
  std::vector<char> used(static_cast<std::size_t>(S * n), 0);
  std::vector<int> joint_of(static_cast<std::size_t>(S * n));
  ArmTerms terms(n);
  MatrixX Y(n, kLoadParameters);
  VectorX dq(n), ddq(n);
  // τ̇_d, q⃛ and the sensors' τ⃛_J per fitted sample, for the lag's column
  MatrixX dtau_rows(S, n), jerk_rows(S, n), sensor_jerk_rows = MatrixX::Zero(S, n);
  ArmEstimate out;
  out.time.resize(S);
  out.measured.resize(S, n);
  for (Eigen::Index s = 0; s < S; ++s) {
    const Eigen::Index k = samples[static_cast<std::size_t>(s)];
    dq = (qf.row(k + 1) - qf.row(k - 1)).transpose() / (2.0 * T);
    ddq = (qf.row(k + 1) - 2.0 * qf.row(k) + qf.row(k - 1)).transpose() / (T * T);
    const VectorX q = qf.row(k).transpose();
    model.compute(q, dq, terms);
    const VectorX dtau = (tf.row(k + 1) - tf.row(k - 1)).transpose() / (2.0 * T);
    dtau_rows.row(s) = dtau.transpose();
    const Eigen::Index k2 = std::min(k + 2, N - 1), k_2 = std::max<Eigen::Index>(k - 2, 0);
    jerk_rows.row(s) = (qf.row(k2) - 2.0 * qf.row(k + 1) + 2.0 * qf.row(k - 1) - qf.row(k_2)) / (2.0 * T * T * T);
    if (elastic) sensor_jerk_rows.row(s) = (sf.row(k2) - 2.0 * sf.row(k + 1) + 2.0 * sf.row(k - 1) - sf.row(k_2)) / (2.0 * T * T * T);
    const VectorX lhs = tf.row(k).transpose() - (terms.inertia * ddq + terms.coriolis + terms.gravity);
    if (o.payload) tip_load_regressor(terms, dq, ddq, model.gravity(), Y);
    out.time(s) = k * T;
    out.measured.row(s) = lhs.transpose();
    for (int i = 0; i < n; ++i) {
      const Eigen::Index r = s * n + i;
      joint_of[static_cast<std::size_t>(r)] = i;
      A(r, col.drive ? col.armature(i) : col.offset(i)) = col.drive ? ddq(i) : 1.0;
      A(r, col.viscous(i)) = dq(i);
      A(r, col.coulomb(i)) = sign(k, i);
      if (elastic) A(r, col.compliance(i)) = (sf(k + 1, i) - 2.0 * sf(k, i) + sf(k - 1, i)) / (T * T);
      if (o.payload) A.row(r).segment(col.load(0), kLoadParameters) = Y.row(i);
      y(r) = lhs(i);
      used[static_cast<std::size_t>(r)] =
          std::abs(dq(i)) >= o.min_velocity && !near_slow(k, i) && !near_fill[static_cast<std::size_t>(k)];
    }
  }
  std::vector<int> per_joint(static_cast<std::size_t>(n), 0);
  for (Eigen::Index r = 0; r < S * n; ++r) per_joint[static_cast<std::size_t>(joint_of[r])] += used[r];
  // A joint the guard leaves too few rows (one held by strong dry friction most of the time) is
  // fitted without it.
  for (Eigen::Index r = 0; r < S * n; ++r) {
    const std::size_t i = static_cast<std::size_t>(joint_of[r]);
    if (per_joint[i] < 3 * p) {
      const std::size_t k = static_cast<std::size_t>(samples[static_cast<std::size_t>(r / n)]);
      used[r] = std::abs(A(r, col.viscous(joint_of[r]))) >= o.min_velocity && !near_fill[k];
    }
  }
  std::fill(per_joint.begin(), per_joint.end(), 0);
  for (Eigen::Index r = 0; r < S * n; ++r) per_joint[static_cast<std::size_t>(joint_of[r])] += used[r];
  // Three passes: equal weights, then each joint's rows divided by its residual spread. The lag
  // acts on the joint torque τ_J = τ_d − B q̈ − T τ̇_J, so its column is τ̇_J ≈ τ̇_d − B q⃛ with the
  // previous pass's B (τ̇_d alone would read T B q⃛ ≈ −T B ω² q̇ as viscous friction).
  // Physically consistent: a rotor has inertia (at least min_armature: the setup needs it > 0),
  // friction does not push, a payload's mass is not negative. The rest is free.
  VectorX lower = VectorX::Constant(p, -std::numeric_limits<double>::infinity());
  if (o.armature_floor.size() != 0 && o.armature_floor.size() != n) {
    throw Error("identification: the rotor inertia floor has " + std::to_string(o.armature_floor.size()) + " values, the arm " +
                std::to_string(n) + " joints");
  }
  for (int i = 0; i < n; ++i) {
    if (col.drive) lower(col.armature(i)) = std::max(o.min_armature, o.armature_floor.size() == n ? o.armature_floor(i) : 0.0);
    lower(col.viscous(i)) = lower(col.coulomb(i)) = 0.0;
    if (elastic) lower(col.compliance(i)) = 0.0;
  }
  if (o.payload) lower(col.load(0)) = 0.0;
  VectorX fixed = VectorX::Constant(p, std::numeric_limits<double>::quiet_NaN());
  for (int i = 0; i < n; ++i) {
    if (per_joint[static_cast<std::size_t>(i)] >= 3 * p) continue;
    if (!o.hold_unmoved_joints) {
      throw Error("identification: joint " + std::to_string(i + 1) + " moved faster than " + std::to_string(o.min_velocity) +
                  " rad/s in only " + std::to_string(per_joint[static_cast<std::size_t>(i)]) + " samples: a longer or larger excitation is needed");
    }
    hold_unmoved_joint(col, i, lower, y, A, joint_of, o.min_velocity, fixed);
    out.unmoved.push_back(i);
  }
  VectorX sigma = VectorX::Ones(n), x = VectorX::Zero(p);
  MatrixX cov(p, p), correlation(p, p);
  const auto passes = [&](const VectorX& held) {
    for (int pass = 0; pass < 3; ++pass) {
      for (Eigen::Index r = 0; r < S * n; ++r) {
        const int i = joint_of[r];
        A(r, col.lag(i)) = dtau_rows(r / n, i) - (col.drive ? x(col.armature(i)) * jerk_rows(r / n, i) : 0.0) -
                           (elastic ? x(col.compliance(i)) * sensor_jerk_rows(r / n, i) : 0.0);
      }
      MatrixX normal = MatrixX::Zero(p, p);
      VectorX rhs = VectorX::Zero(p);
      for (Eigen::Index r = 0; r < S * n; ++r) {
        if (!used[r]) continue;
        const double w = 1.0 / (sigma(joint_of[r]) * sigma(joint_of[r]));
        normal.selfadjointView<Eigen::Lower>().rankUpdate(A.row(r).transpose(), w);
        rhs += w * y(r) * A.row(r).transpose();
      }
      normal = normal.selfadjointView<Eigen::Lower>();
      hold_fixed(held, normal, rhs);
      const VectorX scale = normal.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
      const MatrixX scaled = scale.asDiagonal() * normal * scale.asDiagonal();
      const Eigen::SelfAdjointEigenSolver<MatrixX> eig(scaled, Eigen::EigenvaluesOnly);
      if (!(eig.eigenvalues()(0) > 1e-12 * eig.eigenvalues()(p - 1))) {
        throw Error("identification: the excitation does not separate the parameters (the fit is singular)");
      }
      const Eigen::LDLT<MatrixX> ldlt(scaled);
      x = scale.asDiagonal() * bounded_least_squares(scaled, scale.asDiagonal() * rhs, lower.cwiseQuotient(scale));
      correlation = ldlt.solve(MatrixX::Identity(p, p));
      cov = scale.asDiagonal() * correlation * scale.asDiagonal();
      for (Eigen::Index j = 0; j < p; ++j) {
        if (std::isfinite(held(j))) cov.row(j).setZero(), cov.col(j).setZero();
      }
      const VectorX d = correlation.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
      correlation = d.asDiagonal() * correlation * d.asDiagonal();
      VectorX ss = VectorX::Zero(n);
      for (Eigen::Index r = 0; r < S * n; ++r) {
        if (!used[r]) continue;
        const double e = y(r) - A.row(r).dot(x);
        ss(joint_of[r]) += e * e;
      }
      for (int i = 0; i < n; ++i) sigma(i) = std::max(std::sqrt(ss(i) / std::max(per_joint[static_cast<std::size_t>(i)], 1)), 1e-12);
    }
  };
  passes(fixed);
  // A lag the data cannot tell from its joint's rotor (A7: no gravity torque, a light rotor) is
  // the arm's: every drive has the same torque loop, and a lag off by δT reads as a rotor off by
  // −δT F_v (A7 on issue #27's grid: lags of −5 to +11 ms for 2.8, rotors −22 % to +42 %).
  double tied_spread = 0.0;
  if (col.drive && tie_lags(col, x, correlation, o.lag_tie_correlation, fixed, tied_spread)) passes(fixed);
  // The weighted residuals' variance (one per row, with the fit's degrees of freedom) scales cov.
  int rows = 0;
  double weighted = 0.0;
  VectorX ss = VectorX::Zero(n), lhs_ss = VectorX::Zero(n);
  for (Eigen::Index r = 0; r < S * n; ++r) {
    if (!used[r]) continue;
    const double e = y(r) - A.row(r).dot(x);
    const int i = joint_of[r];
    weighted += e * e / (sigma(i) * sigma(i));
    ss(i) += e * e;
    lhs_ss(i) += y(r) * y(r);
    ++rows;
  }
  cov *= weighted / std::max(rows - p, 1);
  out.rows = rows;
  if (col.drive) out.armature = slice(x, cov, col.armature(0), n);
  out.lag = slice(x, cov, col.lag(0), n);
  for (int i = 0; i < n; ++i) {
    if (std::isfinite(fixed(col.lag(i)))) out.lag.std_error(i) = tied_spread;  // the spread of the lags it was given
  }
  out.viscous = slice(x, cov, col.viscous(0), n);
  out.coulomb = slice(x, cov, col.coulomb(0), n);
  if (elastic) out.compliance = slice(x, cov, col.compliance(0), n);
  out.residual_rms.resize(n);
  out.torque_rms.resize(n);
  for (int i = 0; i < n; ++i) {
    out.residual_rms(i) = std::sqrt(ss(i) / std::max(per_joint[static_cast<std::size_t>(i)], 1));
    out.torque_rms(i) = std::sqrt(lhs_ss(i) / std::max(per_joint[static_cast<std::size_t>(i)], 1));
  }
  out.predicted = MatrixX(S, n);
  for (Eigen::Index r = 0; r < S * n; ++r) out.predicted(r / n, r % n) = A.row(r).dot(x);
  if (o.payload) {
    const int m = col.load(0);
    out.mass = slice(x, cov, m, 1);
    out.inertia_origin = slice(x, cov, m + 4, 6);
    const double mass = x(m);
    const Vector3 first = x.segment<3>(m + 1);
    out.com.value = mass != 0.0 ? VectorX(first / mass) : VectorX(VectorX::Zero(3));
    // com = mc / m to first order: J = [−mc/m², I/m].
    Eigen::Matrix<double, 3, 4> J;
    J.col(0) = -first / (mass * mass);
    J.rightCols<3>() = Matrix3::Identity() / mass;
    const Matrix3 cc = J * cov.block<4, 4>(m, m) * J.transpose();
    out.com.std_error = mass != 0.0 ? VectorX(cc.diagonal().cwiseMax(0.0).cwiseSqrt())
                                    : VectorX(VectorX::Constant(3, std::numeric_limits<double>::infinity()));
  } else {
    out.mass = {VectorX::Zero(1), VectorX::Zero(1)};
    out.com = {VectorX::Zero(3), VectorX::Zero(3)};
    out.inertia_origin = {VectorX::Zero(6), VectorX::Zero(6)};
  }
  return out;
}

}  // namespace

}  // namespace reldyn::identify
