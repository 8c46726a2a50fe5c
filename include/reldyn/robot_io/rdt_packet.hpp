/// @file
/// ATI Net F/T, RDT (raw data transfer) over UDP: the 8-byte request a client sends to the sensor
/// (port 49152) and the 36-byte record the sensor streams back, both big-endian.
///
/// Sign convention of a record: the wrench the environment applies to the tool side of the
/// sensor, [Fx Fy Fz Tx Ty Tz] in the sensor's own frame, moments about the sensor origin.
/// reldyn's controller wants the opposite wrench (tool on environment) in frame {2}: the caller
/// negates and rotates (docs/frames.md, docs/robot.md). Only real-time streaming (one record per
/// datagram) is supported; buffered streaming packs several records per datagram.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "reldyn/core/types.hpp"
#include "reldyn/robot_io/decode_status.hpp"

namespace reldyn::robot {

inline constexpr std::size_t kRdtRequestBytes = 8;
inline constexpr std::size_t kRdtRecordBytes = 36;
inline constexpr std::uint16_t kRdtHeader = 0x1234;
inline constexpr std::uint16_t kRdtPort = 49152;

enum class RdtCommand : std::uint16_t {
  stop_streaming = 0x0000,
  start_realtime = 0x0002,
  start_buffered = 0x0003,
  set_software_bias = 0x0042,
};
constexpr bool is_known(RdtCommand c) {
  return c == RdtCommand::stop_streaming || c == RdtCommand::start_realtime ||
         c == RdtCommand::start_buffered || c == RdtCommand::set_software_bias;
}

struct RdtRequest {
  RdtCommand command = RdtCommand::stop_streaming;
  std::uint32_t sample_count = 0;  ///< 0: stream until told to stop
};

struct RdtRecord {
  std::uint32_t rdt_sequence = 0;  ///< +1 per datagram sent
  std::uint32_t ft_sequence = 0;   ///< +1 per internal sample of the sensor
  std::uint32_t status = 0;        ///< 0: healthy; anything else is a sensor fault or saturation
  std::array<std::int32_t, 6> counts{};  ///< Fx Fy Fz Tx Ty Tz in counts
};

/// Counts per unit, a configuration value of each sensor (its web page / calibration file).
struct RdtScale {
  double counts_per_force = 1e6;   ///< counts per N
  double counts_per_torque = 1e6;  ///< counts per N·m
};
/// Throws reldyn::Error (one line) unless both are positive and finite.
void validate(const RdtScale& scale);

std::size_t encode(const RdtRequest& request, std::uint8_t* out, std::size_t capacity);
std::size_t encode(const RdtRecord& record, std::uint8_t* out, std::size_t capacity);
/// Exactly one request (header 0x1234, a known command) or one record; `out` written only when ok.
DecodeStatus decode(const std::uint8_t* data, std::size_t size, RdtRequest& out);
DecodeStatus decode(const std::uint8_t* data, std::size_t size, RdtRecord& out);

/// [Fx Fy Fz Tx Ty Tz] in N and N·m, sensor frame, environment on tool.
Vector6 wrench_from_counts(const std::array<std::int32_t, 6>& counts, const RdtScale& scale);
/// The inverse for an emulated sensor: rounded to the nearest count, saturated at the int32 range
/// (a real sensor saturates too, and sets its status word, which is the caller's to set).
std::array<std::int32_t, 6> counts_from_wrench(const Vector6& wrench, const RdtScale& scale);

}  // namespace reldyn::robot
