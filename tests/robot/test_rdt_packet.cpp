// ATI Net F/T RDT: byte-exact requests and records (big-endian), scaling, malformed datagrams.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <string>
#include <limits>
#include <vector>

#include "reldyn/core/error.hpp"
#include "reldyn/robot_io/rdt_packet.hpp"

namespace reldyn::testing {
namespace {

using namespace reldyn::robot;
using Bytes = std::vector<std::uint8_t>;

Bytes encoded(const RdtRequest& r) {
  Bytes b(kRdtRequestBytes);
  EXPECT_EQ(encode(r, b.data(), b.size()), kRdtRequestBytes);
  return b;
}

TEST(RdtPacket, RequestsAreBigEndianBytes) {
  EXPECT_EQ(encoded({RdtCommand::start_realtime, 0}), (Bytes{0x12, 0x34, 0x00, 0x02, 0, 0, 0, 0}));
  EXPECT_EQ(encoded({RdtCommand::stop_streaming, 0}), (Bytes{0x12, 0x34, 0x00, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(encoded({RdtCommand::set_software_bias, 0}), (Bytes{0x12, 0x34, 0x00, 0x42, 0, 0, 0, 0}));
  EXPECT_EQ(encoded({RdtCommand::start_buffered, 0x01020304}), (Bytes{0x12, 0x34, 0x00, 0x03, 1, 2, 3, 4}));
}

TEST(RdtPacket, RequestDecoding) {
  RdtRequest r;
  const Bytes start = encoded({RdtCommand::start_realtime, 1000});
  ASSERT_EQ(decode(start.data(), start.size(), r), DecodeStatus::ok);
  EXPECT_EQ(r.command, RdtCommand::start_realtime);
  EXPECT_EQ(r.sample_count, 1000u);
  const Bytes wrong_header = {0x12, 0x35, 0, 2, 0, 0, 0, 0};
  EXPECT_EQ(decode(wrong_header.data(), wrong_header.size(), r), DecodeStatus::wrong_id);
  const Bytes unknown_command = {0x12, 0x34, 0, 1, 0, 0, 0, 0};
  EXPECT_EQ(decode(unknown_command.data(), unknown_command.size(), r), DecodeStatus::invalid_value);
  EXPECT_EQ(decode(start.data(), 7, r), DecodeStatus::truncated);
  Bytes longer = start;
  longer.push_back(0);
  EXPECT_EQ(decode(longer.data(), longer.size(), r), DecodeStatus::oversized);
  EXPECT_EQ(r.sample_count, 1000u);  // untouched by the failures
}

TEST(RdtPacket, RecordLayoutAndRoundTrip) {
  RdtRecord record;
  record.rdt_sequence = 0x01020304;
  record.ft_sequence = 0xa0b0c0d0;
  record.status = 0x80000000;
  record.counts = {1, -1, 1000000, -2000000, std::numeric_limits<std::int32_t>::max(),
                   std::numeric_limits<std::int32_t>::min()};
  Bytes b(kRdtRecordBytes);
  ASSERT_EQ(encode(record, b.data(), b.size()), kRdtRecordBytes);
  EXPECT_EQ((Bytes(b.begin(), b.begin() + 12)), (Bytes{1, 2, 3, 4, 0xa0, 0xb0, 0xc0, 0xd0, 0x80, 0, 0, 0}));
  EXPECT_EQ((Bytes(b.begin() + 12, b.begin() + 20)), (Bytes{0, 0, 0, 1, 0xff, 0xff, 0xff, 0xff}));  // Fx = 1, Fy = -1
  EXPECT_EQ((Bytes(b.begin() + 32, b.end())), (Bytes{0x80, 0, 0, 0}));  // Tz = INT32_MIN
  RdtRecord d;
  ASSERT_EQ(decode(b.data(), b.size(), d), DecodeStatus::ok);
  EXPECT_EQ(d.rdt_sequence, record.rdt_sequence);
  EXPECT_EQ(d.ft_sequence, record.ft_sequence);
  EXPECT_EQ(d.status, record.status);
  EXPECT_EQ(d.counts, record.counts);
  EXPECT_EQ(decode(b.data(), 35, d), DecodeStatus::truncated);
  Bytes two(72);  // a buffered-mode datagram of two records: not accepted
  EXPECT_EQ(decode(two.data(), two.size(), d), DecodeStatus::oversized);
  EXPECT_EQ(encode(record, b.data(), 35), 0u);
}

// Written by tests/fuzz/make_robot_seeds.py with Python's struct: an independent encoder.
TEST(RdtPacket, DecodesARecordWrittenByAnIndependentEncoder) {
  std::ifstream in(std::string(RELDYN_SOURCE_DIR) + "/tests/fuzz/corpus/rdt/record_healthy", std::ios::binary);
  const Bytes b(std::istreambuf_iterator<char>(in), {});
  RdtRecord r;
  ASSERT_EQ(decode(b.data(), b.size(), r), DecodeStatus::ok);
  EXPECT_EQ(r.rdt_sequence, 17u);
  EXPECT_EQ(r.ft_sequence, 170u);
  EXPECT_EQ(r.status, 0u);
  EXPECT_EQ(r.counts, (std::array<std::int32_t, 6>{100000, -200000, -10000000, 5000, 0, -1}));
  EXPECT_DOUBLE_EQ(wrench_from_counts(r.counts, RdtScale{})[2], -10.0);
}

TEST(RdtPacket, CountsToNewtonsAndBack) {
  const RdtScale scale{1'000'000.0, 500'000.0};
  const std::array<std::int32_t, 6> counts = {1'000'000, -2'500'000, 0, 500'000, -250'000, 1};
  const Vector6 w = wrench_from_counts(counts, scale);
  EXPECT_DOUBLE_EQ(w[0], 1.0);
  EXPECT_DOUBLE_EQ(w[1], -2.5);
  EXPECT_DOUBLE_EQ(w[3], 1.0);  // torques with their own scale
  EXPECT_DOUBLE_EQ(w[4], -0.5);
  EXPECT_DOUBLE_EQ(w[5], 2e-6);
  EXPECT_EQ(counts_from_wrench(w, scale), counts);
}

TEST(RdtPacket, EmulatedCountsSaturateAndNeverOverflow) {
  const RdtScale scale;
  Vector6 w;
  w << 1e6, -1e6, std::nan(""), 2147.4836, 1e300, -std::numeric_limits<double>::infinity();
  const auto c = counts_from_wrench(w, scale);
  EXPECT_EQ(c[0], std::numeric_limits<std::int32_t>::max());
  EXPECT_EQ(c[1], std::numeric_limits<std::int32_t>::min());
  EXPECT_EQ(c[2], 0);
  EXPECT_EQ(c[3], 2147483600);
  EXPECT_EQ(c[4], std::numeric_limits<std::int32_t>::max());
  EXPECT_EQ(c[5], std::numeric_limits<std::int32_t>::min());
}

TEST(RdtPacket, ScaleMustBePositive) {
  EXPECT_NO_THROW(validate(RdtScale{}));
  EXPECT_THROW(validate(RdtScale{0.0, 1.0}), Error);
  EXPECT_THROW(validate(RdtScale{1.0, std::nan("")}), Error);
  try {
    validate(RdtScale{1.0, -5.0});
    FAIL() << "a negative scale was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("counts_per_torque"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace reldyn::testing
