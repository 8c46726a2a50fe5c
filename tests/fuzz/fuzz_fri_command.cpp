// libFuzzer target: the FRI command decoder on arbitrary bytes (what the emulated KRC receives).
//
// Contract checked: decode() returns a status for any input without crashing or reading out of
// bounds (ASan, UBSan); a packet it accepts is exactly 376 bytes and encodes back to the same
// bytes, apart from the KRL block's two padding bytes (written as zero).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "reldyn/robot_io/fri_packet.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace reldyn::robot;
  FriCommand packet;
  if (decode(data, size, packet) != DecodeStatus::ok) return 0;
  std::uint8_t again[kFriCommandBytes];
  if (size != kFriCommandBytes || encode(packet, again, sizeof again) != kFriCommandBytes) std::abort();
  std::uint8_t input[kFriCommandBytes];
  std::memcpy(input, data, size);
  input[138] = input[139] = 0;  // KRL block padding
  if (std::memcmp(input, again, sizeof again) != 0) {
    std::fprintf(stderr, "decoded command does not encode back to its bytes\n");
    std::abort();
  }
  return 0;
}
