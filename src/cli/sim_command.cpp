// `reldyn sim SCENARIO.yaml --out DIR [--video] [--run NAME]... [--duration S]`: runs a scenario's
// runs in the MuJoCo plant and writes DIR/metrics.json, DIR/log_<run>.csv (DIR/log.csv is the
// first run's), DIR/plots/*.png (scripts/plot_run.py) and DIR/render/*.png.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <variant>

#include "cli_common.hpp"
#include "reldyn/core/error.hpp"
#include "reldyn/sim/render.hpp"
#include "reldyn/sim/scenario.hpp"

namespace reldyn::cli {

namespace {

namespace fs = std::filesystem;

struct SimOptions {
  std::string scenario, out;
  std::vector<std::string> runs;
  double duration = 0.0;
  bool video = false, no_render = false, no_plots = false;
  int snapshots = 6;
};

nlohmann::json run_json(const sim::Scenario& s, const sim::RunResult& r) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [key, value] : sim::run_metrics(s, r)) {
    std::visit([&out, &key](const auto& v) { out[key] = v; }, value);
  }
  return out;
}

void progress_bar(const std::string& label, double fraction) {
  const int width = 30;
  const int filled = static_cast<int>(fraction * width);
  std::fprintf(stderr, "\r%-34s [%s%s] %3d%%", label.c_str(), std::string(filled, '#').c_str(),
               std::string(width - filled, '.').c_str(), static_cast<int>(fraction * 100));
  std::fflush(stderr);
}

void run_sim(const SimOptions& o) {
  sim::Scenario s = sim::load_scenario(o.scenario);
  if (o.duration > 0) {
    s.duration_s = o.duration;
    if (s.settle_s >= s.duration_s) s.settle_s = 0.5 * s.duration_s;
  }
  if (!o.runs.empty()) {
    std::vector<sim::RunSpec> keep;
    for (const auto& r : s.runs)
      for (const auto& n : o.runs) if (r.name == n) keep.push_back(r);
    if (keep.empty()) throw Error("--run: no run of that name in " + o.scenario);
    s.runs = keep;
  }
  const fs::path out(o.out);
  fs::create_directories(out / "plots");
  fs::create_directories(out / "render");
  const bool tty = isatty(fileno(stderr));
  nlohmann::json runs = nlohmann::json::array();
  std::vector<sim::RunResult> results;
  for (std::size_t i = 0; i < s.runs.size(); ++i) {
    const sim::RunSpec& spec = s.runs[i];
    sim::RunOptions ro;
    ro.log_csv = (out / ("log_" + spec.name + ".csv")).string();
    ro.snapshots = o.no_render ? 0 : o.snapshots;
    ro.video_fps = o.video ? 25.0 : 0.0;
    const std::string label = "[" + std::to_string(i + 1) + "/" + std::to_string(s.runs.size()) + "] " + spec.name;
    if (tty) ro.progress = [label](double f) { progress_bar(label, f); };
    sim::RunResult r = sim::run_scenario_run(s, spec, ro);
    if (tty) std::fprintf(stderr, "\n");
    if (i == 0) fs::copy_file(ro.log_csv, out / "log.csv", fs::copy_options::overwrite_existing);
    if (!o.no_render && !r.snapshots.empty()) {
      sim::render_snapshots(s, r, (out / "render").string(), o.video);
    }
    runs.push_back(run_json(s, r));
    results.push_back(std::move(r));
  }
  const nlohmann::json metrics = {{"scenario", s.name}, {"scenario_file", o.scenario}, {"runs", runs}};
  std::ofstream(out / "metrics.json") << metrics.dump(2) << "\n";

  // Summary table.
  std::printf("%-36s %5s %8s %8s %8s %7s %9s %8s %7s %6s %6s %s\n", "run", "Hz", "f_d[N]", "f_mean", "f_rms",
              "contact", "pos_rms", "rot_rms", "travel", "tau", "RTF", "");
  for (const auto& r : results) {
    std::printf("%-36s %5.0f %8.2f %8.2f %8.2f %6.1f%% %7.2fmm %8.4f %6.3fm %6.2f %6.1f %s\n", r.spec.name.c_str(),
                r.spec.rate_hz, r.force_desired, r.force_mean, r.force_rms_error, 100 * r.contact_fraction,
                1000 * r.position_rms_error, r.orientation_rms_error, r.reference_travel, r.max_torque_ratio,
                r.realtime_factor, r.diverged ? ("DIVERGED: " + r.failure).c_str() : "");
  }
  if (!o.no_plots) {
    const fs::path script = fs::path(RELDYN_SOURCE_DIR) / "scripts" / "plot_run.py";
    const std::string cmd = "/usr/bin/python3 '" + script.string() + "' '" + out.string() + "'";
    if (std::system(cmd.c_str()) != 0) std::cerr << "reldyn: warning: plotting failed (" << cmd << ")\n";
  }
  std::printf("metrics: %s\nplots:   %s\nrenders: %s\n", (out / "metrics.json").c_str(), (out / "plots").c_str(),
              (out / "render").c_str());
}

}  // namespace

void add_sim_command(CLI::App& app) {
  auto o = std::make_shared<SimOptions>();
  CLI::App* cmd = app.add_subcommand("sim", "Run a simulation scenario (MuJoCo plant, hybrid controller)");
  cmd->add_option("scenario", o->scenario, "Scenario YAML (e.g. scenarios/chain_cleaning.yaml)")->required();
  cmd->add_option("--out", o->out, "Output directory")->required();
  cmd->add_option("--run", o->runs, "Only the named run(s)");
  cmd->add_option("--duration", o->duration, "Override the scenario duration (s)");
  cmd->add_option("--snapshots", o->snapshots, "Rendered snapshots per run");
  cmd->add_flag("--video", o->video, "Also write an MP4 per run (ffmpeg)");
  cmd->add_flag("--no-render", o->no_render, "Skip the MuJoCo renders");
  cmd->add_flag("--no-plots", o->no_plots, "Skip the matplotlib plots");
  cmd->callback([o] { run_sim(*o); });
}

}  // namespace reldyn::cli
