// The FRI 1.0 codec against the layout of shared/reference/robot-interfaces.md: the offsets in
// these tables are written out from that document (not taken from the library), so a field
// in the wrong place, order or byte order fails here.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <limits>
#include <random>
#include <vector>

#include "reldyn/robot_io/fri_conversions.hpp"
#include "reldyn/robot_io/fri_packet.hpp"
#include "robot/fri_samples.hpp"

namespace reldyn::testing {
namespace {

using namespace reldyn::robot;
using Bytes = std::vector<std::uint8_t>;

std::uint16_t u16_at(const Bytes& b, std::size_t at) { return static_cast<std::uint16_t>(b[at] | b[at + 1] << 8); }
std::uint32_t u32_at(const Bytes& b, std::size_t at) {
  return static_cast<std::uint32_t>(b[at]) | static_cast<std::uint32_t>(b[at + 1]) << 8 |
         static_cast<std::uint32_t>(b[at + 2]) << 16 | static_cast<std::uint32_t>(b[at + 3]) << 24;
}
float f32_at(const Bytes& b, std::size_t at) {
  const std::uint32_t bits = u32_at(b, at);
  float v;
  std::memcpy(&v, &bits, 4);
  return v;
}
void put_f32(Bytes& b, std::size_t at, float v) {
  std::uint32_t bits;
  std::memcpy(&bits, &v, 4);
  for (int i = 0; i < 4; ++i) b[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(bits >> (8 * i));
}

Bytes encoded(const FriMeasurement& m) {
  Bytes b(kFriMeasurementBytes);
  EXPECT_EQ(encode(m, b.data(), b.size()), kFriMeasurementBytes);
  return b;
}
Bytes encoded(const FriCommand& c) {
  Bytes b(kFriCommandBytes);
  EXPECT_EQ(encode(c, b.data(), b.size()), kFriCommandBytes);
  return b;
}

// An array's first and last element at the documented offset.
template <std::size_t n>
void expect_array_at(const Bytes& b, std::size_t at, const std::array<float, n>& values, const char* name) {
  EXPECT_EQ(f32_at(b, at), values[0]) << name << " at " << at;
  EXPECT_EQ(f32_at(b, at + 4 * (n - 1)), values[n - 1]) << name << " last element";
}

TEST(FriPacket, SizesAndIdsFromTheReference) {
  EXPECT_EQ(kFriMeasurementBytes, 8u + 132u + 40u + 36u + 700u);
  EXPECT_EQ(kFriCommandBytes, 8u + 132u + 236u);
  EXPECT_EQ(kFriMeasurementId, 0x2006);
  EXPECT_EQ(kFriCommandId, 0x1005);
}

TEST(FriPacket, MeasurementHeaderAndKrlBlockOffsets) {
  const FriMeasurement m = sample_measurement();
  const Bytes b = encoded(m);
  EXPECT_EQ(u16_at(b, 0), 0xfffe);  // sendSeqCount
  EXPECT_EQ(u16_at(b, 2), 0x1234);  // reflSeqCount
  EXPECT_EQ(u16_at(b, 4), 916);     // packetSize
  EXPECT_EQ(u16_at(b, 6), 0x2006);  // datagramId
  EXPECT_EQ(b[4], 0x94);            // little-endian: low byte first
  expect_array_at(b, 8, m.krl.reals, "krl reals");
  EXPECT_EQ(static_cast<std::int32_t>(u32_at(b, 72)), m.krl.ints[0]);
  EXPECT_EQ(static_cast<std::int32_t>(u32_at(b, 72 + 4 * 15)), std::numeric_limits<std::int32_t>::min());
  EXPECT_EQ(u16_at(b, 136), 0xa5c3);  // bools
  EXPECT_EQ(u16_at(b, 138), 0);       // padding
}

TEST(FriPacket, MeasurementInterfaceAndRobotStateOffsets) {
  const FriMeasurement m = sample_measurement();
  const Bytes b = encoded(m);
  EXPECT_EQ(f32_at(b, 140), 123.5f);  // timestamp
  EXPECT_EQ(u16_at(b, 144), 2);       // state: command
  EXPECT_EQ(u16_at(b, 146), 3);       // quality: perfect
  EXPECT_EQ(f32_at(b, 148), 0.008f);  // desired measurement sample time
  EXPECT_EQ(f32_at(b, 156), 0.25f);   // safety limits
  EXPECT_EQ(f32_at(b, 160), 0.99f);   // answer rate
  EXPECT_EQ(f32_at(b, 164), 0.0012f); // latency
  EXPECT_EQ(f32_at(b, 168), 0.0003f); // jitter
  EXPECT_EQ(f32_at(b, 172), 0.01f);   // miss rate
  EXPECT_EQ(u32_at(b, 176), 4000000001u);  // miss counter
  EXPECT_EQ(u16_at(b, 180), 0x7f);    // power
  EXPECT_EQ(u16_at(b, 182), 3);       // control: joint impedance
  EXPECT_EQ(u16_at(b, 184), 0x0102);  // error
  EXPECT_EQ(u16_at(b, 186), 0x0304);  // warning
  expect_array_at(b, 188, m.robot.temperature, "temperature");
}

TEST(FriPacket, MeasurementRobotDataOffsets) {
  const FriMeasurement m = sample_measurement();
  const Bytes b = encoded(m);
  const FriRobotData& d = m.data;
  expect_array_at(b, 216, d.measured_joint_position, "msrJntPos");
  expect_array_at(b, 244, d.measured_frame, "msrCartPos");
  expect_array_at(b, 292, d.commanded_joint_position, "cmdJntPos");
  expect_array_at(b, 320, d.joint_position_offset, "cmdJntPosFriOffset");
  expect_array_at(b, 348, d.commanded_frame, "cmdCartPos");
  expect_array_at(b, 396, d.frame_offset, "cmdCartPosFriOffset");
  expect_array_at(b, 444, d.measured_torque, "msrJntTrq");
  expect_array_at(b, 472, d.external_torque, "estExtJntTrq");
  expect_array_at(b, 500, d.external_wrench, "estExtTcpFT");
  expect_array_at(b, 524, d.jacobian, "jacobian");
  expect_array_at(b, 692, d.mass_matrix, "massMatrix");
  expect_array_at(b, 888, d.gravity, "gravity");
  EXPECT_EQ(888u + 7u * 4u, kFriMeasurementBytes);  // gravity is the last field
}

TEST(FriPacket, CommandOffsets) {
  const FriCommand c = sample_command();
  const Bytes b = encoded(c);
  EXPECT_EQ(u16_at(b, 0), 0x0001);
  EXPECT_EQ(u16_at(b, 2), 0xfffe);
  EXPECT_EQ(u16_at(b, 4), 376);
  EXPECT_EQ(u16_at(b, 6), 0x1005);
  expect_array_at(b, 8, c.krl.reals, "krl reals");
  EXPECT_EQ(u32_at(b, 140), 0x0035u);  // flags: joint position | torque | stiffness | damping
  expect_array_at(b, 144, c.joint_position, "jntPos");
  expect_array_at(b, 172, c.frame, "cartPos");
  expect_array_at(b, 220, c.joint_torque, "addJntTrq");
  expect_array_at(b, 248, c.tcp_wrench, "addTcpFT");
  expect_array_at(b, 272, c.joint_stiffness, "jntStiffness");
  expect_array_at(b, 300, c.joint_damping, "jntDamping");
  expect_array_at(b, 328, c.cartesian_stiffness, "cartStiffness");
  expect_array_at(b, 352, c.cartesian_damping, "cartDamping");
  EXPECT_EQ(352u + 6u * 4u, kFriCommandBytes);
}

TEST(FriPacket, KnownFloatBytes) {
  FriCommand c;
  c.joint_torque[0] = 1.0f;  // IEEE-754 0x3f800000
  const Bytes b = encoded(c);
  EXPECT_EQ(b[220], 0x00);
  EXPECT_EQ(b[221], 0x00);
  EXPECT_EQ(b[222], 0x80);
  EXPECT_EQ(b[223], 0x3f);
}

TEST(FriPacket, MeasurementRoundTrip) {
  const FriMeasurement m = sample_measurement();
  const Bytes b = encoded(m);
  FriMeasurement d;
  ASSERT_EQ(decode(b.data(), b.size(), d), DecodeStatus::ok);
  EXPECT_EQ(d.header.send_sequence, m.header.send_sequence);
  EXPECT_EQ(d.header.reflected_sequence, m.header.reflected_sequence);
  EXPECT_EQ(d.krl.ints, m.krl.ints);
  EXPECT_EQ(d.krl.bools, m.krl.bools);
  EXPECT_EQ(d.interface.state, FriState::command);
  EXPECT_EQ(d.interface.quality, FriQuality::perfect);
  EXPECT_EQ(d.interface.miss_counter, m.interface.miss_counter);
  EXPECT_EQ(d.robot.control, FriControl::joint_impedance);
  EXPECT_EQ(d.data.mass_matrix, m.data.mass_matrix);
  EXPECT_EQ(d.data.gravity, m.data.gravity);
  EXPECT_EQ(d.data.jacobian, m.data.jacobian);
  EXPECT_EQ(encoded(d), b);  // every field survived
}

TEST(FriPacket, CommandRoundTrip) {
  const FriCommand c = sample_command();
  const Bytes b = encoded(c);
  FriCommand d;
  ASSERT_EQ(decode(b.data(), b.size(), d), DecodeStatus::ok);
  EXPECT_EQ(d.flags, c.flags);
  EXPECT_EQ(d.joint_torque, c.joint_torque);
  EXPECT_EQ(d.cartesian_damping, c.cartesian_damping);
  EXPECT_EQ(encoded(d), b);
}

TEST(FriPacket, EncodeNeedsRoomForTheWholePacket) {
  Bytes b(kFriMeasurementBytes - 1);
  EXPECT_EQ(encode(sample_measurement(), b.data(), b.size()), 0u);
  Bytes c(kFriCommandBytes - 1);
  EXPECT_EQ(encode(sample_command(), c.data(), c.size()), 0u);
}

// Decoding a malformed packet reports why and leaves the output as it was.
DecodeStatus decode_measurement(const Bytes& b) {
  FriMeasurement out;
  out.header.send_sequence = 777;
  const DecodeStatus status = decode(b.data(), b.size(), out);
  if (status != DecodeStatus::ok) {
    EXPECT_EQ(out.header.send_sequence, 777) << "output written on " << to_string(status);
  }
  return status;
}

TEST(FriPacket, MalformedMeasurementsAreRejectedWithTheReason) {
  const Bytes good = encoded(sample_measurement());
  EXPECT_EQ(decode_measurement(Bytes{}), DecodeStatus::truncated);
  EXPECT_EQ(decode_measurement(Bytes(good.begin(), good.begin() + 7)), DecodeStatus::truncated);
  EXPECT_EQ(decode_measurement(Bytes(good.begin(), good.end() - 1)), DecodeStatus::truncated);
  Bytes longer = good;
  longer.push_back(0);
  EXPECT_EQ(decode_measurement(longer), DecodeStatus::oversized);
  Bytes id = good;
  id[6] = 0x05;  // 0x2005: another FRI version
  EXPECT_EQ(decode_measurement(id), DecodeStatus::wrong_id);
  EXPECT_EQ(decode_measurement(encoded(sample_command())), DecodeStatus::wrong_id);
  Bytes size_field = good;
  size_field[4] = 0x93;
  EXPECT_EQ(decode_measurement(size_field), DecodeStatus::wrong_size_field);
  for (const std::size_t enum_at : {144u, 146u, 182u}) {  // state, quality, control
    Bytes bad = good;
    bad[enum_at] = 9;
    EXPECT_EQ(decode_measurement(bad), DecodeStatus::invalid_value) << "enum at " << enum_at;
  }
  for (const std::size_t float_at : {8u, 140u, 216u, 692u + 4u * 24u, 912u}) {
    for (const float v : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                          -std::numeric_limits<float>::infinity()}) {
      Bytes bad = good;
      put_f32(bad, float_at, v);
      EXPECT_EQ(decode_measurement(bad), DecodeStatus::non_finite) << "float at " << float_at;
    }
  }
}

TEST(FriPacket, MalformedCommandsAreRejectedWithTheReason) {
  const Bytes good = encoded(sample_command());
  FriCommand out;
  EXPECT_EQ(decode(good.data(), 3, out), DecodeStatus::truncated);
  EXPECT_EQ(decode(good.data(), good.size() - 4, out), DecodeStatus::truncated);
  const Bytes measurement = encoded(sample_measurement());
  EXPECT_EQ(decode(measurement.data(), measurement.size(), out), DecodeStatus::wrong_id);
  Bytes bad = good;
  put_f32(bad, 220, std::numeric_limits<float>::quiet_NaN());  // an additional torque
  EXPECT_EQ(decode(bad.data(), bad.size(), out), DecodeStatus::non_finite);
  bad = good;
  bad[5] = 0x02;
  EXPECT_EQ(decode(bad.data(), bad.size(), out), DecodeStatus::wrong_size_field);
}

// Random bytes, also behind a valid header: never ok unless every field is valid, never a crash
// (the fuzzers push this much further).
TEST(FriPacket, GarbageIsRejected) {
  std::mt19937 rng(13);
  int ok = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    Bytes b(trial % 2 ? kFriMeasurementBytes : rng() % 1200);
    for (auto& byte : b) byte = static_cast<std::uint8_t>(rng());
    if (trial % 2) {  // a valid header in front of garbage
      const std::uint8_t header[4] = {0x94, 0x03, 0x06, 0x20};
      std::memcpy(b.data() + 4, header, 4);
    }
    FriMeasurement m;
    const DecodeStatus status = decode(b.data(), b.size(), m);
    ok += status == DecodeStatus::ok;
    if (!(trial % 2)) {
      EXPECT_NE(status, DecodeStatus::ok);
    }
  }
  EXPECT_EQ(ok, 0);  // three random enums all in range and 219 random floats all finite: never
}

Bytes seed(const char* corpus, const char* name) {
  std::ifstream in(std::string(RELDYN_SOURCE_DIR) + "/tests/fuzz/corpus/" + corpus + "/" + name, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), {});
}

// The fuzzers' seeds are written by tests/fuzz/make_robot_seeds.py with Python's struct, from
// the documented layout: a second, independent encoder to decode against.
TEST(FriPacket, DecodesPacketsWrittenByAnIndependentEncoder) {
  FriMeasurement m;
  const Bytes valid = seed("fri_measurement", "valid");
  ASSERT_EQ(decode(valid.data(), valid.size(), m), DecodeStatus::ok);
  EXPECT_EQ(m.header.send_sequence, 100);
  EXPECT_EQ(m.interface.state, FriState::command);
  EXPECT_EQ(m.interface.quality, FriQuality::perfect);
  EXPECT_EQ(m.robot.control, FriControl::joint_impedance);
  EXPECT_EQ(m.data.measured_joint_position[3], -1.2f);
  EXPECT_EQ(m.data.measured_frame[11], 0.9f);
  EXPECT_EQ(m.data.external_wrench[2], 10.0f);
  EXPECT_EQ(m.data.mass_matrix[8 * 3], 0.25f);  // diagonal 1/(i + 1)
  EXPECT_EQ(m.data.gravity[1], -20.0f);
  const Bytes nan = seed("fri_measurement", "nan_gravity");
  EXPECT_EQ(decode(nan.data(), nan.size(), m), DecodeStatus::non_finite);
  FriCommand c;
  const Bytes command = seed("fri_command", "valid_joint_torque");
  ASSERT_EQ(decode(command.data(), command.size(), c), DecodeStatus::ok);
  EXPECT_EQ(c.flags, 0x35u);
  EXPECT_EQ(c.joint_torque[1], -2.0f);
  EXPECT_EQ(c.joint_damping[6], 0.7f);
  EXPECT_EQ(c.krl.ints[0], 1);
}

TEST(FriPacket, NamesOfStatesAndStatuses) {
  EXPECT_STREQ(to_string(DecodeStatus::wrong_size_field), "wrong_size_field");
  EXPECT_STREQ(to_string(DecodeStatus::non_finite), "non_finite");
  EXPECT_STREQ(to_string(FriQuality::ok), "ok");
  EXPECT_STREQ(to_string(FriState::monitor), "monitor");
  EXPECT_STREQ(to_string(FriControl::joint_impedance), "joint impedance");
  EXPECT_STREQ(to_string(static_cast<FriQuality>(7)), "invalid");
}

// ---- conversions to reldyn's conventions ---------------------------------------------------

TEST(FriConversions, JacobianRowsAreReorderedToXYZ) {
  std::array<float, 42> fri{};
  for (int c = 0; c < 7; ++c) {
    fri[static_cast<std::size_t>(3 * 7 + c)] = 30.0f + c;  // FRI row 3: about z
    fri[static_cast<std::size_t>(5 * 7 + c)] = 50.0f + c;  // FRI row 5: about x
    fri[static_cast<std::size_t>(0 * 7 + c)] = 1.0f + c;   // FRI row 0: x
  }
  const Jacobian67 j = jacobian_from_fri(fri);
  EXPECT_EQ(j(0, 2), 3.0);
  EXPECT_EQ(j(3, 2), 52.0);  // about x
  EXPECT_EQ(j(5, 2), 32.0);  // about z
  EXPECT_EQ(fri_from_jacobian(j), fri);
}

TEST(FriConversions, WrenchOrderPoseAndMatrices) {
  const FriCartesian kuka = {1, 2, 3, 30, 20, 10};  // Fx Fy Fz Tz Ty Tx
  const Vector6 w = vector_from_fri(kuka);
  EXPECT_EQ(w, (Vector6() << 1, 2, 3, 10, 20, 30).finished());
  EXPECT_EQ(fri_from_vector(w), kuka);

  const FriFrame frame = {0, -1, 0, 0.5f, 1, 0, 0, -0.25f, 0, 0, 1, 1.0f};
  const Pose pose = pose_from_fri(frame);
  EXPECT_EQ(pose.rotation(0, 1), -1.0);
  EXPECT_EQ(pose.rotation(1, 0), 1.0);
  EXPECT_EQ(pose.position, Vector3(0.5, -0.25, 1.0));
  EXPECT_EQ(fri_from_pose(pose), frame);

  std::array<float, 49> mass{};
  mass[1] = 2.5f;  // row 0, column 1
  const Matrix7 m = matrix_from_fri(mass);
  EXPECT_EQ(m(0, 1), 2.5);
  EXPECT_EQ(m(1, 0), 0.0);
  EXPECT_EQ(fri_from_matrix(m), mass);

  const FriJoints q = {1, 2, 3, 4, 5, 6, 7.5f};
  EXPECT_EQ(joints_from_fri(q)[6], 7.5);
  EXPECT_EQ(fri_from_joints(joints_from_fri(q)), q);
}

}  // namespace
}  // namespace reldyn::testing
