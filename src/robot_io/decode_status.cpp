#include "reldyn/robot_io/decode_status.hpp"

namespace reldyn::robot {

namespace {

// One name per DecodeStatus, in declaration order.
constexpr const char* kNames[kDecodeStatusCount] = {
    "ok", "truncated", "oversized", "wrong_id", "wrong_size_field", "invalid_value", "non_finite"};

constexpr const char* kPhrases[kDecodeStatusCount] = {
    "valid",
    "short packet (truncated)",
    "packet too long",
    "wrong datagram id",
    "wrong packetSize field",
    "bad state value (an FRI state, quality or control, or an RDT command, out of range)",
    "non-finite value (NaN or infinite)"};

}  // namespace

const char* describe(DecodeStatus status) {
  const auto index = static_cast<std::size_t>(status);
  return index < kDecodeStatusCount ? kPhrases[index] : "unknown decode status";
}

const char* to_string(DecodeStatus status) {
  const auto index = static_cast<std::size_t>(status);
  return index < kDecodeStatusCount ? kNames[index] : "unknown";
}

}  // namespace reldyn::robot
