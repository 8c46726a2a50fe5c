// `reldyn robot CONFIG.yaml [--duration S] [--stats FILE] [--dry-run]`: the hybrid controller of
// a scenario configuration on two LWR 4+ through FRI and the F/T sensor over RDT (docs/robot.md).
// `reldyn robot CONFIG.yaml --identify --out DIR [--duration S] [--seed N] [--amplitude RAD]
// [--first-pass S] [--tracker-bandwidth F]`: the identification's passes through FRI instead (a
// first small pass, its fit, the full pass; retries after a runaway, as `reldyn identify`), and
// the files of `reldyn identify` (docs/identification.md).
// Exit status: 0 when the duration ended the run, 3 after a safety stop, 4 when an arm or the F/T
// sensor never answered (nothing was commanded; the wait is start_timeout_s, or the duration when
// shorter), 128 + the signal's number after Ctrl-C (SIGINT) or SIGTERM, 2 for bad input.
#include <cstdio>
#include <iostream>

#include "cli_common.hpp"
#include "identification_output.hpp"
#include "reldyn/core/error.hpp"
#include "reldyn/experiment/controller_configuration.hpp"
#include "reldyn/robot_loop/robot_loop.hpp"

namespace reldyn::cli {

namespace {

using namespace reldyn::robot;

constexpr int kSafetyStop = 3;
constexpr int kNoAnswer = 4;

struct RobotOptions {
  std::string config, stats, model_setup, out;
  double duration = 0.0, amplitude = identify::ExcitationOptions{}.amplitude;
  double first_pass = identify::FirstPassOptions{}.duration_s, bandwidth = 1.0;
  long long seed = 1;
  bool dry_run = false, identify = false, no_plots = false;
};

constexpr double kDefaultExcitationS = 30.0;

// --identify's excitation (the options of `reldyn identify`); checked before anything is sent.
RobotIdentificationOptions identification_options(const RobotOptions& o) {
  if (o.out.empty()) throw Error("--identify needs --out DIR");
  const double duration = o.duration > 0 ? o.duration : kDefaultExcitationS;
  if (!(duration <= 300)) throw Error("--duration must be at most 300 s with --identify");
  if (o.seed < 0 || o.seed > 4294967294LL) throw Error("--seed must be 0..4294967294");
  RobotIdentificationOptions io;
  io.excitation.duration_s = duration;
  io.excitation.amplitude = o.amplitude;
  io.excitation.fade_s = std::min(io.excitation.fade_s, 0.2 * duration);
  io.seed = static_cast<unsigned>(o.seed);
  identify::check_excitation_options(io.excitation);
  if (!(o.first_pass >= 0) || !(o.first_pass <= 300)) throw Error("--first-pass must be 0 (none) to 300 s");
  if (!(o.bandwidth > 0) || !(o.bandwidth <= 2)) throw Error("--tracker-bandwidth must be in (0, 2]");
  io.first.duration_s = std::min(o.first_pass, duration);  // never longer than the excitation itself
  io.bandwidth.omega *= o.bandwidth;
  io.bandwidth.wrist_omega *= o.bandwidth;
  return io;
}

// After a complete excitation: the fit and the files of `reldyn identify`, with the controller's
// model of the arms (the scenario's setup, or --model-setup) as the nominal one.
void write_identification(const RobotConfig& config, const RobotOptions& o, const RobotRunOptions& ro, const RobotRunStatistics& s) {
  const RobotIdentificationRecord& r = *s.identification;
  std::printf("excitation: %zu pass%s; the last: %.1f s of both arms through FRI; tracking error ≤ %.4f rad; measurements filled in: "
              "A %llu, B %llu; late answers: A %llu, B %llu\n",
              r.passes.size(), r.passes.size() == 1 ? "" : "es", ro.identify->excitation.duration_s, r.max_tracking_error, static_cast<unsigned long long>(r.missing_rows[0]),
              static_cast<unsigned long long>(r.missing_rows[1]), static_cast<unsigned long long>(s.arms[0].sequence.late_answers),
              static_cast<unsigned long long>(s.arms[1].sequence.late_answers));
  if (r.bandwidth_share < 1) std::printf("excitation: tracked at %.2g of the tracker's bandwidth (the tracker ran away above)\n", r.bandwidth_share);
  experiment::Scenario scenario = experiment::load_scenario(config.scenario_path);
  if (!config.model_setup_path.empty()) experiment::use_model_setup(scenario, config.model_setup_path);
  identify::Identification id;
  id.source = o.config;
  id.seed = ro.identify->seed;
  id.duration_s = ro.identify->excitation.duration_s;
  id.excitation_wall_s = s.commanded_s;
  id.passes = r.passes;
  id.bandwidth_share = r.bandwidth_share;
  IdentificationFit fit;
  fit.plots = !o.no_plots;
  fit_and_write(experiment::controller_setup(scenario), r.arms[0], r.arms[1], id, fit, o.out);
}

double ms(std::int64_t ns) { return 1e-6 * static_cast<double>(ns); }

// A run that stopped before settle_s of commanding has no task metrics: null, never 0.
nlohmann::json task_value(const TaskStatistics& t, double value) {
  return t.samples > 0 ? nlohmann::json(value) : nlohmann::json(nullptr);
}

std::string task_text(const TaskStatistics& t, double value, const char* format) {
  if (t.samples == 0) return "null";
  char text[32];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

std::string link_name(const std::string& key) { return key == "ft" ? "the F/T sensor" : "arm " + key; }

nlohmann::json time_or_null(double s) { return s >= 0.0 ? nlohmann::json(s) : nlohmann::json(nullptr); }

// The collision block (docs/robot.md, Collisions): the first alarm, and per arm the free-motion
// noise floor the thresholds are set from.
nlohmann::json collision_json(const CollisionStatistics& c) {
  nlohmann::json floor = nlohmann::json::object(), residual = nlohmann::json::object(), krc = nlohmann::json::object(),
                 krc_difference = nlohmann::json::object();
  for (std::size_t a = 0; a < kArmCount; ++a) {
    floor[a == 0 ? "A" : "B"] = c.fast_max_Nm[a];
    residual[a == 0 ? "A" : "B"] = c.residual_max_Nm[a];
    krc[a == 0 ? "A" : "B"] = c.krc_external_max_Nm[a];
    krc_difference[a == 0 ? "A" : "B"] = c.krc_difference_max_Nm[a];
  }
  return {{"detected_s", time_or_null(c.detected_s)},
          {"alarms", c.alarms},
          {"arm", c.arm < 0 ? nlohmann::json(nullptr) : nlohmann::json(c.arm == 0 ? "A" : "B")},
          {"joint", c.joint < 0 ? nlohmann::json(nullptr) : nlohmann::json(c.joint)},
          {"reaction", c.reaction},
          {"reacted_s", time_or_null(c.reacted_s)},
          {"peak_threshold_ratio", c.peak_threshold_ratio},
          {"fast_max_Nm", floor},
          {"residual_max_Nm", residual},
          {"krc_external_max_Nm", krc},
          {"krc_difference_max_Nm", krc_difference}};
}

// The hand block (docs/robot.md, The hand): the estimate at A's gripper and A's answer to it.
nlohmann::json hand_json(const HandStatistics& h) {
  return {{"disturbance_compensation", h.disturbance_compensation},
          {"yield_damping_Ns_per_m", h.yield_damping_Ns_per_m},
          {"samples", h.samples},
          {"force_rms_N", h.force_rms_N},
          {"force_peak_N", h.force_peak_N},
          {"force_peak_world_N", h.force_peak_world_N},
          {"yield_offset_max_m", h.yield_offset_max_m},
          {"yield_offset_m", h.yield_offset_m},
          {"gripper_travel_max_m", h.gripper_travel_max_m},
          {"gripper_displacement_m", h.gripper_displacement_m}};
}

// The statistics as issue #13 lists them, and the rest under "details".
nlohmann::json stats_json(const RobotRunStatistics& s) {
  nlohmann::json arms = nlohmann::json::object(), endpoints = nlohmann::json::object(), sequence = nlohmann::json::object();
  for (std::size_t a = 0; a < kArmCount; ++a) {
    const ArmRunStatistics& arm = s.arms[a];
    const LatencySummary& l = arm.answer_latency;
    const LatencySummary& c = arm.compute;
    const char* name = a == 0 ? "A" : "B";
    arms[name] = {{"cycles", arm.cycles},
                  {"answer_latency_ms", {{"p50", ms(l.p50)}, {"p99", ms(l.p99)}, {"p999", ms(l.p999)}, {"max", ms(l.max)}}},
                  {"compute_us", {{"p50", 1e-3 * c.p50}, {"p99", 1e-3 * c.p99}, {"max", 1e-3 * c.max}}},
                  {"late", arm.sequence.late_answers},
                  {"lost", arm.sequence.lost}};
    endpoints[name] = endpoint_json(arm.endpoint);
    sequence[name] = {{"measurements", arm.sequence.measurements}, {"duplicates", arm.sequence.duplicates},
                      {"stale", arm.sequence.stale}, {"jumps", arm.sequence.jumps},
                      {"largest_step", arm.sequence.largest_step}, {"answers", arm.sequence.answers}};
  }
  endpoints["ft"] = endpoint_json(s.ft_endpoint);
  nlohmann::json identification = nullptr;  // with --identify: how the excitation went
  if (s.identification) {
    const RobotIdentificationRecord& r = *s.identification;
    identification = {{"complete", r.complete}, {"max_tracking_error_rad", r.max_tracking_error},
                      {"rows", {{"A", r.arms[0].q.rows()}, {"B", r.arms[1].q.rows()}}},
                      {"missing_rows", {{"A", r.missing_rows[0]}, {"B", r.missing_rows[1]}}},
                      {"passes", r.passes.size()}, {"bandwidth_share", r.bandwidth_share}};
  }
  return {{"arms", arms},
          {"skew_ms", {{"p50", ms(s.skew.p50)}, {"max", ms(s.skew.max)}}},
          {"ft", {{"samples", s.ft_samples}, {"max_age_ms", 1e3 * s.ft_max_age_s}}},
          {"task", {{"force_mean_N", task_value(s.task, s.task.force_mean_N)},
                    {"force_rms_error_N", task_value(s.task, s.task.force_rms_error_N)},
                    {"position_rms_error_m", task_value(s.task, s.task.position_rms_error_m)}}},
          {"constraints", {{"enabled", s.constraints.enabled}, {"qp_active_max", s.constraints.qp_active_max},
                           {"qp_iterations_max", s.constraints.qp_iterations_max},
                           {"qp_infeasible_cycles", s.constraints.qp_infeasible_cycles}}},
          {"collision", collision_json(s.collision)},
          {"hand", hand_json(s.hand)},
          {"stopped_by", s.stopped_by.empty() ? nlohmann::json(nullptr) : nlohmann::json(s.stopped_by)},
          {"never_answered", s.never_answered},
          {"identification", identification},
          {"details", {{"commanded_s", s.commanded_s}, {"task_samples", s.task.samples}, {"fault", s.fault},
                       {"no_answer", s.no_answer},
                       {"signal", s.signal}, {"log_rows", s.log_rows}, {"log_overflows", s.log_overflows},
                       {"sequence", sequence}, {"endpoints", endpoints}}}};
}

void run_robot_command(const RobotOptions& o) {
  if (!(o.duration >= 0.0) || !std::isfinite(o.duration)) throw Error("--duration must be >= 0");
  RobotConfig config = load_robot_config(o.config);
  config.model_setup_path = o.model_setup;
  RobotRunOptions ro;
  ro.duration_s = o.identify ? 0.0 : o.duration;
  ro.dry_run = o.dry_run;
  if (!o.identify && !o.out.empty()) throw Error("--out is for --identify");
  if (o.identify) {
    ro.identify = identification_options(o);
    create_output_dir(o.out);
  }
  ro.say = [](const std::string& line) { std::cerr << "reldyn robot: " << line << "\n"; };
  RobotRunStatistics s;
  {
    const StopSignals signals;
    ro.signal = &signals.received();
    s = run_robot(config, ro);
  }
  if (!o.stats.empty()) write_file(o.stats, stats_json(s).dump(2) + "\n");
  const TaskStatistics& t = s.task;
  std::printf("A: %llu cycles, B: %llu cycles, commanded %.2f s; force %s, force RMS error %s, position RMS error %s%s\n",
              static_cast<unsigned long long>(s.arms[0].cycles), static_cast<unsigned long long>(s.arms[1].cycles),
              s.commanded_s, task_text(t, t.force_mean_N, "%.3f N").c_str(), task_text(t, t.force_rms_error_N, "%.3f N").c_str(),
              task_text(t, 1e3 * t.position_rms_error_m, "%.2f mm").c_str(),
              t.samples == 0 ? " (no task samples: stopped before settle_s of commanding)" : "");
  const CollisionStatistics& c = s.collision;
  if (c.alarms > 0) {
    std::printf("collision: %ld alarm%s, the first at %.3f s on arm %s joint %d; reaction %s%s\n", c.alarms, c.alarms == 1 ? "" : "s",
                c.detected_s, c.arm == 0 ? "A" : "B", c.joint, c.reaction.c_str(),
                c.reacted_s >= 0.0 ? (" from " + std::to_string(c.reacted_s) + " s").c_str() : " (not commanding)");
  }
  const HandStatistics& h = s.hand;
  if (h.samples > 0 && (h.disturbance_compensation || h.yield_damping_Ns_per_m > 0.0)) {
    std::printf("hand: estimated force at A's gripper RMS %.2f N, peak %.2f N; A's gripper travelled %.3f m at most, yield offset %.3f m "
                "at most\n",
                h.force_rms_N, h.force_peak_N, h.gripper_travel_max_m, h.yield_offset_max_m);
  }
  for (std::size_t a = 0; a < kArmCount; ++a) {
    const FriSequenceCounters& q = s.arms[a].sequence;
    if (q.jumps == 0) continue;
    std::cerr << "reldyn robot: warning: arm " << (a == 0 ? "A" : "B") << ": the KRC's sequence counter jumped ahead "
              << q.jumps << (q.jumps == 1 ? " time" : " times") << " by more than " << kSequenceJumpSteps << " (largest step "
              << q.largest_step << "; " << q.lost << " measurements lost in all)\n";
  }
  if (!s.never_answered.empty() && !s.no_answer) {
    std::string names;
    for (std::size_t i = 0; i < s.never_answered.size(); ++i) names += (i ? ", " : "") + link_name(s.never_answered[i]);
    std::cerr << "reldyn robot: never answered: " << names << "\n";
  }
  if (s.log_failed) std::cerr << "reldyn robot: warning: writing the log '" << config.log_path << "' failed\n";
  if (s.identification && s.identification->complete && s.stopped_by.empty()) {
    write_identification(config, o, ro, s);
  } else if (s.identification) {
    std::cerr << "reldyn robot: the excitation was not completed: nothing identified, nothing written to " << o.out << "\n";
  }
  if (s.stopped_by.empty()) return;
  const int status = s.signal ? 128 + s.signal : s.no_answer ? kNoAnswer : kSafetyStop;
  throw CommandExit{status, "stopped: " + s.stopped_by};
}

}  // namespace

void add_robot_command(CLI::App& app) {
  add_robot_options(*app.add_subcommand("robot", "Run a scenario configuration's controller on two LWR 4+ (FRI) and an F/T sensor (RDT)"));
}

void add_robot_options(CLI::App& app) {
  CLI::App* cmd = &app;
  auto o = std::make_shared<RobotOptions>();
  cmd->add_option("config", o->config, "Robot configuration YAML (e.g. examples/robot/chain_cleaning_emulated.yaml)")->required();
  cmd->add_option("--duration", o->duration, "Stop after this many seconds of commanding (0: until Ctrl-C)");
  cmd->add_option("--stats", o->stats, "Write the run's statistics (JSON) to this file");
  cmd->add_option("--model-setup", o->model_setup,
                  "Setup YAML of the controller's model of the arms and drives (e.g. an identified one) instead of the scenario's");
  cmd->add_flag("--dry-run", o->dry_run, "Never command: answer zero torques, run and log the controller (monitor-mode rehearsal)");
  cmd->add_flag("--identify", o->identify,
                "Play the identification's excitation instead of the task and write DIR/identified.yaml, identification.json "
                "(docs/identification.md); --duration is then the excitation's length (default 30 s)");
  cmd->add_option("--out", o->out, "With --identify: output directory");
  cmd->add_option("--seed", o->seed, "With --identify: seed of the excitation's trajectories (default 1)");
  cmd->add_option("--amplitude", o->amplitude, "With --identify: largest joint excursion from the centre (rad, default 0.5)");
  cmd->add_option("--first-pass", o->first_pass,
                  "With --identify: length of the first, small excitation whose fit the full one's tracker uses (s, default 10; 0: none)");
  cmd->add_option("--tracker-bandwidth", o->bandwidth,
                  "With --identify: factor on the excitation tracker's bandwidth (25 rad/s, 30 at the wrist; default 1)");
  cmd->add_flag("--no-plots", o->no_plots, "With --identify: skip the matplotlib plots");
  cmd->callback([o] { run_robot_command(*o); });
}

}  // namespace reldyn::cli
