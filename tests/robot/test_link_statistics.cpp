// LatencyHistogram against a sorted reference, and FRI sequence counters across the wrap.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "reldyn/robot_io/latency_histogram.hpp"
#include "reldyn/robot_io/sequence_tracker.hpp"

namespace reldyn::testing {
namespace {

using namespace reldyn::robot;

// The nearest-rank percentile of a sorted sample: the value of rank ceil(p·n).
std::int64_t reference_percentile(const std::vector<std::int64_t>& sorted, double p) {
  const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(sorted.size())));
  return sorted[std::max<std::size_t>(rank, 1) - 1];
}

TEST(LatencyHistogram, PercentilesWithinTheResolutionOfASortedReference) {
  std::mt19937_64 rng(7);
  std::lognormal_distribution<double> latency(std::log(200'000.0), 1.0);  // around 0.2 ms, long tail
  LatencyHistogram h;
  std::vector<std::int64_t> samples;
  for (int i = 0; i < 100'000; ++i) {
    const auto ns = static_cast<std::int64_t>(latency(rng));
    samples.push_back(ns);
    h.add(ns);
  }
  std::sort(samples.begin(), samples.end());
  const double resolution = std::ldexp(1.0, -LatencyHistogram::kSubBucketBits);
  for (const double p : {0.001, 0.1, 0.5, 0.9, 0.99, 0.999, 0.9999, 1.0}) {
    const std::int64_t truth = reference_percentile(samples, p);
    const std::int64_t got = h.percentile(p);
    EXPECT_GE(got, truth) << "p" << p;
    EXPECT_LE(static_cast<double>(got), static_cast<double>(truth) * (1.0 + resolution)) << "p" << p;
  }
  EXPECT_EQ(h.count(), samples.size());
  EXPECT_EQ(h.max(), samples.back());
  EXPECT_EQ(h.min(), samples.front());
  double sum = 0.0;
  for (const auto s : samples) sum += static_cast<double>(s);
  EXPECT_NEAR(h.mean(), sum / static_cast<double>(samples.size()), 1e-6 * h.mean());
  const LatencySummary s = h.summary();
  EXPECT_EQ(s.p50, h.percentile(0.5));
  EXPECT_EQ(s.p99, h.percentile(0.99));
  EXPECT_EQ(s.p999, h.percentile(0.999));
  EXPECT_EQ(s.max, h.max());
}

TEST(LatencyHistogram, SmallValuesAreExact) {
  LatencyHistogram h;
  std::vector<std::int64_t> samples;
  for (std::int64_t v = 0; v < 256; ++v)
    for (int k = 0; k <= v % 3; ++k) {
      samples.push_back(v);
      h.add(v);
    }
  for (const double p : {0.01, 0.25, 0.5, 0.75, 0.99, 1.0}) EXPECT_EQ(h.percentile(p), reference_percentile(samples, p));
}

TEST(LatencyHistogram, EdgeCases) {
  LatencyHistogram h;
  EXPECT_EQ(h.percentile(0.5), 0);
  EXPECT_EQ(h.max(), 0);
  EXPECT_EQ(h.mean(), 0.0);
  h.add(-5);  // recorded as 0, counted
  EXPECT_EQ(h.negatives(), 1u);
  EXPECT_EQ(h.min(), 0);
  const std::int64_t hour = 3600LL * 1'000'000'000LL;  // beyond the 2^40 ns range
  h.add(hour);
  EXPECT_EQ(h.max(), hour);
  EXPECT_EQ(h.percentile(1.0), hour);
  EXPECT_EQ(h.percentile(0.5), 0);
  h.clear();
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.negatives(), 0u);
}

FriHeader measurement(std::uint16_t sequence, std::uint16_t reflected = 0) { return {sequence, reflected}; }

TEST(FriSequenceTracker, CountsThroughTheWrap) {
  FriSequenceTracker t;
  EXPECT_EQ(t.on_measurement(measurement(65533)), SequenceStep::first);
  EXPECT_EQ(t.on_measurement(measurement(65534)), SequenceStep::next);
  EXPECT_EQ(t.on_measurement(measurement(65535)), SequenceStep::next);
  EXPECT_EQ(t.on_measurement(measurement(0)), SequenceStep::next);  // 65535 → 0 is one step
  EXPECT_EQ(t.on_measurement(measurement(1)), SequenceStep::next);
  EXPECT_EQ(t.counters().lost, 0u);
  EXPECT_EQ(t.counters().measurements, 5u);
}

TEST(FriSequenceTracker, GapsDuplicatesAndStalePackets) {
  FriSequenceTracker t;
  t.on_measurement(measurement(65534));
  EXPECT_EQ(t.on_measurement(measurement(2)), SequenceStep::gap);  // 65535, 0, 1 lost
  EXPECT_EQ(t.counters().lost, 3u);
  EXPECT_EQ(t.on_measurement(measurement(2)), SequenceStep::duplicate);
  EXPECT_EQ(t.on_measurement(measurement(0)), SequenceStep::stale);  // arrived after 2
  EXPECT_EQ(t.on_measurement(measurement(3)), SequenceStep::next);   // 2 is still the newest
  EXPECT_EQ(t.counters().duplicates, 1u);
  EXPECT_EQ(t.counters().stale, 1u);
  EXPECT_EQ(t.counters().measurements, 3u);
  EXPECT_FALSE(is_new(SequenceStep::stale));
  EXPECT_TRUE(is_new(SequenceStep::gap));
  // Half the counter range ahead is still a gap; one more is behind.
  FriSequenceTracker u;
  u.on_measurement(measurement(0));
  EXPECT_EQ(u.on_measurement(measurement(0x8000)), SequenceStep::gap);
  EXPECT_EQ(u.on_measurement(measurement(0x0001)), SequenceStep::stale);  // 0x8001 behind 0x8000
}

TEST(FriSequenceTracker, JumpsAheadAreCountedApart) {
  FriSequenceTracker t;
  t.on_measurement(measurement(65530));
  EXPECT_EQ(t.counters().largest_step, 0u);
  t.on_measurement(measurement(65531));
  t.on_measurement(measurement(65534));  // a step of 3: two lost, not a jump
  EXPECT_EQ(t.counters().jumps, 0u);
  EXPECT_EQ(t.counters().largest_step, 3u);
  t.on_measurement(measurement(2));  // a step of 4 through the wrap: a jump
  t.on_measurement(measurement(1000));
  t.on_measurement(measurement(999));  // behind: stale, not a step
  EXPECT_EQ(t.counters().jumps, 2u);
  EXPECT_EQ(t.counters().largest_step, 998u);
  EXPECT_EQ(t.counters().lost, 2u + 3u + 997u);
  EXPECT_STREQ(describe_rejection(SequenceStep::stale), "sequence counter ran backwards");
  EXPECT_STREQ(describe_rejection(SequenceStep::duplicate), "sequence counter repeated");
  EXPECT_EQ(describe_rejection(SequenceStep::gap), nullptr);
}

TEST(FriSequenceTracker, AnswersAndLateAnswers) {
  FriSequenceTracker t;
  t.on_measurement(measurement(100, 0));
  const FriHeader a1 = t.answer_header();
  EXPECT_EQ(a1.reflected_sequence, 100);
  t.on_measurement(measurement(101, a1.send_sequence));  // our answer arrived in time
  EXPECT_EQ(t.counters().late_answers, 0u);
  const FriHeader a2 = t.answer_header();
  EXPECT_EQ(a2.send_sequence, static_cast<std::uint16_t>(a1.send_sequence + 1));
  EXPECT_EQ(a2.reflected_sequence, 101);
  t.on_measurement(measurement(102, a1.send_sequence));  // still reflects a1: a2 was late
  EXPECT_EQ(t.counters().late_answers, 1u);
  t.on_measurement(measurement(103, a1.send_sequence));  // we did not answer 102: no judgement
  EXPECT_EQ(t.counters().late_answers, 1u);
  t.answer_header();
  t.on_measurement(measurement(103, 0));  // a duplicate is not judged either
  EXPECT_EQ(t.counters().late_answers, 1u);
  EXPECT_EQ(t.counters().answers, 3u);
}

TEST(FriSequenceTracker, AnswerCounterWraps) {
  FriSequenceTracker t;
  t.on_measurement(measurement(5));
  std::uint16_t last = 0;
  for (int i = 0; i < 65536; ++i) last = t.answer_header().send_sequence;
  EXPECT_EQ(last, 0);  // 1, 2, ..., 65535, 0
}

}  // namespace
}  // namespace reldyn::testing
