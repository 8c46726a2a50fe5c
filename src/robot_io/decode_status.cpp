#include "reldyn/robot_io/decode_status.hpp"

namespace reldyn::robot {

namespace {

// One name per DecodeStatus, in declaration order.
constexpr const char* kNames[kDecodeStatusCount] = {
    "ok", "truncated", "oversized", "wrong_id", "wrong_size_field", "invalid_value", "non_finite"};

}  // namespace

const char* to_string(DecodeStatus status) {
  const auto index = static_cast<std::size_t>(status);
  return index < kDecodeStatusCount ? kNames[index] : "unknown";
}

}  // namespace reldyn::robot
