#include "reldyn/control/state_predictor.hpp"

#include <algorithm>
#include <cmath>

#include "reldyn/control/hybrid_controller.hpp"

namespace reldyn {

namespace {

constexpr double kMaxStepS = 0.008;  // one RK4 step per cycle at 125 Hz: 1e-12 rad from the truth (tests)

int ring_size(const StatePredictorSettings& s) { return s.delay_cycles > 0 ? s.delay_cycles + s.latency_cycles : 0; }

// q̈ of both arms at (q, q̇) under the joint torques tau (as the robot receives them).
bool acceleration(DualArm& arms, const StatePredictorSettings& s, const ModelTerms& model,
                  const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq,
                  const Eigen::Ref<const VectorX>& tau, StatePredictorData& d) {
  if (!compute_model_terms(arms, model, q, dq, d.terms_A, d.terms_B)) return false;
  const int nA = d.terms_A.dof(), nB = d.terms_B.dof(), n = nA + nB;
  compute_relative_kinematics(arms.model(), d.terms_A, d.terms_B, dq, d.relative);
  // The tool's contact on the robot: −J_Rᵀ f_R (f_R: the tool's wrench on the environment).
  d.tau.noalias() = -d.relative.jacobian.transpose() * d.wrench;
  d.tau += tau;
  d.tau.head(nA) -= d.terms_A.coriolis;
  d.tau.tail(nB) -= d.terms_B.coriolis;
  if (s.send_gravity) {  // otherwise the robot's controller adds g to what it receives
    d.tau.head(nA) -= d.terms_A.gravity;
    d.tau.tail(nB) -= d.terms_B.gravity;
  }
  if (s.viscous.size() == n) d.tau -= s.viscous.cwiseProduct(dq);
  if (s.coulomb.size() == n) {
    for (int i = 0; i < n; ++i) d.tau(i) -= s.coulomb(i) * std::tanh(dq(i) / kCoulombSmoothingVelocity);
  }
  d.llt_A.compute(d.terms_A.inertia);
  d.llt_B.compute(d.terms_B.inertia);
  d.ddq = d.tau;
  auto head = d.ddq.head(nA);
  auto tail = d.ddq.tail(nB);
  d.llt_A.solveInPlace(head);
  d.llt_B.solveInPlace(tail);
  return all_finite(d.ddq);
}

// One RK4 step of (q, q̇) by h under the torque tau.
bool rk4_step(DualArm& arms, const StatePredictorSettings& s, const ModelTerms& model, double h,
              const Eigen::Ref<const VectorX>& tau, StatePredictorData& d) {
  static constexpr double kStage[4] = {0.0, 0.5, 0.5, 1.0};
  for (int k = 0; k < 4; ++k) {
    if (k == 0) {
      d.q_stage = d.q;
      d.dq_stage = d.dq;
    } else {
      d.q_stage = d.q + (kStage[k] * h) * d.k_q[k - 1];
      d.dq_stage = d.dq + (kStage[k] * h) * d.k_dq[k - 1];
    }
    if (!acceleration(arms, s, model, d.q_stage, d.dq_stage, tau, d)) return false;
    d.k_q[k] = d.dq_stage;
    d.k_dq[k] = d.ddq;
  }
  d.q += (h / 6.0) * (d.k_q[0] + 2.0 * d.k_q[1] + 2.0 * d.k_q[2] + d.k_q[3]);
  d.dq += (h / 6.0) * (d.k_dq[0] + 2.0 * d.k_dq[1] + 2.0 * d.k_dq[2] + d.k_dq[3]);
  return all_finite(d.q) && all_finite(d.dq);
}

}  // namespace

StatePredictorData::StatePredictorData(const DualArm& arms, const StatePredictorSettings& s)
    : sent(MatrixX::Zero(arms.dof(), ring_size(s))),
      q(VectorX::Zero(arms.dof())),
      dq(VectorX::Zero(arms.dof())),
      terms_A(arms.arm_A().dof()),
      terms_B(arms.arm_B().dof()),
      relative(arms.model()),
      llt_A(arms.arm_A().dof()),
      llt_B(arms.arm_B().dof()),
      tau(VectorX::Zero(arms.dof())),
      ddq(VectorX::Zero(arms.dof())),
      q_stage(VectorX::Zero(arms.dof())),
      dq_stage(VectorX::Zero(arms.dof())),
      wrench(Vector6::Zero()) {
  for (int k = 0; k < 4; ++k) k_q[k] = k_dq[k] = VectorX::Zero(arms.dof());
}

void reset_state_predictor(StatePredictorData& d) {
  d.newest = -1;
  d.recorded = 0;
  d.sent.setZero();
}

void record_sent_torque(const StatePredictorSettings& s, const Eigen::Ref<const VectorX>& tau, StatePredictorData& d) {
  const int size = ring_size(s);
  if (size == 0 || tau.size() != d.sent.rows()) return;
  d.newest = (d.newest + 1) % size;
  d.sent.col(d.newest) = tau;
  d.recorded = std::min(d.recorded + 1, size);
}

bool predict_state(DualArm& arms, const StatePredictorSettings& s, const ModelTerms& model,
                   const ArmTerms& measured_A, const ArmTerms& measured_B, const Eigen::Ref<const VectorX>& q,
                   const Eigen::Ref<const VectorX>& dq, const Vector3& ft_force, const Vector3& ft_torque,
                   const Pose& sensor_in_tool, StatePredictorData& d) {
  d.q = q;
  d.dq = dq;
  const int size = ring_size(s);
  if (size == 0 || d.recorded < size || !all_finite(q) || !all_finite(dq)) return false;
  if (!all_finite(ft_force) || !all_finite(ft_torque)) return false;
  // f_R at the measured instant, held in {2} over the prediction.
  compute_relative_kinematics(arms.model(), measured_A, measured_B, dq, d.relative);
  d.wrench = relative_wrench_from_reading(FtReading{ft_force, ft_torque}, sensor_in_tool, d.relative.rotation);
  const double period = 1.0 / s.rate_hz;
  const int steps = std::max(1, static_cast<int>(std::ceil(period / kMaxStepS - 1e-9)));
  const double h = period / steps;
  // Cycle i after the measurement received the torque sent d + L − i cycles before this one.
  for (int i = 0; i < s.delay_cycles; ++i) {
    const int back = size - 1 - i;  // columns behind the newest
    const int column = ((d.newest - back) % size + size) % size;
    for (int step = 0; step < steps; ++step) {
      if (!rk4_step(arms, s, model, h, d.sent.col(column), d)) {
        d.q = q;
        d.dq = dq;
        return false;
      }
    }
  }
  return true;
}

}  // namespace reldyn
