/// @file
/// The one clock of the robot interface: CLOCK_MONOTONIC in nanoseconds (never steps with NTP or
/// date changes; shared by every thread, so ages and latencies compare across threads).
#pragma once

#include <time.h>

#include <cstdint>

namespace reldyn::robot {

inline std::int64_t monotonic_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

}  // namespace reldyn::robot
