#include "reldyn/control/controller_settings.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "reldyn/core/error.hpp"

namespace reldyn {

namespace {

using C = HybridControllerConfig;

// A setting stored in one field of the config.
template <typename T>
ControllerSetting field(const char* key, SettingType type, int size, SettingRange range, const char* help,
                        T C::*member) {
  ControllerSetting s{key, type, size, range, help, {}, {}, {}};
  s.set = [member](C& c, const SettingValue& v) {
    if constexpr (std::is_same_v<T, Vector3> || std::is_same_v<T, Vector6>) {
      c.*member = std::get<VectorX>(v);
    } else {
      c.*member = std::get<T>(v);
    }
  };
  s.get = [member](const C& c) -> SettingValue {
    if constexpr (std::is_same_v<T, Vector3> || std::is_same_v<T, Vector6>) {
      return VectorX(c.*member);
    } else {
      return c.*member;
    }
  };
  return s;
}

// A setting of the constrained law (config.constraints).
template <typename T>
ControllerSetting constraint(const char* key, SettingType type, SettingRange range, const char* help,
                             T ConstraintConfig::*member) {
  ControllerSetting s{key, type, 0, range, help, {}, {}, {}};
  s.set = [member](C& c, const SettingValue& v) { c.constraints.*member = std::get<T>(v); };
  s.get = [member](const C& c) -> SettingValue { return c.constraints.*member; };
  return s;
}

// A `name` setting of an enum stored at `access(config)`.
template <typename Enum, typename Access>
ControllerSetting named(const char* key, const char* help, Access access) {
  ControllerSetting s{key, SettingType::name, 0, SettingRange::any, help, enum_names<Enum>(), {}, {}};
  s.set = [access](C& c, const SettingValue& v) { access(c) = enum_from_name<Enum>(std::get<std::string>(v)); };
  s.get = [access](const C& c) -> SettingValue { return std::string(name_of(access(c))); };
  return s;
}

std::string number_text(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

// The problem alone: callers say which key and where it came from.
[[noreturn]] void bad(const std::string& problem) { throw Error(problem); }

std::vector<ControllerSetting> make_settings() {
  using T = SettingType;
  using R = SettingRange;
  std::vector<ControllerSetting> s = {
      named<RelativeJacobian>("jacobian", "relative Jacobian: relative (J_R) or identity_wrench (J'_R, Ψ = I)",
                              [](auto& c) -> auto& { return c.op.jacobian; }),
      named<InertiaFormula>("inertia", "relative inertia: exact (J_R A⁻¹ J_Rᵀ)⁻¹ or paper (eq. 17)",
                            [](auto& c) -> auto& { return c.op.inertia; }),
      named<SingularityHandling>("singularity", "exact Λ_R where J_R loses rank: none (error), clamp or damped",
                                 [](auto& c) -> auto& { return c.op.singularity; }),
      named<ForceLaw>("force_law", "how position and force commands combine: paper, unified or unified_projected",
                      [](auto& c) -> auto& { return c.force_law; }),
      field("rate_hz", T::number, 0, R::positive, "control rate (Hz)", &C::rate_hz),
      field("task_rotation", T::matrix, 0, R::rotation, "R_R: {2} coordinates to task coordinates", &C::task_rotation),
      field("position_axes", T::vector, 3, R::selection, "diag Σ_t, task axes: 1 position-, 0 force-controlled",
            &C::position_axes),
      field("orientation_axes", T::vector, 3, R::selection, "diag Σ_r, task axes: 1 orientation-, 0 moment-controlled",
            &C::orientation_axes),
      field("kp", T::vector, 6, R::non_negative, "K_p (1/s²), task axes", &C::kp),
      field("kv", T::vector, 6, R::non_negative, "K_v (1/s), task axes", &C::kv),
      field("kp_force", T::vector, 6, R::non_negative, "K_pF (dimensionless), task axes", &C::kp_force),
      field("ki_force", T::vector, 6, R::non_negative, "K_iF (1/s), task axes", &C::ki_force),
      field("kd_force", T::vector, 6, R::non_negative, "K_dF (1/s): damping on force axes", &C::kd_force),
      field("integral_limit", T::vector, 6, R::non_negative, "|K_iF ∫| clamp (N, N·m), task axes", &C::integral_limit),
      field("coriolis", T::flag, 0, R::any, "add the Coriolis torques h (the paper's robot had none)", &C::coriolis),
      named<VelocityEstimate>("velocity_estimate",
                              "joint velocity: measured (as given) or second_order (from the positions, no half-cycle lag)",
                              [](auto& c) -> auto& { return c.velocity_estimate; }),
      field("posture_kp", T::joint_vector, 0, R::non_negative, "null-space posture stiffness (1/s², × A_i)",
            &C::posture_kp),
      field("posture_kd", T::joint_vector, 0, R::non_negative, "null-space posture damping (1/s, × A_i)",
            &C::posture_kd),
      field("absolute_task", T::flag, 0, R::any, "pose task of the reference arm A in the null space",
            &C::absolute_task),
      field("absolute_kp", T::vector, 6, R::non_negative, "absolute task stiffness (N/m, N·m/rad), A's base",
            &C::absolute_kp),
      field("absolute_kd", T::vector, 6, R::non_negative, "absolute task damping (N·s/m, N·m·s/rad), A's base",
            &C::absolute_kd),
      field("torque_limit", T::joint_vector, 0, R::positive, "per-joint torque limit (N·m); empty = none",
            &C::torque_limit),
      field("send_gravity", T::flag, 0, R::any, "τ includes g (false: the robot's own controller adds it)",
            &C::send_gravity),
      field("joint_armature", T::joint_vector, 0, R::non_negative,
            "rotor inertia the model adds to A's diagonal (kg·m²); empty = link inertia only", &C::joint_armature),
      field("joint_viscous", T::joint_vector, 0, R::non_negative, "viscous friction compensated (N·m·s/rad)",
            &C::joint_viscous),
      field("joint_coulomb", T::joint_vector, 0, R::non_negative, "Coulomb friction compensated (N·m)",
            &C::joint_coulomb),
      field("sensor_in_tool", T::pose, 0, R::any, "F/T sensor frame {s} in the tool tip frame {3}", &C::sensor_in_tool),
      field("tool_mass", T::number, 0, R::non_negative, "mass of the tool beyond the F/T sensor (kg)", &C::tool_mass),
      field("tool_com", T::vector, 3, R::any, "the tool's centre of mass in the sensor frame {s} (m)", &C::tool_com),
      field("ft_bias", T::flag, 0, R::any, "take the F/T sensor's bias from the first reading after reset",
            &C::ft_bias),
      field("ft_lowpass_hz", T::number, 0, R::non_negative, "F/T first-order low-pass cutoff (Hz), 0 = none",
            &C::ft_lowpass_hz),
      constraint("constraint_joint_position", T::flag, R::any, "keep the joint position limits (QP)",
                 &ConstraintConfig::joint_position),
      constraint("constraint_position_margin_rad", T::number, R::non_negative,
                 "kept from each joint position limit (rad)", &ConstraintConfig::margin_rad),
      constraint("constraint_joint_velocity", T::flag, R::any, "keep the joint velocity limits (QP)",
                 &ConstraintConfig::joint_velocity),
      constraint("constraint_velocity_fraction", T::number, R::positive,
                 "share of each joint's velocity limit allowed, (0, 1]", &ConstraintConfig::velocity_fraction),
      constraint("constraint_torque", T::flag, R::any, "keep |τ| <= torque_limit inside the QP", &ConstraintConfig::torque),
      constraint("constraint_task_weight", T::number, R::positive,
                 "QP weight of the relative task's motion axes over the null-space tasks (>= 1)",
                 &ConstraintConfig::task_weight),
      constraint("constraint_task_force_weight", T::number, R::positive,
                 "QP weight of the relative task's force axes over the null-space tasks (>= 1)",
                 &ConstraintConfig::task_force_weight),
      constraint("constraint_deceleration_share", T::number, R::positive,
                 "share of the spare torque the position limits count on to stop a joint, (0, 1]",
                 &ConstraintConfig::deceleration_share),
      constraint("constraint_position_approach_s", T::number, R::non_negative,
                 "time constant of a joint's approach to its limit minus the margin (s; 0: off)",
                 &ConstraintConfig::approach_s),
      constraint("constraint_latency_cycles", T::number, R::non_negative,
                 "control cycles between a command and its effect the constraints predict over (FRI: 1)",
                 &ConstraintConfig::latency_cycles),
      constraint("constraint_external_torque", T::flag, R::any,
                 "count the external joint torques (the measured contact, set_external_torques) in the constraints' predicted q''",
                 &ConstraintConfig::external_torque),
      constraint("constraint_arm_distance", T::flag, R::any,
                 "keep the arms' capsules (and the torso) constraint_arm_distance_min_m apart (QP)",
                 &ConstraintConfig::arm_distance),
      constraint("constraint_arm_distance_min_m", T::number, R::non_negative,
                 "the least distance kept between the capsules (m)", &ConstraintConfig::arm_distance_min_m),
      constraint("constraint_arm_distance_pairs", T::text, R::any,
                 "the link pairs kept apart: auto, or \"A:link B:link, A:link torso, ...\"",
                 &ConstraintConfig::arm_distance_pairs),
      constraint("constraint_arm_distance_omega", T::number, R::positive,
                 "rate of the distance barrier d'' >= -2w d' - w^2 (d - d_min) (1/s)",
                 &ConstraintConfig::arm_distance_omega),
      constraint("joint_lower", T::joint_vector, R::any, "joint position lower limits (rad); empty = the URDF's",
                 &ConstraintConfig::joint_lower),
      constraint("joint_upper", T::joint_vector, R::any, "joint position upper limits (rad); empty = the URDF's",
                 &ConstraintConfig::joint_upper),
      constraint("joint_velocity_limit", T::joint_vector, R::positive,
                 "joint velocity limits (rad/s); empty = the URDF's", &ConstraintConfig::joint_velocity_limit),
  };
  ControllerSetting payload_mass{"payload_mass", T::number, 0, R::non_negative, "mass of the load held by A (kg)", {}, {}, {}};
  payload_mass.set = [](C& c, const SettingValue& v) { c.payload_A.mass = std::get<double>(v); };
  payload_mass.get = [](const C& c) -> SettingValue { return c.payload_A.mass; };
  ControllerSetting payload_com{"payload_com", T::vector, 3, R::any, "its centre of mass in {2} (m)", {}, {}, {}};
  payload_com.set = [](C& c, const SettingValue& v) { c.payload_A.com = std::get<VectorX>(v); };
  payload_com.get = [](const C& c) -> SettingValue { return VectorX(c.payload_A.com); };
  ControllerSetting payload_inertia{"payload_inertia", T::matrix, 0, R::any, "its inertia about the COM, {2} axes (kg·m²)", {}, {}, {}};
  payload_inertia.set = [](C& c, const SettingValue& v) { c.payload_A.inertia = std::get<Matrix3>(v); };
  payload_inertia.get = [](const C& c) -> SettingValue { return c.payload_A.inertia; };
  ControllerSetting min_eigenvalue{"min_eigenvalue", T::number, 0, R::positive,
                                   "σ_min of clamp/damped (1/kg, 1/(kg·m²))", {}, {}, {}};
  min_eigenvalue.set = [](C& c, const SettingValue& v) { c.op.min_eigenvalue = std::get<double>(v); };
  min_eigenvalue.get = [](const C& c) -> SettingValue { return c.op.min_eigenvalue; };
  s.insert(s.begin() + 3, min_eigenvalue);
  // Whole numbers of control cycles (the delay compensation, reldyn/control/state_predictor.hpp).
  auto cycles = [](const char* key, const char* help, int C::*member) {
    ControllerSetting c{key, T::number, 0, R::non_negative, help, {}, {}, {}};
    c.set = [member](C& config, const SettingValue& v) {
      const double n = std::get<double>(v);
      if (n != std::floor(n) || n > 100) bad("must be a whole number of cycles, 0..100, got " + number_text(n));
      config.*member = static_cast<int>(n);
    };
    c.get = [member](const C& config) -> SettingValue { return static_cast<double>(config.*member); };
    return c;
  };
  const auto after_velocity = std::find_if(s.begin(), s.end(), [](const ControllerSetting& x) { return x.key == "velocity_estimate"; }) + 1;
  s.insert(after_velocity,
           {cycles("delay_compensation_cycles",
                   "measurement delay (control cycles) the state is predicted over with the model; 0 = off",
                   &C::delay_compensation_cycles),
            cycles("delay_compensation_latency_cycles",
                   "cycles between a sent command and its effect, for that prediction (FRI: 1)",
                   &C::delay_compensation_latency_cycles)});
  for (auto& p : {payload_mass, payload_com, payload_inertia}) s.push_back(p);
  // The collision reaction (reldyn/control/collision_reaction.hpp) and its detectors' thresholds.
  s.push_back(named<CollisionReactionKind>("collision_reaction",
                                           "once a collision alarms: stop (brake), compliant (float), retract or none",
                                           [](auto& c) -> auto& { return c.collision.kind; }));
  auto collision = [](const char* key, SettingType type, SettingRange range, const char* help, auto member) {
    ControllerSetting c{key, type, 0, range, help, {}, {}, {}};
    using V = std::decay_t<decltype(CollisionReactionSettings{}.*member)>;
    c.set = [member](C& config, const SettingValue& v) { config.collision.*member = std::get<V>(v); };
    c.get = [member](const C& config) -> SettingValue { return config.collision.*member; };
    return c;
  };
  s.push_back(collision("collision_damping", T::number, R::positive, "the reaction's joint damping k_d (1/s, × A_i)",
                        &CollisionReactionSettings::damping));
  s.push_back(collision("collision_retract_speed", T::number, R::positive, "retract joint speed |q̇_d| (rad/s)",
                        &CollisionReactionSettings::retract_speed));
  s.push_back(collision("collision_retract_distance", T::number, R::positive,
                        "retract joint distance |q_d − q_alarm| before holding (rad)",
                        &CollisionReactionSettings::retract_distance));
  s.push_back(collision("collision_threshold", T::joint_vector, R::positive,
                        "collision detectors' per-joint threshold (N·m); empty = 10 N·m",
                        &CollisionReactionSettings::threshold));
  return s;
}


void check_range(const ControllerSetting& s, const double* values, Eigen::Index n) {
  for (Eigen::Index i = 0; i < n; ++i) {
    const double v = values[i];
    if (!std::isfinite(v)) bad("must be finite, got " + number_text(v));
    if (s.range == SettingRange::non_negative && v < 0) bad("must be >= 0, got " + number_text(v));
    if (s.range == SettingRange::positive && !(v > 0)) bad("must be > 0, got " + number_text(v));
    if (s.range == SettingRange::selection && v != 0 && v != 1) bad("entries must be 0 or 1, got " + number_text(v));
  }
}

// `value` in the setting's own representation, checked.
SettingValue checked(const ControllerSetting& s, SettingValue value, int dof) {
  const bool is_number = std::holds_alternative<double>(value);
  switch (s.type) {
    case SettingType::number:
      if (!is_number) bad("must be a number");
      check_range(s, &std::get<double>(value), 1);
      return value;
    case SettingType::flag:
      if (!std::holds_alternative<bool>(value)) bad("must be true or false");
      return value;
    case SettingType::name: {
      if (!std::holds_alternative<std::string>(value)) bad("must be a string");
      const std::string& name = std::get<std::string>(value);
      for (const std::string& c : s.choices) {
        if (c == name) return value;
      }
      bad("must be one of " + choices_text(s.choices) + ", got '" + name + "'");
    }
    case SettingType::text:
      if (!std::holds_alternative<std::string>(value)) bad("must be a string");
      return value;
    case SettingType::vector:
    case SettingType::joint_vector: {
      const bool joints = s.type == SettingType::joint_vector;
      const int n = joints ? dof : s.size;
      if (is_number) value = VectorX(VectorX::Constant(n, std::get<double>(value)));
      if (!std::holds_alternative<VectorX>(value)) bad("must be a number or " + std::to_string(n) + " values");
      const VectorX& v = std::get<VectorX>(value);
      if (v.size() != n && !(joints && v.size() == 0)) {
        bad("must be a number or " + std::to_string(n) + " values, got " + std::to_string(v.size()));
      }
      check_range(s, v.data(), v.size());
      return value;
    }
    case SettingType::matrix: {
      if (!std::holds_alternative<Matrix3>(value)) bad("must be a 3 x 3 matrix");
      const Matrix3& m = std::get<Matrix3>(value);
      check_range(s, m.data(), 9);
      if (s.range == SettingRange::rotation &&
          ((m.transpose() * m - Matrix3::Identity()).norm() > 1e-6 || m.determinant() < 0.0)) {
        bad("must be a rotation matrix");
      }
      return value;
    }
    case SettingType::pose: {
      if (!std::holds_alternative<Pose>(value)) bad("must be a pose");
      const Pose& p = std::get<Pose>(value);
      if (!all_finite(p.position) || (p.rotation.transpose() * p.rotation - Matrix3::Identity()).norm() > 1e-6) {
        bad("must be a finite rigid transform");
      }
      return value;
    }
  }
  return value;
}

}  // namespace

const std::vector<ControllerSetting>& controller_settings() {
  static const std::vector<ControllerSetting> table = make_settings();
  return table;
}

const char* constraint_setting_key(std::string_view family, std::string_view field) {
  static constexpr const char* table[][3] = {
      {"joint_position", "", "constraint_joint_position"},
      {"joint_position", "margin_rad", "constraint_position_margin_rad"},
      {"joint_position", "approach_s", "constraint_position_approach_s"},
      {"joint_velocity", "", "constraint_joint_velocity"},
      {"joint_velocity", "fraction", "constraint_velocity_fraction"},
      {"torque", "", "constraint_torque"},
      {"task_weight", "", "constraint_task_weight"},
      {"task_force_weight", "", "constraint_task_force_weight"},
      {"deceleration_share", "", "constraint_deceleration_share"},
      {"latency_cycles", "", "constraint_latency_cycles"},
      {"external_torque", "", "constraint_external_torque"},
      {"arm_distance", "", "constraint_arm_distance"},
      {"arm_distance", "min_m", "constraint_arm_distance_min_m"},
      {"arm_distance", "pairs", "constraint_arm_distance_pairs"},
      {"arm_distance", "omega", "constraint_arm_distance_omega"},
  };
  for (const auto& row : table) {
    if (family == row[0] && field == row[1]) return row[2];
  }
  return nullptr;
}

const ControllerSetting* find_controller_setting(std::string_view key) {
  for (const ControllerSetting& s : controller_settings()) {
    if (s.key == key) return &s;
  }
  return nullptr;
}

void set_controller_setting(HybridControllerConfig& config, const ControllerSetting& setting, SettingValue value,
                            int dof) {
  setting.set(config, checked(setting, std::move(value), dof));
}

void check_controller_config(const HybridControllerConfig& config, int dof) {
  for (const ControllerSetting& s : controller_settings()) {
    try {
      checked(s, s.get(config), dof);
    } catch (const Error& e) {
      throw Error("controller: '" + s.key + "' " + e.what());
    }
  }
}

}  // namespace reldyn
