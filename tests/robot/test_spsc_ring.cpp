// SpscRing and LogWriter with a real producer/consumer thread pair, including overflow.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>
#include <unistd.h>

#include "reldyn/core/error.hpp"
#include "reldyn/robot_io/log_writer.hpp"
#include "reldyn/robot_io/spsc_ring.hpp"

namespace reldyn::testing {
namespace {

using namespace reldyn::robot;

struct Record {
  std::uint64_t sequence;
  double value;
};

TEST(SpscRing, CapacityMustBeAPowerOfTwo) {
  EXPECT_THROW(SpscRing<Record>(0), Error);
  EXPECT_THROW(SpscRing<Record>(1), Error);
  EXPECT_THROW(SpscRing<Record>(12), Error);
  EXPECT_EQ(SpscRing<Record>(16).capacity(), 16u);
}

TEST(SpscRing, FullRingDropsAndCounts) {
  SpscRing<Record> ring(4);
  for (std::uint64_t i = 0; i < 4; ++i) EXPECT_TRUE(ring.try_push({i, 0.0}));
  EXPECT_FALSE(ring.try_push({99, 0.0}));
  EXPECT_EQ(ring.overflows(), 1u);
  Record r;
  for (std::uint64_t i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.try_pop(r));
    EXPECT_EQ(r.sequence, i);
  }
  EXPECT_FALSE(ring.try_pop(r));
  EXPECT_TRUE(ring.try_push({4, 0.0}));  // wraps around the storage
  ASSERT_TRUE(ring.try_pop(r));
  EXPECT_EQ(r.sequence, 4u);
}

// The producer fills the ring before the consumer starts (a known overflow), then both run at
// full speed. Every record arrives once, in order and whole; the missing ones are exactly the
// overflows.
TEST(SpscRing, ProducerAndConsumerThreads) {
  constexpr std::uint64_t kRecords = 300'000;
  constexpr std::size_t kCapacity = 1024;
  constexpr std::uint64_t kEarly = kCapacity + 100;
  SpscRing<Record> ring(kCapacity);
  std::atomic<bool> consumer_may_start{false}, producer_done{false};
  std::uint64_t popped = 0, out_of_order = 0, torn = 0, last = 0;
  std::thread consumer([&] {
    while (!consumer_may_start.load()) std::this_thread::yield();
    Record r;
    for (;;) {
      const bool finished = producer_done.load();  // read before the pop: nothing can follow
      if (!ring.try_pop(r)) {
        if (finished) break;
        std::this_thread::yield();
        continue;
      }
      out_of_order += popped > 0 && r.sequence <= last;
      torn += r.value != static_cast<double>(r.sequence) * 0.5;
      last = r.sequence;
      ++popped;
    }
  });
  for (std::uint64_t i = 0; i < kEarly; ++i) ring.try_push({i, i * 0.5});
  EXPECT_EQ(ring.overflows(), kEarly - kCapacity);
  consumer_may_start = true;
  for (std::uint64_t i = kEarly; i < kRecords; ++i) ring.try_push({i, i * 0.5});
  producer_done = true;
  consumer.join();
  EXPECT_EQ(out_of_order, 0u);
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(popped + ring.overflows(), kRecords);
  EXPECT_GE(ring.overflows(), kEarly - kCapacity);
}

std::string temp_path(const char* name) {
  return "/tmp/reldyn-test-" + std::to_string(::getpid()) + "-" + name;
}

void write_row(std::FILE* file, const Record& r) {
  std::fprintf(file, "%llu,%.3f\n", static_cast<unsigned long long>(r.sequence), r.value);
}

TEST(LogWriter, DrainsTheRingIntoCsvWhileTheProducerRuns) {
  constexpr std::uint64_t kRecords = 50'000;
  const std::string path = temp_path("log.csv");
  SpscRing<Record> ring(256);
  std::uint64_t rows = 0;
  {
    LogWriter<Record> writer(ring, path, "sequence,value", write_row, std::chrono::milliseconds(1));
    std::thread producer([&] {
      for (std::uint64_t i = 0; i < kRecords; ++i) ring.try_push({i, i * 0.25});
    });
    producer.join();
    writer.stop();
    EXPECT_FALSE(writer.failed());
    rows = writer.rows();
  }
  EXPECT_EQ(rows + ring.overflows(), kRecords);
  std::ifstream in(path);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "sequence,value");
  std::uint64_t count = 0, previous = 0;
  bool ordered = true;
  while (std::getline(in, line)) {
    const std::uint64_t sequence = std::stoull(line.substr(0, line.find(',')));
    ordered &= count == 0 || sequence > previous;
    previous = sequence;
    ++count;
  }
  EXPECT_TRUE(ordered);
  EXPECT_EQ(count, rows);
  std::remove(path.c_str());
}

TEST(LogWriter, UnwritablePathIsAnError) {
  SpscRing<Record> ring(4);
  try {
    LogWriter<Record> writer(ring, "/nonexistent-dir/log.csv", "h", write_row);
    FAIL() << "opened";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/log.csv"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace reldyn::testing
