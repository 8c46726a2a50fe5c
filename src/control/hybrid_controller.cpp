#include "reldyn/control/hybrid_controller.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <string>

#include "reldyn/control/controller_settings.hpp"
#include "reldyn/core/error.hpp"
#include "core/fixed_size.hpp"
#include "core/kernel_clones.hpp"

namespace reldyn {

namespace {

Matrix6 block_rotation(const Matrix3& R) {
  Matrix6 T = Matrix6::Zero();
  T.topLeftCorner<3, 3>() = R;
  T.bottomRightCorner<3, 3>() = R;
  return T;
}

// blkdiag(R_Rᵀ diag(k) R_R) for the two halves.
Matrix6 axis_matrix(const Matrix3& R, const Vector6& k) {
  const Matrix6 T = block_rotation(R);
  return T.transpose() * k.asDiagonal() * T;
}

}  // namespace

HybridControllerModel::HybridControllerModel(const RelativeModel& relative,
                                             const HybridControllerConfig& config)
    : relative_(relative), config_(config) {
  check_controller_config(config, relative.dof());
  check_constraint_config(config.constraints, config.torque_limit, relative.dof());
  const Matrix3& R = config.task_rotation;
  Vector6 sigma;
  sigma << config.position_axes, config.orientation_axes;
  selection_ = axis_matrix(R, sigma);
  kp_ = axis_matrix(R, config.kp);
  kv_ = axis_matrix(R, config.kv);
  kp_force_ = axis_matrix(R, config.kp_force);
  ki_force_ = axis_matrix(R, config.ki_force);
  kd_force_ = axis_matrix(R, config.kd_force);
  task_rotation6_ = block_rotation(R);
}

HybridControllerData::HybridControllerData(const HybridControllerModel& model)
    : relative(model.relative()),
      force_integral(Vector6::Zero()),
      posture(VectorX::Zero(model.relative().dof())),
      error(Vector6::Zero()),
      wrench_measured(Vector6::Zero()),
      position_command(Vector6::Zero()),
      force_command(Vector6::Zero()),
      task_wrench(Vector6::Zero()),
      tau0(VectorX::Zero(model.relative().dof())),
      posture_acceleration(VectorX::Zero(model.relative().dof())),
      tau_requested(VectorX::Zero(model.relative().dof())),
      tau(VectorX::Zero(model.relative().dof())),
      tau_friction(VectorX::Zero(model.relative().dof())) {
  if (model.config().constraints.any())
    constraints = ConstraintData(model.config().constraints, model.relative().dof_A(), model.relative().dof_B());
}

void reset_controller(const HybridControllerModel& model, const Eigen::Ref<const VectorX>& q,
                      HybridControllerData& data) {
  if (q.size() != model.relative().dof()) throw Error("controller reset: q has the wrong size");
  data.force_integral.setZero();
  data.posture = q;
  data.saturated = false;
  data.tau.setZero();
  data.tau_requested.setZero();
  data.last_ft = FtReading{};
  data.ft_state = FtProcessingState{};
  data.fault = nullptr;
  data.faults = 0;
  reset_constraints(data.constraints);
}

namespace {

// The applied torques: the requested ones clamped to ±torque_limit; without send_gravity the
// robot's own controller adds the gravity torques, so they are taken out after the clamp.
void send(const HybridControllerConfig& c, const ArmTerms& arm_A, const ArmTerms& arm_B, HybridControllerData& data) {
  const int nA = arm_A.dof();
  const int n = nA + arm_B.dof();
  const bool limited = c.torque_limit.size() == n;
  bool saturated = false;
  double max_ratio = 0.0;  // in registers: a member here is stored and reloaded every joint
  for (int i = 0; i < n; ++i) {
    const double t = data.tau_requested(i);
    const double lim = limited ? c.torque_limit(i) : INFINITY;
    max_ratio = std::max(max_ratio, std::abs(t) / lim);
    saturated = saturated || std::abs(t) > lim;
    data.tau(i) = std::clamp(t, -lim, lim);
  }
  data.saturated = saturated;
  data.max_torque_ratio = max_ratio;
  if (!c.send_gravity) {
    data.tau.head(nA) -= arm_A.gravity;
    data.tau.tail(n - nA) -= arm_B.gravity;
  }
}

// The hold torque of a faulty step: gravity (and the known payload) of the given terms, saturated.
void hold_torque(const HybridControllerConfig& c, const ArmTerms& arm_A, const ArmTerms& arm_B, const char* fault,
                 HybridControllerData& data) {
  const int nA = arm_A.dof();
  data.fault = fault;
  ++data.faults;
  data.tau_requested.head(nA) = arm_A.gravity;
  data.tau_requested.tail(arm_B.dof()) = arm_B.gravity;
  if (!all_finite(data.tau_requested)) data.tau_requested.setZero();
  send(c, arm_A, arm_B, data);
  data.saturated = false;
  data.max_torque_ratio = 0.0;
  if (!all_finite(data.tau)) data.tau.setZero();
}

// Friction compensation from the configured joint friction model (a smooth Coulomb term).
void add_friction(const HybridControllerConfig& c, const Eigen::Ref<const VectorX>& dq, HybridControllerData& data) {
  data.tau_friction.setZero();
  if (c.joint_viscous.size() == dq.size()) data.tau_friction += c.joint_viscous.cwiseProduct(dq);
  if (c.joint_coulomb.size() == dq.size()) {
    for (Eigen::Index i = 0; i < dq.size(); ++i)
      data.tau_friction(i) += c.joint_coulomb(i) * std::tanh(dq(i) / kCoulombSmoothingVelocity);
  }
  data.tau_requested += data.tau_friction;
}

// τ0 = A_T (K_q (q_d − q) − D_q q̇) + J_Aᵀ w_A (the absolute task of arm A), on fixed-size views.
template <int NA, int NB>
void null_space_torque_sized(const HybridControllerConfig& c, const ArmTerms& arm_A, const ArmTerms& arm_B,
                             const Vector6& twist_A, const Eigen::Ref<const VectorX>& q_all,
                             const Eigen::Ref<const VectorX>& dq_all, const AbsoluteTarget* absolute,
                             HybridControllerData& data) {
  using fixed_size::ConstMap;
  using fixed_size::MutableMap;
  constexpr int N = fixed_size::sum_of(NA, NB);
  const int nA = arm_A.dof(), nB = arm_B.dof(), n = nA + nB;
  MutableMap<N, 1> tau0(data.tau0.data(), n);
  tau0.setZero();
  if (c.posture_kp.size() == n || c.posture_kd.size() == n) {
    MutableMap<N, 1> acceleration(data.posture_acceleration.data(), n);
    acceleration.setZero();
    if (c.posture_kp.size() == n) {
      acceleration += ConstMap<N, 1>(c.posture_kp.data(), n).cwiseProduct(ConstMap<N, 1>(data.posture.data(), n) -
                                                                         ConstMap<N, 1>(q_all.data(), n));
    }
    if (c.posture_kd.size() == n) {
      acceleration -= ConstMap<N, 1>(c.posture_kd.data(), n).cwiseProduct(ConstMap<N, 1>(dq_all.data(), n));
    }
    tau0.template head<NA>(nA).noalias() =
        ConstMap<NA, NA>(arm_A.inertia.data(), nA, nA) * acceleration.template head<NA>(nA);
    tau0.template segment<NB>(nA, nB).noalias() =
        ConstMap<NB, NB>(arm_B.inertia.data(), nB, nB) * acceleration.template segment<NB>(nA, nB);
  }
  if (c.absolute_task && absolute != nullptr) {
    Vector6 e;
    e.head<3>() = absolute->pose.position - arm_A.tip.position;
    e.tail<3>() = -orientation_error(arm_A.tip.rotation, absolute->pose.rotation);
    const Vector6 wrench_A = c.absolute_kp.cwiseProduct(e) + c.absolute_kd.cwiseProduct(absolute->velocity - twist_A);
    tau0.template head<NA>(nA).noalias() += ConstMap<6, NA>(arm_A.jacobian.data(), 6, nA).transpose() * wrench_A;
  }
}

void null_space_torque(const HybridControllerConfig& c, const ArmTerms& arm_A, const ArmTerms& arm_B,
                       const Vector6& twist_A, const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq,
                       const AbsoluteTarget* absolute, HybridControllerData& data) {
  fixed_size::with_arm_sizes(arm_A.dof(), arm_B.dof(), [&](auto a, auto b) {
    null_space_torque_sized<decltype(a)::value, decltype(b)::value>(c, arm_A, arm_B, twist_A, q, dq, absolute, data);
  });
}

}  // namespace

Vector3 orientation_error(const Matrix3& rotation, const Matrix3& desired) {
  const Matrix3 Re = desired.transpose() * rotation;
  const Vector3 vee(Re(2, 1) - Re(1, 2), Re(0, 2) - Re(2, 0), Re(1, 0) - Re(0, 1));  // 2 sin θ · axis
  const double c = std::clamp(0.5 * (Re.trace() - 1.0), -1.0, 1.0);
  const double s = 0.5 * vee.norm();
  const double angle = std::atan2(s, c);
  Vector3 local;
  if (s < 1e-9) {
    if (c > 0.0) {
      local = 0.5 * vee;  // θ ≈ 0
    } else {
      // θ ≈ π: axis from the diagonal of R_e = 2 a aᵀ − I.
      const Vector3 d = (Re.diagonal().array() + 1.0).max(0.0).sqrt() / std::sqrt(2.0);
      Eigen::Index k;
      d.maxCoeff(&k);
      Vector3 a = 0.5 * (Re.col(k) + Matrix3::Identity().col(k)) / std::max(d(k), 1e-12);
      local = angle * a.normalized();
    }
  } else {
    local = (angle / (2.0 * s)) * vee;
  }
  return desired * local;
}

Vector6 relative_wrench_from_reading(const FtReading& ft, const Pose& sensor_in_tool,
                                     const Matrix3& rotation_23) {
  const Vector3 f3 = sensor_in_tool.rotation * ft.force;
  const Vector3 m3 = sensor_in_tool.rotation * ft.torque + sensor_in_tool.position.cross(f3);
  Vector6 w;
  w.head<3>() = -(rotation_23 * f3);
  w.tail<3>() = -(rotation_23 * m3);
  return w;
}

void process_ft_reading(const HybridControllerConfig& c, const Matrix3& sensor_in_B_base, const Vector3& gravity_B,
                        const FtReading& raw, FtProcessingState& state, FtReading& out) {
  out = raw;
  if (!all_finite(raw.force) || !all_finite(raw.torque)) return;
  // The tool's weight in {s}, about the origin of {s}.
  const Vector3 weight = sensor_in_B_base.transpose() * (c.tool_mass * gravity_B);
  out.force -= weight;
  out.torque -= c.tool_com.cross(weight);
  if (c.ft_bias) {
    if (!state.bias_taken) {
      state.bias = out;
      state.bias_taken = true;
    }
    out.force -= state.bias.force;
    out.torque -= state.bias.torque;
  }
  if (c.ft_lowpass_hz > 0.0) {
    if (!state.filter_started) {
      state.filtered = out;
      state.filter_started = true;
    }
    // Exact discretisation of a first-order lag at the control period.
    const double alpha = 1.0 - std::exp(-2.0 * M_PI * c.ft_lowpass_hz / c.rate_hz);
    state.filtered.force += alpha * (out.force - state.filtered.force);
    state.filtered.torque += alpha * (out.torque - state.filtered.torque);
    out = state.filtered;
  }
}

RELDYN_KERNEL void hybrid_control_step(const HybridControllerModel& model, const ArmTerms& arm_A,
                         const ArmTerms& arm_B, const Eigen::Ref<const VectorX>& q,
                         const Eigen::Ref<const VectorX>& dq, const FtReading& ft,
                         const RelativeTarget& target, const AbsoluteTarget* absolute,
                         HybridControllerData& data) {
  const HybridControllerConfig& c = model.config();
  const RelativeModel& rm = model.relative();
  const int n = rm.dof();
  const int nA = rm.dof_A();
  if (q.size() != n || dq.size() != n) throw Error("controller step: q/dq have the wrong size");
  data.fault = nullptr;
  if (!all_finite(q) || !all_finite(dq)) {
    hold_torque(c, arm_A, arm_B, "joint state not finite: holding gravity torques", data);
    return;
  }

  RelativeData& rel = data.relative;
  compute_relative_kinematics(rm, arm_A, arm_B, dq, rel);
  compute_operational_space(rm, arm_A, arm_B, c.op, rel);
  // The velocity consistent with the chosen Jacobian (J'_R q̇ for identity_wrench).
  const Vector6& velocity = rel.op.velocity;

  // Position/orientation PD (eq. 24).
  data.error.head<3>() = rel.position - target.position;
  data.error.tail<3>() = orientation_error(rel.rotation, target.rotation);
  // The law's 6x6 matrices (gains, selection, task rotation) are block-diagonal by construction
  // (axis_matrix, block_rotation), but whole 6x6 products are faster than two 3x3 ones, with the
  // same sums: they write each vector in three packets, where the halves of 3 were a packet and
  // a scalar each, which the next packed read had to wait for (docs/performance.md).
  data.position_command = target.acceleration - model.kv_matrix() * (velocity - target.velocity) -
                          model.kp_matrix() * data.error;

  // Force PI (eq. 25) with anti-windup: per task axis, |K_iF ∫| <= integral_limit, and the
  // integral is frozen while the torques saturate.
  const bool ft_finite = all_finite(ft.force) && all_finite(ft.torque);
  if (ft_finite) {
    data.last_ft = ft;
  } else {
    data.fault = "F/T reading not finite: holding the last finite reading";
    ++data.faults;
  }
  data.wrench_measured = relative_wrench_from_reading(data.last_ft, c.sensor_in_tool, rel.rotation);
  const Vector6 force_error = data.wrench_measured - target.wrench;
  const Matrix6& T = model.task_rotation6();
  Vector6 integral_term = Vector6::Zero();  // in task coordinates
  {
    const Vector6 error_task = T * force_error;
    for (int i = 0; i < 6; ++i) {
      const double ki = c.ki_force(i);
      if (ki <= 0.0) {
        data.force_integral(i) = 0.0;
        continue;
      }
      if (!data.saturated) data.force_integral(i) += model.dt() * error_task(i);
      const double bound = c.integral_limit(i) / ki;
      data.force_integral(i) = std::clamp(data.force_integral(i), -bound, bound);
      integral_term(i) = ki * data.force_integral(i);
    }
  }
  const Vector6 force_part = target.wrench - model.kp_force_matrix() * force_error - T.transpose() * integral_term;
  const Vector6 damping_part = model.kd_force_matrix() * velocity;
  data.force_command = force_part - damping_part;

  null_space_torque(c, arm_A, arm_B, rel.tip_twist_A, q, dq, absolute, data);

  // Composition and torques: Ω selects the motion axes, Ω̄ = I − Ω the force axes.
  const Matrix6& omega = model.selection();
  const auto motion_axes = [&omega](const Vector6& v) -> Vector6 { return omega * v; };
  const auto force_axes = [&omega](const Vector6& v) -> Vector6 { return v - omega * v; };
  if (c.force_law == ForceLaw::paper) {
    const Vector6 u = motion_axes(data.position_command) + force_axes(data.force_command);
    data.task_wrench.noalias() = rel.op.inertia * (u - rel.op.jdot_qdot);
  } else if (c.force_law == ForceLaw::unified_projected) {
    // Motion part only on motion axes; the force axes get the force command (damping scaled by Λ).
    const Vector6 u = motion_axes(data.position_command) - rel.op.jdot_qdot;
    Vector6 motion;
    motion.noalias() = rel.op.inertia * u;
    Vector6 damping_wrench;
    damping_wrench.noalias() = rel.op.inertia * force_axes(damping_part);
    data.force_command = force_part - damping_wrench;
    data.task_wrench = motion_axes(motion) + force_axes(data.force_command);
  } else {
    const Vector6 u = motion_axes(data.position_command) - force_axes(damping_part) - rel.op.jdot_qdot;
    data.task_wrench.noalias() = rel.op.inertia * u;
    data.task_wrench += force_axes(force_part);
  }
  task_wrench_torque(arm_A, arm_B, rel, data.task_wrench, data.tau0, data.tau_requested);
  if (!c.coriolis) {
    data.tau_requested.head(nA) -= arm_A.coriolis;
    data.tau_requested.tail(rm.dof_B()) -= arm_B.coriolis;
  }

  add_friction(c, dq, data);

  if (!all_finite(data.tau_requested)) {
    hold_torque(c, arm_A, arm_B, "torque not finite: holding gravity torques", data);
    return;
  }
  if (c.constraints.any()) {
    if (data.constraints.tau_unconstrained.size() != n) throw Error("controller step: the law's constraints were not sized for this controller");
    // The distance rows count the tool's contact (J_Rᵀ f_R): without it the force axes' command
    // reads as an acceleration of the tools towards each other. With external_torque every row does.
    if (c.constraints.arm_distance || c.constraints.external_torque)
      data.constraints.contact_torque.noalias() = rel.op.jacobian.transpose() * data.wrench_measured;
    constrain_torques(c.constraints, c.rate_hz, c.torque_limit, arm_A, arm_B, rel, omega, q, dq,
                      data.tau_friction, data.tau_requested, data.constraints);
  }
  send(c, arm_A, arm_B, data);
}

HybridControllerConfig with_joint_limits(HybridControllerConfig c, const DualArm& arms) {
  ConstraintConfig& k = c.constraints;
  if (!k.any()) return c;
  const JointLimits limits = joint_limits(arms);
  if (k.joint_lower.size() == 0) k.joint_lower = limits.lower;
  if (k.joint_upper.size() == 0) k.joint_upper = limits.upper;
  if (k.joint_velocity_limit.size() == 0) k.joint_velocity_limit = limits.velocity;
  if (k.torque && c.torque_limit.size() == 0) c.torque_limit = limits.effort;
  return c;
}

namespace {

StatePredictorSettings predictor_settings(const HybridControllerConfig& c) {
  StatePredictorSettings s;
  s.delay_cycles = c.delay_compensation_cycles;
  s.latency_cycles = c.delay_compensation_latency_cycles;
  s.rate_hz = c.rate_hz;
  s.send_gravity = c.send_gravity;
  s.viscous = c.joint_viscous;
  s.coulomb = c.joint_coulomb;
  return s;
}

}  // namespace

HybridController::HybridController(DualArm dual_arm, const HybridControllerConfig& config)
    : dual_arm_(std::move(dual_arm)),
      model_(dual_arm_.model(), with_joint_limits(config, dual_arm_)),
      data_(model_),
      terms_A_(dual_arm_.arm_A().dof()),
      terms_B_(dual_arm_.arm_B().dof()),
      predictor_(predictor_settings(model_.config())),
      predictor_data_(dual_arm_, predictor_) {
  set_model_payload(config.payload_A, model_terms_);
  model_terms_.armature = model_.config().joint_armature;
  for (int arm = 0; arm < 2; ++arm) {  // sized here, so that set_robot_terms() only copies
    const int n = arm == 0 ? dual_arm_.arm_A().dof() : dual_arm_.arm_B().dof();
    model_terms_.robot_inertia[arm] = MatrixX::Zero(n, n);
    model_terms_.robot_gravity[arm] = VectorX::Zero(n);
  }
  q_previous_[0] = q_previous_[1] = dq_estimate_ = VectorX::Zero(dual_arm_.dof());
}

void HybridController::reset(const Eigen::Ref<const VectorX>& q) {
  reset_controller(model_, q, data_);
  positions_seen_ = 0;
  reset_state_predictor(predictor_data_);
  predicted_ = false;
}

// The backward difference a robot's q̇ usually is lags by half a cycle, which at 125 Hz with the
// command latency costs a quarter of the tolerated model error (docs/drive-train.md); the
// second-order difference is exact for a constant acceleration. Until two earlier positions
// exist, the given q̇.
const Eigen::Ref<const VectorX>& HybridController::joint_velocity(const Eigen::Ref<const VectorX>& q,
                                                                  const Eigen::Ref<const VectorX>& dq) {
  dq_estimate_ = dq;
  if (model_.config().velocity_estimate == VelocityEstimate::measured || !all_finite(q)) return dq;
  const double rate = model_.config().rate_hz;
  if (positions_seen_ >= 2) dq_estimate_ = (0.5 * rate) * (3.0 * q - 4.0 * q_previous_[0] + q_previous_[1]);
  q_previous_[1] = q_previous_[0];
  q_previous_[0] = q;
  positions_seen_ = std::min(positions_seen_ + 1, 2);
  // The law takes a Ref: a member one, bound again each step (no allocation), not a temporary
  // of step() — GCC 12 with LTO left such a temporary's storage uninitialised on step()'s unwind
  // path and ended an exception from the law in std::terminate (test_singularity).
  dq_estimate_ref_.emplace(dq_estimate_);
  return *dq_estimate_ref_;
}

void HybridController::set_robot_terms(int arm, const Eigen::Ref<const MatrixX>& inertia,
                                       const Eigen::Ref<const VectorX>& gravity) {
  if (arm != 0 && arm != 1) throw Error("controller: robot terms for arm " + std::to_string(arm) + ", expected 0 (A) or 1 (B)");
  const int n = arm == 0 ? dual_arm_.arm_A().dof() : dual_arm_.arm_B().dof();
  if (inertia.rows() != n || inertia.cols() != n || gravity.size() != n)
    throw Error("controller: robot terms of arm " + std::string(arm == 0 ? "A" : "B") + " must be " + std::to_string(n) +
                " x " + std::to_string(n) + " and " + std::to_string(n));
  model_terms_.robot_inertia[arm] = inertia;
  model_terms_.robot_gravity[arm] = gravity;
  model_terms_.robot[arm] = true;
}

void HybridController::set_external_torques(const Eigen::Ref<const VectorX>& tau_ext) {
  if (tau_ext.size() != dof())
    throw Error("controller: external torques have " + std::to_string(tau_ext.size()) + " values, expected " +
                std::to_string(dof()));
  VectorX& kept = data_.constraints.external_torque;
  if (kept.size() != dof()) return;  // no constraints: nothing counts them
  // A non-finite estimate (an observer fed a bad reading) leaves the prediction to the model and the F/T.
  if (all_finite(tau_ext))
    kept = tau_ext;
  else
    kept.setZero();
}

void HybridController::set_payload(const TipLoad& payload) {
  check_tip_load(payload);
  set_model_payload(payload, model_terms_);
}

void HybridController::set_posture(const Eigen::Ref<const VectorX>& q) {
  if (q.size() != dof()) throw Error("controller posture: q has the wrong size");
  data_.posture = q;
}

namespace {

// The law called through a function the optimiser may not analyse: GCC 12 with LTO left step()'s
// call of the target_clones kernel out of step()'s exception table, so the unwinder ended the
// law's SingularConfiguration in std::terminate (test_reliability.py, test_controller_at_rank_loss).
[[gnu::noipa]] void run_law(const HybridControllerModel& law, const ArmTerms& arm_A, const ArmTerms& arm_B,
                            const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq,
                            const FtReading& ft, const RelativeTarget& target, const AbsoluteTarget* absolute,
                            HybridControllerData& data) {
  hybrid_control_step(law, arm_A, arm_B, q, dq, ft, target, absolute, data);
}

}  // namespace

const VectorX& HybridController::step(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq,
                                      const FtReading& raw_ft, const RelativeTarget& target,
                                      const AbsoluteTarget* absolute) {
  return step(model_, q, dq, raw_ft, target, absolute);
}

const VectorX& HybridController::step(const HybridControllerModel& law, const Eigen::Ref<const VectorX>& q,
                                      const Eigen::Ref<const VectorX>& measured_dq, const FtReading& raw_ft,
                                      const RelativeTarget& target, const AbsoluteTarget* absolute) {
  const int nA = dual_arm_.arm_A().dof();
  const int nB = dual_arm_.arm_B().dof();
  if (q.size() != nA + nB || measured_dq.size() != nA + nB) throw Error("controller step: q/dq have the wrong size");
  const Eigen::Ref<const VectorX>& dq = joint_velocity(q, measured_dq);
  if (law.relative().dof_A() != nA || law.relative().dof_B() != nB) throw Error("controller step: the law is for another dual arm");
  compute_terms(q, dq);
  // The F/T reading is of the measured instant: the tool's weight is taken out at its pose then.
  const Matrix3 sensor_in_B_base = terms_B_.tip.rotation * model_.config().sensor_in_tool.rotation;
  process_ft_reading(model_.config(), sensor_in_B_base, dual_arm_.arm_B().gravity(), raw_ft, data_.ft_state, data_.ft);
  if (predictor_.delay_cycles == 0) {  // the measured state
    run_law(law, terms_A_, terms_B_, q, dq, data_.ft, target, absolute, data_);
    return data_.tau;
  }
  predict(q, dq);
  run_law(law, terms_A_, terms_B_, *q_law_ref_, *dq_estimate_ref_, data_.ft, target, absolute, data_);
  record_sent_torque(predictor_, data_.tau, predictor_data_);
  return data_.tau;
}

// The law's state: the measured one, or the one predicted over the measurement delay (with each
// arm's terms there). Members, bound again each step (no allocation; see joint_velocity()).
void HybridController::predict(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq) {
  const FtReading& held = all_finite(data_.ft.force) && all_finite(data_.ft.torque) ? data_.ft : data_.last_ft;
  predicted_ = predict_state(dual_arm_, predictor_, model_terms_, terms_A_, terms_B_, q, dq, held.force, held.torque,
                             model_.config().sensor_in_tool, predictor_data_);
  if (predicted_) {
    compute_terms(predictor_data_.q, predictor_data_.dq);
    dq_estimate_ = predictor_data_.dq;
  } else {  // predict_state left the measured q in predictor_data_.q
    dq_estimate_ = dq;
  }
  q_law_ref_.emplace(predictor_data_.q);
  dq_estimate_ref_.emplace(dq_estimate_);
}

// Each arm's terms at (q, q̇) (compute_model_terms). A non-finite state keeps the last finite
// terms (the law then holds gravity).
void HybridController::compute_terms(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq) {
  compute_model_terms(dual_arm_, model_terms_, q, dq, terms_A_, terms_B_);
}

}  // namespace reldyn
