// Watchdog configurations and inputs of a realistic size, for the watchdog and allocation tests.
#pragma once

#include "reldyn/robot_io/watchdog.hpp"

namespace reldyn::testing {

// The LWR 4+ limits of models/lwr4.urdf for both arms, and an F/T range of the size of an ATI
// Mini45 SI-580-20 calibration: a configuration of realistic size for exercising the watchdog.
inline robot::WatchdogConfig lwr_watchdog_config() {
  constexpr double kPositionMax[7] = {2.96705972839, 2.094395102393, 2.96705972839, 2.094395102393,
                                      2.96705972839, 2.094395102393, 2.96705972839};
  constexpr double kVelocityMax[7] = {1.919862177194, 1.919862177194, 2.234021442553, 2.234021442553,
                                      3.560471674068, 3.21140582367, 3.21140582367};
  constexpr double kTorqueMax[7] = {176, 176, 100, 100, 100, 38, 38};
  robot::WatchdogConfig c;
  for (robot::ArmLimits& arm : c.arms) {
    for (std::size_t i = 0; i < 7; ++i) {
      arm.position_min[i] = -kPositionMax[i];
      arm.position_max[i] = kPositionMax[i];
      arm.velocity_max[i] = kVelocityMax[i];
      arm.torque_max[i] = kTorqueMax[i];
    }
  }
  c.ft_range = {580.0, 580.0, 1160.0, 20.0, 20.0, 20.0};
  return c;
}

// Both arms in command mode, joint impedance, drives on, fresh, at rest; a fresh healthy F/T.
inline robot::WatchdogInput healthy_input(double time_s) {
  robot::WatchdogInput in;
  in.time_s = time_s;
  for (robot::ArmReading& arm : in.arms) {
    arm.measurement_age_cycles = 0;
    arm.fri_state = robot::FriState::command;
    arm.quality = robot::FriQuality::perfect;
    arm.control = robot::FriControl::joint_impedance;
    arm.power = 0x7f;
    arm.position = {0.1, 0.5, 0.0, -1.2, 0.0, 0.6, 0.0};
    arm.torque = {10.0, -20.0, 5.0, 8.0, -1.0, 2.0, 0.5};
  }
  in.ft.age_s = 0.001;
  in.ft.wrench = {1.0, 2.0, -10.0, 0.1, 0.0, 0.05};
  return in;
}

}  // namespace reldyn::testing
