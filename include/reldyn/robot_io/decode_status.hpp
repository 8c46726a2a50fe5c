/// @file
/// The outcome of decoding one datagram (FRI, RDT). Decoders never throw, never read past the
/// size they are given and write their output only when the result is `ok`; a rejected datagram
/// is counted by reason (UdpEndpoint::count_malformed) and otherwise ignored.
#pragma once

#include <cstddef>

namespace reldyn::robot {

enum class DecodeStatus {
  ok,
  truncated,         ///< fewer bytes than the packet (or than its header)
  oversized,         ///< more bytes than the packet
  wrong_id,          ///< FRI datagram id, or RDT header word, is not the expected one
  wrong_size_field,  ///< the FRI header's packetSize disagrees with the packet type
  invalid_value,     ///< an enumerated field (FRI state, quality, control; RDT command) out of range
  non_finite,        ///< a float field is NaN or infinite
};

inline constexpr std::size_t kDecodeStatusCount = 7;

/// "ok", "truncated", "oversized", ...: the names statistics and logs use.
const char* to_string(DecodeStatus status);

/// What a person reads in a stop reason: "short packet (truncated)", "wrong datagram id", ...
const char* describe(DecodeStatus status);

}  // namespace reldyn::robot
