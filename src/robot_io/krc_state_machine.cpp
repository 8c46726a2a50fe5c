#include "reldyn/robot_io/krc_state_machine.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "reldyn/core/error.hpp"

namespace reldyn::robot {

namespace {

[[noreturn]] void reject(const std::string& what) { throw Error("KRC emulation: " + what); }

bool fraction(double v) { return std::isfinite(v) && v >= 0.0 && v <= 1.0; }

void validate(const KrcConfig& c) {
  const KrcQualityThresholds& q = c.quality;
  if (!(std::isfinite(c.cycle_s) && c.cycle_s > 0.0)) reject("cycle_s must be positive and finite");
  if (c.window < 1) reject("window must be at least 1 cycle");
  if (!fraction(q.perfect_answer_rate) || !fraction(q.ok_answer_rate) || !fraction(q.bad_answer_rate) ||
      !(q.perfect_answer_rate >= q.ok_answer_rate && q.ok_answer_rate >= q.bad_answer_rate))
    reject("answer rate thresholds must lie in [0, 1] with perfect >= ok >= bad");
  if (!(std::isfinite(q.ok_latency) && q.perfect_latency > 0.0 && q.perfect_latency <= q.ok_latency))
    reject("latency thresholds must be finite with 0 < perfect <= ok");
  if (q.unacceptable_consecutive_misses < 1) reject("unacceptable_consecutive_misses must be at least 1");
  if (!is_known(c.command_quality) || c.command_quality == FriQuality::unacceptable)
    reject("command_quality must be bad, ok or perfect");
}

}  // namespace

KrcStateMachine::KrcStateMachine(const KrcConfig& config)
    : config_(config), latency_(static_cast<std::size_t>(std::max(config.window, 1)), -1.0f) {
  validate(config_);
  // begin_cycle() increments before sending: the first measurement carries first_sequence.
  cycle_.header.send_sequence = static_cast<std::uint16_t>(config_.first_sequence - 1);
}

void KrcStateMachine::close_cycle() {
  latency_[slot_] = answered_ ? static_cast<float>(answer_latency_s_) : -1.0f;
  slot_ = (slot_ + 1) % latency_.size();
  if (answered_) {
    stats_.consecutive_misses = 0;
  } else {
    ++stats_.consecutive_misses;
    ++stats_.miss_counter;
  }
}

void KrcStateMachine::rate_window() {
  double sum = 0.0, sum_squares = 0.0;
  int answered = 0;
  for (const float latency : latency_) {
    if (latency < 0.0f) continue;
    ++answered;
    sum += latency;
    sum_squares += static_cast<double>(latency) * latency;
  }
  stats_.answer_rate = static_cast<double>(answered) / static_cast<double>(latency_.size());
  stats_.latency_s = answered ? sum / answered : 0.0;
  stats_.jitter_s = answered ? std::sqrt(std::max(0.0, sum_squares / answered - stats_.latency_s * stats_.latency_s)) : 0.0;
}

FriQuality KrcStateMachine::grade() const {
  const KrcQualityThresholds& q = config_.quality;
  if (stats_.consecutive_misses >= q.unacceptable_consecutive_misses) return FriQuality::unacceptable;
  const double rate = stats_.answer_rate;
  const double latency_cycles = stats_.latency_s / config_.cycle_s;
  if (rate >= q.perfect_answer_rate && latency_cycles <= q.perfect_latency) return FriQuality::perfect;
  if (rate >= q.ok_answer_rate && latency_cycles <= q.ok_latency) return FriQuality::ok;
  if (rate >= q.bad_answer_rate) return FriQuality::bad;
  return FriQuality::unacceptable;
}

void KrcStateMachine::move_state() {
  if (cycle_.state == FriState::command && cycle_.quality == FriQuality::unacceptable) {
    cycle_.drives_on = false;
    cycle_.state = FriState::monitor;
  } else if (cycle_.state == FriState::monitor && cycle_.drives_on && config_.auto_command &&
             cycle_.quality >= config_.command_quality) {
    cycle_.state = FriState::command;
  }
}

const KrcCycle& KrcStateMachine::begin_cycle(double time_s) {
  if (cycle_open_) close_cycle();
  rate_window();
  cycle_.quality = grade();
  move_state();
  cycle_.header.send_sequence = static_cast<std::uint16_t>(cycle_.header.send_sequence + 1);
  cycle_.header.reflected_sequence = last_command_sequence_;
  cycle_open_ = true;
  answered_ = false;
  sent_at_s_ = time_s;
  return cycle_;
}

bool KrcStateMachine::on_command(const FriHeader& header, double time_s) {
  last_command_sequence_ = header.send_sequence;
  if (cycle_open_ && !answered_ && header.reflected_sequence == cycle_.header.send_sequence) {
    answered_ = true;
    answer_latency_s_ = std::max(0.0, time_s - sent_at_s_);
  }
  return cycle_.state == FriState::command && cycle_.drives_on;
}

void KrcStateMachine::stop_commanding() {
  cycle_.state = FriState::monitor;
  config_.auto_command = false;
}

FriInterfaceState KrcStateMachine::interface_state(double krc_time_s) const {
  FriInterfaceState s;
  s.timestamp_s = static_cast<float>(krc_time_s);
  s.state = cycle_.state;
  s.quality = cycle_.quality;
  s.measurement_period_s = static_cast<float>(config_.cycle_s);
  s.command_period_s = static_cast<float>(config_.cycle_s);
  s.answer_rate = static_cast<float>(stats_.answer_rate);
  s.latency_s = static_cast<float>(stats_.latency_s);
  s.jitter_s = static_cast<float>(stats_.jitter_s);
  s.miss_rate = static_cast<float>(1.0 - stats_.answer_rate);
  s.miss_counter = static_cast<std::uint32_t>(std::min<std::uint64_t>(stats_.miss_counter, std::numeric_limits<std::uint32_t>::max()));
  return s;
}

}  // namespace reldyn::robot
