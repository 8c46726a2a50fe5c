/// @file
/// The safety supervisor of the robot loop, as a pure state machine: the loop hands it, once per
/// cycle, what it knows about both arms and the F/T stream plus the torques the controller wants
/// to add, and sends what comes out. No I/O, no clock of its own (time is an input), no allocation
/// in update(): scripted scenarios test it exactly.
///
///   monitor ──(everything healthy, commanding allowed)──► commanding
///   commanding ──(a fault or a stop request)──► ramping_down ──(ramp done)──► stopped
///   monitor ──(a stop request)──► stopped
///
/// In monitor it sends zero added torque and `reason` says what it waits for. Entering
/// commanding, the torques are faded in over ramp_up_s. On a fault it freezes the torques it last
/// sent and ramps them linearly to zero over ramp_down_s (the KRC keeps compensating gravity),
/// then stops for good; `reason` is the one-line cause and `fault` tells a fault from a request.
#pragma once

#include <array>
#include <cstdint>

#include "reldyn/robot_io/fri_packet.hpp"

namespace reldyn::robot {

enum class WatchdogState { monitor, commanding, ramping_down, stopped };
const char* to_string(WatchdogState state);  ///< "monitor", "commanding", "ramping_down", "stopped"

using JointValues = std::array<double, kFriJoints>;
inline constexpr int kArmCount = 2;  ///< arm 0 is "A" (reference), arm 1 is "B" (tool)

struct ArmLimits {
  JointValues position_min{}, position_max{};  ///< rad
  JointValues velocity_max{};                  ///< rad/s, on |q̇|
  JointValues torque_max{};                    ///< N·m, on |added torque|
};

struct WatchdogConfig {
  std::array<ArmLimits, kArmCount> arms;
  int max_measurement_age_cycles = 3;  ///< cycles without a new measurement before it is a fault
  FriQuality min_quality = FriQuality::ok;
  double max_ft_age_s = 0.02;          ///< newest F/T sample at most this old
  std::array<double, 6> ft_range{};    ///< |Fx Fy Fz| N, |Tx Ty Tz| N·m: the sensor's range per axis
  double ramp_up_s = 0.5;
  double ramp_down_s = 0.5;
};

struct ArmReading {
  int measurement_age_cycles = -1;  ///< 0: a new measurement arrived this cycle; < 0: none yet
  FriState fri_state = FriState::off;
  FriQuality quality = FriQuality::unacceptable;
  FriControl control = FriControl::other;
  std::uint16_t power = 0;   ///< FRI's power bits: all seven drives on is 0x7f
  JointValues position{};    ///< rad
  JointValues velocity{};    ///< rad/s
  JointValues torque{};      ///< N·m: the additional torque the controller asks for this cycle
  /// Datagrams from the KRC rejected since its newest valid measurement (or since the start),
  /// and why the last of them was (a static phrase, e.g. "wrong datagram id"): a link that
  /// falls silent because everything it sends is rejected says so.
  std::uint64_t rejected = 0;
  const char* rejection = nullptr;
};

/// The F/T sensor as the watchdog sees it (the controller's reading is reldyn::FtReading).
struct FtSensorState {
  double age_s = 0.0;        ///< since the newest sample arrived
  std::uint32_t status = 0;  ///< the sensor's status word, 0 = healthy
  std::array<double, 6> wrench{};  ///< N, N·m
  std::uint64_t rejected = 0;        ///< as ArmReading's: rejected since the newest valid record
  const char* rejection = nullptr;
};

struct WatchdogInput {
  double time_s = 0.0;  ///< monotonic
  std::array<ArmReading, kArmCount> arms;
  FtSensorState ft;
  bool allow_commanding = true;        ///< false: stay in monitor (a dry run); read in monitor only
  bool stop_requested = false;         ///< the run ends (duration, Ctrl-C)
  const char* stop_reason = nullptr;   ///< e.g. "interrupted (Ctrl-C)"; nullptr: a normal end
};

struct WatchdogOutput {
  WatchdogState state = WatchdogState::monitor;
  std::array<JointValues, kArmCount> torque{};  ///< the additional joint torque to send, N·m
  bool fault = false;       ///< ramping_down/stopped because something went wrong
  const char* reason = "";  ///< one line; valid until the next update()
};

class Watchdog {
 public:
  /// Throws reldyn::Error (one line) on an inconsistent configuration.
  explicit Watchdog(const WatchdogConfig& config);
  /// Not copyable: the output's reason points into this object's message buffer.
  Watchdog(const Watchdog&) = delete;
  Watchdog& operator=(const Watchdog&) = delete;

  const WatchdogOutput& update(const WatchdogInput& input);
  const WatchdogOutput& output() const { return out_; }

 private:
  const char* stop_request(const WatchdogInput& input);
  const char* find_problem(const WatchdogInput& input);
  const char* arm_problem(int arm, const ArmReading& reading);
  const char* ft_problem(const FtSensorState& reading);
  const char* say(const char* format, ...) __attribute__((format(printf, 2, 3)));
  void start_ramp_down(double time_s, const char* reason, bool fault);
  void monitor(const WatchdogInput& input);
  void command(const WatchdogInput& input);
  void ramp_down(double time_s);

  WatchdogConfig config_;
  WatchdogOutput out_;
  double commanding_since_s_ = 0.0;
  double ramp_down_since_s_ = 0.0;
  std::array<JointValues, kArmCount> frozen_torque_{};
  std::array<char, 512> message_{};  ///< the text `out_.reason` points to
};

}  // namespace reldyn::robot
