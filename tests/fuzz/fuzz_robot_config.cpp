// libFuzzer target: the robot configuration loader (reldyn::robot::load_robot_config) on
// arbitrary bytes. Same contract as fuzz_scenario.cpp: a RobotConfig or one-line reldyn::Error,
// nothing else escapes. The loader does not open the scenario, so the input is the whole input.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "loader_fuzzing.hpp"
#include "reldyn/core/error.hpp"
#include "reldyn/robot_loop/robot_config.hpp"

namespace {

std::string g_input;

bool positive(double v) { return std::isfinite(v) && v > 0; }

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_input = (reldyn::fuzzing::private_folder("robot-config") / "robot.yaml").string();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  reldyn::fuzzing::write_input(g_input, data, size);
  try {
    const reldyn::robot::RobotConfig c = reldyn::robot::load_robot_config(g_input);
    // A loaded configuration must be usable as far as its numbers go.
    bool usable = positive(c.cycle_s) && c.arms[0].local.port != 0 && c.arms[1].local.port != 0 &&
                  !(c.arms[0].local == c.arms[1].local) && c.ft.sensor.port != 0 && positive(c.ft.scale.counts_per_force) &&
                  positive(c.ft.scale.counts_per_torque) && positive(c.limits.torque_fraction) &&
                  c.limits.torque_fraction <= 1 && positive(c.limits.velocity_fraction) && c.limits.velocity_fraction <= 1 &&
                  std::isfinite(c.limits.joint_margin_rad) && c.limits.joint_margin_rad >= 0 &&
                  positive(c.timing.max_ft_age_s) && c.timing.max_measurement_age_cycles >= 1 &&
                  std::isfinite(c.joint_damping) && c.joint_damping >= 0 && c.joint_damping <= 1;
    for (double r : c.ft.range) usable = usable && positive(r);
    if (!usable) {
      std::fprintf(stderr, "robot configuration loaded with an unusable value\n");
      std::abort();
    }
  } catch (const reldyn::Error& e) {
    reldyn::fuzzing::one_line_or_abort(e.what());
  }
  return 0;
}
