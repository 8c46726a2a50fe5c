// The watchdog over scripted scenarios: start-up, fade-in, each fault cause, ramp-down, stops.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "reldyn/core/error.hpp"
#include "reldyn/robot_io/watchdog.hpp"
#include "robot/watchdog_samples.hpp"

namespace reldyn::testing {
namespace {

using namespace reldyn::robot;

constexpr double kCycle = 0.008;

// A watchdog with 0.1 s ramps, driven one 8 ms cycle at a time from a healthy input.
class WatchdogScenario : public ::testing::Test {
 protected:
  WatchdogScenario() : watchdog_(config()) {}

  static WatchdogConfig config() {
    WatchdogConfig c = lwr_watchdog_config();
    c.ramp_up_s = 0.1;
    c.ramp_down_s = 0.1;
    return c;
  }

  const WatchdogOutput& step() {
    input_.time_s = kCycle * cycle_++;
    return watchdog_.update(input_);
  }
  // Healthy until commanding with the torques fully faded in.
  void reach_full_torque() {
    input_ = healthy_input(0.0);
    while (step().state != WatchdogState::commanding) ASSERT_LT(cycle_, 10);
    for (int i = 0; i < 13; ++i) step();  // 0.1 s of fade-in
    ASSERT_EQ(watchdog_.output().torque[1][1], input_.arms[1].torque[1]);
  }
  // Applies a fault and checks that it ramps down linearly from the torque last sent to zero.
  std::string fault_cause() {
    const auto sent = watchdog_.output().torque;
    const WatchdogOutput& first = step();
    EXPECT_EQ(first.state, WatchdogState::ramping_down);
    EXPECT_TRUE(first.fault);
    EXPECT_EQ(first.torque, sent);  // the ramp starts from what went out, not from this cycle's input
    const std::string cause = first.reason;
    EXPECT_EQ(cause.find('\n'), std::string::npos);
    const double ramp_start = input_.time_s;
    step();  // 8 of 100 ms into the ramp
    EXPECT_NEAR(watchdog_.output().torque[0][1], sent[0][1] * (1.0 - kCycle / 0.1), 1e-9);
    while (step().state == WatchdogState::ramping_down && input_.time_s - ramp_start < 1.0) {
    }
    const double ramp_time = input_.time_s - ramp_start;  // the first cycle at or after 100 ms
    EXPECT_GE(ramp_time, 0.1 - 1e-9);
    EXPECT_LT(ramp_time, 0.1 + kCycle);
    EXPECT_EQ(watchdog_.output().torque, (std::array<JointValues, 2>{}));
    EXPECT_EQ(std::string(watchdog_.output().reason), cause);
    return cause;
  }

  Watchdog watchdog_;
  WatchdogInput input_;
  int cycle_ = 0;
};

TEST_F(WatchdogScenario, WaitsInMonitorForBothArmsAndTheSensor) {
  EXPECT_EQ(step().state, WatchdogState::monitor);
  EXPECT_STREQ(watchdog_.output().reason, "arm A: no measurement yet");
  input_ = healthy_input(0.0);
  input_.arms[1].fri_state = FriState::monitor;
  EXPECT_EQ(step().state, WatchdogState::monitor);
  EXPECT_STREQ(watchdog_.output().reason, "arm B: KRC not in command mode (FRI state monitor)");
  EXPECT_EQ(watchdog_.output().torque, (std::array<JointValues, 2>{}));
  input_.arms[1].fri_state = FriState::command;
  input_.ft.age_s = 1.0;
  step();
  EXPECT_STREQ(watchdog_.output().reason, "F/T: newest sample 1000 ms old (limit 20 ms)");
  input_.ft.age_s = 0.0;
  input_.allow_commanding = false;
  step();
  EXPECT_STREQ(watchdog_.output().reason, "commanding not allowed (monitor only)");
  EXPECT_FALSE(watchdog_.output().fault);
  input_.allow_commanding = true;
  EXPECT_EQ(step().state, WatchdogState::commanding);
  EXPECT_STREQ(watchdog_.output().reason, "");
}

TEST_F(WatchdogScenario, FadesTorquesInOverTheRampUpTime) {
  input_ = healthy_input(0.0);
  EXPECT_EQ(step().state, WatchdogState::commanding);  // at t = 0: scale 0
  EXPECT_EQ(watchdog_.output().torque[0][0], 0.0);
  for (int i = 0; i < 5; ++i) step();  // t = 40 ms
  EXPECT_NEAR(watchdog_.output().torque[0][0], 0.4 * input_.arms[0].torque[0], 1e-12);
  for (int i = 0; i < 10; ++i) step();  // past 100 ms
  EXPECT_EQ(watchdog_.output().torque[0][0], input_.arms[0].torque[0]);
  input_.arms[0].torque[0] = -3.0;  // then follows the controller
  EXPECT_EQ(step().torque[0][0], -3.0);
}

TEST_F(WatchdogScenario, DeadArmBeyondTheAllowedAge) {
  reach_full_torque();
  for (int age = 1; age <= 3; ++age) {  // up to the limit: still commanding
    input_.arms[0].measurement_age_cycles = age;
    EXPECT_EQ(step().state, WatchdogState::commanding) << age;
  }
  input_.arms[0].measurement_age_cycles = 4;
  EXPECT_EQ(fault_cause(), "arm A: no measurement for 4 cycles (limit 3)");
  input_ = healthy_input(0.0);  // recovery changes nothing: stopped for good
  EXPECT_EQ(step().state, WatchdogState::stopped);
}

TEST_F(WatchdogScenario, ASilenceOfRejectedDatagramsNamesTheLastCause) {
  input_.arms[0].rejected = 1;
  input_.arms[0].rejection = "wrong datagram id";
  step();
  EXPECT_STREQ(watchdog_.output().reason, "arm A: no valid measurement yet: 1 datagram rejected, the last: wrong datagram id");
  input_ = healthy_input(0.0);
  input_.ft.age_s = INFINITY;
  step();
  EXPECT_STREQ(watchdog_.output().reason, "F/T: no sample yet");
  input_.ft.rejected = 3;
  input_.ft.rejection = "packet too long";
  step();
  EXPECT_STREQ(watchdog_.output().reason, "F/T: no valid sample yet: 3 datagrams rejected, the last: packet too long");
  reach_full_torque();
  input_.arms[1].measurement_age_cycles = 4;
  input_.arms[1].rejected = 4;
  input_.arms[1].rejection = "sequence counter ran backwards";
  EXPECT_EQ(fault_cause(),
            "arm B: no valid measurement for 4 cycles (limit 3): 4 datagrams rejected since, the last: sequence counter ran backwards");
}

TEST_F(WatchdogScenario, AStaleSensorNamesItsLastRejection) {
  reach_full_torque();
  input_.ft.age_s = 0.025;
  input_.ft.rejected = 12;
  input_.ft.rejection = "short packet (truncated)";
  EXPECT_EQ(fault_cause(), "F/T: newest valid sample 25 ms old (limit 20 ms): 12 datagrams rejected since, the last: short packet (truncated)");
}

TEST_F(WatchdogScenario, QualityDrop) {
  reach_full_torque();
  input_.arms[1].quality = FriQuality::bad;
  EXPECT_EQ(fault_cause(), "arm B: FRI quality bad, below ok");
}

TEST_F(WatchdogScenario, KrcLeavesCommandMode) {
  reach_full_torque();
  input_.arms[0].fri_state = FriState::monitor;
  EXPECT_EQ(fault_cause(), "arm A: KRC not in command mode (FRI state monitor)");
}

TEST_F(WatchdogScenario, DrivesOff) {
  reach_full_torque();
  input_.arms[1].power = 0x3f;
  EXPECT_EQ(fault_cause(), "arm B: drives off (power bits 0x3f)");
}

TEST_F(WatchdogScenario, WrongControlStrategy) {
  reach_full_torque();
  input_.arms[0].control = FriControl::joint_position;
  EXPECT_EQ(fault_cause(), "arm A: KRC control strategy is joint position, not joint impedance");
}

TEST_F(WatchdogScenario, NonFiniteTorqueFromTheController) {
  reach_full_torque();
  input_.arms[1].torque[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(fault_cause(), "arm B: joint 5: non-finite position, velocity or torque");
}

TEST_F(WatchdogScenario, TorqueLimit) {
  reach_full_torque();
  input_.arms[0].torque[5] = 39.5;
  EXPECT_EQ(fault_cause(), "arm A: joint 6 torque 39.5 N·m beyond the limit 38");
}

TEST_F(WatchdogScenario, VelocityLimit) {
  reach_full_torque();
  input_.arms[1].velocity[0] = -2.0;
  EXPECT_EQ(fault_cause(), "arm B: joint 1 velocity -2 rad/s beyond the limit 1.92");
}

TEST_F(WatchdogScenario, JointLimit) {
  reach_full_torque();
  input_.arms[0].position[3] = 2.2;
  EXPECT_EQ(fault_cause(), "arm A: joint 4 at 2.2 rad, outside [-2.094, 2.094]");
}

TEST_F(WatchdogScenario, StaleForceTorqueStream) {
  reach_full_torque();
  input_.ft.age_s = 0.025;
  EXPECT_EQ(fault_cause(), "F/T: newest sample 25 ms old (limit 20 ms)");
}

TEST_F(WatchdogScenario, ForceTorqueSensorFaultAndRange) {
  reach_full_torque();
  input_.ft.status = 0x80000000u;
  EXPECT_EQ(fault_cause(), "F/T: sensor status 0x80000000");
}

TEST(Watchdog, ForceBeyondTheSensorRange) {
  Watchdog w(lwr_watchdog_config());
  WatchdogInput in = healthy_input(0.0);
  w.update(in);
  in.ft.wrench[2] = -1200.0;
  in.time_s = 0.008;
  EXPECT_TRUE(w.update(in).fault);
  EXPECT_STREQ(w.output().reason, "F/T: Fz -1200 beyond the sensor range 1160");
  in.ft.wrench[2] = std::numeric_limits<double>::infinity();
  Watchdog v(lwr_watchdog_config());
  v.update(in);
  EXPECT_STREQ(v.output().reason, "F/T: non-finite Fz");
}

TEST_F(WatchdogScenario, StopRequestRampsDownWithoutFault) {
  reach_full_torque();
  const auto sent = watchdog_.output().torque;
  input_.stop_requested = true;
  input_.stop_reason = "interrupted (Ctrl-C)";
  EXPECT_EQ(step().state, WatchdogState::ramping_down);
  EXPECT_FALSE(watchdog_.output().fault);
  EXPECT_EQ(watchdog_.output().torque, sent);
  while (step().state == WatchdogState::ramping_down) {
  }
  EXPECT_EQ(watchdog_.output().state, WatchdogState::stopped);
  EXPECT_STREQ(watchdog_.output().reason, "interrupted (Ctrl-C)");
}

TEST_F(WatchdogScenario, StopInMonitorIsImmediate) {
  input_.stop_requested = true;
  EXPECT_EQ(step().state, WatchdogState::stopped);
  EXPECT_FALSE(watchdog_.output().fault);
  EXPECT_STREQ(watchdog_.output().reason, "stop requested");
}

TEST(Watchdog, ZeroRampDownStopsAtOnce) {
  WatchdogConfig c = lwr_watchdog_config();
  c.ramp_up_s = 0.0;
  c.ramp_down_s = 0.0;
  Watchdog w(c);
  WatchdogInput in = healthy_input(0.0);
  EXPECT_EQ(w.update(in).torque[0][0], in.arms[0].torque[0]);  // no fade-in
  in.arms[0].measurement_age_cycles = 10;
  EXPECT_EQ(w.update(in).state, WatchdogState::stopped);
  EXPECT_EQ(w.output().torque[0][0], 0.0);
  EXPECT_TRUE(w.output().fault);
}

TEST(Watchdog, ConfigurationErrors) {
  const auto rejects = [](WatchdogConfig c, const std::string& expected) {
    try {
      Watchdog w(c);
      ADD_FAILURE() << "accepted; expected: " << expected;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  WatchdogConfig c = lwr_watchdog_config();
  c.arms[1].position_min[2] = 3.0;
  rejects(c, "watchdog: arm B joint 3: position limits");
  c = lwr_watchdog_config();
  c.arms[0].torque_max[6] = 0.0;
  rejects(c, "arm A joint 7: torque limit");
  c = lwr_watchdog_config();
  c.arms[0].velocity_max[0] = std::nan("");
  rejects(c, "arm A joint 1: velocity limit");
  c = lwr_watchdog_config();
  c.max_measurement_age_cycles = 0;
  rejects(c, "max_measurement_age_cycles");
  c = lwr_watchdog_config();
  c.ft_range[4] = -1.0;
  rejects(c, "F/T range of Ty");
  c = lwr_watchdog_config();
  c.ramp_down_s = -0.1;
  rejects(c, "ramp times");
  c = lwr_watchdog_config();
  c.max_ft_age_s = 0.0;
  rejects(c, "max_ft_age_s");
  rejects(WatchdogConfig{}, "position limits");  // limits have no defaults
}

}  // namespace
}  // namespace reldyn::testing
