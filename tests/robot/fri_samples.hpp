// FRI packets with every field set to a different value, for codec and allocation tests.
#pragma once

#include <cstdint>
#include <limits>

#include "reldyn/robot_io/fri_packet.hpp"

namespace reldyn::testing {

// Fills each float of an array with base, base + 1/64, ... (exact in single precision).
template <std::size_t n>
void fill(std::array<float, n>& values, float base) {
  for (std::size_t i = 0; i < n; ++i) values[i] = base + static_cast<float>(i) / 64.0f;
}

inline robot::FriKrlData sample_krl(float base) {
  robot::FriKrlData krl;
  fill(krl.reals, base);
  for (std::size_t i = 0; i < krl.ints.size(); ++i) krl.ints[i] = static_cast<std::int32_t>(i) * -1000003;
  krl.ints[15] = std::numeric_limits<std::int32_t>::min();
  krl.bools = 0xa5c3;
  return krl;
}

inline robot::FriMeasurement sample_measurement() {
  robot::FriMeasurement m;
  m.header = {0xfffe, 0x1234};
  m.krl = sample_krl(-3.0f);
  m.interface = {123.5f, robot::FriState::command, robot::FriQuality::perfect, 0.008f, 0.008f, 0.25f,
                 0.99f, 0.0012f, 0.0003f, 0.01f, 4000000001u};
  m.robot = {0x7f, robot::FriControl::joint_impedance, 0x0102, 0x0304, {}};
  fill(m.robot.temperature, 30.0f);
  robot::FriRobotData& d = m.data;
  fill(d.measured_joint_position, 100.0f);
  fill(d.measured_frame, 200.0f);
  fill(d.commanded_joint_position, 300.0f);
  fill(d.joint_position_offset, 400.0f);
  fill(d.commanded_frame, 500.0f);
  fill(d.frame_offset, 600.0f);
  fill(d.measured_torque, 700.0f);
  fill(d.external_torque, 800.0f);
  fill(d.external_wrench, 900.0f);
  fill(d.jacobian, 1000.0f);
  fill(d.mass_matrix, 1100.0f);
  fill(d.gravity, 1200.0f);
  return m;
}

inline robot::FriCommand sample_command() {
  robot::FriCommand c;
  c.header = {0x0001, 0xfffe};
  c.krl = sample_krl(7.0f);
  c.flags = robot::kFriCmdJointPosition | robot::kFriCmdJointTorque | robot::kFriCmdJointStiffness | robot::kFriCmdJointDamping;
  fill(c.joint_position, 10.0f);
  fill(c.frame, 20.0f);
  fill(c.joint_torque, -30.0f);
  fill(c.tcp_wrench, 40.0f);
  fill(c.joint_stiffness, 50.0f);
  fill(c.joint_damping, 60.0f);
  fill(c.cartesian_stiffness, 70.0f);
  fill(c.cartesian_damping, 80.0f);
  return c;
}

}  // namespace reldyn::testing
