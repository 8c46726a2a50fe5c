/// @file
/// FRI's sequence counters (uint16, +1 per packet, 65535 → 0) on the remote PC's side: packets
/// lost or duplicated on the way from the KRC, and our answers that reached the KRC too late.
///
/// Steps are taken modulo 2^16: 1 is the next packet, 2..32768 a gap (step − 1 lost), 0 a
/// duplicate, 32769..65535 a packet older than the newest one (reordered or replayed; it was
/// already counted as lost and is not used). A gap of more than kSequenceJumpSteps is also a
/// jump: counted apart, for a warning after the run (more measurements lost in a row than the
/// watchdog's default age limit, or a KRC whose counter skipped).
#pragma once

#include <cstdint>

#include "reldyn/robot_io/fri_packet.hpp"

namespace reldyn::robot {

enum class SequenceStep { first, next, gap, duplicate, stale };

inline constexpr std::uint16_t kSequenceJumpSteps = 3;

/// What a person reads in a stop reason for a packet that was not used: "sequence counter ran
/// backwards" (stale), "sequence counter repeated" (duplicate); nullptr for a new one.
const char* describe_rejection(SequenceStep step);

/// Whether a packet with this step carries new data (use it) or not (drop it).
constexpr bool is_new(SequenceStep step) { return step != SequenceStep::duplicate && step != SequenceStep::stale; }

struct FriSequenceCounters {
  std::uint64_t measurements = 0;  ///< new ones (first, next, gap)
  std::uint64_t lost = 0;          ///< measurements never received (gaps in the counter)
  std::uint64_t duplicates = 0;
  std::uint64_t stale = 0;
  std::uint64_t jumps = 0;         ///< gaps of more than kSequenceJumpSteps
  std::uint16_t largest_step = 0;  ///< the largest step between new measurements (1: no gap; 0: fewer than two)
  std::uint64_t answers = 0;       ///< commands sent
  std::uint64_t late_answers = 0;  ///< the next measurement did not reflect our latest command
};

class FriSequenceTracker {
 public:
  /// Classifies a measurement's send_sequence. For a new one, also checks its reflected_sequence:
  /// when we answered the previous measurement, the KRC must reflect that answer's counter,
  /// otherwise the answer arrived after the KRC's next cycle began (late) or was lost.
  SequenceStep on_measurement(const FriHeader& header);

  /// The header of our answer to the newest measurement: our counter + 1, reflecting its
  /// send_sequence. Counts the answer as sent.
  FriHeader answer_header();

  const FriSequenceCounters& counters() const { return counters_; }

 private:
  bool have_measurement_ = false;
  std::uint16_t last_measurement_ = 0;
  std::uint16_t last_answer_ = 0;
  bool answer_pending_ = false;  ///< an answer went out since the newest measurement
  FriSequenceCounters counters_;
};

}  // namespace reldyn::robot
