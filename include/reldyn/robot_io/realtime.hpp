/// @file
/// Best-effort real-time setup for the control loop's thread: SCHED_FIFO scheduling and locked
/// memory. Neither is required (CI, the emulator and most desktops run without them): each
/// reports what happened, with one line saying why and how to allow it when it was refused.
/// Call them once at start-up, before the loop; they allocate (the message), the loop does not.
#pragma once

#include <cstddef>
#include <string>

namespace reldyn::robot {

struct RealtimeStatus {
  bool ok = false;
  std::string message;  ///< what was done, or the warning (one line)
};

/// SCHED_FIFO at `priority` (clamped to the system's range) for the calling thread.
RealtimeStatus try_fifo_scheduling(int priority);

/// mlockall(MCL_CURRENT | MCL_FUTURE), then touches `stack_bytes` of stack so that the loop's
/// first deep calls do not page-fault.
RealtimeStatus try_lock_memory(std::size_t stack_bytes = 256 * 1024);

}  // namespace reldyn::robot
