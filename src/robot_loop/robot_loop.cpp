// The robot loop (robot_loop.hpp, docs/robot.md): setup, one iteration, the end.
#include "reldyn/robot_loop/robot_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>

#include "reldyn/core/error.hpp"
#include "reldyn/robot_io/monotonic_clock.hpp"
#include "reldyn/robot_io/realtime.hpp"
#include "reldyn/experiment/controller_configuration.hpp"
#include "robot_loop_impl.hpp"

namespace reldyn::robot {

namespace {

constexpr const char* kArmNames[kArmCount] = {"A", "B"};
constexpr const char* kDurationReached = "duration reached";
constexpr const char* kIdentificationDone = "excitation recorded";
constexpr int kMaxReadsPerIteration = 64;  // per socket: a flood from an accepted peer cannot hold the loop
constexpr std::size_t kLogRecords = 8192;  // ≈ 30 s of records at 2 × 125 Hz before a stalled disk drops rows

experiment::Scenario robot_scenario(const RobotConfig& c) {
  experiment::Scenario s = experiment::load_scenario(c.scenario_path);
  if (!s.configurations.count(c.configuration)) {
    throw Error(c.path + ": 'configuration' names no configuration of " + c.scenario_path + " ('" + c.configuration + "')");
  }
  if (!c.ft.frame.empty()) s.sensor.frame = c.ft.frame;
  if (!c.model_setup_path.empty()) experiment::use_model_setup(s, c.model_setup_path);
  return s;
}

// reldyn's own allocation-free backend: the control cycle's (docs/performance.md).
DualArm fri_arms(const RobotConfig& c, const DualArmSetup& setup) {
  DualArm arms = make_dual_arm(setup, ArmBackend::fast);
  for (int a = 0; a < kArmCount; ++a) {
    const int dof = a == 0 ? arms.arm_A().dof() : arms.arm_B().dof();
    if (dof != kFriJoints) {
      throw Error(c.path + ": arm " + kArmNames[a] + " of the scenario's setup has " + std::to_string(dof) +
                  " joints; an LWR 4+ on FRI has 7");
    }
  }
  return arms;
}

// The scenario's configuration as the simulator builds it, stepped once per measurement (twice
// per FRI cycle), with gravity left to the KRC or sent.
// The scenario's configuration as the robot runs it, at `rate_hz`.
HybridControllerConfig configuration_at(const RobotConfig& c, const experiment::Scenario& s, const DualArmSetup& setup,
                                        const DualArm& arms, double rate_hz) {
  experiment::RunSpec run;
  run.name = "robot";
  run.configuration = c.configuration;
  run.disturbance = "none";
  run.rate_hz = rate_hz;
  return experiment::controller_config(s, run, setup, arms);
}

HybridControllerConfig robot_controller_config(const RobotConfig& c, const experiment::Scenario& s, const DualArmSetup& setup,
                                               const DualArm& arms) {
  HybridControllerConfig config = configuration_at(c, s, setup, arms, 2.0 / c.cycle_s);
  config.send_gravity = c.gravity == GravitySource::pc;
  // The controller steps twice per cycle (once per arm's measurement): its own second-order
  // difference would difference the other arm's unchanged positions. Each arm's link makes it
  // from that arm's measurements instead (ArmLink, VelocityEstimator).
  config.velocity_estimate = VelocityEstimate::measured;
  // The predictor counts whole control cycles of both arms; here each step has one arm's new
  // measurement, half a cycle after the other's.
  if (config.delay_compensation_cycles > 0) {
    throw Error(c.path + ": configuration '" + c.configuration +
                "' sets delay_compensation_cycles, which reldyn robot does not support (its controller steps once per "
                "arm's measurement); set it to 0 for the robot");
  }
  return config;
}

// The arms' links; each makes the second-order velocity estimate if the scenario's configuration
// asks for it.
std::array<std::unique_ptr<ArmLink>, kArmCount> arm_links(const RobotConfig& c, const experiment::Scenario& s,
                                                          const DualArmSetup& setup, const DualArm& arms) {
  const bool second_order =
      configuration_at(c, s, setup, arms, 1.0 / c.cycle_s).velocity_estimate == VelocityEstimate::second_order;
  std::array<std::unique_ptr<ArmLink>, kArmCount> links;
  for (std::size_t a = 0; a < kArmCount; ++a)
    links[a] = std::make_unique<ArmLink>(kArmNames[a], c.arms[a], c.cycle_s, c.velocity_lowpass_hz, second_order);
  return links;
}

WatchdogConfig watchdog_config(const RobotConfig& c, const DualArm& arms) {
  WatchdogConfig w;
  for (std::size_t a = 0; a < kArmCount; ++a) {
    const JointLimits& urdf = (a == 0 ? arms.arm_A() : arms.arm_B()).info().limits;
    ArmLimits& l = w.arms[a];
    for (std::size_t i = 0; i < kFriJoints; ++i) {
      const auto j = static_cast<Eigen::Index>(i);
      l.position_min[i] = urdf.lower(j) + c.limits.joint_margin_rad;
      l.position_max[i] = urdf.upper(j) - c.limits.joint_margin_rad;
      l.velocity_max[i] = c.limits.velocity_fraction * urdf.velocity(j);
      l.torque_max[i] = c.limits.torque_fraction * urdf.effort(j);
    }
  }
  w.max_measurement_age_cycles = c.timing.max_measurement_age_cycles;
  w.min_quality = c.timing.min_quality;
  w.max_ft_age_s = c.timing.max_ft_age_s;
  w.ft_range = c.ft.range;
  w.ramp_up_s = c.timing.ramp_up_s;
  w.ramp_down_s = c.timing.ramp_down_s;
  return w;
}

// Reads what is queued on a link's socket, at most kMaxReadsPerIteration datagrams.
template <class Link>
void drain(Link& link) {
  for (int k = 0; k < kMaxReadsPerIteration && link.receive() != Received::nothing; ++k) {
  }
}

// "192.168.0.10" for a filter that accepts any port, else "192.168.0.10:49938".
std::string peer_text(const Ipv4Endpoint& peer) {
  const std::string text = to_string(peer);
  return peer.port == 0 ? text.substr(0, text.rfind(':')) : text;
}

// A link that has not answered yet waits at most start_timeout_s, and at most the duration when
// one is given: silence for as long as the run would last means nothing will come.
double answer_deadline(const RobotConfig& c, const RobotRunOptions& o) {
  return o.duration_s > 0 ? std::min(o.duration_s, c.timing.start_timeout_s) : c.timing.start_timeout_s;
}

// The load data the KRC has for A: a chain carried in its gripper (not one lying on its stand).
TipLoad krc_load_A(const experiment::Scenario& s) {
  return s.plant.chain.enabled && !s.plant.stand.enabled ? s.plant.chain.load() : TipLoad{};
}

std::unique_ptr<ExcitationPlayer> excitation_player(const RobotConfig& c, const RobotRunOptions& o, const experiment::Scenario& s,
                                                    const DualArmSetup& setup) {
  if (!o.identify) return nullptr;
  if (o.dry_run) throw Error("--identify commands the arms: it cannot be a dry run");
  if (o.duration_s != 0.0) throw Error("--identify stops by itself once the excitation is recorded: no run duration");
  // While the torques fade in the arms stay where they are; the move begins after that.
  return std::make_unique<ExcitationPlayer>(setup, krc_load_A(s), c.gravity == GravitySource::krc, *o.identify, c.cycle_s,
                                            c.timing.ramp_up_s + 0.5);
}

template <class Values>
void copy_to(const Values& from, double* to, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) to[i] = from[static_cast<Eigen::Index>(i)];
}

}  // namespace

RobotLoop::RobotLoop(const RobotConfig& config, const RobotRunOptions& options)
    : config_(config),
      options_(options),
      scenario_(robot_scenario(config)),
      setup_(experiment::controller_setup(scenario_)),
      kinematics_(fri_arms(config, setup_)),
      controller_config_(robot_controller_config(config, scenario_, setup_, kinematics_)),
      controller_(DualArm(kinematics_), controller_config_),
      spec_(scenario_.configurations.at(config.configuration)),
      collision_(setup_, controller_config_, config.cycle_s, config.collision, !scenario_.plant.cabinet.enabled),
      reaction_model_(setup_.arm_A.dof, setup_.arm_B.dof, controller_config_.rate_hz, controller_config_.collision,
                      controller_config_.send_gravity, controller_config_.torque_limit),
      reaction_(reaction_model_),
      start_(kinematics_.make_data()),
      base_A_(setup_.arm_A.base_in_world),
      task_(scenario_),
      watchdog_(watchdog_config(config, kinematics_)),
      links_(arm_links(config, scenario_, setup_, kinematics_)),
      ft_(config.ft),
      player_(excitation_player(config, options, scenario_, setup_)),
      q_(VectorX::Zero(2 * kFriJoints)),
      dq_(VectorX::Zero(2 * kFriJoints)),
      zeros_(VectorX::Zero(2 * kFriJoints)),
      cycle_ns_(std::llround(config.cycle_s * 1e9)),
      start_ns_(monotonic_ns()),
      answer_deadline_s_(answer_deadline(config, options)) {
  for (std::size_t a = 0; a < kArmCount; ++a) {
    link_text_[a] = std::string("arm ") + kArmNames[a] + " (KRC " + peer_text(config.arms[a].krc) + " to " +
                    to_string(links_[a]->endpoint().local()) + ")";
  }
  link_text_[kArmCount] = "the F/T sensor (" + peer_text(config.ft.sensor) + ")";
  if (!config.log_path.empty()) {
    ring_ = std::make_unique<SpscRing<RobotLogRecord>>(kLogRecords);
    writer_ = std::make_unique<LogWriter<RobotLogRecord>>(*ring_, config.log_path, robot_log_header(), write_robot_log_row);
  }
  next_supervision_ns_ = start_ns_;
  if (player_) {
    fitter_ = std::thread([this] {
      while (!stop_fitter_.load(std::memory_order_relaxed)) {
        if (const std::optional<std::string> line = player_->between_passes()) {
          if (options_.say) options_.say(*line);
        } else {
          std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
      }
    });
  }
}

RobotLoop::~RobotLoop() { stop_fitter(); }

void RobotLoop::stop_fitter() {
  stop_fitter_.store(true, std::memory_order_relaxed);
  if (fitter_.joinable()) fitter_.join();
}

std::string RobotLoop::waiting_message() const {
  char deadline[32];
  std::snprintf(deadline, sizeof deadline, "%.4g", answer_deadline_s_);
  return "waiting up to " + std::string(deadline) + " s for " + link_text_[0] + ", " + link_text_[1] + " and " +
         link_text_[2];
}

bool RobotLoop::silent(int link) const {
  const UdpEndpoint& e = link < kArmCount ? links_[static_cast<std::size_t>(link)]->endpoint() : ft_.endpoint();
  return e.counters().accepted == 0;
}

// Before anything was commanded: one line naming every link that never answered, with the
// datagrams from other sources its socket dropped (a peer address that is off by one).
void RobotLoop::stop_for_silence(double waited_s) {
  std::size_t n = static_cast<std::size_t>(std::snprintf(message_, sizeof message_, "no answer within %.4g s from", waited_s));
  int listed = 0, count = 0;
  for (int link = 0; link < kLinks; ++link) count += silent(link);
  for (int link = 0; link < kLinks && n < sizeof message_; ++link) {
    if (!silent(link)) continue;
    const char* separator = listed == 0 ? " " : listed == count - 1 ? " and " : ", ";
    const UdpEndpoint& e = link < kArmCount ? links_[static_cast<std::size_t>(link)]->endpoint() : ft_.endpoint();
    const auto others = static_cast<unsigned long long>(e.counters().dropped_unknown_peer);
    n += static_cast<std::size_t>(std::snprintf(message_ + n, sizeof message_ - n, "%s%s", separator,
                                                link_text_[static_cast<std::size_t>(link)].c_str()));
    if (others > 0 && n < sizeof message_) {
      n += static_cast<std::size_t>(std::snprintf(message_ + n, sizeof message_ - n, " [%llu datagram%s from other sources dropped]",
                                                  others, others == 1 ? "" : "s"));
    }
    ++listed;
  }
  no_answer_ = true;
  request_stop(message_, false);
}

bool RobotLoop::ready() const {
  return links_[0]->has_measurement() && links_[1]->has_measurement() && ft_.has_sample();
}

bool RobotLoop::iterate(std::int64_t max_wait_ns) {
  if (finished_) return false;
  UdpEndpoint* endpoints[] = {&links_[0]->endpoint(), &links_[1]->endpoint(), &ft_.endpoint()};
  wait_readable(endpoints, 3, std::min(max_wait_ns, next_supervision_ns_ - monotonic_ns()));
  drain(ft_);
  for (auto& link : links_) drain(*link);
  const std::int64_t now = monotonic_ns();
  ft_.keep_streaming(now);
  for (int a = 0; a < kArmCount; ++a) {
    const ArmLink& link = *links_[static_cast<std::size_t>(a)];
    if (link.has_measurement() && !link.answered()) serve(a);
  }
  if (now >= next_supervision_ns_) supervise(now);
  check_stop(now);
  if (watchdog_.output().state == WatchdogState::stopped) {
    if (stopped_since_ns_ == 0) stopped_since_ns_ = now;
    finished_ = released(now);
  }
  return !finished_;
}

// One measurement of `arm`: a controller step with the newest state of both arms, the watchdog,
// the answer.
void RobotLoop::serve(int arm) {
  const std::int64_t begin = monotonic_ns();
  ArmLink& link = *links_[static_cast<std::size_t>(arm)];
  const ArmLink& other = *links_[static_cast<std::size_t>(1 - arm)];
  if (other.has_measurement()) {
    const std::int64_t apart = std::abs(link.received_ns() - other.received_ns()) % cycle_ns_;
    skew_.add(std::min(apart, cycle_ns_ - apart));
  }
  if (link.config().model == ModelSource::krc) {
    controller_.set_robot_terms(arm, matrix_from_fri(link.measurement().data.mass_matrix),
                                joints_from_fri(link.measurement().data.gravity));
  }
  const WatchdogState state = watchdog_.output().state;
  if (ready() && (state == WatchdogState::monitor || state == WatchdogState::commanding)) {
    if (player_) {
      excitation_step(arm, begin);
    } else {
      control_step(arm, begin);
    }
  }
  supervise(begin);
  const WatchdogOutput& out = watchdog_.output();
  if (player_ && task_started_) {
    player_->record(arm, link.measurement().header.send_sequence, link.measurement(), link.velocity(),
                    out.torque[static_cast<std::size_t>(arm)]);
  }
  const std::int64_t computed = monotonic_ns() - begin;
  link.answer(out.torque[static_cast<std::size_t>(arm)], config_.joint_damping, out.state == WatchdogState::stopped);
  compute_[static_cast<std::size_t>(arm)].add(computed);
  ++cycles_[static_cast<std::size_t>(arm)];
  log(arm, begin, computed);
}

// The other arm's positions are brought forward to this measurement's arrival by its velocity
// estimate (at most the watchdog's age limit): the pair is then one instant, not up to a cycle apart.
void RobotLoop::control_step(int arm, std::int64_t now) {
  const ArmLink& self = *links_[static_cast<std::size_t>(arm)];
  const ArmLink& peer = *links_[static_cast<std::size_t>(1 - arm)];
  const double limit = config_.timing.max_measurement_age_cycles * config_.cycle_s;
  const double lead = std::clamp(1e-9 * static_cast<double>(self.received_ns() - peer.received_ns()), -limit, limit);
  q_.segment<kFriJoints>(kFriJoints * arm) = self.position();
  dq_.segment<kFriJoints>(kFriJoints * arm) = self.velocity();
  q_.segment<kFriJoints>(kFriJoints * (1 - arm)) = peer.position() + lead * peer.velocity();
  dq_.segment<kFriJoints>(kFriJoints * (1 - arm)) = peer.velocity();
  const WatchdogState state = watchdog_.output().state;
  if (!stepped_ || (state == WatchdogState::commanding && !task_started_)) start_task(now);
  const double t = task_started_ ? seconds(task_start_ns_, now) : 0.0;
  targets_->relative(t, target_);
  targets_->absolute(t, absolute_);
  // The hand's estimate of A's last measurement, as the simulator answers it (two half steps per
  // cycle on an estimate that changes once per cycle: the cycle's yield).
  experiment::respond_to_external_forces(spec_.disturbance_compensation, spec_.yield_damping, collision_.hand(),
                                         1.0 / controller_config_.rate_hz, yield_offset_, target_, absolute_);
  try {
    // The observers' newest estimate beyond the measured contact: a push the model does not know.
    if (controller_config_.constraints.external_torque) controller_.set_external_torques(collision_.beyond_contact());
    controller_.step(q_, dq_, ft_.reading(), target_, controller_config_.absolute_task ? &absolute_ : nullptr);
  } catch (const Error& e) {  // e.g. a singular exact Λ_R: a fault like any other
    std::snprintf(message_, sizeof message_, "controller: %s", e.what());
    request_stop(message_, true);
    return;
  }
  collision_.update(arm, controller_, self.position(), self.velocity(), joints_from_fri(self.measurement().data.measured_torque),
                    self.measurement().header.send_sequence, task_started_ ? t : seconds(start_ns_, now),
                    joints_from_fri(self.measurement().data.external_torque));
  // The detectors have seen this measurement before its answer goes out: a reaction starts now,
  // latched, in place of the controller's torques (only while commanding: before, the KRC holds).
  const bool reacting = state == WatchdogState::commanding &&
                        collision_reaction_step(reaction_model_, collision_.detector(0).alarm, collision_.detector(1).alarm,
                                                collision_.unexplained(), controller_.arm_A_terms(),
                                                controller_.arm_B_terms(), q_, dq_, reaction_);
  if (reacting && reacted_s_ < 0.0) reacted_s_ = t;
  const VectorX& tau = reacting ? reaction_.tau : controller_.data().tau;
  for (std::size_t a = 0; a < kArmCount; ++a) copy_to(tau.segment<kFriJoints>(kFriJoints * static_cast<Eigen::Index>(a)), tau_controller_[a].data(), kFriJoints);
  if (task_started_ && state == WatchdogState::commanding && !reacting) {
    task_.add(t, controller_.data());
    if (arm == 0) hand_.add(collision_.hand(), yield_offset_, controller_.arm_A_terms());
  }
  ft_max_age_s_ = std::max(ft_max_age_s_, seconds(ft_.received_ns(), now));
  stepped_ = true;
}

// With --identify: the excitation's tracker on this arm's own measurement (nothing to bring
// forward: each arm tracks its own trajectory). Before commanding it sends nothing; commanding
// starts the moves to the excitation's centres from where the arms are.
void RobotLoop::excitation_step(int arm, std::int64_t now) {
  const ArmLink& self = *links_[static_cast<std::size_t>(arm)];
  const WatchdogState state = watchdog_.output().state;
  if (state == WatchdogState::commanding && !task_started_) {
    for (int a = 0; a < kArmCount; ++a) q_.segment<kFriJoints>(kFriJoints * a) = links_[static_cast<std::size_t>(a)]->position();
    player_->start(q_);
    task_started_ = true;
    task_start_ns_ = now;
  }
  JointValues& tau = tau_controller_[static_cast<std::size_t>(arm)];
  if (task_started_) {
    q_.segment<kFriJoints>(kFriJoints * arm) = self.position();
    dq_.segment<kFriJoints>(kFriJoints * arm) = self.velocity();
    player_->step(arm, seconds(task_start_ns_, now), self.measurement().header.send_sequence, self.position(), self.velocity(), tau);
  } else {
    tau.fill(0.0);
  }
  stepped_ = true;
}

// The controller starts from the state it is given: the posture, the F/T bias and the targets'
// start pose are taken here, at the first step and again when commanding begins.
void RobotLoop::start_task(std::int64_t now) {
  controller_.reset(q_);
  reset_collision_reaction(reaction_);
  yield_offset_.setZero();  // A's pose gives way from where commanding starts
  kinematics_.compute_kinematics(q_, zeros_, start_);
  const Pose relative{start_.relative.rotation, start_.relative.position};
  const Pose& gripper = start_.arm_A.tip;
  targets_.emplace(scenario_, relative, gripper, base_A_, (base_A_ * gripper).position);
  task_started_ = watchdog_.output().state == WatchdogState::commanding;
  task_start_ns_ = now;
}

void RobotLoop::supervise(std::int64_t now) {
  WatchdogInput in;
  in.time_s = seconds(start_ns_, now);
  for (std::size_t a = 0; a < kArmCount; ++a) {
    const ArmLink& link = *links_[a];
    ArmReading& r = in.arms[a];
    r.rejected = link.rejections().since_valid();
    r.rejection = link.rejections().last();
    if (!link.has_measurement()) continue;
    const FriMeasurement& m = link.measurement();
    r.measurement_age_cycles = static_cast<int>(std::min<std::int64_t>((now - link.received_ns()) / cycle_ns_, 1 << 20));
    r.fri_state = m.interface.state;
    r.quality = m.interface.quality;
    r.control = m.robot.control;
    r.power = m.robot.power;
    copy_to(link.position(), r.position.data(), kFriJoints);
    copy_to(link.velocity(), r.velocity.data(), kFriJoints);
    r.torque = tau_controller_[a];
  }
  in.ft.age_s = ft_.has_sample() ? seconds(ft_.received_ns(), now) : INFINITY;
  in.ft.status = ft_.status();
  in.ft.rejected = ft_.rejections().since_valid();
  in.ft.rejection = ft_.rejections().last();
  copy_to(ft_.reading().force, in.ft.wrench.data(), 3);
  copy_to(ft_.reading().torque, in.ft.wrench.data() + 3, 3);
  in.allow_commanding = !options_.dry_run && stepped_;
  in.stop_requested = stop_requested_;
  in.stop_reason = stop_reason_;
  const WatchdogState before = watchdog_.output().state;
  const WatchdogState after = watchdog_.update(in).state;
  if (before != WatchdogState::commanding && after == WatchdogState::commanding) commanding_since_ns_ = now;
  if (before == WatchdogState::commanding && after != WatchdogState::commanding) commanding_until_ns_ = now;
  next_supervision_ns_ = now + cycle_ns_;
}

void RobotLoop::request_stop(const char* reason, bool fault) {
  if (stop_requested_) return;
  stop_requested_ = true;
  stop_reason_ = reason;
  stop_is_fault_ = fault;
}

void RobotLoop::check_stop(std::int64_t now) {
  if (stop_requested_) return;
  if (const int sig = options_.signal ? options_.signal->load() : 0) {
    signal_ = sig;
    request_stop(sig == SIGINT ? "interrupted (SIGINT)" : sig == SIGTERM ? "terminated (SIGTERM)" : "stopped by a signal", false);
    return;
  }
  for (std::size_t a = 0; a < kArmCount; ++a) {
    const ArmLink& link = *links_[a];
    const double period = link.has_measurement() ? link.measurement().interface.measurement_period_s : config_.cycle_s;
    if (std::abs(period - config_.cycle_s) > 2.5e-4) {  // float seconds: a whole millisecond apart
      std::snprintf(message_, sizeof message_, "arm %s: the KRC's FRI cycle is %.4g ms, cycle_ms says %.4g", kArmNames[a],
                    1e3 * period, 1e3 * config_.cycle_s);
      request_stop(message_, true);
      return;
    }
  }
  const bool waiting = watchdog_.output().state == WatchdogState::monitor;
  if (waiting && seconds(start_ns_, now) >= answer_deadline_s_ && (silent(0) || silent(1) || silent(2))) {
    stop_for_silence(answer_deadline_s_);
    return;
  }
  if (const char* failure = player_ ? player_->failure() : nullptr) {
    request_stop(failure, true);
    return;
  }
  if (player_ && player_->done()) {
    request_stop(kIdentificationDone, false);
    return;
  }
  const double duration = options_.duration_s;
  if (duration > 0 && ((options_.dry_run && seconds(start_ns_, now) >= duration) ||
                       (task_started_ && seconds(task_start_ns_, now) >= duration))) {
    request_stop(kDurationReached, false);
  } else if (!options_.dry_run && waiting && seconds(start_ns_, now) >= config_.timing.start_timeout_s) {
    std::snprintf(message_, sizeof message_, "not ready after %.4g s: %s", config_.timing.start_timeout_s,
                  watchdog_.output().reason);
    request_stop(message_, true);
  }
}

// After the stop: the KRCs are released once each has left command mode (or gone silent), or
// after stop_timeout_s of answering zero torque.
bool RobotLoop::released(std::int64_t now) const {
  if (seconds(stopped_since_ns_, now) >= config_.timing.stop_timeout_s) return true;
  for (const auto& link : links_) {
    const bool silent = !link->has_measurement() ||
                        (now - link->received_ns()) / cycle_ns_ > config_.timing.max_measurement_age_cycles;
    if (!silent && link->measurement().interface.state == FriState::command) return false;
  }
  return true;
}

void RobotLoop::log(int arm, std::int64_t now, std::int64_t computed_ns) {
  if (!ring_) return;
  RobotLogRecord r;
  const ArmLink& link = *links_[static_cast<std::size_t>(arm)];
  const ArmLink& other = *links_[static_cast<std::size_t>(1 - arm)];
  const HybridControllerData& d = controller_.data();
  r.t = seconds(start_ns_, now);
  r.task_t = task_started_ ? seconds(task_start_ns_, now) : 0.0;
  r.arm = static_cast<std::uint8_t>(arm);
  r.state = static_cast<std::uint8_t>(watchdog_.output().state);
  r.sequence = link.measurement().header.send_sequence;
  for (std::size_t a = 0; a < kArmCount; ++a) {
    r.quality[a] = static_cast<std::uint8_t>(links_[a]->measurement().interface.quality);
    std::copy(tau_controller_[a].begin(), tau_controller_[a].end(), r.tau_controller.begin() + kFriJoints * a);
    std::copy(watchdog_.output().torque[a].begin(), watchdog_.output().torque[a].end(), r.tau_sent.begin() + kFriJoints * a);
  }
  r.answer_latency_us = static_cast<float>(1e-3 * static_cast<double>(monotonic_ns() - link.received_ns()));
  r.compute_us = static_cast<float>(1e-3 * static_cast<double>(computed_ns));
  r.other_age_ms = other.has_measurement() ? static_cast<float>(1e-6 * static_cast<double>(now - other.received_ns())) : -1.0f;
  r.ft_age_ms = ft_.has_sample() ? static_cast<float>(1e3 * seconds(ft_.received_ns(), now)) : -1.0f;
  copy_to(q_, r.q.data(), r.q.size());
  copy_to(dq_, r.dq.data(), r.dq.size());
  copy_to(d.wrench_measured, r.f_rel.data(), 6);
  copy_to(target_.wrench, r.f_rel_d.data(), 6);
  copy_to(d.relative.position, r.p_rel.data(), 3);
  copy_to(target_.position, r.p_rel_d.data(), 3);
  copy_to(ft_.reading().force, r.ft_raw.data(), 3);
  copy_to(ft_.reading().torque, r.ft_raw.data() + 3, 3);
  r.collision_alarm = collision_.alarm() ? 1 : 0;
  r.collision_reacting = reaction_.active ? 1 : 0;
  for (int a = 0; a < kArmCount; ++a) {
    copy_to(collision_.observer(a).residual, r.tau_ext.data() + kFriJoints * a, kFriJoints);
    copy_to(collision_.detector(a).fast, r.tau_fast.data() + kFriJoints * a, kFriJoints);
  }
  copy_to(collision_.hand().gripper_force_world(), r.f_hand_est.data(), 3);
  const Vector3 yield_world = base_A_.rotation * yield_offset_;
  copy_to(yield_world, r.yield_offset.data(), 3);
  ring_->try_push(r);
}

RobotRunStatistics RobotLoop::finish() {
  ft_.stop_streaming();
  stop_fitter();
  RobotRunStatistics s;
  if (writer_) {
    writer_->stop();
    s.log_rows = writer_->rows();
    s.log_overflows = ring_->overflows();
    s.log_failed = writer_->failed();
  }
  for (std::size_t a = 0; a < kArmCount; ++a) {
    ArmRunStatistics& arm = s.arms[a];
    arm.cycles = cycles_[a];
    arm.answer_latency = links_[a]->answer_latency().summary();
    arm.compute = compute_[a].summary();
    arm.sequence = links_[a]->sequence();
    arm.endpoint = links_[a]->endpoint().counters();
  }
  s.skew = skew_.summary();
  s.ft_samples = ft_.samples();
  s.ft_max_age_s = ft_max_age_s_;
  s.ft_endpoint = ft_.endpoint().counters();
  s.task = task_.result();
  const ConstraintData& constraints = controller_.data().constraints;
  s.constraints.enabled = controller_.model().config().constraints.any();
  s.constraints.qp_active_max = constraints.active_max;
  s.constraints.qp_iterations_max = constraints.iterations_max;
  s.constraints.qp_infeasible_cycles = constraints.infeasible_cycles;
  s.collision = collision_.statistics();
  s.collision.reaction = name_of(controller_config_.collision.kind);
  s.collision.reacted_s = reacted_s_;
  s.hand = hand_.result(spec_.disturbance_compensation, spec_.yield_damping);
  if (commanding_since_ns_ != 0) {
    s.commanded_s = seconds(commanding_since_ns_, commanding_until_ns_ != 0 ? commanding_until_ns_ : monotonic_ns());
  }
  const WatchdogOutput& out = watchdog_.output();
  for (int link = 0; link < kLinks; ++link) {
    if (silent(link)) s.never_answered.push_back(link < kArmCount ? kArmNames[link] : "ft");
  }
  s.no_answer = no_answer_;
  s.fault = out.fault || stop_is_fault_;
  const bool by_duration = !s.fault && out.reason &&
                           (std::strcmp(out.reason, kDurationReached) == 0 || std::strcmp(out.reason, kIdentificationDone) == 0);
  if (player_) s.identification = player_->result();
  if (!by_duration) s.stopped_by = out.reason ? out.reason : "";
  if (!s.fault) s.signal = signal_;
  return s;
}

RobotRunStatistics run_robot(const RobotConfig& config, const RobotRunOptions& options) {
  RobotLoop loop(config, options);  // the log writer's thread starts here, with normal scheduling
  for (const RealtimeStatus& status : {try_lock_memory(), try_fifo_scheduling(config.realtime_priority)}) {
    if (options.say) options.say(status.ok ? status.message : "warning: " + status.message);
  }
  if (options.say) options.say(loop.waiting_message());
  while (loop.iterate(std::llround(config.cycle_s * 1e9))) {
  }
  return loop.finish();
}

}  // namespace reldyn::robot
