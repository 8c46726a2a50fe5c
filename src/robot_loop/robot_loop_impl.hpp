// The robot loop as a class, so that tests can drive it one iteration at a time (run_robot() is
// setup + iterate() until done + finish()). Internal to reldyn_robot_loop.
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "arm_link.hpp"
#include "excitation_player.hpp"
#include "collision_monitor.hpp"
#include "ft_link.hpp"
#include "hand_statistics.hpp"
#include "reldyn/robot_io/log_writer.hpp"
#include "reldyn/robot_loop/robot_loop.hpp"
#include "reldyn/robot_io/watchdog.hpp"
#include "reldyn/experiment/scenario.hpp"
#include "reldyn/experiment/task_targets.hpp"
#include "robot_log.hpp"
#include "task_statistics.hpp"

namespace reldyn::robot {

class RobotLoop {
 public:
  // Everything that allocates: scenario, models, controller, sockets, log. Throws reldyn::Error.
  RobotLoop(const RobotConfig& config, const RobotRunOptions& options);
  ~RobotLoop();

  // Waits up to `max_wait_ns` (never past the next supervision time) for datagrams, serves them
  // and supervises. False once the run is over (stopped and the KRCs released or timed out).
  bool iterate(std::int64_t max_wait_ns);
  // Stops the F/T stream and the log writer, and returns the statistics.
  RobotRunStatistics finish();

  const Watchdog& watchdog() const { return watchdog_; }
  const HybridController& controller() const { return controller_; }
  const ArmLink& link(int arm) const { return *links_[static_cast<std::size_t>(arm)]; }
  const FtLink& ft() const { return ft_; }
  const CollisionMonitor& collision() const { return collision_; }
  // A's absolute target given way to the hand so far (A's base, m).
  const Vector3& yield_offset() const { return yield_offset_; }
  // "arm A (KRC 192.168.0.10 to 0.0.0.0:49938), ..." and how long the loop waits for them: the
  // start-up line, so that a wait for a robot that is not there is not a silent one.
  std::string waiting_message() const;

 private:
  static constexpr int kLinks = kArmCount + 1;  // A, B, the F/T sensor
  bool silent(int link) const;  // no datagram from the link's peer so far
  void stop_for_silence(double waited_s);
  bool ready() const;
  void serve(int arm);
  void control_step(int arm, std::int64_t now);
  void excitation_step(int arm, std::int64_t now);
  void start_task(std::int64_t now);
  void supervise(std::int64_t now);
  void check_stop(std::int64_t now);
  void request_stop(const char* reason, bool fault);
  bool released(std::int64_t now) const;
  void log(int arm, std::int64_t now, std::int64_t computed_ns);
  void stop_fitter();
  double seconds(std::int64_t since_ns, std::int64_t now) const { return 1e-9 * static_cast<double>(now - since_ns); }

  RobotConfig config_;
  RobotRunOptions options_;
  experiment::Scenario scenario_;
  DualArmSetup setup_;
  DualArm kinematics_;  // the controller's models once more: the start pose of the task
  HybridControllerConfig controller_config_;
  HybridController controller_;
  const experiment::ConfigurationSpec& spec_;  // the configuration's answer to the hand
  CollisionMonitor collision_;
  CollisionReactionModel reaction_model_;
  CollisionReactionData reaction_;
  double reacted_s_ = -1.0;  // s of the task the reaction took over; -1: never
  DualArmData start_;
  Pose base_A_;         // A's base in the world (TaskTargets' door path)
  std::optional<experiment::TaskTargets> targets_;
  RelativeTarget target_;
  AbsoluteTarget absolute_;
  TaskAccumulator task_;
  Vector3 yield_offset_ = Vector3::Zero();  // A's absolute target given way to the hand (A's base)
  HandAccumulator hand_;
  Watchdog watchdog_;
  std::array<std::unique_ptr<ArmLink>, kArmCount> links_;
  FtLink ft_;
  std::unique_ptr<ExcitationPlayer> player_;  // with --identify: plays the excitation instead of the task
  // With --identify: the player's work between passes (fit, next plan, the operator's lines), at
  // normal priority, off the real-time thread.
  std::thread fitter_;
  std::atomic<bool> stop_fitter_{false};
  std::unique_ptr<SpscRing<RobotLogRecord>> ring_;
  std::unique_ptr<LogWriter<RobotLogRecord>> writer_;

  VectorX q_, dq_, zeros_;
  std::array<JointValues, kArmCount> tau_controller_{};
  std::array<LatencyHistogram, kArmCount> compute_;
  std::array<std::uint64_t, kArmCount> cycles_{};
  LatencyHistogram skew_;
  double ft_max_age_s_ = 0.0;
  std::int64_t cycle_ns_, start_ns_, next_supervision_ns_ = 0, task_start_ns_ = 0, stopped_since_ns_ = 0;
  std::int64_t commanding_since_ns_ = 0, commanding_until_ns_ = 0;
  bool stepped_ = false, task_started_ = false, stop_requested_ = false, stop_is_fault_ = false, finished_ = false;
  bool no_answer_ = false;  // stopped because a link never answered
  double answer_deadline_s_;  // since the start: every link must have answered by then
  std::array<std::string, kLinks> link_text_;  // made before the loop: "arm A (KRC ... to ...)"
  const char* stop_reason_ = nullptr;
  int signal_ = 0;
  char message_[512] = "";  // the text of a stop reason the loop composes
};

}  // namespace reldyn::robot
