/// @file
/// The KRC's side of one FRI connection, for an emulated robot: monitor/command state, the
/// rating of the remote side's answers and the drives. No I/O and no clock: the emulator calls
/// begin_cycle() when it sends a measurement and on_command() when a command packet arrives.
///
/// KUKA does not publish how the KRC rates quality, only what the grades mean (commanding is not
/// allowed at unacceptable). This emulation, with thresholds in KrcQualityThresholds:
/// - an answer is a command packet reflecting the current measurement's counter that arrives
///   before the next measurement goes out; its latency is its arrival time minus the send time;
/// - answer rate, mean latency and jitter (standard deviation of the latency) are taken over the
///   last `window` cycles (100, as friComm.h states for its statistics); cycles before the first
///   one count as missed, so the grade rises as answers come in;
/// - the grade is the best one whose answer rate and latency limits are both met; at
///   `unacceptable_consecutive_misses` missed answers in a row it is unacceptable at once;
/// - monitor → command once the grade reaches `command_quality` (what the KRL program does with
///   friStart); in command mode, unacceptable switches the drives off (latched, as on a real
///   KRC, where an operator has to re-enable them) and falls back to monitor.
#pragma once

#include <cstdint>
#include <vector>

#include "reldyn/robot_io/fri_packet.hpp"

namespace reldyn::robot {

/// Our assumption, not KUKA's numbers (none are published). `ok` is wide enough that 5 % loss in
/// each direction (answer rate 0.95² ≈ 0.90, σ ≈ 0.03 over 100 cycles) stays ok with a 5σ margin.
struct KrcQualityThresholds {
  double perfect_answer_rate = 0.98;  ///< and mean latency <= perfect_latency (in cycles)
  double perfect_latency = 0.3;
  double ok_answer_rate = 0.75;
  double ok_latency = 0.6;
  double bad_answer_rate = 0.5;  ///< below: unacceptable
  int unacceptable_consecutive_misses = 10;
};

struct KrcConfig {
  double cycle_s = 0.008;  ///< friOpen(period); the paper ran 8 ms
  int window = 100;
  KrcQualityThresholds quality;
  FriQuality command_quality = FriQuality::ok;
  bool auto_command = true;  ///< false: stay in monitor mode (friStart never called)
  std::uint16_t first_sequence = 0;
};

struct KrcStatistics {
  double answer_rate = 0.0;
  double latency_s = 0.0;  ///< mean over the answered cycles of the window
  double jitter_s = 0.0;
  std::uint64_t miss_counter = 0;  ///< missed answers since the start
  int consecutive_misses = 0;
};

struct KrcCycle {
  FriHeader header;  ///< counters for the measurement being sent
  FriState state = FriState::monitor;
  FriQuality quality = FriQuality::unacceptable;
  bool drives_on = true;
};

class KrcStateMachine {
 public:
  /// Throws reldyn::Error (one line) on an inconsistent configuration.
  explicit KrcStateMachine(const KrcConfig& config);

  /// Closes the previous cycle (answered or missed), rates the window, moves the state, and opens
  /// a new cycle whose measurement is sent at `time_s`.
  const KrcCycle& begin_cycle(double time_s);
  /// A command packet arrived at `time_s`. True when the KRC applies it: command mode, drives on.
  bool on_command(const FriHeader& header, double time_s);

  /// The KRL program's friStop(): back to monitor mode for good (friStart is not called again).
  void stop_commanding();

  const KrcCycle& cycle() const { return cycle_; }
  const KrcStatistics& statistics() const { return stats_; }
  /// The measurement's interface block: state, quality, periods and the statistics, with the
  /// timestamp `krc_time_s`: the KRC's system time at this cycle (its own clock, one cycle apart
  /// from one measurement to the next, whenever the packet actually leaves).
  FriInterfaceState interface_state(double krc_time_s) const;

 private:
  void close_cycle();
  void rate_window();
  FriQuality grade() const;
  void move_state();

  KrcConfig config_;
  KrcCycle cycle_;
  KrcStatistics stats_;
  std::vector<float> latency_;  ///< per window slot, s; < 0: missed
  std::size_t slot_ = 0;
  bool cycle_open_ = false;
  bool answered_ = false;
  double sent_at_s_ = 0.0;
  double answer_latency_s_ = 0.0;
  std::uint16_t last_command_sequence_ = 0;  ///< reflected in the next measurement
};

}  // namespace reldyn::robot
