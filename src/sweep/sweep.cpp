#include "reldyn/sweep/sweep.hpp"

#include <tinyxml2.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "files/durable_file.hpp"
#include "reldyn/core/error.hpp"
#include "reldyn/setup/dual_arm_setup.hpp"
#include "strict_yaml.hpp"

namespace reldyn::sim {

using namespace reldyn::experiment;  // the scenario's types

namespace fs = std::filesystem;

namespace {

std::string number_text(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}

// A copy of `urdf` with every link's mass and inertia scaled by (1 + mass_error) and the COM of
// `tool_links` moved by `com_shift` (link frame).
std::string perturbed_urdf(const std::string& urdf, double mass_error, const std::vector<std::string>& tool_links,
                           const Vector3& com_shift) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(urdf.c_str()) != tinyxml2::XML_SUCCESS) throw Error("cannot read URDF '" + urdf + "'");
  tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) throw Error("'" + urdf + "' has no <robot>");
  const double scale = 1.0 + mass_error;
  for (auto* link = robot->FirstChildElement("link"); link; link = link->NextSiblingElement("link")) {
    auto* inertial = link->FirstChildElement("inertial");
    if (!inertial) continue;
    if (auto* mass = inertial->FirstChildElement("mass")) mass->SetAttribute("value", number_text(scale * mass->DoubleAttribute("value")).c_str());
    if (auto* inertia = inertial->FirstChildElement("inertia")) {
      for (const char* a : {"ixx", "iyy", "izz", "ixy", "ixz", "iyz"}) inertia->SetAttribute(a, number_text(scale * inertia->DoubleAttribute(a)).c_str());
    }
    const std::string name = link->Attribute("name") ? link->Attribute("name") : "";
    if (com_shift.isZero() || std::find(tool_links.begin(), tool_links.end(), name) == tool_links.end()) continue;
    auto* origin = inertial->FirstChildElement("origin");
    if (!origin) origin = inertial->InsertNewChildElement("origin");
    Vector3 xyz = Vector3::Zero();
    if (const char* text = origin->Attribute("xyz")) {
      std::istringstream in(text);
      in >> xyz.x() >> xyz.y() >> xyz.z();
    }
    xyz += com_shift;  // <inertial><origin> is in the link frame, as the shift
    origin->SetAttribute("xyz", (number_text(xyz.x()) + " " + number_text(xyz.y()) + " " + number_text(xyz.z())).c_str());
  }
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

// The controller's model for one (mass error, COM error): perturbed URDFs and a setup file.
std::string model_variant(const Scenario& scenario, const SweepSpec& sweep, const fs::path& models_dir,
                          double mass_error, double com_error) {
  char variant[64];
  std::snprintf(variant, sizeof(variant), "mass%+.0fpct_com%+.1fcm", 100 * mass_error, 100 * com_error);
  const fs::path dir = models_dir / variant;
  const fs::path setup = dir / "setup.yaml";
  if (fs::exists(setup)) return setup.string();
  const DualArmSetup truth = load_dual_arm_setup(scenario.setup_path);
  fs::create_directories(dir);
  const fs::path urdf_A = fs::absolute(dir / "arm_A.urdf"), urdf_B = fs::absolute(dir / "arm_B.urdf");
  write_atomically(urdf_A.string(), perturbed_urdf(truth.arm_A.urdf, mass_error, {}, Vector3::Zero()));
  write_atomically(urdf_B.string(), perturbed_urdf(truth.arm_B.urdf, mass_error, scenario.sensor.tool_links,
                                          com_error * sweep.tool_com_axis));
  // The setup file as written but for the URDFs: every other number (the mounting's rpy, the
  // drive blocks) parses to the same bits as the plant's, so a case without model errors runs
  // exactly as `reldyn sim` runs the scenario.
  YAML::Node copy = YAML::LoadFile(truth.path);
  copy["arms"]["A"]["urdf"] = urdf_A.string();
  copy["arms"]["B"]["urdf"] = urdf_B.string();
  YAML::Emitter emitter;
  emitter << copy;
  std::ostringstream out;
  out << "# The controller's model in reldyn sweep " << sweep.path << ": " << truth.path << " with link masses x"
      << 1.0 + mass_error << ", tool COM shifted by " << com_error << " m\n"
      << emitter.c_str() << "\n";
  write_atomically(setup.string(), out.str());
  return setup.string();
}

std::size_t key_index(const std::string& key) {
  const auto& keys = sweep_grid_keys();
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (keys[i].key == key) return i;
  }
  throw Error("no sweep grid key '" + key + "'");
}

// The given keys' labels, e.g. "mass+0%_com-1.0cm_noise0.0N_delay0_125hz".
std::string case_name(const SweepSpec& sw, const SweepCase& c) {
  std::string name;
  for (std::size_t i = 0; i < sweep_grid_keys().size(); ++i) {
    if (!sw.given[i]) continue;
    const SweepGridKey& k = sweep_grid_keys()[i];
    char label[64];
    std::snprintf(label, sizeof(label), k.label, k.label_scale * c.values[i]);
    name += (name.empty() ? "" : "_") + std::string(label);
  }
  return name.empty() ? "case" : name;
}

}  // namespace

const std::vector<SweepGridKey>& sweep_grid_keys() {
  using S = Scenario&;
  using R = RunSpec&;
  static const std::vector<SweepGridKey> keys = {
      {"link_mass_error", "relative error of every link's mass and inertia in the controller's model", -1.0, true, false,
       0.0, "mass%+.0f%%", 100.0, nullptr, "link mass and inertia error (relative)"},
      {"tool_com_error_m", "error of the tool's COM along tool_com_axis in the controller's model (m)", -0.5, false, false,
       0.0, "com%+.1fcm", 100.0, nullptr, "tool COM error (m)"},
      {"ft_noise_N", "σ of the F/T force noise per axis and cycle (N)", 0.0, false, false, 0.0, "noise%.1fN", 1.0,
       [](double v, S s, R) { s.sensor.noise_N = v; }, "F/T force noise σ (N)"},
      {"delay_cycles", "measurement delay of q, q̇ and F/T (control cycles)", 0.0, false, true, 0.0, "delay%.0f", 1.0,
       [](double v, S s, R) { s.sensor.delay_cycles = static_cast<int>(v); }, "measurement delay (control cycles)"},
      {"rate_hz", "control rate (Hz), dividing the plant rate", 0.0, true, false, 125.0, "%.0fhz", 1.0,
       [](double v, S, R r) { r.rate_hz = v; }, "control rate (Hz)"},
      {"plant_armature_scale", "the plant's rotor inertias × this (drive train)", 0.0, false, false, NAN, "arm%.2g", 1.0,
       [](double v, S s, R) { s.plant.drive_scale.armature = v; }, "plant rotor inertia scale"},
      {"plant_viscous", "the plant's viscous friction on every joint (N·m·s/rad)", 0.0, false, false, NAN, "visc%.2g", 1.0,
       [](double v, S s, R) { s.plant.viscous = v; }, "plant viscous friction (N·m·s/rad)"},
      {"plant_coulomb", "the plant's Coulomb friction on every joint (N·m)", 0.0, false, false, NAN, "coul%.2g", 1.0,
       [](double v, S s, R) { s.plant.coulomb = v; }, "plant Coulomb friction (N·m)"},
      {"plant_krc_stiffness", "the robot controller's joint stiffness (N·m/rad)", 0.0, false, false, NAN, "kj%.0f", 1.0,
       [](double v, S s, R) { s.plant.robot_controller.stiffness = v; },
       "robot controller joint stiffness (N·m/rad)"},
      {"plant_krc_damping", "the robot controller's normalised joint damping", 0.0, false, false, NAN, "dj%.2g", 1.0,
       [](double v, S s, R) { s.plant.robot_controller.damping = v; },
       "robot controller joint damping (normalised)"},
      {"plant_krc_hold_start", "1: the robot controller's q_cmd is the start pose, 0: the last measured q", 0.0, false,
       true, NAN, "hold%.0f", 1.0, [](double v, S s, R) { s.plant.robot_controller.command_start = v > 0.5; },
       "robot controller holds the start pose (0/1)"},
      {"command_latency_cycles", "the robot controller's command latency (control cycles)", 0.0, false, true, NAN,
       "lat%.0f", 1.0, [](double v, S s, R) { s.plant.robot_controller.latency_cycles = static_cast<int>(v); },
       "command latency (control cycles)"},
  };
  return keys;
}

const std::string& SweepSpec::configuration_at(double rate_hz) const {
  if (configuration_by_rate.empty()) return configuration;
  const auto it = configuration_by_rate.find(rate_hz);
  if (it == configuration_by_rate.end()) {
    throw Error(path + ": 'configuration' names none for " + number_text(rate_hz) + " Hz");
  }
  return it->second;
}

double SweepCase::value(const std::string& key) const { return values.at(key_index(key)); }

SweepSpec load_sweep(const std::string& path) {
  const yaml::Reader r = yaml::Reader::load(path, "sweep");
  const YAML::Node& root = r.root();
  // A scenario file also has a `scenario` key: say what it is rather than list its keys as unknown.
  if (root.IsMap() && !root["sweep"] && (root["runs"] || root["configurations"] || root["setup"])) {
    r.fail("", "this is a scenario file, not a sweep file (`reldyn sim` runs it; a sweep file has `sweep`, `scenario` and `grid`)");
  }
  r.keys(root, "", {"sweep", "scenario", "configuration", "disturbance", "duration_s", "settle_s", "tool_com_axis",
                    "min_contact_fraction", "drive", "jacobian", "grid"},
         {"sweep", "scenario", "configuration", "grid"});
  SweepSpec s;
  s.path = path;
  s.name = r.text(root["sweep"], "sweep");
  s.scenario_path = r.path(root["scenario"], "scenario");
  if (root["configuration"].IsMap()) {
    for (const auto& item : root["configuration"]) {
      const std::string key = "configuration." + yaml::Reader::one_line(item.first);
      s.configuration_by_rate[r.positive(item.first, key)] = r.text(item.second, key);
    }
    if (s.configuration_by_rate.empty()) r.fail("configuration", "must name a configuration");
    s.configuration = s.configuration_by_rate.begin()->second;
  } else {
    s.configuration = r.text(root["configuration"], "configuration");
  }
  if (root["disturbance"]) s.disturbance = r.text(root["disturbance"], "disturbance");
  if (root["drive"]) s.drive = r.boolean(root["drive"], "drive");
  if (root["jacobian"]) s.jacobian = r.choice<RelativeJacobian>(root["jacobian"], "jacobian");
  if (root["duration_s"]) s.duration_s = r.positive(root["duration_s"], "duration_s");
  if (root["settle_s"]) s.settle_s = r.non_negative(root["settle_s"], "settle_s");
  if (s.duration_s > 0 && s.settle_s >= s.duration_s) r.fail("settle_s", "must be < duration_s");
  if (root["tool_com_axis"]) {
    s.tool_com_axis = r.vector(root["tool_com_axis"], "tool_com_axis", 3);
    if (!(s.tool_com_axis.norm() > 1e-9)) r.fail("tool_com_axis", "must not be zero");
    s.tool_com_axis.normalize();
  }
  if (root["min_contact_fraction"]) {
    s.min_contact_fraction = r.number(root["min_contact_fraction"], "min_contact_fraction");
    if (s.min_contact_fraction < 0 || s.min_contact_fraction > 1) r.fail("min_contact_fraction", "must be in [0, 1]");
  }
  const YAML::Node g = root["grid"];
  std::set<std::string> allowed;
  for (const SweepGridKey& k : sweep_grid_keys()) allowed.insert(k.key);
  r.keys(g, "grid", allowed);
  if (g.size() == 0) r.fail("grid", "is empty: it must vary at least one key (" + [] {
    std::string names;
    for (const SweepGridKey& k : sweep_grid_keys()) names += (names.empty() ? "" : ", ") + k.key;
    return names;
  }() + ")");
  for (const SweepGridKey& k : sweep_grid_keys()) {
    const std::string key = "grid." + k.key;
    s.given.push_back(static_cast<bool>(g[k.key]));
    s.grid.push_back(g[k.key] ? r.numbers(g[k.key], key, k.lower, k.strict) : std::vector<double>{k.default_value});
    for (std::size_t i = 0; s.given.back() && i < s.grid.back().size(); ++i) {
      const double v = s.grid.back()[i];
      if (k.integer && (v != std::floor(v) || v > 1000)) r.fail(key + "[" + std::to_string(i) + "]", "must be an integer in 0..1000");
      if (k.key == "tool_com_error_m" && std::abs(v) > 0.5) r.fail(key + "[" + std::to_string(i) + "]", "must be within ±0.5 m");
    }
  }
  return s;
}

Scenario sweep_scenario(const SweepSpec& sw) {
  Scenario base = load_scenario(sw.scenario_path);
  for (double rate : sw.grid[key_index("rate_hz")]) {
    const std::string& c = sw.configuration_at(rate);
    if (!base.configurations.count(c)) {
      throw Error(sw.path + ": 'configuration' names '" + c + "', which " + sw.scenario_path + " does not define");
    }
  }
  if (!base.disturbances.count(sw.disturbance)) {
    throw Error(sw.path + ": 'disturbance' names '" + sw.disturbance + "', which " + sw.scenario_path + " does not define");
  }
  if (sw.drive) base.plant.drive = *sw.drive;
  if (sw.duration_s > 0) base.duration_s = sw.duration_s;
  if (sw.settle_s >= 0) base.settle_s = sw.settle_s;
  if (base.settle_s >= base.duration_s) base.settle_s = 0.5 * base.duration_s;
  for (std::size_t i = 0; i < sweep_grid_keys().size(); ++i) {
    const std::string& key = sweep_grid_keys()[i].key;
    if (sw.given[i] && (key.rfind("plant_", 0) == 0 || key == "command_latency_cycles") && !base.plant.drive) {
      throw Error(sw.path + ": 'grid." + key + "' varies the drive-train plant, but " + sw.scenario_path +
                  " has plant.drive false");
    }
  }
  for (double rate : sw.grid[key_index("rate_hz")]) {
    const double ratio = 1.0 / (rate * base.plant.timestep);
    if (std::abs(ratio - std::round(ratio)) > 1e-9 || std::round(ratio) < 1) {
      throw Error(sw.path + ": 'grid.rate_hz' " + number_text(rate) + " Hz does not divide the plant rate " +
                  number_text(1.0 / base.plant.timestep) + " Hz");
    }
    check_target_rates(base, rate, "sweep " + sw.path + ", grid.rate_hz");
  }
  return base;
}

std::vector<SweepCase> sweep_cases(const SweepSpec& sw) {
  std::vector<SweepCase> cases{SweepCase{}};
  for (const std::vector<double>& axis : sw.grid) {
    std::vector<SweepCase> next;
    for (const SweepCase& c : cases) {
      for (double v : axis) {
        SweepCase d = c;
        d.values.push_back(v);
        next.push_back(d);
      }
    }
    cases = std::move(next);
  }
  for (SweepCase& c : cases) c.name = case_name(sw, c);
  return cases;
}

RunResult run_sweep_case(const SweepSpec& sw, const Scenario& base, const SweepCase& c, const std::string& models_dir) {
  Scenario s = base;
  s.controller_setup_path = model_variant(base, sw, models_dir, c.value("link_mass_error"), c.value("tool_com_error_m"));
  RunSpec run{c.name, "", sw.disturbance, sw.jacobian, 125.0, std::nullopt, std::nullopt};
  for (std::size_t i = 0; i < sweep_grid_keys().size(); ++i) {
    const SweepGridKey& k = sweep_grid_keys()[i];
    if (k.apply && !std::isnan(c.values[i])) k.apply(c.values[i], s, run);
  }
  run.configuration = sw.configuration_at(run.rate_hz);
  RunOptions options;
  options.snapshots = 0;
  return run_scenario_run(s, run, options);
}

bool meets_target(const SweepSpec& sw, const RunResult& r) {
  return !r.diverged && r.contact_fraction >= sw.min_contact_fraction;
}

}  // namespace reldyn::sim
