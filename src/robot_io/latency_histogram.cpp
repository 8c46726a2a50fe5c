#include "reldyn/robot_io/latency_histogram.hpp"

#include <algorithm>
#include <cmath>

namespace reldyn::robot {

namespace {

constexpr int kSub = LatencyHistogram::kSubBucketBits;
constexpr std::int64_t kLargest = (std::int64_t{1} << LatencyHistogram::kRangeBits) - 1;

int highest_bit(std::uint64_t v) { return 63 - __builtin_clzll(v); }

}  // namespace

// Values below 2^(kSub+1) are their own bucket. A value with highest bit e > kSub lies in block
// e − kSub + 1 of 2^kSub buckets, each 2^(e − kSub) wide.
std::size_t LatencyHistogram::bucket_of(std::int64_t ns) {
  const auto v = static_cast<std::uint64_t>(std::min(ns, kLargest));
  if (v < (std::uint64_t{1} << (kSub + 1))) return static_cast<std::size_t>(v);
  const int e = highest_bit(v);
  const std::uint64_t sub = (v >> (e - kSub)) - (std::uint64_t{1} << kSub);
  return (static_cast<std::size_t>(e - kSub + 1) << kSub) + static_cast<std::size_t>(sub);
}

std::int64_t LatencyHistogram::upper_edge(std::size_t bucket) {
  if (bucket < (std::size_t{1} << (kSub + 1))) return static_cast<std::int64_t>(bucket);
  const int e = static_cast<int>(bucket >> kSub) + kSub - 1;
  const std::uint64_t sub = (bucket & ((std::size_t{1} << kSub) - 1)) + (std::uint64_t{1} << kSub);
  const std::uint64_t lower = sub << (e - kSub);
  return static_cast<std::int64_t>(lower + (std::uint64_t{1} << (e - kSub)) - 1);
}

void LatencyHistogram::add(std::int64_t ns) {
  if (ns < 0) {
    ++negatives_;
    ns = 0;
  }
  ++buckets_[bucket_of(ns)];
  min_ = count_ ? std::min(min_, ns) : ns;
  max_ = std::max(max_, ns);
  sum_ += ns;
  ++count_;
}

void LatencyHistogram::clear() { *this = LatencyHistogram(); }

std::int64_t LatencyHistogram::percentile(double p) const {
  if (count_ == 0) return 0;
  const double rank_real = std::ceil(std::clamp(p, 0.0, 1.0) * static_cast<double>(count_));
  const std::uint64_t rank = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(rank_real));
  std::uint64_t seen = 0;
  for (std::size_t b = 0; b < kBucketCount; ++b) {
    seen += buckets_[b];
    // The last bucket also holds the samples beyond the range: only max() bounds them.
    if (seen >= rank) return b + 1 == kBucketCount ? max_ : std::min(upper_edge(b), max_);
  }
  return max_;
}

LatencySummary LatencyHistogram::summary() const { return {percentile(0.5), percentile(0.99), percentile(0.999), max_}; }

}  // namespace reldyn::robot
