// The real-time helpers never fail: they either did what they say or return a one-line warning.
#include <gtest/gtest.h>

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <fstream>
#include <string>
#include <thread>

#include "reldyn/robot_io/realtime.hpp"

namespace reldyn::testing {
namespace {

using namespace reldyn::robot;

void expect_one_line(const RealtimeStatus& s) {
  EXPECT_FALSE(s.message.empty());
  EXPECT_EQ(s.message.find('\n'), std::string::npos);
  if (!s.ok) {
    EXPECT_EQ(s.message.rfind("warning: ", 0), 0u) << s.message;
  }
}

// On a thread of its own, so the test runner keeps its normal scheduling.
TEST(Realtime, FifoSchedulingOrAWarning) {
  RealtimeStatus status;
  int policy = -1;
  std::thread([&] {
    status = try_fifo_scheduling(10);
    sched_param param{};
    pthread_getschedparam(pthread_self(), &policy, &param);
  }).join();
  expect_one_line(status);
  EXPECT_EQ(status.ok, policy == SCHED_FIFO) << status.message;
  std::printf("try_fifo_scheduling: %s\n", status.message.c_str());
}

// Locked memory as the kernel reports it (kB).
long locked_kb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmLck:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

TEST(Realtime, LockedMemoryOrAWarning) {
  const RealtimeStatus status = try_lock_memory(64 * 1024);
  expect_one_line(status);
  std::printf("try_lock_memory: %s\n", status.message.c_str());
  if (status.ok) {
    EXPECT_GT(locked_kb(), 64);
    munlockall();  // the rest of the test binary does not need it
  }
}

}  // namespace
}  // namespace reldyn::testing
