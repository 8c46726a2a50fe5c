/// @file
/// Percentiles of durations on the real-time path: a fixed log-linear histogram (HdrHistogram's
/// layout). Values below 2^(kSubBucketBits + 1) ns are exact; above, each power of two is split
/// into 2^kSubBucketBits buckets, so a reported percentile is never below the true sample value
/// and at most 2^-kSubBucketBits (0.78 %) above it. add() is a few integer operations on
/// preallocated storage: no allocation, no lock.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace reldyn::robot {

struct LatencySummary {
  std::int64_t p50 = 0, p99 = 0, p999 = 0, max = 0;  ///< ns
};

class LatencyHistogram {
 public:
  static constexpr int kSubBucketBits = 7;
  static constexpr int kRangeBits = 40;  ///< up to 2^40 ns ≈ 18 min; longer samples share the last bucket
  static constexpr std::size_t kBucketCount = std::size_t{kRangeBits - kSubBucketBits + 1} << kSubBucketBits;

  /// A negative duration (clocks of two hosts, a bug) is recorded as 0 and counted in negatives().
  void add(std::int64_t ns);
  void clear();

  std::uint64_t count() const { return count_; }
  std::uint64_t negatives() const { return negatives_; }
  std::int64_t min() const { return count_ ? min_ : 0; }
  std::int64_t max() const { return max_; }
  double mean() const { return count_ ? static_cast<double>(sum_) / static_cast<double>(count_) : 0.0; }

  /// Nearest-rank percentile, p in (0, 1]: the sample of rank ceil(p·count) in sorted order, to
  /// within the bucket resolution (the bucket's upper edge, capped at max()). 0 when empty.
  std::int64_t percentile(double p) const;
  LatencySummary summary() const;

 private:
  static std::size_t bucket_of(std::int64_t ns);
  static std::int64_t upper_edge(std::size_t bucket);

  std::array<std::uint64_t, kBucketCount> buckets_{};
  std::uint64_t count_ = 0;
  std::uint64_t negatives_ = 0;
  std::int64_t min_ = 0;
  std::int64_t max_ = 0;
  std::int64_t sum_ = 0;
};

}  // namespace reldyn::robot
