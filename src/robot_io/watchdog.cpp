#include "reldyn/robot_io/watchdog.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <string>

#include "reldyn/core/error.hpp"

namespace reldyn::robot {

namespace {

constexpr const char* kArmNames[kArmCount] = {"A", "B"};
constexpr const char* kFtAxes[6] = {"Fx", "Fy", "Fz", "Tx", "Ty", "Tz"};
constexpr std::uint16_t kAllDrives = 0x7f;

bool positive(double v) { return std::isfinite(v) && v > 0.0; }
bool non_negative(double v) { return std::isfinite(v) && v >= 0.0; }

[[noreturn]] void reject(const std::string& what) { throw Error("watchdog: " + what); }

void validate(const ArmLimits& limits, const char* arm) {
  for (int j = 0; j < kFriJoints; ++j) {
    const auto i = static_cast<std::size_t>(j);
    const std::string joint = std::string("arm ") + arm + " joint " + std::to_string(j + 1) + ": ";
    if (!(std::isfinite(limits.position_min[i]) && std::isfinite(limits.position_max[i]) &&
          limits.position_min[i] < limits.position_max[i]))
      reject(joint + "position limits must be finite with min < max");
    if (!positive(limits.velocity_max[i])) reject(joint + "velocity limit must be positive and finite");
    if (!positive(limits.torque_max[i])) reject(joint + "torque limit must be positive and finite");
  }
}

void validate(const WatchdogConfig& c) {
  for (int a = 0; a < kArmCount; ++a) validate(c.arms[static_cast<std::size_t>(a)], kArmNames[a]);
  if (c.max_measurement_age_cycles < 1) reject("max_measurement_age_cycles must be at least 1");
  if (!is_known(c.min_quality)) reject("min_quality is not an FRI quality");
  if (!positive(c.max_ft_age_s)) reject("max_ft_age_s must be positive and finite");
  for (int k = 0; k < 6; ++k)
    if (!positive(c.ft_range[static_cast<std::size_t>(k)]))
      reject(std::string("F/T range of ") + kFtAxes[k] + " must be positive and finite");
  if (!non_negative(c.ramp_up_s) || !non_negative(c.ramp_down_s)) reject("ramp times must be finite and >= 0");
}

}  // namespace

const char* to_string(WatchdogState state) {
  constexpr const char* kNames[] = {"monitor", "commanding", "ramping_down", "stopped"};
  return kNames[static_cast<int>(state)];
}

Watchdog::Watchdog(const WatchdogConfig& config) : config_(config) { validate(config_); }

const char* Watchdog::say(const char* format, ...) {
  va_list args;
  va_start(args, format);
  std::vsnprintf(message_.data(), message_.size(), format, args);
  va_end(args);
  return message_.data();
}

// Numbers print with %.4g: short whatever the value, and never a heap allocation in printf.
const char* Watchdog::arm_problem(int arm, const ArmReading& r) {
  const char* name = kArmNames[arm];
  const ArmLimits& limits = config_.arms[static_cast<std::size_t>(arm)];
  const bool rejecting = r.rejected > 0 && r.rejection;
  const auto rejected = static_cast<unsigned long long>(r.rejected);
  if (r.measurement_age_cycles < 0) {
    if (rejecting)
      return say("arm %s: no valid measurement yet: %llu datagram%s rejected, the last: %s", name, rejected,
                 rejected == 1 ? "" : "s", r.rejection);
    return say("arm %s: no measurement yet", name);
  }
  if (r.measurement_age_cycles > config_.max_measurement_age_cycles) {
    if (rejecting)
      return say("arm %s: no valid measurement for %d cycles (limit %d): %llu datagram%s rejected since, the last: %s",
                 name, r.measurement_age_cycles, config_.max_measurement_age_cycles, rejected, rejected == 1 ? "" : "s",
                 r.rejection);
    return say("arm %s: no measurement for %d cycles (limit %d)", name, r.measurement_age_cycles,
               config_.max_measurement_age_cycles);
  }
  if (r.fri_state != FriState::command) return say("arm %s: KRC not in command mode (FRI state %s)", name, to_string(r.fri_state));
  if (r.quality < config_.min_quality)
    return say("arm %s: FRI quality %s, below %s", name, to_string(r.quality), to_string(config_.min_quality));
  if (r.control != FriControl::joint_impedance)
    return say("arm %s: KRC control strategy is %s, not joint impedance", name, to_string(r.control));
  if ((r.power & kAllDrives) != kAllDrives) return say("arm %s: drives off (power bits 0x%02x)", name, r.power);
  for (std::size_t i = 0; i < kFriJoints; ++i) {
    const int joint = static_cast<int>(i) + 1;
    if (!std::isfinite(r.position[i]) || !std::isfinite(r.velocity[i]) || !std::isfinite(r.torque[i]))
      return say("arm %s: joint %d: non-finite position, velocity or torque", name, joint);
    if (r.position[i] < limits.position_min[i] || r.position[i] > limits.position_max[i])
      return say("arm %s: joint %d at %.4g rad, outside [%.4g, %.4g]", name, joint, r.position[i],
                 limits.position_min[i], limits.position_max[i]);
    if (std::abs(r.velocity[i]) > limits.velocity_max[i])
      return say("arm %s: joint %d velocity %.4g rad/s beyond the limit %.4g", name, joint, r.velocity[i],
                 limits.velocity_max[i]);
    if (std::abs(r.torque[i]) > limits.torque_max[i])
      return say("arm %s: joint %d torque %.4g N·m beyond the limit %.4g", name, joint, r.torque[i], limits.torque_max[i]);
  }
  return nullptr;
}

const char* Watchdog::ft_problem(const FtSensorState& r) {
  if (!(r.age_s <= config_.max_ft_age_s)) {
    const auto rejected = static_cast<unsigned long long>(r.rejected);
    if (std::isinf(r.age_s) && r.rejected > 0 && r.rejection)
      return say("F/T: no valid sample yet: %llu datagram%s rejected, the last: %s", rejected, rejected == 1 ? "" : "s",
                 r.rejection);
    if (std::isinf(r.age_s)) return say("F/T: no sample yet");
    if (r.rejected > 0 && r.rejection)
      return say("F/T: newest valid sample %.4g ms old (limit %.4g ms): %llu datagram%s rejected since, the last: %s",
                 1e3 * r.age_s, 1e3 * config_.max_ft_age_s, rejected, rejected == 1 ? "" : "s", r.rejection);
    return say("F/T: newest sample %.4g ms old (limit %.4g ms)", 1e3 * r.age_s, 1e3 * config_.max_ft_age_s);
  }
  if (r.status != 0) return say("F/T: sensor status 0x%08x", static_cast<unsigned>(r.status));
  for (std::size_t k = 0; k < 6; ++k) {
    if (!std::isfinite(r.wrench[k])) return say("F/T: non-finite %s", kFtAxes[k]);
    if (std::abs(r.wrench[k]) > config_.ft_range[k])
      return say("F/T: %s %.4g beyond the sensor range %.4g", kFtAxes[k], r.wrench[k], config_.ft_range[k]);
  }
  return nullptr;
}

const char* Watchdog::find_problem(const WatchdogInput& input) {
  for (int a = 0; a < kArmCount; ++a)
    if (const char* problem = arm_problem(a, input.arms[static_cast<std::size_t>(a)])) return problem;
  return ft_problem(input.ft);
}

void Watchdog::command(const WatchdogInput& input) {
  const double faded = config_.ramp_up_s > 0.0 ? (input.time_s - commanding_since_s_) / config_.ramp_up_s : 1.0;
  const double scale = std::clamp(faded, 0.0, 1.0);
  for (std::size_t a = 0; a < kArmCount; ++a)
    for (std::size_t i = 0; i < kFriJoints; ++i) out_.torque[a][i] = scale * input.arms[a].torque[i];
  frozen_torque_ = out_.torque;
}

void Watchdog::start_ramp_down(double time_s, const char* reason, bool fault) {
  out_.state = WatchdogState::ramping_down;
  out_.fault = fault;
  out_.reason = reason;
  ramp_down_since_s_ = time_s;
}

void Watchdog::ramp_down(double time_s) {
  const double left = config_.ramp_down_s > 0.0 ? 1.0 - (time_s - ramp_down_since_s_) / config_.ramp_down_s : 0.0;
  const double scale = std::clamp(left, 0.0, 1.0);
  for (std::size_t a = 0; a < kArmCount; ++a)
    for (std::size_t i = 0; i < kFriJoints; ++i) out_.torque[a][i] = scale * frozen_torque_[a][i];
  if (scale == 0.0) out_.state = WatchdogState::stopped;
}

const char* Watchdog::stop_request(const WatchdogInput& input) {
  if (!input.stop_requested) return nullptr;
  return say("%s", input.stop_reason ? input.stop_reason : "stop requested");
}

void Watchdog::monitor(const WatchdogInput& input) {
  if (const char* requested = stop_request(input)) {
    out_ = {WatchdogState::stopped, {}, false, requested};
    return;
  }
  const char* problem = find_problem(input);
  if (!problem && !input.allow_commanding) problem = "commanding not allowed (monitor only)";
  if (problem) {
    out_.reason = problem;
    return;
  }
  out_.state = WatchdogState::commanding;
  out_.reason = "";
  commanding_since_s_ = input.time_s;
  command(input);
}

const WatchdogOutput& Watchdog::update(const WatchdogInput& input) {
  switch (out_.state) {
    case WatchdogState::monitor:
      monitor(input);
      break;
    case WatchdogState::commanding:
      if (const char* requested = stop_request(input)) {
        start_ramp_down(input.time_s, requested, false);
        ramp_down(input.time_s);
      } else if (const char* problem = find_problem(input)) {
        start_ramp_down(input.time_s, problem, true);
        ramp_down(input.time_s);
      } else {
        command(input);
      }
      break;
    case WatchdogState::ramping_down:  // the cause is kept; nothing but time matters now
      ramp_down(input.time_s);
      break;
    case WatchdogState::stopped:
      break;
  }
  return out_;
}

}  // namespace reldyn::robot
