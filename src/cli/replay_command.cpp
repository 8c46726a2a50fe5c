// `reldyn replay ROBOT_LOG.csv --setup SETUP --out DIR`: the browser replay (docs/replay.md) of a
// `reldyn robot` log — the setup's plant posed at the logged joint positions — and the viewer's
// installation into an output folder, which `reldyn sim` shares.
#include <Eigen/Geometry>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli_common.hpp"
#include "reldyn/core/error.hpp"
#include "reldyn/plant/plant.hpp"
#include "reldyn/sim/replay.hpp"

namespace reldyn::cli {

namespace fs = std::filesystem;

namespace {

constexpr double kFrameInterval = 1.0 / 50.0;  // s between frames, as the simulator's replays
constexpr std::size_t kMaxFrames = 2000;       // long logs: fewer frames per second, ≤ ~16 MB of them
constexpr std::size_t kMaxPlotSamples = 100000;  // long logs: plots as min/max envelopes

fs::path viewer_dir() { return share_dir() / "replay"; }

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read '" + path.string() + "'");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct ReplayOptions {
  std::string log, setup, out, title;
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) return fields;
    start = comma + 1;
  }
}

// The log's columns by name; every row parsed into numbers.
struct Log {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  int column(const std::string& name) const {
    for (std::size_t i = 0; i < columns.size(); ++i) {
      if (columns[i] == name) return static_cast<int>(i);
    }
    return -1;
  }
};

Log read_log(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("cannot read the robot log '" + path + "': " + std::strerror(errno ? errno : ENOENT));
  Log log;
  std::string line;
  if (!std::getline(in, line) || line.empty()) throw Error(path + ": empty file, not a reldyn robot log");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  log.columns = split(line);
  long number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::vector<std::string> fields = split(line);
    if (fields.size() != log.columns.size()) {
      throw Error(path + ":" + std::to_string(number) + ": " + std::to_string(fields.size()) + " fields, the header has " +
                  std::to_string(log.columns.size()));
    }
    std::vector<double> row(fields.size());
    for (std::size_t i = 0; i < fields.size(); ++i) {
      char* end = nullptr;
      row[i] = std::strtod(fields[i].c_str(), &end);
      if (fields[i].empty() || *end != '\0') {
        throw Error(path + ":" + std::to_string(number) + ": " + log.columns[i] + " '" + fields[i] + "' is not a number");
      }
    }
    log.rows.push_back(std::move(row));
  }
  if (log.rows.empty()) throw Error(path + ": no rows after the header");
  return log;
}

// The columns q_<arm>1, q_<arm>2, ... in order; their count must be the setup's.
std::vector<int> joint_columns(const Log& log, const std::string& path, char arm, int dof) {
  std::vector<int> columns;
  for (int k = 1;; ++k) {
    const int c = log.column(std::string("q_") + arm + std::to_string(k));
    if (c < 0) break;
    columns.push_back(c);
  }
  if (static_cast<int>(columns.size()) != dof) {
    throw Error(path + ": the log has " + std::to_string(columns.size()) + " joint positions of arm " + arm + " (q_" + arm +
                "1...), the setup's arm " + arm + " has " + std::to_string(dof) + " joints");
  }
  return columns;
}

// Three columns base_x, base_y, base_z (and optionally the next ones), or empty.
std::vector<int> vector_columns(const Log& log, const std::string& base) {
  std::vector<int> c;
  for (const char* a : {"x", "y", "z"}) c.push_back(log.column(base + "_" + a));
  for (const int i : c) {
    if (i < 0) return {};
  }
  return c;
}

sim::ReplayData robot_replay(const ReplayOptions& o) {
  const DualArmSetup setup = load_dual_arm_setup(o.setup);
  sim::Plant plant(setup, experiment::PlantOptions{});
  const Log log = read_log(o.log);
  const int t_col = log.column("t");
  if (t_col < 0) throw Error(o.log + ": no column 't' (not a reldyn robot log)");
  const int dof_A = plant.dof_A(), dof = plant.dof();
  std::vector<int> q_cols = joint_columns(log, o.log, 'A', dof_A);
  const std::vector<int> q_B = joint_columns(log, o.log, 'B', dof - dof_A);
  q_cols.insert(q_cols.end(), q_B.begin(), q_B.end());
  const std::vector<int> f_rel = vector_columns(log, "f_rel"), f_rel_d = vector_columns(log, "f_rel_d");
  const std::vector<int> p_rel = vector_columns(log, "p_rel"), p_rel_d = vector_columns(log, "p_rel_d");
  const int state_col = log.column("state"), latency_col = log.column("answer_latency_us");

  // Rows in time order (the log's two arms share its clock; a repeated time is one sample).
  std::vector<std::size_t> rows;
  for (std::size_t r = 0; r < log.rows.size(); ++r) {
    const double t = log.rows[r][static_cast<std::size_t>(t_col)];
    if (!std::isfinite(t)) throw Error(o.log + ":" + std::to_string(r + 2) + ": t is not finite");
    if (rows.empty() || t > log.rows[rows.back()][static_cast<std::size_t>(t_col)]) rows.push_back(r);
  }
  const auto value = [&](std::size_t r, int c) { return log.rows[r][static_cast<std::size_t>(c)]; };
  const double t0 = value(rows.front(), t_col), t1 = value(rows.back(), t_col);
  const double interval = std::max(kFrameInterval, (t1 - t0) / kMaxFrames);

  sim::ReplayData d;
  d.title = o.title.empty() ? fs::path(o.log).filename().string() : o.title;
  d.source = "robot";
  d.info = {{"log", o.log}, {"setup", o.setup}, {"rows", std::to_string(log.rows.size())}};
  d.geometry = sim::scene_geometry(plant);
  const int moving = d.geometry.moving_count;
  std::vector<double> poses(static_cast<std::size_t>(7 * moving));
  VectorX q(dof);
  const VectorX zero = VectorX::Zero(dof);
  double next_frame = -INFINITY;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const std::size_t r = rows[k];
    const double t = value(r, t_col);
    if (t < next_frame && k + 1 < rows.size()) continue;
    next_frame = t + interval - 1e-9;
    for (int j = 0; j < dof; ++j) {
      q(j) = value(r, q_cols[static_cast<std::size_t>(j)]);
      if (!std::isfinite(q(j))) throw Error(o.log + ":" + std::to_string(r + 2) + ": " + log.columns[static_cast<std::size_t>(q_cols[static_cast<std::size_t>(j)])] + " is not finite");
    }
    plant.set_state(q, zero);  // the plant's kinematics at the logged joint positions
    sim::moving_body_poses(plant, d.geometry, poses.data());
    d.frame_t.push_back(t);
    d.poses.insert(d.poses.end(), poses.begin(), poses.end());
    const Pose gripper = plant.gripper_pose();
    if (!p_rel_d.empty()) {
      // The log holds the desired position of {3} in {2}, not its orientation: the actual one.
      const Eigen::Quaterniond rotation(plant.relative_pose().rotation);
      for (const int c : p_rel_d) d.desired_rel.push_back(value(r, c));
      for (const double v : {rotation.w(), rotation.x(), rotation.y(), rotation.z()}) d.desired_rel.push_back(v);
    }
    if (!f_rel.empty()) {
      const Vector3 f(value(r, f_rel[0]), value(r, f_rel[1]), value(r, f_rel[2]));
      const Vector3 force = -(gripper.rotation * f);
      const Vector3 point = plant.sensor_pose().position;
      for (int i = 0; i < 3; ++i) d.ft.push_back(point(i));
      for (int i = 0; i < 3; ++i) d.ft.push_back(std::isfinite(force(i)) ? force(i) : 0.0);
    }
  }

  // Plots: every row, or min/max envelopes of buckets for a long log.
  int axis = 2;  // the force axis: where the desired force is largest
  if (!f_rel_d.empty()) {
    double best = 0.0;
    for (int i = 0; i < 3; ++i) {
      double sum = 0.0;
      for (const std::size_t r : rows) sum += std::abs(value(r, f_rel_d[static_cast<std::size_t>(i)]));
      if (sum > best) {
        best = sum;
        axis = i;
      }
    }
  }
  std::vector<sim::ReplayPanel> panels;
  std::vector<std::vector<int>> sources;  // per panel, per series: the column, and a second one subtracted
  const char* xyz[] = {"x", "y", "z"};
  if (!f_rel.empty()) {
    sim::ReplayPanel p{std::string("force along {2} ") + xyz[axis] + " (controller)", "N", {}};
    p.series.push_back({"F/T", "#c2185b", false, {}});
    std::vector<int> s{f_rel[static_cast<std::size_t>(axis)], -1};
    if (!f_rel_d.empty()) {
      p.series.push_back({"desired", "#333333", true, {}});
      s.push_back(f_rel_d[static_cast<std::size_t>(axis)]);
      s.push_back(-1);
    }
    panels.push_back(p);
    sources.push_back(s);
  }
  if (!p_rel.empty() && !p_rel_d.empty()) {
    sim::ReplayPanel p{"relative position error (controller)", "mm", {}};
    const char* colors[] = {"#d62728", "#2ca02c", "#1f77b4"};
    std::vector<int> s;
    for (int i = 0; i < 3; ++i) {
      p.series.push_back({xyz[i], colors[i], false, {}});
      s.push_back(p_rel[static_cast<std::size_t>(i)]);
      s.push_back(p_rel_d[static_cast<std::size_t>(i)]);
    }
    panels.push_back(p);
    sources.push_back(s);
  }
  if (latency_col >= 0) {
    panels.push_back({"answer latency", "µs", {{"latency", "#6d4c41", false, {}}}});
    sources.push_back({latency_col, -1});
  }
  const auto sample = [&](std::size_t r, std::size_t p, std::size_t s) {
    const int a = sources[p][2 * s], b = sources[p][2 * s + 1];
    const double v = b < 0 ? value(r, a) : value(r, a) - value(r, b);
    return panels[p].unit == "mm" ? 1e3 * v : v;
  };
  const std::size_t bucket = (rows.size() + kMaxPlotSamples / 2 - 1) / (kMaxPlotSamples / 2);
  for (std::size_t start = 0; start < rows.size(); start += (bucket > 1 ? bucket : 1)) {
    if (bucket <= 1) {
      d.plot_t.push_back(value(rows[start], t_col));
      for (std::size_t p = 0; p < panels.size(); ++p)
        for (std::size_t s = 0; s < panels[p].series.size(); ++s) panels[p].series[s].y.push_back(sample(rows[start], p, s));
      continue;
    }
    const std::size_t end = std::min(rows.size(), start + bucket);
    d.plot_t.push_back(value(rows[start], t_col));
    d.plot_t.push_back(value(rows[(start + end) / 2], t_col));
    for (std::size_t p = 0; p < panels.size(); ++p) {
      for (std::size_t s = 0; s < panels[p].series.size(); ++s) {
        double lo = INFINITY, hi = -INFINITY;
        for (std::size_t k = start; k < end; ++k) {
          lo = std::min(lo, sample(rows[k], p, s));
          hi = std::max(hi, sample(rows[k], p, s));
        }
        panels[p].series[s].y.push_back(lo);
        panels[p].series[s].y.push_back(hi);
      }
    }
  }
  d.panels = panels;

  // Events: the watchdog's states (robot_io/watchdog.hpp).
  const char* states[] = {"monitor", "commanding", "ramping down", "stopped"};
  int state = -1;
  std::string last_state = "?";
  if (state_col >= 0) {
    for (const std::size_t r : rows) {
      const int s = static_cast<int>(value(r, state_col));
      if (s != state && s >= 0 && s < 4) {
        d.events.push_back({value(r, t_col), std::string("state: ") + states[s], s >= 2 ? "warn" : "info"});
        last_state = states[s];
      }
      state = s;
    }
  }
  d.status = -1;  // a robot log does not say whether the task succeeded
  char text[160];
  std::snprintf(text, sizeof(text), "robot log: %zu samples over %.2f s, last state %s", rows.size(), t1 - t0, last_state.c_str());
  d.status_text = text;
  return d;
}

void run_replay(const ReplayOptions& o) {
  if (!replay_viewer_available()) {
    throw Error("the replay viewer is not installed (" + (viewer_dir() / "replay.js").string() +
                " is missing: build reldyn with node and web/node_modules, docs/replay.md)");
  }
  const sim::ReplayData data = robot_replay(o);
  const fs::path out(o.out);
  create_output_dir(out);
  sim::write_replay_data(data, (out / "replay_data.js").string());
  install_replay_page(out, "replay.html", "replay_data.js");
  std::printf("replay: %s (%zu frames, %.1f s)\n", (out / "replay.html").c_str(), data.frame_t.size(),
              data.frame_t.back() - data.frame_t.front());
}

}  // namespace

bool replay_viewer_available() {
  return fs::is_regular_file(viewer_dir() / "replay.js") && fs::is_regular_file(viewer_dir() / "replay.html");
}

void install_replay_page(const fs::path& out, const std::string& page, const std::string& data_file) {
  std::string html = read_text(viewer_dir() / "replay.html");
  const std::string script = "src=\"replay_data.js\"";
  const std::size_t at = html.find(script);
  if (at == std::string::npos) throw Error("the replay viewer's page " + (viewer_dir() / "replay.html").string() + " loads no replay_data.js");
  html.replace(at, script.size(), "src=\"" + data_file + "\"");
  write_file(out / page, html);
  const fs::path js = out / "replay.js";
  std::error_code ec;
  if (!fs::exists(js) || fs::file_size(js, ec) != fs::file_size(viewer_dir() / "replay.js") || read_text(js) != read_text(viewer_dir() / "replay.js")) {
    write_file(js, read_text(viewer_dir() / "replay.js"));
  }
}

void add_replay_command(CLI::App& app) {
  auto o = std::make_shared<ReplayOptions>();
  CLI::App* cmd = app.add_subcommand("replay", "Write the 3D browser replay of a `reldyn robot` log (replay.html)");
  cmd->add_option("log", o->log, "The robot log (CSV written by reldyn robot)")->required();
  cmd->add_option("--setup", o->setup, "Dual-arm setup YAML of the robot (e.g. models/dual_lwr4.yaml)")->required();
  cmd->add_option("--out", o->out, "Output directory (replay.html, replay.js, replay_data.js)")->required();
  cmd->add_option("--title", o->title, "Title shown in the replay (default: the log's file name)");
  cmd->callback([o] { run_replay(*o); });
}

}  // namespace reldyn::cli
