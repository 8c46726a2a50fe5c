// The KRC emulation's state machine over scripted answer patterns. The expected cycle numbers
// follow from the rules in krc_state_machine.hpp: with every cycle answered, the answer rate at
// the start of cycle n is (n − 1)/window, cycles before the first counting as missed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>

#include "reldyn/core/error.hpp"
#include "reldyn/robot_io/krc_state_machine.hpp"

namespace reldyn::testing {
namespace {

using namespace reldyn::robot;

constexpr double kCycle = 0.008;

// One KRC cycle: the measurement goes out at n·cycle; the remote side answers after
// `latency_cycles` of a cycle, or not at all.
struct Krc {
  KrcStateMachine machine;
  int n = 0;
  std::uint16_t remote_sequence = 0;

  explicit Krc(const KrcConfig& config = {}) : machine(config) {}
  const KrcCycle& cycle(bool answer, double latency_cycles = 0.1) {
    const double sent = kCycle * n++;
    const KrcCycle& c = machine.begin_cycle(sent);
    if (answer) machine.on_command({++remote_sequence, c.header.send_sequence}, sent + latency_cycles * kCycle);
    return c;
  }
};

TEST(KrcStateMachine, QualityRisesAsAnswersComeInThenCommandMode) {
  Krc krc;
  FriQuality previous = FriQuality::unacceptable;
  int bad_at = 0, ok_at = 0, perfect_at = 0, command_at = 0;
  for (int n = 1; n <= 150; ++n) {
    const KrcCycle& c = krc.cycle(true);
    if (c.quality != previous && c.quality == FriQuality::bad) bad_at = n;
    if (c.quality != previous && c.quality == FriQuality::ok) ok_at = n;
    if (c.quality != previous && c.quality == FriQuality::perfect) perfect_at = n;
    previous = c.quality;
    if (!command_at && c.state == FriState::command) command_at = n;
  }
  EXPECT_EQ(bad_at, 51);      // rate 0.50
  EXPECT_EQ(ok_at, 76);       // rate 0.75
  EXPECT_EQ(perfect_at, 99);  // rate 0.98
  EXPECT_EQ(command_at, ok_at);
  EXPECT_TRUE(krc.machine.cycle().drives_on);
  EXPECT_NEAR(krc.machine.statistics().latency_s, 0.1 * kCycle, 1e-9);
  EXPECT_NEAR(krc.machine.statistics().jitter_s, 0.0, 1e-6);
  EXPECT_EQ(krc.machine.statistics().miss_counter, 0u);
}

TEST(KrcStateMachine, SlowAnswersNeverReachOk) {
  Krc krc;
  for (int n = 0; n < 300; ++n) krc.cycle(true, 0.7);  // above ok_latency = 0.6 cycle
  EXPECT_EQ(krc.machine.cycle().quality, FriQuality::bad);
  EXPECT_EQ(krc.machine.cycle().state, FriState::monitor);
}

TEST(KrcStateMachine, ConsecutiveMissesInCommandModeSwitchTheDrivesOff) {
  Krc krc;
  for (int n = 0; n < 200; ++n) krc.cycle(true);
  ASSERT_EQ(krc.machine.cycle().state, FriState::command);
  // The n-th unanswered cycle opens after n − 1 missed ones.
  for (int miss = 1; miss <= 10; ++miss) EXPECT_EQ(krc.cycle(false).state, FriState::command) << miss;
  const KrcCycle& c = krc.cycle(false);  // opened after 10 missed cycles
  EXPECT_EQ(c.quality, FriQuality::unacceptable);
  EXPECT_FALSE(c.drives_on);
  EXPECT_EQ(c.state, FriState::monitor);
  // Answers again: the quality recovers, the drives stay off and commands are not applied.
  for (int n = 0; n < 200; ++n) krc.cycle(true);
  EXPECT_EQ(krc.machine.cycle().quality, FriQuality::perfect);
  EXPECT_FALSE(krc.machine.cycle().drives_on);
  EXPECT_EQ(krc.machine.cycle().state, FriState::monitor);
  EXPECT_FALSE(krc.machine.on_command({1, krc.machine.cycle().header.send_sequence}, kCycle * krc.n));
  EXPECT_EQ(krc.machine.statistics().miss_counter, 11u);  // the 11th was not answered either
}

// 5 % of measurements and 5 % of answers lost (seeded): about 9.75 % of cycles unanswered. The
// grade stays at least ok and the drives on, as the robot-side test with packet loss needs.
TEST(KrcStateMachine, FivePercentLossEachWayStaysOk) {
  Krc krc;
  std::mt19937 rng(2024);
  const auto lost = [&] { return rng() < static_cast<std::uint32_t>(0.05 * 4294967296.0); };
  for (int n = 0; n < 200; ++n) krc.cycle(true);
  int below_ok = 0;
  const int cycles = 20000;
  for (int n = 0; n < cycles; ++n) {
    const bool answered = !lost() && !lost();
    below_ok += krc.cycle(answered).quality < FriQuality::ok;
  }
  EXPECT_EQ(below_ok, 0);
  EXPECT_TRUE(krc.machine.cycle().drives_on);
  EXPECT_EQ(krc.machine.cycle().state, FriState::command);
  const double miss_fraction = static_cast<double>(krc.machine.statistics().miss_counter) / cycles;
  EXPECT_GT(miss_fraction, 0.08);
  EXPECT_LT(miss_fraction, 0.115);
}

TEST(KrcStateMachine, AnswerToAnOlderMeasurementDoesNotCount) {
  Krc krc;
  for (int n = 0; n < 200; ++n) krc.cycle(true);
  for (int n = 0; n < 10; ++n) {
    const KrcCycle& c = krc.machine.begin_cycle(kCycle * krc.n++);
    krc.machine.on_command({++krc.remote_sequence, static_cast<std::uint16_t>(c.header.send_sequence - 1)},
                           kCycle * (krc.n - 1) + 0.001);
  }
  EXPECT_EQ(krc.machine.begin_cycle(kCycle * krc.n).quality, FriQuality::unacceptable);
}

TEST(KrcStateMachine, SequenceCountersWrapAndReflect) {
  KrcConfig config;
  config.first_sequence = 65534;
  KrcStateMachine m(config);
  EXPECT_EQ(m.begin_cycle(0.0).header.send_sequence, 65534);
  m.on_command({4242, 65534}, 0.001);
  const KrcCycle& c = m.begin_cycle(kCycle);
  EXPECT_EQ(c.header.send_sequence, 65535);
  EXPECT_EQ(c.header.reflected_sequence, 4242);  // the last command's counter
  EXPECT_EQ(m.begin_cycle(2 * kCycle).header.send_sequence, 0);
}

TEST(KrcStateMachine, StaysInMonitorWithoutAutoCommand) {
  KrcConfig config;
  config.auto_command = false;
  Krc krc(config);
  for (int n = 0; n < 300; ++n) krc.cycle(true);
  EXPECT_EQ(krc.machine.cycle().quality, FriQuality::perfect);
  EXPECT_EQ(krc.machine.cycle().state, FriState::monitor);
  EXPECT_FALSE(krc.machine.on_command({1, krc.machine.cycle().header.send_sequence}, kCycle * krc.n));
}

TEST(KrcStateMachine, InterfaceStateCarriesTheStatistics) {
  Krc krc;
  for (int n = 0; n < 100; ++n) krc.cycle(n % 4 != 0, n % 2 ? 0.1 : 0.2);  // 75 % answered
  krc.machine.begin_cycle(kCycle * krc.n);
  const FriInterfaceState s = krc.machine.interface_state(1.5);
  EXPECT_EQ(s.timestamp_s, 1.5f);
  EXPECT_FLOAT_EQ(s.answer_rate, 0.75f);
  EXPECT_FLOAT_EQ(s.miss_rate, 0.25f);
  EXPECT_EQ(s.miss_counter, 25u);
  EXPECT_FLOAT_EQ(s.measurement_period_s, 0.008f);
  // Answered: n odd (latency 0.1 cycle) 50, n even not multiple of 4 (0.2 cycle) 25.
  const double mean = (50 * 0.1 + 25 * 0.2) / 75 * kCycle;
  EXPECT_NEAR(s.latency_s, mean, 1e-7);
  const double variance = (50 * 0.01 + 25 * 0.04) / 75 * kCycle * kCycle - mean * mean;
  EXPECT_NEAR(s.jitter_s, std::sqrt(variance), 1e-6);
  EXPECT_EQ(s.quality, FriQuality::ok);  // exactly ok's 0.75, latency well below 0.6 cycle
}

TEST(KrcStateMachine, ConfigurationErrors) {
  const auto rejects = [](const KrcConfig& c, const std::string& expected) {
    try {
      KrcStateMachine m(c);
      ADD_FAILURE() << "accepted; expected: " << expected;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  KrcConfig c;
  c.cycle_s = 0.0;
  rejects(c, "KRC emulation: cycle_s");
  c = {};
  c.window = 0;
  rejects(c, "window");
  c = {};
  c.quality.ok_answer_rate = 0.99;  // above perfect
  rejects(c, "answer rate thresholds");
  c = {};
  c.quality.perfect_latency = 0.0;
  rejects(c, "latency thresholds");
  c = {};
  c.command_quality = FriQuality::unacceptable;
  rejects(c, "command_quality");
}

}  // namespace
}  // namespace reldyn::testing
