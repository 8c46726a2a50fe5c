#include "reldyn/robot_io/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace reldyn::robot {

namespace {

// Writes one byte per page of a stack array the compiler cannot drop (it is volatile), deeper
// and deeper; reading it after the recursive call keeps that call from becoming a loop in one frame.
char touch_stack(std::size_t bytes) {
  constexpr std::size_t kChunk = 16 * 1024;
  volatile char page[kChunk];
  for (std::size_t i = 0; i < kChunk; i += 4096) page[i] = 1;
  const char deeper = bytes > kChunk ? touch_stack(bytes - kChunk) : 0;
  return static_cast<char>(page[0] + deeper);
}

}  // namespace

RealtimeStatus try_fifo_scheduling(int priority) {
  const int lo = sched_get_priority_min(SCHED_FIFO), hi = sched_get_priority_max(SCHED_FIFO);
  sched_param param{};
  param.sched_priority = std::clamp(priority, lo, hi);
  const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  const std::string what = "SCHED_FIFO priority " + std::to_string(param.sched_priority);
  if (error == 0) return {true, "real-time scheduling: " + what};
  return {false, "warning: no real-time scheduling (" + what + ": " + std::strerror(error) +
                     "); cycles may be late under load — allow it with CAP_SYS_NICE or an rtprio limit "
                     "(/etc/security/limits.conf)"};
}

RealtimeStatus try_lock_memory(std::size_t stack_bytes) {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    return {false, std::string("warning: memory not locked (mlockall: ") + std::strerror(errno) +
                       "); page faults may delay cycles — raise the memlock limit (ulimit -l, limits.conf)"};
  }
  static_cast<void>(touch_stack(stack_bytes));
  return {true, "memory locked (mlockall), " + std::to_string(stack_bytes / 1024) + " KiB of stack touched"};
}

}  // namespace reldyn::robot
