/// @file
/// The dual arm's joint state now, predicted from a measurement a known number of control cycles
/// old: the predictor of a Smith-predictor-like delay compensation. The law runs on the state the
/// model predicts from the delayed measurement and the commands still in flight, so that the loop
/// it was tuned for sees no measurement delay (O. J. M. Smith, "Closer control of loops with dead
/// time", Chem. Eng. Progress 53(5), 1957; for nonlinear systems the state predictor over a known
/// delay: M. Krstic, "Delay Compensation for Nonlinear, Adaptive, and PDE Systems", Birkhäuser
/// 2009; for robot arms, Smith-predictor schemes compared in A. Arcara and C. Melchiorri, "Control
/// schemes for teleoperation with time delay: a comparative study", Robotics and Autonomous
/// Systems 38(1), 2002).
///
/// With a measurement delay of d cycles and a command latency of L cycles (FRI: 1), the command
/// sent at cycle j acts during cycle j + L, and the state measured at cycle k is the one of cycle
/// k − d. The predictor keeps the last d + L sent torques and integrates each arm's own model
///   A_i(q) q̈_i = τ_i − h_i(q, q̇) − g_i(q) − τ_friction,i(q̇) − (J_Rᵀ f_R)_i
/// from the measured (q, q̇) over the d cycles, with the torque each cycle actually received
/// (τ_{j−L}), the robot controller's gravity compensation (send_gravity false: g is neither sent
/// nor subtracted) and the measured contact wrench f_R held (the F/T reading of the same delayed
/// instant, in {2}; the contact between the tools, Experiment 1's chain, or a wrench that the
/// other arm's hold balances). Fourth-order Runge–Kutta, steps of at most 8 ms, the torque held
/// over each cycle. For an exactly modelled arm the prediction is the true state up to the
/// integration error (tests/test_state_predictor.cpp). Allocation-free after construction.
#pragma once

#include <Eigen/Cholesky>

#include "reldyn/control/model_terms.hpp"
#include "reldyn/core/dual_arm.hpp"
#include "reldyn/core/relative_dynamics.hpp"

namespace reldyn {

/// What the predictor knows: the delay, the command path and the controller's model of the drives'
/// friction (its model of the arms' terms, with the payload and the armature: ModelTerms).
struct StatePredictorSettings {
  int delay_cycles = 0;       ///< d: the measurement delay compensated (0 = off)
  int latency_cycles = 1;     ///< L: cycles between a sent command and its effect (FRI: 1)
  double rate_hz = 1000.0;    ///< control rate
  bool send_gravity = true;   ///< false: the robot's own controller adds g to the sent torque
  VectorX viscous, coulomb;   ///< the modelled friction per joint (smooth Coulomb sign); empty = none
};

/// The sent torques and the workspace, sized once.
struct StatePredictorData {
  StatePredictorData(const DualArm& arms, const StatePredictorSettings& settings);

  MatrixX sent;          ///< n × (d + L): the last sent torques, a ring
  int newest = -1;       ///< column of the newest
  int recorded = 0;      ///< sent torques since reset (at most d + L)
  VectorX q, dq;         ///< the last prediction

  // Workspace.
  ArmTerms terms_A, terms_B;
  RelativeData relative;
  Eigen::LLT<MatrixX> llt_A, llt_B;
  VectorX tau, ddq, q_stage, dq_stage, k_q[4], k_dq[4];
  Vector6 wrench;        ///< f_R held over the prediction (in {2})
};

/// The sent torques are forgotten: no prediction until d + L have been recorded again.
void reset_state_predictor(StatePredictorData& data);

/// Records the torque sent this cycle (what the robot receives: without g when send_gravity is false).
void record_sent_torque(const StatePredictorSettings& settings, const Eigen::Ref<const VectorX>& tau,
                        StatePredictorData& data);

/// Predicts (data.q, data.dq) d cycles ahead of the measured (q, dq) under the controller's model
/// of the arms' terms (compute_model_terms), with the processed F/T reading of the same instant
/// (the environment's force and moment on the tool in the sensor frame {s}, about its origin;
/// sensor_in_tool: {s} in {3}); measured_A, measured_B: the arms' terms at (q, dq), which the
/// caller has (their tips give the reading's frame). Returns false, leaving the measured state in
/// data.q, data.dq, when the predictor is off, fewer than d + L torques were recorded, or the
/// state or a prediction is not finite.
bool predict_state(DualArm& arms, const StatePredictorSettings& settings, const ModelTerms& model,
                   const ArmTerms& measured_A, const ArmTerms& measured_B, const Eigen::Ref<const VectorX>& q,
                   const Eigen::Ref<const VectorX>& dq, const Vector3& ft_force, const Vector3& ft_torque,
                   const Pose& sensor_in_tool, StatePredictorData& data);

}  // namespace reldyn
