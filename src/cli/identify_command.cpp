// `reldyn identify SCENARIO.yaml --out DIR [--duration S] [--seed N] [--amplitude RAD]`: plays the
// identification's excitation on the scenario's plant (both arms, free space: task objects
// removed, a chain in A's gripper kept as its payload), estimates each joint's rotor inertia,
// viscous and Coulomb friction and each arm's tip payload, and writes DIR/identified.yaml (the
// scenario's setup with them), DIR/identification.json and DIR/plots/identification_<arm>.png
// (python/reldyn_plots/identification.py). docs/identification.md.
#include <unistd.h>

#include <cmath>
#include <cstdio>

#include "cli_common.hpp"
#include "identification_output.hpp"
#include "reldyn/core/error.hpp"
#include "reldyn/experiment/controller_configuration.hpp"
#include "reldyn/sim/excitation_run.hpp"

namespace reldyn::cli {

namespace {

namespace fs = std::filesystem;

struct IdentifyOptions {
  std::string scenario, out;
  double duration = 30.0, amplitude = 0.5, min_velocity = identify::EstimatorOptions{}.min_velocity,
         cutoff = identify::EstimatorOptions{}.cutoff_hz;
  double first_pass = sim::FirstPassOptions{}.duration_s, bandwidth = 1.0;
  long long seed = 1;
  bool no_plots = false;
};

void run_identify(const IdentifyOptions& o) {
  // The fit holds every recorded sample in memory (about 1.5 MB per second of excitation).
  if (!(o.duration > 0) || !(o.duration <= 300)) throw Error("--duration must be > 0 s and at most 300 s");
  if (o.seed < 0 || o.seed > 4294967294LL) throw Error("--seed must be 0..4294967294");
  const experiment::Scenario s = experiment::load_scenario(o.scenario);
  sim::ExcitationRunOptions ro;
  ro.excitation.duration_s = o.duration;
  ro.excitation.amplitude = o.amplitude;
  ro.excitation.fade_s = std::min(ro.excitation.fade_s, 0.2 * o.duration);
  ro.seed = static_cast<unsigned>(o.seed);
  identify::check_excitation_options(ro.excitation);
  identify::EstimatorOptions checked_fit;  // bad fit options fail before the excitation runs
  checked_fit.min_velocity = o.min_velocity;
  checked_fit.cutoff_hz = o.cutoff;
  identify::check_estimator_options(checked_fit);
  const fs::path out(o.out);
  create_output_dir(out);
  const bool tty = isatty(fileno(stderr));
  if (tty) ro.progress = [](double f) { progress_bar("excitation (both arms)", f); };
  if (!(o.first_pass >= 0) || !(o.first_pass <= 300)) throw Error("--first-pass must be 0 (none) to 300 s");
  if (!(o.bandwidth > 0) || !(o.bandwidth <= 2)) throw Error("--tracker-bandwidth must be in (0, 2]");
  ro.tracking_omega *= o.bandwidth;
  ro.wrist_omega *= o.bandwidth;
  sim::FirstPassOptions first;
  first.duration_s = std::min(o.first_pass, o.duration);  // never longer than the excitation itself
  const sim::ExcitationRecord rec = sim::run_two_pass_excitation(s, ro, first);
  if (tty) std::fprintf(stderr, "\n");
  std::printf("excitation: %.1f s of both arms in %.1f s wall; tracking error ≤ %.4f rad, velocity ≤ %.0f %% of the limits, "
              "≥ %.2f rad from the position limits, torque ≤ %.0f %% of the limits\n",
              o.duration, rec.wall_s, rec.max_tracking_error, 100 * rec.max_velocity_ratio, rec.min_limit_distance,
              100 * rec.max_torque_ratio);
  if (rec.bandwidth_share < 1) std::printf("excitation: tracked at %.2g of the tracker's bandwidth (the tracker ran away above)\n", rec.bandwidth_share);
  if (rec.max_torque_ratio > 0.95) std::fprintf(stderr, "reldyn: warning: the drives reached their torque limits: the fit is biased\n");
  const DualArmSetup setup = experiment::controller_setup(s);
  identify::Identification id;
  id.source = o.scenario;
  id.seed = ro.seed;
  id.duration_s = o.duration;
  id.excitation_wall_s = rec.wall_s;
  id.passes = rec.passes;
  id.bandwidth_share = rec.bandwidth_share;
  IdentificationFit fit;
  fit.estimator.min_velocity = o.min_velocity;
  fit.estimator.cutoff_hz = o.cutoff;
  fit.plots = !o.no_plots;
  fit.progress = tty;
  fit_and_write(setup, rec.A, rec.B, id, fit, out);
}

}  // namespace

void add_identify_command(CLI::App& app) {
  auto o = std::make_shared<IdentifyOptions>();
  CLI::App* cmd = app.add_subcommand("identify", "Identify the drive trains and payloads on a scenario's plant (docs/identification.md)");
  cmd->add_option("scenario", o->scenario, "Scenario YAML (its setup and plant)")->required();
  cmd->add_option("--out", o->out, "Output directory")->required();
  cmd->add_option("--duration", o->duration, "Excitation length (s of simulated time, default 30)");
  cmd->add_option("--seed", o->seed, "Seed of the excitation's trajectories (default 1)");
  cmd->add_option("--amplitude", o->amplitude, "Largest joint excursion from the centre (rad, default 0.5)");
  cmd->add_option("--first-pass", o->first_pass,
                  "Length of the first, small excitation whose fit the full one's tracker uses (s, default 10; 0: none)");
  cmd->add_option("--tracker-bandwidth", o->bandwidth, "Factor on the excitation tracker's bandwidth (25 rad/s, 30 at the wrist; default 1)");
  cmd->add_option("--min-velocity", o->min_velocity, "Rows of a joint slower than this are left out (rad/s)");
  cmd->add_option("--cutoff", o->cutoff, "Low-pass cutoff of positions and torques before differentiation (Hz)");
  cmd->add_flag("--no-plots", o->no_plots, "Skip the matplotlib plots");
  cmd->callback([o] { run_identify(*o); });
}

}  // namespace reldyn::cli
