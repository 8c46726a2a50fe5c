// `reldyn sweep SWEEP.yaml --out DIR [--duration S] [--no-plots]`: one scenario run over a grid
// of model and sensor errors (docs/reliability.md). Writes DIR/sweep.json, DIR/models/ (the
// controller's perturbed arm models) and DIR/sweep.png (scripts/plot_sweep.py).
//
// Sweep file (strict: unknown keys, wrong types, empty lists, non-finite or out-of-range values
// are errors):
//   sweep: robustness                  # name
//   scenario: chain_cleaning.yaml      # relative to the sweep file
//   configuration: default             # of the scenario
//   disturbance: none                  # of the scenario, or none
//   duration_s: 10                     # optional: override the scenario's (> 0)
//   settle_s: 3                        # optional (>= 0, < duration)
//   tool_com_axis: [1, 0, 0]           # optional: direction of the tool COM error, tool link frame
//   min_contact_fraction: 0.95         # optional: the target a case must meet
//   grid:                              # every combination is one case
//     link_mass_error: [-0.2, 0, 0.2]  # relative error of every link's mass and inertia (> -1)
//     tool_com_error_m: [-0.01, 0.01]  # along tool_com_axis, on the scenario's sensor.tool_links
//     ft_noise_N: [0, 0.5]             # σ of the F/T force noise (>= 0)
//     delay_cycles: [0, 1, 2]          # measurement delay in control cycles (integer >= 0)
//     rate_hz: [125, 1000]             # control rate (> 0, divides the plant rate)
// The errors are in the controller's model only: the plant is the scenario's true dual arm.
#include <tinyxml2.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>

#include "cli_common.hpp"
#include "reldyn/core/error.hpp"
#include "reldyn/sim/scenario.hpp"

namespace reldyn::cli {

namespace {

namespace fs = std::filesystem;

struct SweepSpec {
  std::string path, name, scenario, configuration, disturbance = "none";
  double duration_s = 0.0, settle_s = -1.0, min_contact_fraction = 0.95;
  Vector3 tool_com_axis = Vector3::UnitX();
  std::vector<double> link_mass_error{0.0}, tool_com_error_m{0.0}, ft_noise_N{0.0}, rate_hz{125.0};
  std::vector<int> delay_cycles{0};
};

// Strict reader; every error names the file and the key.
struct SweepReader {
  std::string file;

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw Error(file + ": '" + key + "' " + what);
  }
  static std::string key_text(const YAML::Node& k) {
    if (!k.IsScalar()) return "<non-scalar key>";
    std::string s = k.Scalar();
    for (char& c : s) if (static_cast<unsigned char>(c) < 0x20) c = '?';  // errors are one line
    return s;
  }
  void keys(const YAML::Node& n, const std::string& key, const std::set<std::string>& allowed,
            const std::set<std::string>& required) const {
    if (!n.IsMap()) fail(key, "must be a mapping");
    for (const auto& kv : n) {
      const std::string k = key_text(kv.first);
      if (!kv.first.IsScalar() || !allowed.count(k)) fail(key.empty() ? k : key + "." + k, "is not a known key");
    }
    for (const std::string& r : required) {
      if (!n[r]) fail(key.empty() ? r : key + "." + r, "is missing");
    }
  }
  std::string text(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar() || n.Scalar().empty()) fail(key, "must be a non-empty string");
    return n.Scalar();
  }
  double number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, "must be a number");
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, "must be a number, got '" + key_text(n) + "'");
    }
    if (!std::isfinite(v)) fail(key, "must be finite, got '" + key_text(n) + "'");
    return v;
  }
  std::vector<double> numbers(const YAML::Node& n, const std::string& key, double lower, bool strict) const {
    if (!n.IsSequence() || n.size() == 0) fail(key, "must be a non-empty list of numbers");
    if (n.size() > 100) fail(key, "has more than 100 values");
    std::vector<double> out;
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string k = key + "[" + std::to_string(i) + "]";
      const double v = number(n[i], k);
      if (strict ? !(v > lower) : !(v >= lower)) {
        std::ostringstream bound;
        bound << (strict ? "must be > " : "must be >= ") << lower << ", got " << v;
        fail(k, bound.str());
      }
      out.push_back(v);
    }
    return out;
  }
};

SweepSpec load_sweep(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw Error("cannot open sweep file '" + path + "'");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw Error(path + ": malformed YAML at line " + std::to_string(e.mark.line + 1));
  }
  const SweepReader r{path};
  if (!root.IsMap()) throw Error(path + ": must be a mapping");
  r.keys(root, "",
         {"sweep", "scenario", "configuration", "disturbance", "duration_s", "settle_s", "tool_com_axis",
          "min_contact_fraction", "grid"},
         {"sweep", "scenario", "configuration", "grid"});
  SweepSpec s;
  s.path = path;
  s.name = r.text(root["sweep"], "sweep");
  const fs::path scenario = r.text(root["scenario"], "scenario");
  s.scenario = (scenario.is_absolute() ? scenario : (fs::path(path).parent_path() / scenario).lexically_normal()).string();
  s.configuration = r.text(root["configuration"], "configuration");
  if (root["disturbance"]) s.disturbance = r.text(root["disturbance"], "disturbance");
  if (root["duration_s"]) {
    s.duration_s = r.number(root["duration_s"], "duration_s");
    if (!(s.duration_s > 0)) r.fail("duration_s", "must be > 0");
  }
  if (root["settle_s"]) {
    s.settle_s = r.number(root["settle_s"], "settle_s");
    if (s.settle_s < 0) r.fail("settle_s", "must be >= 0");
  }
  if (root["tool_com_axis"]) {
    const YAML::Node a = root["tool_com_axis"];
    if (!a.IsSequence() || a.size() != 3) r.fail("tool_com_axis", "must be a list of 3 numbers");
    for (int i = 0; i < 3; ++i) s.tool_com_axis(i) = r.number(a[i], "tool_com_axis[" + std::to_string(i) + "]");
    if (!(s.tool_com_axis.norm() > 1e-9)) r.fail("tool_com_axis", "must not be zero");
    s.tool_com_axis.normalize();
  }
  if (root["min_contact_fraction"]) {
    s.min_contact_fraction = r.number(root["min_contact_fraction"], "min_contact_fraction");
    if (s.min_contact_fraction < 0 || s.min_contact_fraction > 1) r.fail("min_contact_fraction", "must be in [0, 1]");
  }
  const YAML::Node g = root["grid"];
  r.keys(g, "grid", {"link_mass_error", "tool_com_error_m", "ft_noise_N", "delay_cycles", "rate_hz"}, {});
  if (g["link_mass_error"]) s.link_mass_error = r.numbers(g["link_mass_error"], "grid.link_mass_error", -1.0, true);
  if (g["tool_com_error_m"]) s.tool_com_error_m = r.numbers(g["tool_com_error_m"], "grid.tool_com_error_m", -1.0, true);
  for (double v : s.tool_com_error_m) {
    if (std::abs(v) > 0.5) r.fail("grid.tool_com_error_m", "values must be within ±0.5 m");
  }
  if (g["ft_noise_N"]) s.ft_noise_N = r.numbers(g["ft_noise_N"], "grid.ft_noise_N", 0.0, false);
  if (g["rate_hz"]) s.rate_hz = r.numbers(g["rate_hz"], "grid.rate_hz", 0.0, true);
  if (g["delay_cycles"]) {
    s.delay_cycles.clear();
    for (double v : r.numbers(g["delay_cycles"], "grid.delay_cycles", 0.0, false)) {
      if (v != std::floor(v) || v > 1000) r.fail("grid.delay_cycles", "values must be integers in [0, 1000]");
      s.delay_cycles.push_back(static_cast<int>(v));
    }
  }
  if (s.duration_s > 0 && s.settle_s >= s.duration_s) r.fail("settle_s", "must be < duration_s");
  return s;
}

std::string number_text(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}

// A copy of `urdf` with every link's mass and inertia scaled by (1 + mass_error) and the COM of
// `tool_links` moved by `com_shift` (link frame).
void write_perturbed_urdf(const std::string& urdf, const std::string& out, double mass_error,
                          const std::vector<std::string>& tool_links, const Vector3& com_shift) {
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
      for (const char* a : {"ixx", "iyy", "izz", "ixy", "ixz", "iyz"}) {
        inertia->SetAttribute(a, number_text(scale * inertia->DoubleAttribute(a)).c_str());
      }
    }
    const std::string name = link->Attribute("name") ? link->Attribute("name") : "";
    bool tool = false;
    for (const std::string& t : tool_links) tool = tool || t == name;
    if (!tool || com_shift.isZero()) continue;
    auto* origin = inertial->FirstChildElement("origin");
    if (!origin) origin = inertial->InsertNewChildElement("origin");
    Vector3 xyz = Vector3::Zero();
    if (const char* text = origin->Attribute("xyz")) {
      std::istringstream in(text);
      in >> xyz.x() >> xyz.y() >> xyz.z();
    }
    // The shift is given in the link frame; <inertial><origin> xyz is in the link frame too.
    xyz += com_shift;
    origin->SetAttribute("xyz", (number_text(xyz.x()) + " " + number_text(xyz.y()) + " " + number_text(xyz.z())).c_str());
  }
  if (doc.SaveFile(out.c_str()) != tinyxml2::XML_SUCCESS) throw Error("cannot write '" + out + "'");
}

std::string rpy_text(const Matrix3& R) {
  // URDF rpy of R = Rz(y) Ry(p) Rx(r).
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return "[" + number_text(roll) + ", " + number_text(pitch) + ", " + number_text(yaw) + "]";
}

std::string arm_yaml(const ArmSetup& arm, const std::string& urdf) {
  const Vector3& p = arm.base_in_world.position;
  return "{urdf: '" + urdf + "', base_link: '" + arm.base_link + "', tip_link: '" + arm.tip_link +
         "', base_in_world: {position: [" + number_text(p.x()) + ", " + number_text(p.y()) + ", " + number_text(p.z()) +
         "], rpy: " + rpy_text(arm.base_in_world.rotation) + "}}";
}

// The controller's model for one (mass error, COM error): perturbed URDFs + a setup file.
std::string model_variant(const sim::Scenario& scenario, const SweepSpec& sweep, const fs::path& dir, double mass_error,
                          double com_error) {
  const DualArmSetup truth = load_dual_arm_setup(scenario.setup_path);
  fs::create_directories(dir);
  const Vector3 shift = com_error * sweep.tool_com_axis;
  const std::string urdf_A = (dir / "arm_A.urdf").string(), urdf_B = (dir / "arm_B.urdf").string();
  write_perturbed_urdf(truth.arm_A.urdf, urdf_A, mass_error, {}, Vector3::Zero());
  write_perturbed_urdf(truth.arm_B.urdf, urdf_B, mass_error, scenario.tool_links, shift);
  const std::string setup = (dir / "setup.yaml").string();
  std::ofstream out(setup);
  out << "# The controller's model in reldyn sweep " << sweep.path << ": link masses x" << 1.0 + mass_error
      << ", tool COM shifted by " << com_error << " m\n"
      << "world: {gravity: [" << number_text(truth.gravity_world.x()) << ", " << number_text(truth.gravity_world.y()) << ", "
      << number_text(truth.gravity_world.z()) << "]}\narms:\n  A: " << arm_yaml(truth.arm_A, fs::absolute(urdf_A).string())
      << "\n  B: " << arm_yaml(truth.arm_B, fs::absolute(urdf_B).string()) << "\n";
  out.close();
  if (!out) throw Error("cannot write '" + setup + "'");
  load_dual_arm_setup(setup);  // round trip: the mounting must be the true one
  return setup;
}

std::string case_name(double mass, double com, double noise, int delay, double rate) {
  char buf[160];
  std::snprintf(buf, sizeof(buf), "mass%+.0f%%_com%+.1fcm_noise%.1fN_delay%d_%.0fhz", 100 * mass, 100 * com, noise, delay,
                rate);
  return buf;
}

struct SweepOptions {
  std::string sweep, out;
  double duration = 0.0;
  bool no_plots = false;
};

void run_sweep(const SweepOptions& o) {
  const SweepSpec sw = load_sweep(o.sweep);
  sim::Scenario base = sim::load_scenario(sw.scenario);
  if (!base.configurations.count(sw.configuration)) {
    throw Error(o.sweep + ": 'configuration' names '" + sw.configuration + "', which " + sw.scenario + " does not define");
  }
  if (sw.disturbance != "none" && !base.disturbances.count(sw.disturbance)) {
    throw Error(o.sweep + ": 'disturbance' names '" + sw.disturbance + "', which " + sw.scenario + " does not define");
  }
  if (!base.disturbances.count("none")) base.disturbances["none"] = sim::DisturbanceSpec{};
  base.disturbances["none"].name = "none";
  if (sw.duration_s > 0) base.duration_s = sw.duration_s;
  if (o.duration > 0) base.duration_s = o.duration;
  if (sw.settle_s >= 0) base.settle_s = sw.settle_s;
  if (base.settle_s >= base.duration_s) base.settle_s = 0.5 * base.duration_s;
  for (double rate : sw.rate_hz) {
    const double ratio = 1.0 / (rate * base.plant.timestep);
    if (std::abs(ratio - std::round(ratio)) > 1e-9 || std::round(ratio) < 1) {
      throw Error(o.sweep + ": 'grid.rate_hz' " + number_text(rate) + " Hz does not divide the plant rate " +
                  number_text(1.0 / base.plant.timestep) + " Hz");
    }
  }

  const fs::path out(o.out);
  fs::create_directories(out / "models");
  const bool tty = isatty(fileno(stderr));
  const std::size_t total = sw.link_mass_error.size() * sw.tool_com_error_m.size() * sw.ft_noise_N.size() *
                            sw.delay_cycles.size() * sw.rate_hz.size();
  nlohmann::json cases = nlohmann::json::array();
  std::size_t index = 0, failing = 0;
  std::printf("%-44s %8s %8s %7s %6s %s\n", "case", "contact", "f_rms", "tau", "RTF", "");
  for (double mass : sw.link_mass_error) {
    for (double com : sw.tool_com_error_m) {
      char variant[64];
      std::snprintf(variant, sizeof(variant), "mass%+.0fpct_com%+.1fcm", 100 * mass, 100 * com);
      const std::string model_setup = model_variant(base, sw, out / "models" / variant, mass, com);
      for (double noise : sw.ft_noise_N) {
        for (int delay : sw.delay_cycles) {
          for (double rate : sw.rate_hz) {
            ++index;
            sim::Scenario s = base;
            s.controller_setup_path = model_setup;
            s.noise_N = noise;
            s.delay_cycles = delay;
            sim::RunSpec run;
            run.name = case_name(mass, com, noise, delay, rate);
            run.configuration = sw.configuration;
            run.disturbance = sw.disturbance;
            run.rate_hz = rate;
            sim::RunOptions ro;
            ro.snapshots = 0;
            const std::string label = "[" + std::to_string(index) + "/" + std::to_string(total) + "] " + run.name;
            if (tty) {
              ro.progress = [label](double f) {
                std::fprintf(stderr, "\r%-60s %3d%%", label.c_str(), static_cast<int>(100 * f));
                std::fflush(stderr);
              };
            }
            const sim::RunResult r = sim::run_scenario_run(s, run, ro);
            if (tty) std::fprintf(stderr, "\r%80s\r", "");
            const bool ok = !r.diverged && r.contact_fraction >= sw.min_contact_fraction;
            failing += !ok;
            std::printf("%-44s %7.1f%% %7.2fN %7.2f %6.1f %s\n", run.name.c_str(), 100 * r.contact_fraction,
                        r.force_rms_error, r.max_torque_ratio, r.realtime_factor,
                        r.diverged ? ("DIVERGED: " + r.failure).c_str() : (ok ? "" : "below target"));
            std::fflush(stdout);
            cases.push_back({{"name", run.name},
                             {"link_mass_error", mass},
                             {"tool_com_error_m", com},
                             {"ft_noise_N", noise},
                             {"delay_cycles", delay},
                             {"rate_hz", rate},
                             {"contact_fraction", r.contact_fraction},
                             {"force_rms_error_N", r.force_rms_error},
                             {"force_mean_N", r.force_mean},
                             {"position_rms_error_m", r.position_rms_error},
                             {"max_torque_ratio", r.max_torque_ratio},
                             {"saturated_fraction", r.saturated_fraction},
                             {"max_condition_number", r.max_condition_number},
                             {"diverged", r.diverged},
                             {"failure", r.failure},
                             {"meets_target", ok}});
          }
        }
      }
    }
  }
  const nlohmann::json result = {{"sweep", sw.name},
                                 {"sweep_file", o.sweep},
                                 {"scenario_file", sw.scenario},
                                 {"configuration", sw.configuration},
                                 {"disturbance", sw.disturbance},
                                 {"duration_s", base.duration_s},
                                 {"settle_s", base.settle_s},
                                 {"force_desired_N", base.wrench.head<3>().norm()},
                                 {"min_contact_fraction", sw.min_contact_fraction},
                                 {"cases_below_target", failing},
                                 {"cases", cases}};
  std::ofstream(out / "sweep.json") << result.dump(2) << "\n";
  std::printf("%zu cases, %zu below target (contact >= %.0f%%, no divergence)\nresults: %s\n", total, failing,
              100 * sw.min_contact_fraction, (out / "sweep.json").c_str());
  if (!o.no_plots) {
    const fs::path script = fs::path(RELDYN_SOURCE_DIR) / "scripts" / "plot_sweep.py";
    const std::string cmd = "/usr/bin/python3 '" + script.string() + "' '" + out.string() + "'";
    if (std::system(cmd.c_str()) != 0) std::cerr << "reldyn: warning: plotting failed (" << cmd << ")\n";
  }
}

}  // namespace

void add_sweep_command(CLI::App& app) {
  auto o = std::make_shared<SweepOptions>();
  CLI::App* cmd = app.add_subcommand("sweep", "Run a scenario over a grid of model and sensor errors");
  cmd->add_option("sweep", o->sweep, "Sweep YAML (e.g. scenarios/robustness.yaml)")->required();
  cmd->add_option("--out", o->out, "Output directory")->required();
  cmd->add_option("--duration", o->duration, "Override the duration of every case (s)");
  cmd->add_flag("--no-plots", o->no_plots, "Skip the summary plot");
  cmd->callback([o] {
    if (o->duration < 0 || !std::isfinite(o->duration)) throw Error("--duration must be > 0");
    run_sweep(*o);
  });
}

}  // namespace reldyn::cli
