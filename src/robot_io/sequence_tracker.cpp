#include "reldyn/robot_io/sequence_tracker.hpp"

namespace reldyn::robot {

namespace {

SequenceStep classify(std::uint16_t step) {
  if (step == 0) return SequenceStep::duplicate;
  if (step == 1) return SequenceStep::next;
  return step <= 0x8000 ? SequenceStep::gap : SequenceStep::stale;
}

}  // namespace

const char* describe_rejection(SequenceStep step) {
  if (step == SequenceStep::stale) return "sequence counter ran backwards";
  if (step == SequenceStep::duplicate) return "sequence counter repeated";
  return nullptr;
}

SequenceStep FriSequenceTracker::on_measurement(const FriHeader& header) {
  const SequenceStep step = have_measurement_
                                ? classify(static_cast<std::uint16_t>(header.send_sequence - last_measurement_))
                                : SequenceStep::first;
  if (step == SequenceStep::duplicate) ++counters_.duplicates;
  if (step == SequenceStep::stale) ++counters_.stale;
  if (!is_new(step)) return step;
  if (step == SequenceStep::gap || step == SequenceStep::next) {
    const auto steps = static_cast<std::uint16_t>(header.send_sequence - last_measurement_);
    counters_.lost += steps - 1u;
    if (steps > kSequenceJumpSteps) ++counters_.jumps;
    if (steps > counters_.largest_step) counters_.largest_step = steps;
  }
  if (answer_pending_ && header.reflected_sequence != last_answer_) ++counters_.late_answers;
  answer_pending_ = false;
  have_measurement_ = true;
  last_measurement_ = header.send_sequence;
  ++counters_.measurements;
  return step;
}

FriHeader FriSequenceTracker::answer_header() {
  last_answer_ = static_cast<std::uint16_t>(last_answer_ + 1);
  answer_pending_ = true;
  ++counters_.answers;
  return {last_answer_, last_measurement_};
}

}  // namespace reldyn::robot
