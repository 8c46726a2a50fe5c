// One scenario run: plant, controller (own stand-alone models), sensors, disturbances, metrics.
#include <mujoco/mujoco.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <deque>
#include <fstream>
#include <random>

#include "reldyn/core/error.hpp"
#include "reldyn/setup/combined_urdf.hpp"
#include "reldyn/sim/scenario.hpp"
#include "reldyn/urdf/arm_description.hpp"

namespace reldyn::sim {

namespace {

Pose inverse(const Pose& p) {
  Pose out;
  out.rotation = p.rotation.transpose();
  out.position = -(out.rotation * p.position);
  return out;
}
Pose compose(const Pose& a, const Pose& b) {
  Pose out;
  out.rotation = a.rotation * b.rotation;
  out.position = a.position + a.rotation * b.position;
  return out;
}

// A chain's tip pose in its base at q = 0: the product of its joint origins.
Pose pose_at_zero(const ArmDescription& chain) {
  Pose pose;
  for (const ChainJoint& joint : chain.joints) pose = compose(pose, joint.origin);
  return pose;
}

Pose pose_at_zero(const ArmSetup& arm, const std::string& link) {
  return pose_at_zero(load_arm_description(arm.urdf, arm.base_link, link));
}

// Damped least squares IK for one arm's tip pose (in its base frame); deterministic seeds.
// Returns the best solution found, scored by distance from the joint limits.
VectorX solve_ik(ArmModel& arm, const Pose& target, const std::string& which) {
  const int n = arm.dof();
  const JointLimits& lim = arm.info().limits;
  ArmTerms terms(n);
  std::mt19937 rng(12345);
  VectorX best;
  double best_score = -1e9;
  const VectorX zero = VectorX::Zero(n);
  for (int attempt = 0; attempt < 60; ++attempt) {
    VectorX q(n);
    for (int i = 0; i < n; ++i) {
      std::uniform_real_distribution<double> u(0.6 * lim.lower(i), 0.6 * lim.upper(i));
      q(i) = u(rng);
    }
    double err = 1e9;
    for (int it = 0; it < 400; ++it) {
      arm.compute(q, zero, terms);
      Vector6 e;
      e.head<3>() = target.position - terms.tip.position;
      e.tail<3>() = -orientation_error(terms.tip.rotation, target.rotation);
      err = e.norm();
      if (err < 1e-9) break;
      const MatrixX& J = terms.jacobian;
      const Matrix6 JJt = J * J.transpose() + 1e-4 * Matrix6::Identity();
      VectorX dq = J.transpose() * JJt.ldlt().solve(e);
      // Secondary: stay near the middle of the range (projected into J's null space).
      if (it < 200) {
        const VectorX mid = -0.1 * q;
        dq += mid - J.transpose() * JJt.ldlt().solve(J * mid);
      }
      const double scale = std::min(1.0, 0.3 / dq.cwiseAbs().maxCoeff());
      q += scale * dq;
      for (int i = 0; i < n; ++i) q(i) = std::clamp(q(i), 0.95 * lim.lower(i), 0.95 * lim.upper(i));
    }
    if (err > 1e-6) continue;
    double score = 1e9;
    for (int i = 0; i < n; ++i) {
      const double r = std::min(q(i) - lim.lower(i), lim.upper(i) - q(i)) / (lim.upper(i) - lim.lower(i));
      score = std::min(score, r);
    }
    // Prefer well-conditioned postures.
    arm.compute(q, zero, terms);
    const Eigen::JacobiSVD<MatrixX> svd(terms.jacobian);
    score += 0.5 * svd.singularValues().minCoeff();
    if (score > best_score) {
      best_score = score;
      best = q;
    }
  }
  if (best.size() == 0) throw Error("initial pose of arm " + which + " is not reachable (inverse kinematics failed)");
  return best;
}

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

Vector3 rotation_vector(const Matrix3& R) { return orientation_error(R, Matrix3::Identity()); }

// Tool load seen by the F/T sensor: mass and centre of mass (sensor frame) of the links beyond it.
struct ToolLoad {
  double mass = 0.0;
  Vector3 com = Vector3::Zero();
};

}  // namespace

VectorX initial_configuration(const Scenario& s) {
  const DualArmSetup setup = load_dual_arm_setup(s.setup_path);
  DualArm arm = make_dual_arm(setup);
  const Pose gripper_in_A = compose(inverse(setup.arm_A.base_in_world), s.gripper_in_world);
  const Pose tool_in_world = compose(s.gripper_in_world, s.relative_initial);
  const Pose tool_in_B = compose(inverse(setup.arm_B.base_in_world), tool_in_world);
  VectorX q(14);
  q << solve_ik(arm.arm_A(), gripper_in_A, "A"), solve_ik(arm.arm_B(), tool_in_B, "B");
  return q;
}

RunResult run_scenario_run(const Scenario& s, const RunSpec& run, const RunOptions& opts) {
  RunResult res;
  res.spec = run;
  // The controller's own arm models (reldyn sweep gives it perturbed ones); the plant is the truth.
  const DualArmSetup setup = load_dual_arm_setup(s.controller_setup_path.empty() ? s.setup_path : s.controller_setup_path);
  const DualArmSetup plant_setup = s.controller_setup_path.empty() ? setup : load_dual_arm_setup(s.setup_path);
  const ConfigurationSpec& conf = s.configurations.at(run.configuration);
  const DisturbanceSpec& dist = s.disturbances.at(run.disturbance);

  // ---- the controller's own world: stand-alone arm models, mounting, sensor calibration ----
  HybridControllerConfig cc = conf.config;
  cc.rate_hz = run.rate_hz;
  res.jacobian = run.jacobian.empty() ? conf.jacobian : run.jacobian;
  cc.op.jacobian = res.jacobian == "identity_wrench" ? RelativeJacobian::identity_wrench : RelativeJacobian::relative;
  res.inertia = conf.inertia;
  res.force_law = conf.force_law;
  cc.position_axes = s.position_axes;
  // An orientation axis is position-controlled when both the task and the configuration say so.
  cc.orientation_axes = conf.config.orientation_axes.cwiseMin(s.orientation_axes);
  DualArm dual = make_dual_arm(setup);
  cc.torque_limit.resize(14);
  cc.torque_limit << dual.arm_A().info().limits.effort, dual.arm_B().info().limits.effort;
  if (s.reference_task.enabled) {
    cc.absolute_task = true;
    cc.absolute_kp = s.reference_task.kp;
    cc.absolute_kd = s.reference_task.kd;
  }
  // Sensor frame in the tool frame, and the tool's load, from B's own description at q = 0.
  const Pose sensor = pose_at_zero(setup.arm_B, s.sensor_frame);
  cc.sensor_in_tool = compose(inverse(pose_at_zero(setup.arm_B, setup.arm_B.tip_link)), sensor);
  ToolLoad load;
  for (const std::string& link : s.tool_links) {
    const ArmDescription chain = load_arm_description(setup.arm_B.urdf, setup.arm_B.base_link, link);
    const BodyInertia& inertia = chain.joints.back().child_inertia;
    if (inertia.mass <= 0.0) continue;
    const Pose link_in_sensor = compose(inverse(sensor), pose_at_zero(chain));
    const Vector3 com = link_in_sensor.position + link_in_sensor.rotation * inertia.com;
    load.com = (load.com * load.mass + com * inertia.mass) / (load.mass + inertia.mass);
    load.mass += inertia.mass;
  }
  const Vector3 gravity_B = setup.gravity_in_base(setup.arm_B);
  if (s.plant.chain.enabled && s.payload_known) {
    // The chain is the reference arm's known payload (load data), COM on the gripper's z axis.
    cc.payload_A = s.plant.chain.load();
  }
  // A configuration without a null-space pose task for A (the paper's: τ0 = 0) cannot be commanded:
  // its operator drags the gripper with a spring-damper force instead.
  const bool external_operator = dist.attractor && (dist.external || !cc.absolute_task);
  res.operator_mode = !dist.attractor ? "none" : (external_operator ? "external_force" : "commanded");
  HybridController controller(std::move(dual), cc);

  // ---- the plant ----
  Plant plant(plant_setup, s.plant);
  const VectorX q0 = initial_configuration(s);
  plant.set_state(q0, VectorX::Zero(14));
  plant.attach_handle();
  controller.reset(q0);

  // Initial relative pose from the controller's own models.
  ArmTerms tA(7), tB(7);
  const VectorX zero14 = VectorX::Zero(14);
  controller.dual_arm().arm_A().compute(q0.head(7), zero14.head(7), tA);
  controller.dual_arm().arm_B().compute(q0.tail(7), zero14.tail(7), tB);
  const Pose& mount = controller.dual_arm().model().mounting();
  const Matrix3 R0 = tA.tip.rotation.transpose() * mount.rotation * tB.tip.rotation;
  const Vector3 p0 = tA.tip.rotation.transpose() * (mount.position + mount.rotation * tB.tip.position - tA.tip.position);
  const Pose A0 = tA.tip;

  // Door task: the handle's path about door A's hinge, in A's base frame.
  const Pose base_A = setup.arm_A.base_in_world;
  const Pose gripper0_world = plant.site_pose("gripper_tcp");
  const Vector3 hinge_A = s.plant.cabinet.door_plane_point + Vector3(0, s.plant.cabinet.door_width, 0);
  auto door_target = [&](double t, AbsoluteTarget& out) {
    const ReferenceTask& rt = s.reference_task;
    auto angle = [&](double tt) {
      if (tt < rt.start_s) return 0.0;
      return -rt.amplitude_deg * M_PI / 180.0 * 0.5 * (1 - std::cos(2 * M_PI * (tt - rt.start_s) / rt.period_s));
    };
    auto pos = [&](double tt) {
      const Eigen::AngleAxisd rot(angle(tt), Vector3::UnitZ());
      return Vector3(hinge_A + rot * (gripper0_world.position - hinge_A));
    };
    const double h = 1e-4;
    out.pose.position = base_A.rotation.transpose() * (pos(t) - base_A.position);
    out.pose.rotation = A0.rotation;
    out.velocity.setZero();
    out.velocity.head<3>() = base_A.rotation.transpose() * (pos(t + h) - pos(t - h)) / (2 * h);
  };

  // ---- the loop ----
  const double dt = s.plant.timestep;
  const int decimation = static_cast<int>(std::lround(1.0 / (run.rate_hz * dt)));
  const long steps = static_cast<long>(std::lround(s.duration_s / dt));
  std::mt19937 noise_rng(777);
  std::normal_distribution<double> gauss(0.0, 1.0);
  struct Measurement {
    VectorX q, dq;
    FtReading ft;
  };
  std::deque<Measurement> delay;
  VectorX q(14), dq(14);
  RelativeTarget target;
  AbsoluteTarget absolute;
  absolute.pose = A0;
  // Force axis: the force-controlled translation axis ({2} coordinates, task_rotation = I).
  int force_axis = -1;
  for (int i = 0; i < 3; ++i) if (s.position_axes(i) == 0.0) force_axis = i;
  res.force_desired = force_axis >= 0 ? s.wrench(force_axis) : 0.0;

  std::ofstream log;
  if (!opts.log_csv.empty()) {
    log.open(opts.log_csv);
    if (!log) throw Error("cannot write '" + opts.log_csv + "'");
    log << "t";
    for (const char* g : {"q", "dq", "tau"}) for (int i = 0; i < 14; ++i) log << "," << g << (i < 7 ? "_A" : "_B") << (i % 7 + 1);
    for (const char* g : {"p_rel", "p_rel_d"}) for (const char* a : {"x", "y", "z"}) log << "," << g << "_" << a;
    for (const char* g : {"rot_rel", "rot_err"}) for (const char* a : {"x", "y", "z"}) log << "," << g << "_" << a;
    for (const char* g : {"v_rel", "v_rel_d", "f_rel", "f_rel_d"}) for (const char* a : {"x", "y", "z", "rx", "ry", "rz"}) log << "," << g << "_" << a;
    log << ",f_contact_axis,contact,normal_force,ref_x,ref_y,ref_z,door_A_angle,max_torque_ratio,lambda_condition,door_B_angle,tool_x,tool_y,tool_z\n";
  }

  double sum_f = 0, sum_f2 = 0, sum_fs = 0, sum_p2 = 0, sum_o2 = 0;
  long n_stats = 0, n_contact = 0, n_ticks = 0, n_saturated = 0, n_regularised = 0, n_at_limit = 0;
  const ArmInfo& info_A = controller.dual_arm().arm_A().info();
  const ArmInfo& info_B = controller.dual_arm().arm_B().info();
  const int dof_A = static_cast<int>(info_A.joint_names.size());
  VectorX lower(14), upper(14);
  lower << info_A.limits.lower, info_B.limits.lower;
  upper << info_A.limits.upper, info_B.limits.upper;
  res.min_joint_limit_margin_rad = INFINITY;
  const Vector3 ref_start = plant.site_pose("gripper_tcp").position;
  const double snapshot_every = s.duration_s / std::max(1, opts.snapshots);
  double next_snapshot = 0.0, next_frame = 0.0;
  auto keep_state = [&](std::vector<Snapshot>& where) {
    Snapshot sn;
    sn.t = plant.time();
    sn.qpos.assign(plant.data()->qpos, plant.data()->qpos + plant.model()->nq);
    where.push_back(std::move(sn));
  };
  // Ids looked up once (no name look-ups in the loop).
  const int push_body = dist.push ? plant.body_id(std::string(kCombinedPrefixA) + dist.push_body) : -1;
  const int gripper_body = plant.body_id(std::string(kCombinedPrefixA) + setup.arm_A.tip_link);
  const int site_gripper = plant.site_id("gripper_tcp");
  const int site_sponge = plant.site_id("sponge_tcp");
  const int sponge_geom = plant.sponge_geom();

  const auto wall_start = std::chrono::steady_clock::now();
  double wall_excluded = 0.0;
  try {
    for (long k = 0; k < steps; ++k) {
      const double t = plant.time();
      if (opts.snapshots > 0 && t + 1e-9 >= next_snapshot) {
        keep_state(res.snapshots);
        next_snapshot += snapshot_every;
      }
      if (opts.video_fps > 0 && t + 1e-9 >= next_frame) {
        keep_state(res.frames);
        next_frame += 1.0 / opts.video_fps;
      }
      if (k % decimation == 0) {
        // Sensors: joint encoders and the F/T sensor, tool weight removed with B's own model.
        Measurement m;
        m.q.resize(14);
        m.dq.resize(14);
        plant.joint_state(m.q, m.dq);
        Vector3 f, tq;
        plant.ft_reading(f, tq);
        m.ft.force = f;
        m.ft.torque = tq;
        delay.push_back(m);
        while (static_cast<int>(delay.size()) > s.delay_cycles + 1) delay.pop_front();
        Measurement used = delay.front();
        // The controller's models for this tick (computed once, reused by the control law).
        controller.compute_terms(used.q, used.dq);
        // Tool weight compensation (the controller's model of the tool, B's current kinematics).
        {
          const Matrix3 Rs = controller.arm_B_terms().tip.rotation * cc.sensor_in_tool.rotation;  // sensor in B's base
          const Vector3 w = Rs.transpose() * (load.mass * gravity_B);
          used.ft.force -= w;
          used.ft.torque -= load.com.cross(w);
        }
        if (s.noise_N > 0) for (int i = 0; i < 3; ++i) used.ft.force(i) += s.noise_N * gauss(noise_rng);
        if (s.noise_Nm > 0) for (int i = 0; i < 3; ++i) used.ft.torque(i) += s.noise_Nm * gauss(noise_rng);

        // Targets.
        target.position = p0;
        target.rotation = R0;
        target.velocity.setZero();
        target.acceleration.setZero();
        const Trajectory& tr = s.trajectory;
        if (tr.axis < 3) {
          target.position(tr.axis) += tr.value(t);
        } else {
          target.rotation = R0 * Eigen::AngleAxisd(tr.value(t), Vector3::Unit(tr.axis - 3)).toRotationMatrix();
        }
        target.velocity(tr.axis) = tr.velocity(t);
        target.acceleration(tr.axis) = tr.acceleration(t);
        target.wrench = s.wrench * (s.force_ramp_s > 0 ? smoothstep(t / s.force_ramp_s) : 1.0);
        if (s.reference_task.enabled) door_target(t, absolute);
        if (dist.attractor && !external_operator) {
          // The operator moves the reference arm's commanded pose (a moving attractor in the null space).
          absolute.pose = A0;
          absolute.velocity.setZero();
          for (const AttractorComponent& c : dist.components) {
            const double tt = std::max(0.0, t - dist.start_s);
            const double w = 2 * M_PI / c.period_s;
            const Vector3 axis_base = base_A.rotation.transpose() * c.axis;
            absolute.pose.position += axis_base * c.amplitude * 0.5 * (1 - std::cos(w * tt));
            if (t > dist.start_s) absolute.velocity.head<3>() += axis_base * c.amplitude * 0.5 * w * std::sin(w * tt);
          }
        }

        const VectorX& tau = controller.step_computed(used.q, used.dq, used.ft, target, cc.absolute_task ? &absolute : nullptr);
        plant.set_torque(tau);
        const HybridControllerData& cd = controller.data();
        if (!cd.tau.allFinite()) throw Error("non-finite torque");

        // Ground truth for the metrics: plant's poses and contact forces.
        const Pose P2 = plant.site_pose(site_gripper);
        const Pose P3 = plant.site_pose(site_sponge);
        const Vector3 p_rel = P2.rotation.transpose() * (P3.position - P2.position);
        const Matrix3 R_rel = P2.rotation.transpose() * P3.rotation;
        Vector3 e_pos = p_rel - target.position;
        const Vector3 e_rot = orientation_error(R_rel, target.rotation);
        // Contact wrench of the sponge on the surface, along the force axis of {2}.
        double f_axis = 0.0;
        const mjModel* mm = plant.model();
        const mjData* md = plant.data();
        const int sponge = sponge_geom;
        Vector3 f_world = Vector3::Zero();
        double normal_force = 0.0;  // = plant.contact_normal_force(), from the same loop
        for (int c = 0; c < md->ncon; ++c) {
          const mjContact& con = md->contact[c];
          if (con.geom1 != sponge && con.geom2 != sponge) continue;
          mjtNum cf[6];
          mj_contactForce(mm, md, c, cf);
          normal_force += cf[0];
          Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> frame(con.frame);
          const Vector3 on_geom2 = frame.transpose() * Vector3(cf[0], cf[1], cf[2]);
          f_world += (con.geom1 == sponge) ? on_geom2 : Vector3(-on_geom2);  // tool on surface
        }
        if (force_axis >= 0) f_axis = (P2.rotation.transpose() * f_world)(force_axis);
        const bool contact = normal_force > 1e-6;  // = plant.tool_in_contact()
        const Vector3 ref = P2.position;
        res.reference_travel = std::max(res.reference_travel, (ref - ref_start).norm());
        res.max_torque_ratio_requested = std::max(res.max_torque_ratio_requested, cd.max_torque_ratio);
        double applied_ratio = 0.0;
        for (int i = 0; i < 14; ++i) applied_ratio = std::max(applied_ratio, std::abs(cd.tau(i)) / cc.torque_limit(i));
        res.max_torque_ratio = std::max(res.max_torque_ratio, applied_ratio);
        ++n_ticks;
        if (cd.saturated) ++n_saturated;
        if (cd.relative.op.regularised) ++n_regularised;
        {
          Eigen::Index closest = 0;
          const double margin = (m.q - lower).cwiseMin(upper - m.q).minCoeff(&closest);
          if (margin < 1.0 * M_PI / 180.0) ++n_at_limit;
          if (margin < res.min_joint_limit_margin_rad) {
            res.min_joint_limit_margin_rad = margin;
            const int i = static_cast<int>(closest);
            res.closest_limit_joint = i < dof_A ? "A." + info_A.joint_names[i] : "B." + info_B.joint_names[i - dof_A];
          }
        }
        res.max_condition_number = std::max(res.max_condition_number, cd.relative.op.condition_number);
        if (e_pos.norm() > 0.5 || !std::isfinite(e_pos.norm())) throw Error("relative position error above 0.5 m");
        if (t >= s.settle_s) {
          const double fe = f_axis - res.force_desired;
          sum_f += f_axis;
          sum_f2 += fe * fe;
          sum_fs += force_axis >= 0 ? cd.wrench_measured(force_axis) : 0.0;
          Vector3 sel = e_pos.cwiseProduct(s.position_axes);
          sum_p2 += sel.squaredNorm();
          res.max_position_error = std::max(res.max_position_error, sel.norm());
          sum_o2 += e_rot.squaredNorm();
          if (contact) ++n_contact;
          ++n_stats;
        }
        if (log.is_open()) {
          const auto lw = std::chrono::steady_clock::now();
          log << t;
          for (int i = 0; i < 14; ++i) log << "," << used.q(i);
          for (int i = 0; i < 14; ++i) log << "," << used.dq(i);
          for (int i = 0; i < 14; ++i) log << "," << cd.tau(i);
          for (int i = 0; i < 3; ++i) log << "," << p_rel(i);
          for (int i = 0; i < 3; ++i) log << "," << target.position(i);
          const Vector3 rv = rotation_vector(R_rel);
          for (int i = 0; i < 3; ++i) log << "," << rv(i);
          for (int i = 0; i < 3; ++i) log << "," << e_rot(i);
          for (int i = 0; i < 6; ++i) log << "," << cd.relative.velocity(i);
          for (int i = 0; i < 6; ++i) log << "," << target.velocity(i);
          for (int i = 0; i < 6; ++i) log << "," << cd.wrench_measured(i);
          for (int i = 0; i < 6; ++i) log << "," << target.wrench(i);
          log << "," << f_axis << "," << (contact ? 1 : 0) << "," << normal_force << "," << ref.x()
              << "," << ref.y() << "," << ref.z() << "," << plant.door_angle(0) << "," << cd.max_torque_ratio << ","
              << cd.relative.op.condition_number << "," << plant.door_angle(1) << "," << P3.position.x() << ","
              << P3.position.y() << "," << P3.position.z() << "\n";
          wall_excluded += std::chrono::duration<double>(std::chrono::steady_clock::now() - lw).count();
        }
      }

      // The operator: a moving attractor (spring-damper) on the gripper, a push on the elbow.
      plant.clear_external();
      if (external_operator) {
        Vector3 offset = Vector3::Zero();
        for (const AttractorComponent& c : dist.components) {
          const double tt = std::max(0.0, t - dist.start_s);
          offset += c.axis * c.amplitude * 0.5 * (1 - std::cos(2 * M_PI * tt / c.period_s));
        }
        const Pose P2 = plant.site_pose(site_gripper);
        const Vector3 v = plant.site_velocity(site_gripper);
        const Vector3 force = dist.stiffness * (ref_start + offset - P2.position) - dist.damping * v;
        plant.apply_external(gripper_body, force, P2.position);
      }
      if (dist.push && t >= dist.push_start_s) {
        const double tt = t - dist.push_start_s;
        const double shape = std::sin(2 * M_PI * tt / dist.push_period_s);
        const int b = push_body;
        const Vector3 point(plant.data()->xpos[3 * b], plant.data()->xpos[3 * b + 1], plant.data()->xpos[3 * b + 2]);
        plant.apply_external(b, shape * dist.push_force, point);
      }
      plant.step();
      if (opts.progress && k % 500 == 0) opts.progress(static_cast<double>(k) / steps);
    }
  } catch (const Error& e) {
    res.diverged = true;
    res.failure = e.what();
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count() - wall_excluded;
  res.wall_s = wall;
  res.realtime_factor = plant.time() / std::max(wall, 1e-9);
  if (n_stats > 0) {
    res.force_mean = sum_f / n_stats;
    res.force_sensor_mean = sum_fs / n_stats;
    res.force_rms_error = std::sqrt(sum_f2 / n_stats);
    res.contact_fraction = static_cast<double>(n_contact) / n_stats;
    res.position_rms_error = std::sqrt(sum_p2 / n_stats);
    res.orientation_rms_error = std::sqrt(sum_o2 / n_stats);
  }
  res.saturated_fraction = n_ticks ? static_cast<double>(n_saturated) / n_ticks : 0.0;
  res.regularised_fraction = n_ticks ? static_cast<double>(n_regularised) / n_ticks : 0.0;
  res.joint_limit_fraction = n_ticks ? static_cast<double>(n_at_limit) / n_ticks : 0.0;
  if (opts.progress) opts.progress(1.0);
  return res;
}

std::vector<std::pair<std::string, MetricValue>> run_metrics(const Scenario& s, const RunResult& r) {
  return {{"name", r.spec.name},
          {"configuration", r.spec.configuration},
          {"jacobian", r.jacobian},
          {"inertia", r.inertia},
          {"force_law", r.force_law},
          {"control_rate_hz", r.spec.rate_hz},
          {"disturbance", r.spec.disturbance},
          {"operator", r.operator_mode},
          {"duration_s", s.duration_s},
          {"settle_s", s.settle_s},
          {"force_desired_N", r.force_desired},
          {"force_mean_N", r.force_mean},
          {"force_rms_error_N", r.force_rms_error},
          {"force_sensor_mean_N", r.force_sensor_mean},
          {"contact_fraction", r.contact_fraction},
          {"position_rms_error_m", r.position_rms_error},
          {"position_max_error_m", r.max_position_error},
          {"orientation_rms_error_rad", r.orientation_rms_error},
          {"reference_travel_m", r.reference_travel},
          {"max_torque_ratio", r.max_torque_ratio},
          {"max_torque_ratio_requested", r.max_torque_ratio_requested},
          {"saturated_fraction", r.saturated_fraction},
          {"realtime_factor", r.realtime_factor},
          {"max_condition_number", r.max_condition_number},
          {"regularised_fraction", r.regularised_fraction},
          {"joint_limit_fraction", r.joint_limit_fraction},
          {"min_joint_limit_margin_rad", r.min_joint_limit_margin_rad},
          {"closest_limit_joint", r.closest_limit_joint},
          {"diverged", r.diverged},
          {"failure", r.failure}};
}

}  // namespace reldyn::sim
