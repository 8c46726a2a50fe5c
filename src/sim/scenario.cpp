// Scenario files: strict YAML loader.
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <set>

#include "reldyn/core/error.hpp"
#include "reldyn/sim/scenario.hpp"

namespace reldyn::sim {

namespace fs = std::filesystem;

namespace {

struct Reader {
  std::string file;
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    std::string message = file + ": " + (key.empty() ? std::string("top level") : "'" + key + "'") + ": " + what;
    for (char& c : message) if (static_cast<unsigned char>(c) < 0x20) c = '?';  // one line, whatever the file says
    throw Error(message);
  }
  void keys(const YAML::Node& n, const std::string& key, const std::set<std::string>& allowed,
            const std::set<std::string>& required = {}) const {
    if (!n.IsMap()) fail(key, "must be a mapping");
    for (const auto& kv : n) {
      const std::string k = name_of(kv.first);
      if (!kv.first.IsScalar() || !allowed.count(k)) fail(key.empty() ? k : key + "." + k, "unknown key");
    }
    for (const std::string& r : required) {
      if (!n[r]) fail(key.empty() ? r : key + "." + r, "missing");
    }
  }
  double number(const YAML::Node& n, const std::string& key) const {
    try {
      const double v = n.as<double>();
      if (!std::isfinite(v)) fail(key, "must be finite");
      return v;
    } catch (const YAML::Exception&) {
      fail(key, "must be a number");
    }
  }
  // A mapping key as text for messages and look-ups: scalars only, control characters shown as
  // '?' (errors are one line).
  static std::string name_of(const YAML::Node& k) {
    if (!k.IsScalar()) return "<non-scalar key>";
    std::string s = k.Scalar();
    for (char& c : s) if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
    return s;
  }
  double non_negative(const YAML::Node& n, const std::string& key) const {
    const double v = number(n, key);
    if (!(v >= 0)) fail(key, "must be >= 0");
    return v;
  }
  int integer(const YAML::Node& n, const std::string& key, int lo, int hi) const {
    const double v = number(n, key);
    if (v != std::floor(v) || v < lo || v > hi) {
      fail(key, "must be an integer in " + std::to_string(lo) + ".." + std::to_string(hi));
    }
    return static_cast<int>(v);
  }
  bool boolean(const YAML::Node& n, const std::string& key) const {
    try {
      if (n.IsScalar()) return n.as<bool>();
    } catch (const YAML::Exception&) {
    }
    fail(key, "must be true or false");
  }
  double positive(const YAML::Node& n, const std::string& key) const {
    const double v = number(n, key);
    if (!(v > 0)) fail(key, "must be > 0");
    return v;
  }
  std::string text(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, "must be a string");
    return n.as<std::string>();
  }
  VectorX vector(const YAML::Node& n, const std::string& key, int size) const {
    if (!n.IsSequence() || (size > 0 && static_cast<int>(n.size()) != size)) {
      fail(key, "must be a list of " + std::to_string(size) + " numbers");
    }
    VectorX v(n.size());
    for (std::size_t i = 0; i < n.size(); ++i) v(i) = number(n[i], key + "[" + std::to_string(i) + "]");
    return v;
  }
  std::string choice(const YAML::Node& n, const std::string& key, const std::set<std::string>& options) const {
    const std::string v = text(n, key);
    if (!options.count(v)) {
      std::string list;
      for (const auto& o : options) list += (list.empty() ? "" : ", ") + o;
      fail(key, "'" + v + "' is not one of " + list);
    }
    return v;
  }
  // {position, axes: {x, y}}: z = x × y; x and y must be orthonormal.
  Pose pose(const YAML::Node& n, const std::string& key) const {
    keys(n, key, {"position", "axes"}, {"position", "axes"});
    keys(n["axes"], key + ".axes", {"x", "y"}, {"x", "y"});
    Pose p;
    p.position = vector(n["position"], key + ".position", 3);
    const Vector3 x = vector(n["axes"]["x"], key + ".axes.x", 3);
    const Vector3 y = vector(n["axes"]["y"], key + ".axes.y", 3);
    if (std::abs(x.norm() - 1) > 1e-6 || std::abs(y.norm() - 1) > 1e-6 || std::abs(x.dot(y)) > 1e-6) {
      fail(key + ".axes", "x and y must be orthonormal");
    }
    p.rotation << x, y, x.cross(y);
    return p;
  }
  std::vector<std::string> strings(const YAML::Node& n, const std::string& key) const {
    std::vector<std::string> out;
    if (n.IsSequence()) {
      for (std::size_t i = 0; i < n.size(); ++i) out.push_back(text(n[i], key));
    } else {
      out.push_back(text(n, key));
    }
    return out;
  }
};

Vector3 selection(const Reader& r, const YAML::Node& n, const std::string& key) {
  const Vector3 v = r.vector(n, key, 3);
  for (int i = 0; i < 3; ++i) {
    if (v(i) != 0.0 && v(i) != 1.0) r.fail(key, "entries must be 0 or 1");
  }
  return v;
}

ConfigurationSpec read_configuration(const Reader& r, const YAML::Node& n, const std::string& key,
                                     const std::string& name) {
  r.keys(n, key, {"jacobian", "inertia", "force_law", "kp", "kv", "kp_force", "ki_force", "kd_force",
                  "integral_limit", "orientation_axes", "coriolis", "posture_kp", "posture_kd",
                  "reference_hold_kp", "reference_hold_kd", "singularity", "min_eigenvalue"},
         {"kp", "kv"});
  ConfigurationSpec s;
  s.name = name;
  HybridControllerConfig& c = s.config;
  s.jacobian = n["jacobian"] ? r.choice(n["jacobian"], key + ".jacobian", {"relative", "identity_wrench"}) : "relative";
  s.inertia = n["inertia"] ? r.choice(n["inertia"], key + ".inertia", {"exact", "paper"}) : "exact";
  s.force_law = n["force_law"] ? r.choice(n["force_law"], key + ".force_law", {"paper", "unified", "unified_projected"}) : "unified";
  c.op.inertia = s.inertia == "paper" ? InertiaFormula::paper : InertiaFormula::exact;
  c.composition = s.force_law == "paper"               ? ForceComposition::paper
                  : s.force_law == "unified_projected" ? ForceComposition::unified_projected
                                                       : ForceComposition::unified;
  // Singularity handling of the exact Λ_R (docs/reliability.md): none (the default) | clamp | damped.
  if (n["singularity"]) {
    const std::string h = r.choice(n["singularity"], key + ".singularity", {"none", "clamp", "damped"});
    c.op.singularity = h == "clamp" ? SingularityHandling::clamp
                       : h == "damped" ? SingularityHandling::damped : SingularityHandling::none;
  }
  if (n["min_eigenvalue"]) c.op.min_eigenvalue = r.positive(n["min_eigenvalue"], key + ".min_eigenvalue");
  auto v6 = [&](const char* k, Vector6& out) {
    if (n[k]) out = r.vector(n[k], key + "." + k, 6);
  };
  v6("kp", c.kp);
  v6("kv", c.kv);
  v6("kp_force", c.kp_force);
  v6("ki_force", c.ki_force);
  v6("kd_force", c.kd_force);
  v6("integral_limit", c.integral_limit);
  for (int i = 0; i < 6; ++i) {
    if (c.kp(i) < 0 || c.kv(i) < 0 || c.kp_force(i) < 0 || c.ki_force(i) < 0 || c.kd_force(i) < 0) {
      r.fail(key, "gains must be >= 0");
    }
    if (c.integral_limit(i) < 0) r.fail(key + ".integral_limit", "must be >= 0");
  }
  if (n["reference_hold_kp"] || n["reference_hold_kd"]) {
    c.absolute_task = true;  // hold the reference arm's pose in the null space
    v6("reference_hold_kp", c.absolute_kp);
    v6("reference_hold_kd", c.absolute_kd);
  }
  if (n["orientation_axes"]) c.orientation_axes = selection(r, n["orientation_axes"], key + ".orientation_axes");
  if (n["coriolis"]) c.coriolis = r.boolean(n["coriolis"], key + ".coriolis");
  if (n["posture_kp"]) c.posture_kp = VectorX::Constant(14, r.non_negative(n["posture_kp"], key + ".posture_kp"));
  if (n["posture_kd"]) c.posture_kd = VectorX::Constant(14, r.non_negative(n["posture_kd"], key + ".posture_kd"));
  return s;
}

DisturbanceSpec read_disturbance(const Reader& r, const YAML::Node& n, const std::string& key,
                                 const std::string& name) {
  DisturbanceSpec d;
  d.name = name;
  if (n.IsNull()) return d;
  r.keys(n, key, {"attractor", "push"});
  if (const YAML::Node a = n["attractor"]) {
    const std::string k = key + ".attractor";
    r.keys(a, k, {"stiffness", "damping", "start_s", "components", "mode"}, {"components"});
    d.attractor = true;
    if (a["mode"]) d.external = r.choice(a["mode"], k + ".mode", {"external_force", "commanded"}) == "external_force";
    if (a["stiffness"]) d.stiffness = r.positive(a["stiffness"], k + ".stiffness");
    if (a["damping"]) d.damping = r.number(a["damping"], k + ".damping");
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
    if (p["link"]) d.push_body = r.text(p["link"], k + ".link");
    d.push_force = r.vector(p["force"], k + ".force", 3);
    if (p["start_s"]) d.push_start_s = r.number(p["start_s"], k + ".start_s");
    if (p["period_s"]) d.push_period_s = r.positive(p["period_s"], k + ".period_s");
  }
  return d;
}

}  // namespace

double Trajectory::value(double t) const {
  const double phi = phase_deg * M_PI / 180.0;
  if (kind == "sin") return amplitude * std::sin(omega * t + phi);
  if (kind == "cos_difference") return amplitude * (std::cos(omega * t) - std::cos(omega * t - phi));
  return 0.0;
}
double Trajectory::velocity(double t) const {
  const double phi = phase_deg * M_PI / 180.0;
  if (kind == "sin") return amplitude * omega * std::cos(omega * t + phi);
  if (kind == "cos_difference") return -amplitude * omega * (std::sin(omega * t) - std::sin(omega * t - phi));
  return 0.0;
}
double Trajectory::acceleration(double t) const {
  return kind == "none" ? 0.0 : -omega * omega * value(t);
}

Scenario load_scenario(const std::string& path) {
  std::error_code exists_error;
  if (!fs::is_regular_file(path, exists_error)) throw Error("cannot open scenario file '" + path + "'");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    Reader{path}.fail("", "malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);  // one line
  }
  const Reader r{path};
  r.keys(root, "", {"scenario", "setup", "duration_s", "settle_s", "force_ramp_s", "plant", "initial", "task",
                    "sensor", "reference_task", "configurations", "disturbances", "runs"},
         {"scenario", "setup", "duration_s", "initial", "task", "configurations", "runs"});
  Scenario s;
  s.path = path;
  s.name = r.text(root["scenario"], "scenario");
  const fs::path dir = fs::path(path).parent_path();
  s.setup_path = (dir / r.text(root["setup"], "setup")).lexically_normal().string();
  s.duration_s = r.positive(root["duration_s"], "duration_s");
  if (root["settle_s"]) s.settle_s = r.number(root["settle_s"], "settle_s");
  if (s.settle_s < 0 || s.settle_s >= s.duration_s) r.fail("settle_s", "must be in [0, duration_s)");
  if (root["force_ramp_s"]) s.force_ramp_s = r.non_negative(root["force_ramp_s"], "force_ramp_s");

  if (const YAML::Node p = root["plant"]) {
    r.keys(p, "plant", {"timestep", "joint_damping", "sponge_friction", "contact_solref", "contact_solimp", "chain", "cabinet"});
    if (p["contact_solref"]) s.plant.contact_solref = r.text(p["contact_solref"], "plant.contact_solref");
    if (p["contact_solimp"]) s.plant.contact_solimp = r.text(p["contact_solimp"], "plant.contact_solimp");
    if (p["timestep"]) s.plant.timestep = r.positive(p["timestep"], "plant.timestep");
    if (p["joint_damping"]) s.plant.joint_damping = r.non_negative(p["joint_damping"], "plant.joint_damping");
    if (p["sponge_friction"]) s.plant.sponge_friction = r.positive(p["sponge_friction"], "plant.sponge_friction");
    if (const YAML::Node c = p["chain"]) {
      r.keys(c, "plant.chain", {"mass", "length", "z_start", "half_width", "known_to_controller"});
      if (c["known_to_controller"]) s.payload_known = r.boolean(c["known_to_controller"], "plant.chain.known_to_controller");
      s.plant.chain.enabled = true;
      if (c["mass"]) s.plant.chain.mass = r.non_negative(c["mass"], "plant.chain.mass");
      if (c["length"]) s.plant.chain.length = r.positive(c["length"], "plant.chain.length");
      if (c["z_start"]) s.plant.chain.z_start = r.number(c["z_start"], "plant.chain.z_start");
      if (c["half_width"]) s.plant.chain.half_width = r.positive(c["half_width"], "plant.chain.half_width");
    }
    if (const YAML::Node c = p["cabinet"]) {
      r.keys(c, "plant.cabinet", {"door_plane_point", "door_width", "door_height", "handle_offset", "hinge_damping", "door_B_stiffness"});
      CabinetOptions& o = s.plant.cabinet;
      o.enabled = true;
      if (c["door_plane_point"]) o.door_plane_point = r.vector(c["door_plane_point"], "plant.cabinet.door_plane_point", 3);
      if (c["door_width"]) o.door_width = r.positive(c["door_width"], "plant.cabinet.door_width");
      if (c["door_height"]) o.door_height = r.positive(c["door_height"], "plant.cabinet.door_height");
      if (c["handle_offset"]) o.handle_offset = r.number(c["handle_offset"], "plant.cabinet.handle_offset");
      if (c["hinge_damping"]) o.hinge_damping = r.number(c["hinge_damping"], "plant.cabinet.hinge_damping");
      if (c["door_B_stiffness"]) o.door_B_stiffness = r.number(c["door_B_stiffness"], "plant.cabinet.door_B_stiffness");
    }
    if (s.plant.timestep > 0.005) r.fail("plant.timestep", "must be <= 0.005 s (contact solref is 0.1 s)");
  }

  r.keys(root["initial"], "initial", {"gripper", "relative"}, {"gripper", "relative"});
  s.gripper_in_world = r.pose(root["initial"]["gripper"], "initial.gripper");
  s.relative_initial = r.pose(root["initial"]["relative"], "initial.relative");

  const YAML::Node t = root["task"];
  r.keys(t, "task", {"position_axes", "orientation_axes", "wrench", "trajectory"}, {"position_axes", "wrench"});
  s.position_axes = selection(r, t["position_axes"], "task.position_axes");
  if (t["orientation_axes"]) s.orientation_axes = selection(r, t["orientation_axes"], "task.orientation_axes");
  s.wrench = r.vector(t["wrench"], "task.wrench", 6);
  if (const YAML::Node tr = t["trajectory"]) {
    r.keys(tr, "task.trajectory", {"axis", "kind", "amplitude", "omega", "phase_deg"}, {"axis", "kind"});
    s.trajectory.axis = r.integer(tr["axis"], "task.trajectory.axis", 0, 5);
    s.trajectory.kind = r.choice(tr["kind"], "task.trajectory.kind", {"none", "sin", "cos_difference"});
    if (tr["amplitude"]) s.trajectory.amplitude = r.number(tr["amplitude"], "task.trajectory.amplitude");
    if (tr["omega"]) s.trajectory.omega = r.number(tr["omega"], "task.trajectory.omega");
    if (tr["phase_deg"]) s.trajectory.phase_deg = r.number(tr["phase_deg"], "task.trajectory.phase_deg");
  }
  if (const YAML::Node se = root["sensor"]) {
    r.keys(se, "sensor", {"frame", "tool_links", "noise_N", "noise_Nm", "delay_cycles"});
    if (se["frame"]) s.sensor_frame = r.text(se["frame"], "sensor.frame");
    if (se["tool_links"]) s.tool_links = r.strings(se["tool_links"], "sensor.tool_links");
    if (se["noise_N"]) s.noise_N = r.non_negative(se["noise_N"], "sensor.noise_N");
    if (se["noise_Nm"]) s.noise_Nm = r.non_negative(se["noise_Nm"], "sensor.noise_Nm");
    if (se["delay_cycles"]) s.delay_cycles = r.integer(se["delay_cycles"], "sensor.delay_cycles", 0, 100);
  }
  if (const YAML::Node rt = root["reference_task"]) {
    r.keys(rt, "reference_task", {"kind", "amplitude_deg", "period_s", "start_s", "kp", "kd"}, {"kind", "kp", "kd"});
    r.choice(rt["kind"], "reference_task.kind", {"door"});
    if (!s.plant.cabinet.enabled) r.fail("reference_task", "kind 'door' needs plant.cabinet");
    s.reference_task.enabled = true;
    if (rt["amplitude_deg"]) s.reference_task.amplitude_deg = r.number(rt["amplitude_deg"], "reference_task.amplitude_deg");
    if (rt["period_s"]) s.reference_task.period_s = r.positive(rt["period_s"], "reference_task.period_s");
    if (rt["start_s"]) s.reference_task.start_s = r.number(rt["start_s"], "reference_task.start_s");
    s.reference_task.kp = r.vector(rt["kp"], "reference_task.kp", 6);
    s.reference_task.kd = r.vector(rt["kd"], "reference_task.kd", 6);
  }
  if (!root["configurations"].IsMap()) r.fail("configurations", "must be a mapping");
  for (const auto& kv : root["configurations"]) {
    const std::string name = Reader::name_of(kv.first);
    s.configurations[name] = read_configuration(r, kv.second, "configurations." + name, name);
  }
  s.disturbances["none"] = DisturbanceSpec{};
  s.disturbances["none"].name = "none";
  if (const YAML::Node d = root["disturbances"]) {
    if (!d.IsMap()) r.fail("disturbances", "must be a mapping");
    for (const auto& kv : d) {
      const std::string name = Reader::name_of(kv.first);
      s.disturbances[name] = read_disturbance(r, kv.second, "disturbances." + name, name);
    }
  }
  if (!root["runs"].IsSequence() || root["runs"].size() == 0) r.fail("runs", "must be a non-empty list");
  std::set<std::string> names;
  for (std::size_t i = 0; i < root["runs"].size(); ++i) {
    const std::string k = "runs[" + std::to_string(i) + "]";
    const YAML::Node n = root["runs"][i];
    r.keys(n, k, {"name", "configuration", "rate_hz", "disturbance", "jacobian"}, {"configuration"});
    const std::string conf = r.text(n["configuration"], k + ".configuration");
    if (!s.configurations.count(conf)) r.fail(k + ".configuration", "no configuration '" + conf + "'");
    std::vector<double> rates{125.0};
    if (n["rate_hz"]) {
      rates.clear();
      if (n["rate_hz"].IsSequence()) {
        for (std::size_t j = 0; j < n["rate_hz"].size(); ++j) rates.push_back(r.positive(n["rate_hz"][j], k + ".rate_hz"));
      } else {
        rates.push_back(r.positive(n["rate_hz"], k + ".rate_hz"));
      }
    }
    const std::vector<std::string> dist = n["disturbance"] ? r.strings(n["disturbance"], k + ".disturbance")
                                                            : std::vector<std::string>{"none"};
    const std::string jac = n["jacobian"] ? r.choice(n["jacobian"], k + ".jacobian", {"relative", "identity_wrench"}) : "";
    for (double rate : rates) {
      const double steps = 1.0 / (rate * s.plant.timestep);
      if (std::abs(steps - std::round(steps)) > 1e-9 || steps < 1) {
        r.fail(k + ".rate_hz", "the control period must be a whole number of plant steps");
      }
      for (const std::string& d : dist) {
        if (!s.disturbances.count(d)) r.fail(k + ".disturbance", "no disturbance '" + d + "'");
        RunSpec run;
        run.configuration = conf;
        run.rate_hz = rate;
        run.disturbance = d;
        run.jacobian = jac;
        const std::string jac_name = jac.empty() ? "" : (jac == "relative" ? "_JR" : "_JpR");
        run.name = n["name"] && rates.size() == 1 && dist.size() == 1
                       ? r.text(n["name"], k + ".name")
                       : conf + jac_name + "_" + std::to_string(static_cast<int>(std::lround(rate))) + "hz_" + d;
        if (!names.insert(run.name).second) r.fail(k, "duplicate run name '" + run.name + "'");
        s.runs.push_back(run);
      }
    }
  }
  return s;
}

}  // namespace reldyn::sim
