#include "reldyn/control/momentum_observer.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <string>

#include "reldyn/core/error.hpp"

namespace reldyn {

namespace {

constexpr double kCoulombVelocity = 0.02;  // rad/s, as the controller's friction compensation

// A per-joint vector: empty means `fallback` everywhere; otherwise its size and values are checked.
VectorX per_joint(const VectorX& v, int dof, double fallback, bool signed_values, const char* what) {
  if (v.size() == 0) return VectorX::Constant(dof, fallback);
  if (v.size() != dof) {
    throw Error(std::string("momentum observer: '") + what + "' has " + std::to_string(v.size()) + " values, expected " +
                std::to_string(dof));
  }
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v(i)) || (!signed_values && v(i) < 0.0)) {
      throw Error(std::string("momentum observer: '") + what + "' must be finite" + (signed_values ? "" : " and >= 0"));
    }
  }
  return v;
}

}  // namespace

MomentumObserverModel::MomentumObserverModel(int dof, const MomentumObserverSettings& s) : dof_(dof), settings_(s) {
  if (dof < 1) throw Error("momentum observer: the arm has no joints");
  if (!(s.rate_hz > 0.0) || !std::isfinite(s.rate_hz)) throw Error("momentum observer: 'rate_hz' must be > 0");
  gain_ = per_joint(s.gain, dof, MomentumObserverSettings::kDefaultGain, false, "gain");
  settings_.armature = per_joint(s.armature, dof, 0.0, true, "armature");
  settings_.viscous = per_joint(s.viscous, dof, 0.0, false, "viscous");
  settings_.coulomb = per_joint(s.coulomb, dof, 0.0, false, "coulomb");
  settings_.gain = gain_;
  decay_ = (-gain_.array() / s.rate_hz).exp().matrix();
}

MomentumObserverData::MomentumObserverData(const MomentumObserverModel& model)
    : residual(VectorX::Zero(model.dof())),
      momentum(VectorX::Zero(model.dof())),
      inertia_previous(MatrixX::Zero(model.dof(), model.dof())),
      dq_previous(VectorX::Zero(model.dof())),
      bias_previous(VectorX::Zero(model.dof())),
      inertia(MatrixX::Zero(model.dof(), model.dof())),
      bias(VectorX::Zero(model.dof())),
      rho(VectorX::Zero(model.dof())),
      delta(VectorX::Zero(model.dof())) {}

void reset_observer(MomentumObserverData& data) {
  data.residual.setZero();
  data.momentum.setZero();
  data.started = false;
  data.updates = 0;
}

void observe_external_torques(const MomentumObserverModel& model, const ArmTerms& terms,
                              const Eigen::Ref<const VectorX>& dq, const Eigen::Ref<const VectorX>& tau,
                              MomentumObserverData& data) {
  const int n = model.dof();
  if (terms.dof() != n || terms.inertia.rows() != n || dq.size() != n || tau.size() != n) {
    throw Error("momentum observer: terms, dq and tau must have the arm's " + std::to_string(n) + " joints");
  }
  if (!all_finite(dq) || !all_finite(tau) || !all_finite(terms.inertia) || !all_finite(terms.coriolis) ||
      !all_finite(terms.gravity)) {
    return;
  }
  const MomentumObserverSettings& s = model.settings();
  data.inertia = terms.inertia;
  data.inertia.diagonal() += s.armature;
  // h + g + f − τ of this reading: what the momentum's rate is, short of τ_ext.
  data.bias = terms.coriolis + terms.gravity - tau;
  data.bias += s.viscous.cwiseProduct(dq);
  for (int i = 0; i < n; ++i) {
    if (s.coulomb(i) != 0.0) data.bias(i) += s.coulomb(i) * std::tanh(dq(i) / kCoulombVelocity);
  }
  data.momentum.noalias() = data.inertia * dq;
  if (data.started) {
    // ρ = M̄ Δq̇ / T + mean(h + g + f − τ), M̄ the period's mean inertia (see the header).
    const double rate = s.rate_hz;
    data.delta = (0.5 * rate) * (dq - data.dq_previous);
    data.rho.noalias() = data.inertia * data.delta;
    data.rho.noalias() += data.inertia_previous * data.delta;
    data.rho += 0.5 * (data.bias + data.bias_previous);
    const VectorX& a = model.decay();
    data.residual = a.cwiseProduct(data.residual) + (VectorX::Ones(n) - a).cwiseProduct(data.rho);
  }
  data.inertia_previous = data.inertia;
  data.dq_previous = dq;
  data.bias_previous = data.bias;
  data.started = true;
  ++data.updates;
}

void remove_friction_uncertainty(const MomentumObserverModel& model, const Eigen::Ref<const VectorX>& dq,
                                 Eigen::Ref<VectorX> torques) {
  const int n = model.dof();
  if (dq.size() != n || torques.size() != n) {
    throw Error("friction uncertainty: dq and the torques must have the arm's " + std::to_string(n) + " joints");
  }
  const VectorX& coulomb = model.settings().coulomb;
  for (int i = 0; i < n; ++i) {
    const double band = coulomb(i) * (1.0 - std::abs(std::tanh(dq(i) / kCoulombVelocity)));
    const double t = torques(i);
    torques(i) = t > band ? t - band : (t < -band ? t + band : 0.0);
  }
}

ResidualLagData::ResidualLagData(const MomentumObserverModel& model)
    : value(VectorX::Zero(model.dof())), previous(VectorX::Zero(model.dof())) {}

void reset_residual_lag(ResidualLagData& data) {
  data.value.setZero();
  data.started = false;
}

void lag_as_residual(const MomentumObserverModel& model, const Eigen::Ref<const VectorX>& torque, ResidualLagData& data) {
  if (torque.size() != model.dof() || data.value.size() != model.dof()) {
    throw Error("residual lag: the torque must have the arm's " + std::to_string(model.dof()) + " joints");
  }
  if (!all_finite(torque)) return;
  if (data.started) {
    const VectorX& a = model.decay();
    for (int i = 0; i < model.dof(); ++i) {
      data.value(i) = a(i) * data.value(i) + (1.0 - a(i)) * 0.5 * (torque(i) + data.previous(i));
    }
  }
  data.previous = torque;
  data.started = true;
}

void contact_forces(const Eigen::Ref<const MatrixX>& J, const Eigen::Ref<const VectorX>& tau_ext, double damping,
                    Eigen::Ref<VectorX> forces) {
  const Eigen::Index m = J.rows(), k = J.cols();
  if (m < 1 || m > 6 || k > tau_ext.size() || forces.size() != m) {
    throw Error("contact forces: the contact Jacobian must have 1 to 6 rows and at most the arm's joints, forces its rows");
  }
  if (!(damping >= 0.0)) throw Error("contact forces: the damping must be >= 0");
  if (m == 6) {  // a wrench, or two point forces: fixed-size algebra
    Matrix6 gram6;
    gram6.noalias() = J.lazyProduct(J.transpose());  // coefficient-wise: GEMM is slow at this size
    gram6.diagonal().array() += damping * damping;
    Vector6 projected6;
    projected6.noalias() = J * tau_ext.head(k);
    forces = gram6.ldlt().solve(projected6);
    return;
  }
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
  using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>;
  Small gram(m, m);
  gram.noalias() = J.lazyProduct(J.transpose());
  gram.diagonal().array() += damping * damping;
  SmallVector projected(m);
  projected.noalias() = J * tau_ext.head(k);
  const Eigen::LDLT<Small> solver(gram);
  forces = solver.solve(projected);
}

Vector6 external_wrench(const Eigen::Ref<const Matrix6X>& jacobian, const Eigen::Ref<const VectorX>& tau_ext,
                        double damping) {
  Vector6 wrench;
  contact_forces(jacobian, tau_ext, damping, wrench);
  return wrench;
}

}  // namespace reldyn
