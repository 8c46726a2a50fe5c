/// @file
/// KUKA FRI 1.0 as spoken by the KRC 2 lr of the LWR 4+: the measurement packet (KRC → remote PC,
/// 916 bytes, datagram id 0x2006) and the command packet (remote PC → KRC, 376 bytes, id 0x1005).
///
/// The structs hold the wire values as they are (single-precision floats, KUKA's field order and
/// its [x y z, about z, about y, about x] Cartesian order); fri_conversions.hpp turns them into
/// reldyn's conventions. The codec is explicit little-endian, field by field (src/robot_io/wire.hpp):
/// layout, units and signs in docs/robot.md.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "reldyn/robot_io/decode_status.hpp"

namespace reldyn::robot {

inline constexpr int kFriJoints = 7;
inline constexpr std::size_t kFriMeasurementBytes = 916;
inline constexpr std::size_t kFriCommandBytes = 376;
inline constexpr std::uint16_t kFriMeasurementId = 0x2006;
inline constexpr std::uint16_t kFriCommandId = 0x1005;
inline constexpr std::uint16_t kFriDefaultPort = 49938;

using FriJoints = std::array<float, kFriJoints>;
using FriFrame = std::array<float, 12>;     ///< 3×4 homogeneous transform [R | p], row-major, m
using FriCartesian = std::array<float, 6>;  ///< KUKA order: x, y, z, then about z, about y, about x

enum class FriState : std::uint16_t { off = 0, monitor = 1, command = 2 };
enum class FriQuality : std::uint16_t { unacceptable = 0, bad = 1, ok = 2, perfect = 3 };
enum class FriControl : std::uint16_t { other = 0, joint_position = 1, cartesian_impedance = 2, joint_impedance = 3 };

constexpr bool is_known(FriState s) { return s <= FriState::command; }
constexpr bool is_known(FriQuality q) { return q <= FriQuality::perfect; }
constexpr bool is_known(FriControl c) { return c <= FriControl::joint_impedance; }
const char* to_string(FriState state);      ///< "off", "monitor", "command"
const char* to_string(FriQuality quality);  ///< "unacceptable", "bad", "ok", "perfect"
const char* to_string(FriControl control);  ///< "other", "joint position", ...

/// Command flags: which fields of a command packet the KRC applies.
inline constexpr std::uint32_t kFriCmdJointPosition = 0x0001;
inline constexpr std::uint32_t kFriCmdJointTorque = 0x0004;  ///< additional joint torque
inline constexpr std::uint32_t kFriCmdJointStiffness = 0x0010;
inline constexpr std::uint32_t kFriCmdJointDamping = 0x0020;
inline constexpr std::uint32_t kFriCmdCartesianPose = 0x0100;
inline constexpr std::uint32_t kFriCmdTcpWrench = 0x0400;  ///< additional TCP wrench
inline constexpr std::uint32_t kFriCmdCartesianStiffness = 0x1000;
inline constexpr std::uint32_t kFriCmdCartesianDamping = 0x2000;

/// The header's two counters. Its other two fields, packetSize and datagramId, follow from the
/// packet type: encoders write them, decoders check them.
struct FriHeader {
  std::uint16_t send_sequence = 0;       ///< the sender's counter: +1 per packet, 65535 → 0
  std::uint16_t reflected_sequence = 0;  ///< the last send_sequence received from the other side
};

/// Variables shared with the KRL program: $FRI_TO_* (KRL to the PC) in measurements, $FRI_FRM_*
/// (from the PC to KRL) in commands.
struct FriKrlData {
  std::array<float, 16> reals{};
  std::array<std::int32_t, 16> ints{};
  std::uint16_t bools = 0;  ///< bit i is KRL index i + 1
};

struct FriInterfaceState {
  float timestamp_s = 0;  ///< KRC clock; single precision (1 ms steps from 2.3 h, 2 ms from 4.6 h): not for latency
  FriState state = FriState::off;
  FriQuality quality = FriQuality::unacceptable;
  float measurement_period_s = 0;  ///< configured (friOpen)
  float command_period_s = 0;
  float safety_limits = 0;
  /// The KRC's rating of the remote side over its last packets.
  float answer_rate = 0;  ///< 1 = every measurement answered in time
  float latency_s = 0;
  float jitter_s = 0;
  float miss_rate = 0;
  std::uint32_t miss_counter = 0;  ///< missed answers since friOpen
};

struct FriRobotState {
  std::uint16_t power = 0;  ///< bit i: drive of joint i + 1 powered
  FriControl control = FriControl::other;
  std::uint16_t error = 0;
  std::uint16_t warning = 0;
  FriJoints temperature{};
};

struct FriRobotData {
  FriJoints measured_joint_position{};   ///< rad
  FriFrame measured_frame{};             ///< tool in base ($STIFFNESS.BASE/TOOL)
  FriJoints commanded_joint_position{};  ///< rad, before the FRI offset
  FriJoints joint_position_offset{};     ///< rad, added through FRI
  FriFrame commanded_frame{};
  FriFrame frame_offset{};
  FriJoints measured_torque{};     ///< N·m, joint torque sensors (link side)
  FriJoints external_torque{};     ///< N·m, KRC's estimate
  FriCartesian external_wrench{};  ///< N, N·m at the TCP, in the task frame, KUKA order
  std::array<float, 42> jacobian{};     ///< 6×7 row-major, rows in KUKA order, task frame
  std::array<float, 49> mass_matrix{};  ///< 7×7 row-major, kg·m² (link inertia only)
  FriJoints gravity{};                  ///< N·m, gravity torques of the KRC's model
};

struct FriMeasurement {
  FriHeader header;
  FriKrlData krl;
  FriInterfaceState interface;
  FriRobotState robot;
  FriRobotData data;
};

struct FriCommand {
  FriHeader header;
  FriKrlData krl;
  std::uint32_t flags = 0;  ///< kFriCmd* bits
  FriJoints joint_position{};  ///< rad
  FriFrame frame{};
  FriJoints joint_torque{};        ///< N·m, added to the KRC's joint impedance law
  FriCartesian tcp_wrench{};       ///< KUKA order
  FriJoints joint_stiffness{};     ///< N·m/rad
  FriJoints joint_damping{};       ///< normalised (e.g. 0.7)
  FriCartesian cartesian_stiffness{};
  FriCartesian cartesian_damping{};
};

/// Encoders write the whole packet (kFri*Bytes) into `out` and return its size, or 0 when
/// `capacity` is smaller. They write what they are given, non-finite values included.
std::size_t encode(const FriMeasurement& packet, std::uint8_t* out, std::size_t capacity);
std::size_t encode(const FriCommand& packet, std::uint8_t* out, std::size_t capacity);

/// Decoders accept exactly one packet of the type: the datagram's size, id, packetSize field,
/// enumerators and the finiteness of every float are checked. `out` is written only when `ok`.
DecodeStatus decode(const std::uint8_t* data, std::size_t size, FriMeasurement& out);
DecodeStatus decode(const std::uint8_t* data, std::size_t size, FriCommand& out);

}  // namespace reldyn::robot
