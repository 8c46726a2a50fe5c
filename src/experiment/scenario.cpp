// Scenario files: the strict loader (src/yaml/strict_yaml.hpp).
#include "reldyn/experiment/scenario.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <set>
#include <tuple>

#include "reldyn/control/controller_settings.hpp"
#include "reldyn/core/error.hpp"
#include "reldyn/setup/dual_arm_setup.hpp"
#include "reldyn/urdf/arm_description.hpp"
#include "scenario_vision.hpp"
#include "strict_yaml.hpp"

namespace reldyn::experiment {

using yaml::Reader;

const std::map<std::string, std::string>& scenario_owned_settings() {
  static const std::map<std::string, std::string> owned = {
      {"rate_hz", "runs[].rate_hz"},          {"position_axes", "task.position_axes"},
      {"torque_limit", "the URDF effort limits"}, {"sensor_in_tool", "sensor.frame"},
      {"tool_mass", "sensor.tool_links"},     {"tool_com", "sensor.tool_links"},
      {"payload_mass", "plant.chain"},        {"payload_com", "plant.chain"},
      {"payload_inertia", "plant.chain"},     {"send_gravity", "plant.robot_controller.gravity_compensation"},
      {"joint_armature", "model_drive_inertia"}, {"joint_viscous", "model_friction"},
      {"joint_coulomb", "model_friction"}, {"joint_lower", "the URDF joint limits"},
      {"joint_upper", "the URDF joint limits"}, {"joint_velocity_limit", "the URDF joint limits"}};
  return owned;
}

SettingValue setting_value(const Reader& r, const YAML::Node& n, const std::string& key, const ControllerSetting& s) {
  switch (s.type) {
    case SettingType::number: return r.number(n, key);
    case SettingType::flag: return r.boolean(n, key);
    case SettingType::name:
    case SettingType::text: return r.text(n, key);
    case SettingType::vector:
    case SettingType::joint_vector:
      return n.IsSequence() ? SettingValue(r.vector(n, key, 0)) : SettingValue(r.number(n, key));
    case SettingType::matrix: {
      if (!n.IsSequence() || n.size() != 3) r.fail(key, "must be a 3 x 3 matrix (three rows of 3 numbers)");
      Matrix3 m;
      for (int i = 0; i < 3; ++i) m.row(i) = r.vector(n[i], key + "[" + std::to_string(i) + "]", 3).transpose();
      return m;
    }
    case SettingType::pose: break;
  }
  r.fail(key, "cannot be set in a scenario file");
}

namespace {

int setup_dof(const std::string& setup_path);

Vector3 selection(const Reader& r, const YAML::Node& n, const std::string& key) {
  const Vector3 v = r.vector(n, key, 3);
  for (int i = 0; i < 3; ++i) {
    if (v(i) != 0.0 && v(i) != 1.0) r.fail(key, "entries must be 0 or 1");
  }
  return v;
}

void set_setting(const Reader& r, const YAML::Node& value, const std::string& where, const ControllerSetting& setting,
                 ConfigurationSpec& spec, int dof) {
  // Read outside the try: the reader's own errors already name the file and the key.
  SettingValue v = setting_value(r, value, where, setting);
  try {
    set_controller_setting(spec.config, setting, std::move(v), dof);
  } catch (const Error& e) {
    r.fail(where, e.what());
  }
}

// `pairs: auto` or `pairs: [[A:link, B:link], [A:link, torso], ...]` as the setting's text.
std::string pair_text(const Reader& r, const YAML::Node& n, const std::string& key) {
  if (!n.IsSequence()) {
    const std::string text = r.text(n, key);
    if (text != "auto") r.fail(key, "must be auto or a list of [link, link] pairs");
    return text;
  }
  std::string out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string at = key + "[" + std::to_string(i) + "]";
    if (!n[i].IsSequence() || n[i].size() != 2) r.fail(at, "must be a pair [link, link]");
    out += (out.empty() ? "" : ", ") + r.text(n[i][0], at) + " " + r.text(n[i][1], at);
  }
  if (out.empty()) r.fail(key, "names no pair");
  return out;
}

// `constraints: {joint_position: {margin_rad, approach_s}, joint_velocity: {fraction}, torque, task_weight,
// task_force_weight, deceleration_share, latency_cycles, arm_distance: {min_m, pairs, omega}, external_torque}`: each
// entry one of the constraint_* settings (constraint_setting_key()); a family given as a mapping is on.
void read_constraints(const Reader& r, const YAML::Node& n, const std::string& key, ConfigurationSpec& spec, int dof) {
  r.keys(n, key, {"joint_position", "joint_velocity", "torque", "task_weight", "task_force_weight", "deceleration_share", "latency_cycles",
                  "arm_distance", "external_torque"});
  for (const auto& item : n) {
    const std::string family = Reader::one_line(item.first);
    const std::string where = Reader::join(key, family);
    const ControllerSetting& flag = *find_controller_setting(constraint_setting_key(family, ""));
    if (!item.second.IsMap()) {
      set_setting(r, item.second, where, flag, spec, dof);
      continue;
    }
    if (family == "joint_position") {
      r.keys(item.second, where, {"margin_rad", "approach_s"});
    } else if (family == "joint_velocity") {
      r.keys(item.second, where, {"fraction"});
    } else if (family == "arm_distance") {
      r.keys(item.second, where, {"min_m", "pairs", "omega"});
    } else {
      r.fail(where, flag.type == SettingType::flag ? "must be true or false" : "must be a number");
    }
    set_setting(r, YAML::Node(true), where, flag, spec, dof);
    for (const auto& sub : item.second) {
      const std::string field = Reader::one_line(sub.first);
      const YAML::Node value = field == "pairs" ? YAML::Node(pair_text(r, sub.second, Reader::join(where, field))) : sub.second;
      set_setting(r, value, Reader::join(where, field), *find_controller_setting(constraint_setting_key(family, field)),
                  spec, dof);
    }
  }
}

ConfigurationSpec read_configuration(const Reader& r, const YAML::Node& n, const std::string& key,
                                     const std::string& name, int dof) {
  if (!n.IsMap()) r.fail(key, "must be a mapping");
  ConfigurationSpec spec;
  spec.name = name;
  for (const auto& item : n) {
    const std::string k = Reader::one_line(item.first);
    const std::string where = Reader::join(key, k);
    if (k == "model_friction") {
      spec.friction = r.choice<DriveModel>(item.second, where);
      continue;
    }
    if (k == "expected") {
      spec.expected_fail = r.choice(item.second, where, {"pass", "fail"}) == "fail";
      continue;
    }
    if (k == "disturbance_compensation") {
      spec.disturbance_compensation = r.boolean(item.second, where);
      continue;
    }
    if (k == "yield_damping") {
      spec.yield_damping = r.non_negative(item.second, where);
      continue;
    }
    if (k == "model_drive_inertia") {
      const bool named = item.second.IsScalar() && (item.second.Scalar() == "none" || item.second.Scalar() == "nominal");
      spec.drive_inertia = named ? (item.second.Scalar() == "nominal" ? 1.0 : 0.0) : r.non_negative(item.second, where);
      continue;
    }
    if (k == "model_drive_inertia_floor") {
      spec.drive_inertia_floor = r.non_negative(item.second, where);
      continue;
    }
    if (k == "constraints") {
      if (!item.second.IsMap()) r.fail(where, "must be a mapping");
      read_constraints(r, item.second, where, spec, dof);
      continue;
    }
    const auto owned = scenario_owned_settings().find(k);
    if (owned != scenario_owned_settings().end()) r.fail(where, "is set by the scenario's " + owned->second);
    const ControllerSetting* setting = find_controller_setting(k);
    if (!item.first.IsScalar() || !setting) r.fail(where, "is not a known key");
    set_setting(r, item.second, where, *setting, spec, dof);
  }
  for (const char* required : {"kp", "kv"}) {
    if (!n[required]) r.fail(Reader::join(key, required), "is missing");
  }
  return spec;
}

// A person's forearm striking an arm link (disturbances.NAME.collision_body).
CollisionBodyOptions read_collision_body(const Reader& r, const YAML::Node& n, const std::string& k) {
  r.keys(n, k, {"arm", "link", "offset", "direction", "speed_mps", "start_s", "mass_kg", "radius_m", "length_m",
                "approach_m", "depth_m", "drive_stiffness_N_per_m", "drive_damping_ratio", "contact_stiffness_N_per_m",
                "contact_damping_ratio", "friction"},
         {"arm", "link", "direction"});
  CollisionBodyOptions c;
  c.enabled = true;
  c.arm = r.choice(n["arm"], k + ".arm", {"A", "B"}) == "A" ? 0 : 1;
  c.link = r.text(n["link"], k + ".link");
  if (n["offset"]) c.offset = r.vector(n["offset"], k + ".offset", 3);
  c.direction = r.vector(n["direction"], k + ".direction", 3);
  if (c.direction.norm() < 1e-9) r.fail(k + ".direction", "must be non-zero");
  c.direction.normalize();
  if (n["speed_mps"]) c.speed = r.positive(n["speed_mps"], k + ".speed_mps");
  if (n["start_s"]) c.start_s = r.non_negative(n["start_s"], k + ".start_s");
  if (n["mass_kg"]) c.mass = r.positive(n["mass_kg"], k + ".mass_kg");
  if (n["radius_m"]) c.radius = r.positive(n["radius_m"], k + ".radius_m");
  if (n["length_m"]) c.length = r.positive(n["length_m"], k + ".length_m");
  if (n["approach_m"]) c.approach = r.positive(n["approach_m"], k + ".approach_m");
  if (n["depth_m"]) c.depth = r.number(n["depth_m"], k + ".depth_m");
  if (c.approach + c.depth <= 0.0) r.fail(k + ".depth_m", "must leave the person's motion a positive length (approach_m + depth_m > 0)");
  if (n["drive_stiffness_N_per_m"]) c.drive_stiffness = r.positive(n["drive_stiffness_N_per_m"], k + ".drive_stiffness_N_per_m");
  if (n["drive_damping_ratio"]) c.drive_damping_ratio = r.non_negative(n["drive_damping_ratio"], k + ".drive_damping_ratio");
  if (n["contact_stiffness_N_per_m"]) {
    c.contact_stiffness = r.positive(n["contact_stiffness_N_per_m"], k + ".contact_stiffness_N_per_m");
  }
  if (n["contact_damping_ratio"]) c.contact_damping_ratio = r.non_negative(n["contact_damping_ratio"], k + ".contact_damping_ratio");
  if (n["friction"]) c.friction = r.non_negative(n["friction"], k + ".friction");
  return c;
}

DisturbanceSpec read_disturbance(const Reader& r, const YAML::Node& n, const std::string& key, const std::string& name) {
  DisturbanceSpec d;
  d.name = name;
  if (n.IsNull()) return d;
  r.keys(n, key, {"attractor", "push", "collision_body"});
  if (const YAML::Node a = n["attractor"]) {
    const std::string k = key + ".attractor";
    r.keys(a, k, {"stiffness", "damping", "start_s", "components", "mode"}, {"components"});
    d.attractor = true;
    if (a["mode"]) d.mode = enum_from_name<OperatorMode>(r.choice(a["mode"], k + ".mode", {"commanded", "external_force"}));
    if (a["stiffness"]) d.stiffness = r.positive(a["stiffness"], k + ".stiffness");
    if (a["damping"]) d.damping = r.non_negative(a["damping"], k + ".damping");
    if (a["start_s"]) d.start_s = r.number(a["start_s"], k + ".start_s");
    if (!a["components"].IsSequence()) r.fail(k + ".components", "must be a list");
    for (std::size_t i = 0; i < a["components"].size(); ++i) {
      const std::string ck = k + ".components[" + std::to_string(i) + "]";
      const YAML::Node c = a["components"][i];
      r.keys(c, ck, {"axis", "amplitude", "period_s"}, {"axis", "amplitude", "period_s"});
      AttractorComponent comp;
      comp.axis = r.vector(c["axis"], ck + ".axis", 3);
      if (comp.axis.norm() < 1e-9) r.fail(ck + ".axis", "must be non-zero");
      comp.axis.normalize();
      comp.amplitude = r.number(c["amplitude"], ck + ".amplitude");
      comp.period_s = r.positive(c["period_s"], ck + ".period_s");
      d.components.push_back(comp);
    }
  }
  if (const YAML::Node p = n["push"]) {
    const std::string k = key + ".push";
    r.keys(p, k, {"link", "force", "start_s", "period_s"}, {"force"});
    d.push = true;
    if (p["link"]) d.push_link = r.text(p["link"], k + ".link");
    d.push_force = r.vector(p["force"], k + ".force", 3);
    if (p["start_s"]) d.push_start_s = r.number(p["start_s"], k + ".start_s");
    if (p["period_s"]) d.push_period_s = r.positive(p["period_s"], k + ".period_s");
  }
  if (const YAML::Node c = n["collision_body"]) d.collision_body = read_collision_body(r, c, key + ".collision_body");
  return d;
}

// plant.drive_values: per joint, the same list for both arms (they must have as many joints).
void read_drive_values(const Reader& r, const YAML::Node& n, const std::string& setup_path, DriveValues& v) {
  const std::string key = "plant.drive_values";
  r.keys(n, key, {"armature", "viscous", "coulomb", "joint_stiffness", "motor_viscous", "motor_coulomb"});
  const DualArmSetup setup = load_dual_arm_setup(setup_path);
  if (setup.arm_A.dof != setup.arm_B.dof) {
    r.fail(key, "sets both arms' joints alike, but arm A has " + std::to_string(setup.arm_A.dof) + " joints and arm B " +
                    std::to_string(setup.arm_B.dof));
  }
  const int dof = setup.arm_A.dof;
  for (auto [name, values, positive] : {std::tuple{"armature", &v.armature, true}, std::tuple{"viscous", &v.viscous, false},
                                        std::tuple{"coulomb", &v.coulomb, false},
                                        std::tuple{"joint_stiffness", &v.joint_stiffness, true},
                                        std::tuple{"motor_viscous", &v.motor_viscous, false},
                                        std::tuple{"motor_coulomb", &v.motor_coulomb, false}}) {
    if (!n[name]) continue;
    const std::string k = key + "." + name;
    if (!n[name].IsSequence() || static_cast<int>(n[name].size()) != dof) {
      r.fail(k, "must be a list of " + std::to_string(dof) + " numbers, one per joint of each arm");
    }
    const std::vector<double> x = r.numbers(n[name], k, 0.0, positive);
    *values = Eigen::Map<const VectorX>(x.data(), dof);
  }
  if (v.joint_stiffness.size() > 0 && !(setup.arm_A.drive.elastic() && setup.arm_B.drive.elastic())) {
    r.fail(key + ".joint_stiffness", "needs elastic joints in the setup (its drive blocks' joint_stiffness and joint_damping)");
  }
}

// plant.cover: a soft cover on arm links (the links are checked against the setup in check_cover).
void read_cover(const Reader& r, const YAML::Node& n, CoverOptions& c) {
  const std::string k = "plant.cover";
  r.keys(n, k, {"stiffness_N_per_mm", "thickness_m", "damping_ratio", "arms", "links"}, {"stiffness_N_per_mm", "thickness_m"});
  c.enabled = true;
  const double per_mm = r.positive(n["stiffness_N_per_mm"], k + ".stiffness_N_per_mm");
  if (per_mm > 1000.0) r.fail(k + ".stiffness_N_per_mm", "must be <= 1000 N/mm (stiffer than any body region: no cover)");
  c.stiffness = 1000.0 * per_mm;
  c.thickness = r.positive(n["thickness_m"], k + ".thickness_m");
  if (c.thickness > 0.1) r.fail(k + ".thickness_m", "must be <= 0.1 m (a cover, not a wall)");
  if (n["damping_ratio"]) c.damping_ratio = r.non_negative(n["damping_ratio"], k + ".damping_ratio");
  if (n["arms"]) {
    c.arms = {false, false};
    for (const std::string& arm : r.strings(n["arms"], k + ".arms")) {
      if (arm != "A" && arm != "B") r.fail(k + ".arms", "must list arms A and/or B, not '" + arm + "'");
      c.arms[arm == "A" ? 0 : 1] = true;
    }
  }
  if (n["links"]) c.links = r.strings(n["links"], k + ".links");
}

void read_plant(const Reader& r, const YAML::Node& p, Scenario& s) {
  r.keys(p, "plant", {"timestep", "joint_damping", "sponge_friction", "contact_solref", "contact_solimp", "contact_link",
                      "chain", "cabinet", "drive", "scale", "drive_values", "robot_controller", "stand",
                      "friction_timeconst", "cover"});
  PlantOptions& o = s.plant;
  if (p["contact_link"]) o.contact_link = r.text(p["contact_link"], "plant.contact_link");
  if (p["drive"]) o.drive = r.boolean(p["drive"], "plant.drive");
  if (const YAML::Node k = p["scale"]) {
    r.keys(k, "plant.scale", {"armature", "viscous", "coulomb", "joint_stiffness", "motor_viscous", "motor_coulomb"});
    DriveScale& d = o.drive_scale;
    for (auto [name, value] : {std::pair{"armature", &d.armature}, std::pair{"viscous", &d.viscous},
                               std::pair{"coulomb", &d.coulomb}, std::pair{"joint_stiffness", &d.joint_stiffness},
                               std::pair{"motor_viscous", &d.motor_viscous}, std::pair{"motor_coulomb", &d.motor_coulomb}}) {
      if (k[name]) *value = r.non_negative(k[name], std::string("plant.scale.") + name);
    }
  }
  if (p["drive_values"]) read_drive_values(r, p["drive_values"], s.setup_path, o.drive_values);
  if (const YAML::Node c = p["robot_controller"]) {
    const std::string key = "plant.robot_controller";
    r.keys(c, key, {"latency_cycles", "rate_hz", "stiffness", "damping", "command_position", "gravity_compensation"});
    RobotControllerOptions& rc = o.robot_controller;
    if (c["latency_cycles"]) rc.latency_cycles = r.integer(c["latency_cycles"], key + ".latency_cycles", 0, 100);
    if (c["rate_hz"]) rc.rate_hz = r.positive(c["rate_hz"], key + ".rate_hz");
    if (c["stiffness"]) rc.stiffness = r.non_negative(c["stiffness"], key + ".stiffness");
    if (c["damping"]) rc.damping = r.non_negative(c["damping"], key + ".damping");
    if (c["command_position"]) rc.command_start = r.choice(c["command_position"], key + ".command_position", {"measured", "start"}) == "start";
    if (c["gravity_compensation"]) rc.gravity = r.boolean(c["gravity_compensation"], key + ".gravity_compensation");
  }
  if (p["contact_solref"]) o.contact_solref = r.text(p["contact_solref"], "plant.contact_solref");
  if (p["contact_solimp"]) o.contact_solimp = r.text(p["contact_solimp"], "plant.contact_solimp");
  if (p["timestep"]) o.timestep = r.positive(p["timestep"], "plant.timestep");
  if (o.timestep > 0.005) r.fail("plant.timestep", "must be <= 0.005 s (contact solref is 0.1 s)");
  if (p["joint_damping"]) o.joint_damping = r.non_negative(p["joint_damping"], "plant.joint_damping");
  if (p["friction_timeconst"]) o.friction_timeconst = r.non_negative(p["friction_timeconst"], "plant.friction_timeconst");
  if (p["sponge_friction"]) o.sponge_friction = r.positive(p["sponge_friction"], "plant.sponge_friction");
  if (const YAML::Node c = p["chain"]) {
    r.keys(c, "plant.chain", {"mass", "length", "z_start", "half_width", "known_to_controller"});
    if (c["known_to_controller"]) s.payload_known = r.boolean(c["known_to_controller"], "plant.chain.known_to_controller");
    o.chain.enabled = true;
    if (c["mass"]) o.chain.mass = r.non_negative(c["mass"], "plant.chain.mass");
    if (c["length"]) o.chain.length = r.positive(c["length"], "plant.chain.length");
    if (c["z_start"]) o.chain.z_start = r.number(c["z_start"], "plant.chain.z_start");
    if (c["half_width"]) o.chain.half_width = r.positive(c["half_width"], "plant.chain.half_width");
  }
  if (p["stand"]) read_stand(r, p["stand"], s);
  if (p["cover"]) read_cover(r, p["cover"], o.cover);
  if (const YAML::Node c = p["cabinet"]) {
    const std::string k = "plant.cabinet";
    r.keys(c, k, {"door_plane_point", "door_width", "door_height", "handle_offset", "hinge_damping", "door_B_stiffness"});
    CabinetOptions& cab = o.cabinet;
    cab.enabled = true;
    if (c["door_plane_point"]) cab.door_plane_point = r.vector(c["door_plane_point"], k + ".door_plane_point", 3);
    if (c["door_width"]) cab.door_width = r.positive(c["door_width"], k + ".door_width");
    if (c["door_height"]) cab.door_height = r.positive(c["door_height"], k + ".door_height");
    if (c["handle_offset"]) cab.handle_offset = r.number(c["handle_offset"], k + ".handle_offset");
    if (c["hinge_damping"]) cab.hinge_damping = r.non_negative(c["hinge_damping"], k + ".hinge_damping");
    if (c["door_B_stiffness"]) cab.door_B_stiffness = r.non_negative(c["door_B_stiffness"], k + ".door_B_stiffness");
  }
}

void read_task(const Reader& r, const YAML::Node& t, Scenario& s) {
  r.keys(t, "task", {"position_axes", "orientation_axes", "wrench", "trajectory"}, {"position_axes", "wrench"});
  s.position_axes = selection(r, t["position_axes"], "task.position_axes");
  if (t["orientation_axes"]) s.orientation_axes = selection(r, t["orientation_axes"], "task.orientation_axes");
  s.wrench = r.vector(t["wrench"], "task.wrench", 6);
  if (const YAML::Node tr = t["trajectory"]) {
    const std::string k = "task.trajectory";
    r.keys(tr, k, {"axis", "kind", "amplitude", "omega", "phase_deg"}, {"axis", "kind"});
    s.trajectory.axis = r.integer(tr["axis"], k + ".axis", 0, 5);
    s.trajectory.kind = r.choice<TrajectoryKind>(tr["kind"], k + ".kind");
    if (tr["amplitude"]) s.trajectory.amplitude = r.number(tr["amplitude"], k + ".amplitude");
    if (tr["omega"]) s.trajectory.omega = r.number(tr["omega"], k + ".omega");
    if (tr["phase_deg"]) s.trajectory.phase_deg = r.number(tr["phase_deg"], k + ".phase_deg");
  }
}

void read_sensor(const Reader& r, const YAML::Node& se, Scenario& s) {
  r.keys(se, "sensor", {"frame", "tool_links", "noise_N", "noise_Nm", "delay_cycles", "offset", "encoder_resolution_rad",
                        "encoder_noise_rad", "velocity", "velocity_lowpass_hz", "joint_torque_noise_Nm",
                        "joint_torque_offset_Nm", "joint_torque_filter_hz"});
  SensorSpec& o = s.sensor;
  if (se["encoder_resolution_rad"]) o.encoder_resolution_rad = r.non_negative(se["encoder_resolution_rad"], "sensor.encoder_resolution_rad");
  if (se["encoder_noise_rad"]) o.encoder_noise_rad = r.non_negative(se["encoder_noise_rad"], "sensor.encoder_noise_rad");
  if (se["velocity"]) o.velocity_from_positions = r.choice(se["velocity"], "sensor.velocity", {"differentiated", "exact"}) == "differentiated";
  if (se["velocity_lowpass_hz"]) o.velocity_lowpass_hz = r.non_negative(se["velocity_lowpass_hz"], "sensor.velocity_lowpass_hz");
  if (se["joint_torque_noise_Nm"]) o.joint_torque_noise_Nm = r.non_negative(se["joint_torque_noise_Nm"], "sensor.joint_torque_noise_Nm");
  if (const YAML::Node off = se["joint_torque_offset_Nm"]) {
    const std::string k = "sensor.joint_torque_offset_Nm";
    const int dof = setup_dof(s.setup_path);
    if (off.IsSequence() && static_cast<int>(off.size()) != dof) {
      r.fail(k, "must be one number or a list of " + std::to_string(dof) + " (both arms' joints, A first)");
    }
    o.joint_torque_offset_Nm = off.IsSequence() ? r.vector(off, k, dof) : VectorX::Constant(1, r.number(off, k));
  }
  if (se["joint_torque_filter_hz"]) s.plant.torque_sensor_filter_hz = r.non_negative(se["joint_torque_filter_hz"], "sensor.joint_torque_filter_hz");
  if (se["frame"]) o.frame = r.text(se["frame"], "sensor.frame");
  if (se["tool_links"]) o.tool_links = r.strings(se["tool_links"], "sensor.tool_links");
  if (se["noise_N"]) o.noise_N = r.non_negative(se["noise_N"], "sensor.noise_N");
  if (se["noise_Nm"]) o.noise_Nm = r.non_negative(se["noise_Nm"], "sensor.noise_Nm");
  if (se["delay_cycles"]) o.delay_cycles = r.integer(se["delay_cycles"], "sensor.delay_cycles", 0, 100);
  if (se["offset"]) s.plant.ft_offset = r.vector(se["offset"], "sensor.offset", 6);
}

void read_reference_task(const Reader& r, const YAML::Node& rt, Scenario& s) {
  r.keys(rt, "reference_task", {"kind", "amplitude_deg", "period_s", "start_s", "kp", "kd"}, {"kind", "kp", "kd"});
  r.choice(rt["kind"], "reference_task.kind", {"door"});
  if (!s.plant.cabinet.enabled) r.fail("reference_task", "kind 'door' needs plant.cabinet");
  ReferenceTask& t = s.reference_task;
  t.enabled = true;
  if (rt["amplitude_deg"]) t.amplitude_deg = r.number(rt["amplitude_deg"], "reference_task.amplitude_deg");
  if (rt["period_s"]) t.period_s = r.positive(rt["period_s"], "reference_task.period_s");
  if (rt["start_s"]) t.start_s = r.number(rt["start_s"], "reference_task.start_s");
  t.kp = r.vector(rt["kp"], "reference_task.kp", 6);
  t.kd = r.vector(rt["kd"], "reference_task.kd", 6);
}

// Every (configuration, rate, disturbance) of one runs[] entry.
void read_run(const Reader& r, const YAML::Node& n, const std::string& k, Scenario& s, std::set<std::string>& names) {
  r.keys(n, k, {"name", "configuration", "rate_hz", "disturbance", "jacobian", "drive", "expected", "cover"}, {"configuration"});
  const std::vector<std::string> configurations = r.strings(n["configuration"], k + ".configuration");
  for (const std::string& conf : configurations) {
    if (!s.configurations.count(conf)) r.fail(k + ".configuration", "names no configuration ('" + conf + "')");
  }
  const std::vector<double> rates =
      !n["rate_hz"] ? std::vector<double>{125.0}
                    : (n["rate_hz"].IsSequence() ? r.numbers(n["rate_hz"], k + ".rate_hz", 0.0, true)
                                                 : std::vector<double>{r.positive(n["rate_hz"], k + ".rate_hz")});
  for (double rate : rates) {
    const double steps = 1.0 / (rate * s.plant.timestep);
    if (std::abs(steps - std::round(steps)) > 1e-9 || steps < 1) {
      r.fail(k + ".rate_hz", "the control period must be a whole number of plant steps");
    }
  }
  const std::vector<std::string> disturbances =
      n["disturbance"] ? r.strings(n["disturbance"], k + ".disturbance") : std::vector<std::string>{"none"};
  for (const std::string& d : disturbances) {
    if (!s.disturbances.count(d)) r.fail(k + ".disturbance", "names no disturbance ('" + d + "')");
  }
  RunSpec run;
  if (n["jacobian"]) run.jacobian = r.choice<RelativeJacobian>(n["jacobian"], k + ".jacobian");
  if (n["drive"]) run.plant_drive = r.boolean(n["drive"], k + ".drive");
  if (n["cover"]) run.plant_cover = r.boolean(n["cover"], k + ".cover");
  if (run.plant_cover.value_or(false) && !s.plant.cover.enabled) r.fail(k + ".cover", "is true but the scenario has no plant.cover");
  if (n["expected"]) run.expected_fail = r.choice(n["expected"], k + ".expected", {"pass", "fail"}) == "fail";
  const std::string jacobian = !run.jacobian ? "" : (*run.jacobian == RelativeJacobian::relative ? "_JR" : "_JpR");
  const std::string plant = std::string(run.plant_drive && !*run.plant_drive && s.plant.drive ? "_ideal" : "") +
                            (s.plant.cover.enabled && run.plant_cover.value_or(true) ? "_covered" : "");
  const bool single = configurations.size() == 1 && rates.size() == 1 && disturbances.size() == 1;
  for (const std::string& conf : configurations) {
    for (double rate : rates) {
      for (const std::string& d : disturbances) {
        run.configuration = conf;
        run.rate_hz = rate;
        run.disturbance = d;
        run.name = n["name"] && single ? r.text(n["name"], k + ".name")
                                       : conf + jacobian + "_" + std::to_string(static_cast<int>(std::lround(rate))) +
                                             "hz_" + d + plant;
        if (!names.insert(run.name).second) r.fail(k, "duplicate run name '" + run.name + "'");
        s.runs.push_back(run);
      }
    }
  }
}

// The sensor and the tool on arm B: links of B, the contact among the tool links; the plant
// measures the wrench in the controller's sensor frame.
void check_tool(const Reader& r, Scenario& s) {
  const DualArmSetup setup = load_dual_arm_setup(s.setup_path);
  const ArmSetup& B = setup.arm_B;
  const auto check_link = [&](const std::string& link, const std::string& key) {
    try {
      load_arm_description(B.urdf, B.base_link, link);
    } catch (const Error& e) {
      r.fail(key, "names no usable link of arm B ('" + link + "'): " + e.what());
    }
  };
  check_link(s.sensor.frame, "sensor.frame");
  for (std::size_t i = 0; i < s.sensor.tool_links.size(); ++i) {
    check_link(s.sensor.tool_links[i], "sensor.tool_links[" + std::to_string(i) + "]");
  }
  check_link(s.plant.contact_link, "plant.contact_link");
  const auto& tool = s.sensor.tool_links;
  if (std::find(tool.begin(), tool.end(), s.plant.contact_link) == tool.end()) {
    r.fail("plant.contact_link", "'" + s.plant.contact_link + "' is not one of sensor.tool_links (the links beyond the "
           "F/T sensor): the sensor would not measure the contact");
  }
  s.plant.sensor_frame = s.sensor.frame;
  s.plant.tool_links = s.sensor.tool_links;
}

// plant.cover's links: links of each covered arm, with a collision shape to cover.
void check_cover(const Reader& r, const Scenario& s) {
  const CoverOptions& c = s.plant.cover;
  if (!c.enabled) return;
  const DualArmSetup setup = load_dual_arm_setup(s.setup_path);
  for (int arm = 0; arm < 2; ++arm) {
    if (!c.arms[static_cast<std::size_t>(arm)]) continue;
    const ArmSetup& a = arm == 0 ? setup.arm_A : setup.arm_B;
    for (std::size_t i = 0; i < c.links.size(); ++i) {
      const std::string key = "plant.cover.links[" + std::to_string(i) + "]";
      ArmDescription d;
      try {
        d = load_arm_description(a.urdf, a.base_link, c.links[i]);
      } catch (const Error& e) {
        r.fail(key, std::string("names no link of arm ") + (arm == 0 ? "A" : "B") + " ('" + c.links[i] + "'): " + e.what());
      }
      if (d.joints.empty() || d.joints.back().child_collisions.empty()) {
        r.fail(key, std::string("arm ") + (arm == 0 ? "A" : "B") + "'s link '" + c.links[i] + "' has no collision shape to cover");
      }
    }
  }
}

// plant.drive (or a run's drive) needs both arms' drive trains in the setup.
// The yield moves A's absolute target, which only the absolute task follows (in the simulator and
// on the robot alike): without it the key would be ignored.
void check_yields(const Reader& r, const Scenario& s) {
  for (const auto& [name, conf] : s.configurations) {
    if (conf.yield_damping > 0.0 && !conf.config.absolute_task && !s.reference_task.enabled) {
      r.fail("configurations." + name + ".yield_damping",
             "configuration '" + name + "' sets yield_damping without absolute_task: A's pose has no target to give way with");
    }
  }
}

void check_drive(const Reader& r, const Scenario& s) {
  std::string key = s.plant.drive ? "plant.drive" : "";
  for (std::size_t i = 0; key.empty() && i < s.runs.size(); ++i) {
    if (s.runs[i].plant_drive.value_or(false)) key = "runs[" + std::to_string(i) + "].drive";
  }
  if (key.empty()) return;
  const DualArmSetup setup = load_dual_arm_setup(s.setup_path);
  for (const ArmSetup* arm : {&setup.arm_A, &setup.arm_B}) {
    const std::string name(1, arm == &setup.arm_A ? 'A' : 'B');
    if (!arm->has_drive) {
      r.fail(key, "is true, but the setup '" + s.setup_path + "' has no drive block for arm " + name + " (arms." + name +
                      ".drive: its rotor inertia, friction and joint elasticity, docs/drive-train.md)");
    }
  }
}

// The targets' keys, one table: the loader, its key check and the rate check read it.
constexpr std::array<std::pair<const char*, RateLimit RunTargets::*>, 9> kTargetKeys{{
    {"force_mean_error_max_N", &RunTargets::force_mean_error_max_N},
    {"force_rms_error_max_N", &RunTargets::force_rms_error_max_N},
    {"contact_fraction_min", &RunTargets::contact_fraction_min},
    {"position_rms_error_max_m", &RunTargets::position_rms_error_max_m},
    {"reference_travel_min_m", &RunTargets::reference_travel_min_m},
    {"contact_onset_peak_max_N", &RunTargets::contact_onset_peak_max_N},
    {"collision_detection_latency_max_s", &RunTargets::collision_detection_latency_max_s},
    {"collision_peak_force_max_N", &RunTargets::collision_peak_force_max_N},
    {"collision_alarms_max", &RunTargets::collision_alarms_max},
}};

// A target's limit: a number, or a mapping of control rates to numbers.
RateLimit read_limit(const Reader& r, const YAML::Node& n, const std::string& key, bool fraction) {
  RateLimit limit;
  auto value = [&](const YAML::Node& v, const std::string& where) {
    const double x = r.non_negative(v, where);
    if (fraction && x > 1.0) r.fail(where, "must be in [0, 1]");
    return x;
  };
  if (!n.IsMap()) {
    limit.all = value(n, key);
    return limit;
  }
  if (n.size() == 0) r.fail(key, "must be a number or a mapping of control rates (Hz) to numbers");
  for (const auto& item : n) {
    const std::string where = Reader::join(key, Reader::one_line(item.first));
    limit.by_rate[r.positive(item.first, where)] = value(item.second, where);
  }
  return limit;
}

void read_targets(const Reader& r, const YAML::Node& t, Scenario& s) {
  std::set<std::string> allowed;
  for (const auto& [name, member] : kTargetKeys) allowed.insert(name);
  r.keys(t, "targets", allowed);
  RunTargets& o = s.targets;
  for (const auto& [name, member] : kTargetKeys) {
    if (t[name]) {
      o.*member = read_limit(r, t[name], std::string("targets.") + name, member == &RunTargets::contact_fraction_min);
    }
  }
  if (o.contact_onset_peak_max_N.given() && !s.vision.enabled) {
    r.fail("targets.contact_onset_peak_max_N", "applies to a task sequence only (the scenario has no 'sequence')");
  }
}

// Joints of both arms of a setup (joint-space settings are sized by it).
int setup_dof(const std::string& setup_path) {
  const DualArmSetup setup = load_dual_arm_setup(setup_path);
  int dof = 0;
  for (const ArmSetup* arm : {&setup.arm_A, &setup.arm_B}) {
    dof += static_cast<int>(load_arm_description(arm->urdf, arm->base_link, arm->tip_link).info().joint_names.size());
  }
  return dof;
}

}  // namespace

double Trajectory::value(double t) const {
  const double phi = phase_deg * M_PI / 180.0;
  switch (kind) {
    case TrajectoryKind::sin: return amplitude * std::sin(omega * t + phi);
    case TrajectoryKind::cos_difference: return amplitude * (std::cos(omega * t) - std::cos(omega * t - phi));
    case TrajectoryKind::none: break;
  }
  return 0.0;
}

double Trajectory::velocity(double t) const {
  const double phi = phase_deg * M_PI / 180.0;
  switch (kind) {
    case TrajectoryKind::sin: return amplitude * omega * std::cos(omega * t + phi);
    case TrajectoryKind::cos_difference: return -amplitude * omega * (std::sin(omega * t) - std::sin(omega * t - phi));
    case TrajectoryKind::none: break;
  }
  return 0.0;
}

double Trajectory::acceleration(double t) const { return -omega * omega * value(t); }

Scenario load_scenario(const std::string& path) {
  const Reader r = Reader::load(path, "scenario");
  const YAML::Node& root = r.root();
  if (root.IsMap() && root["sweep"] && root["grid"]) {
    r.fail("", "this is a sweep file, not a scenario file (`reldyn sweep` runs it; its `scenario` key names the scenario file)");
  }
  std::set<std::string> sections = {"scenario", "setup", "duration_s", "settle_s", "force_ramp_s", "plant", "initial",
                                    "task", "sensor", "reference_task", "configurations", "disturbances", "runs",
                                    "targets"};
  sections.insert(std::begin(kVisionSections), std::end(kVisionSections));
  r.keys(root, "", sections, {"scenario", "setup", "duration_s", "initial", "task", "configurations", "runs"});
  Scenario s;
  s.path = path;
  s.name = r.text(root["scenario"], "scenario");
  s.setup_path = r.path(root["setup"], "setup");
  s.duration_s = r.positive(root["duration_s"], "duration_s");
  if (root["settle_s"]) s.settle_s = r.number(root["settle_s"], "settle_s");
  if (s.settle_s < 0 || s.settle_s >= s.duration_s) r.fail("settle_s", "must be in [0, duration_s)");
  if (root["force_ramp_s"]) s.force_ramp_s = r.non_negative(root["force_ramp_s"], "force_ramp_s");
  if (root["plant"]) read_plant(r, root["plant"], s);
  r.keys(root["initial"], "initial", {"gripper", "relative"}, {"gripper", "relative"});
  s.gripper_in_world = r.pose(root["initial"]["gripper"], "initial.gripper");
  s.relative_initial = r.pose(root["initial"]["relative"], "initial.relative");
  read_task(r, root["task"], s);
  if (root["sensor"]) read_sensor(r, root["sensor"], s);
  check_tool(r, s);
  check_cover(r, s);
  if (root["reference_task"]) read_reference_task(r, root["reference_task"], s);

  if (!root["configurations"].IsMap() || root["configurations"].size() == 0) r.fail("configurations", "must be a non-empty mapping");
  const int dof = setup_dof(s.setup_path);
  for (const auto& kv : root["configurations"]) {
    const std::string name = Reader::one_line(kv.first);
    s.configurations[name] = read_configuration(r, kv.second, "configurations." + name, name, dof);
  }
  check_yields(r, s);
  read_vision_task(r, root, dof, s);
  s.disturbances["none"] = DisturbanceSpec{};
  s.disturbances["none"].name = "none";
  if (const YAML::Node d = root["disturbances"]) {
    if (!d.IsMap()) r.fail("disturbances", "must be a mapping");
    for (const auto& kv : d) {
      const std::string name = Reader::one_line(kv.first);
      s.disturbances[name] = read_disturbance(r, kv.second, "disturbances." + name, name);
    }
  }
  if (!root["runs"].IsSequence() || root["runs"].size() == 0) r.fail("runs", "must be a non-empty list");
  std::set<std::string> names;
  for (std::size_t i = 0; i < root["runs"].size(); ++i) {
    read_run(r, root["runs"][i], "runs[" + std::to_string(i) + "]", s, names);
  }
  check_drive(r, s);
  if (root["targets"]) read_targets(r, root["targets"], s);
  for (const RunSpec& run : s.runs) check_target_rates(s, run.rate_hz, "run " + run.name);
  return s;
}

double RateLimit::at(double rate_hz) const {
  const auto it = by_rate.find(rate_hz);
  return it != by_rate.end() ? it->second : all;
}

void check_target_rates(const Scenario& s, double rate_hz, const std::string& what) {
  for (const auto& [name, member] : kTargetKeys) {
    const RateLimit& limit = s.targets.*member;
    if (limit.given() && std::isnan(limit.at(rate_hz))) {
      char rate[32];
      std::snprintf(rate, sizeof rate, "%g", rate_hz);
      throw Error(s.path + ": 'targets." + name + "' has no limit for " + rate + " Hz (" + what + ")");
    }
  }
}

const RunSpec& find_run(const Scenario& s, const std::string& name) {
  for (const RunSpec& r : s.runs) {
    if (r.name == name) return r;
  }
  throw Error("no run '" + name + "' in " + s.path);
}

std::string set_duration(Scenario& s, double duration_s) {
  if (!(duration_s > 0.0) || !std::isfinite(duration_s)) throw Error("--duration must be > 0");
  s.duration_s = duration_s;
  if (s.settle_s < s.duration_s) return "";
  char text[200];
  std::snprintf(text, sizeof text,
                "--duration %g s is not longer than the scenario's settle_s (%g s): the statistics are taken after %g s "
                "(half the duration)",
                duration_s, s.settle_s, 0.5 * duration_s);
  s.settle_s = 0.5 * s.duration_s;
  return text;
}

}  // namespace reldyn::experiment
