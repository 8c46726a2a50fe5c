// libFuzzer target: the FRI measurement decoder on arbitrary bytes (what a robot-side endpoint
// receives from anyone the peer filter lets through).
//
// Contract checked: decode() returns a status for any input without crashing or reading out of
// bounds (ASan, UBSan); a packet it accepts is exactly 916 bytes and encodes back to the same
// bytes, apart from the KRL block's two padding bytes (written as zero), so nothing was misread.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "reldyn/robot_io/fri_packet.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace reldyn::robot;
  FriMeasurement packet;
  if (decode(data, size, packet) != DecodeStatus::ok) return 0;
  std::uint8_t again[kFriMeasurementBytes];
  if (size != kFriMeasurementBytes || encode(packet, again, sizeof again) != kFriMeasurementBytes) std::abort();
  std::uint8_t input[kFriMeasurementBytes];
  std::memcpy(input, data, size);
  input[138] = input[139] = 0;  // KRL block padding
  if (std::memcmp(input, again, sizeof again) != 0) {
    std::fprintf(stderr, "decoded measurement does not encode back to its bytes\n");
    std::abort();
  }
  return 0;
}
