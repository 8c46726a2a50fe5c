#include "reldyn/robot_io/rdt_packet.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "reldyn/core/error.hpp"
#include "wire.hpp"

namespace reldyn::robot {

namespace {

using Reader = wire::WireReader<wire::ByteOrder::big>;
using Writer = wire::WireWriter<wire::ByteOrder::big>;

template <class Io, class R>
void record_fields(Io& io, R& r) {
  io(r.rdt_sequence);
  io(r.ft_sequence);
  io(r.status);
  io(r.counts);
}

DecodeStatus check_size(std::size_t size, std::size_t expected) {
  if (size < expected) return DecodeStatus::truncated;
  if (size > expected) return DecodeStatus::oversized;
  return DecodeStatus::ok;
}

double scale_of(int axis, const RdtScale& scale) { return axis < 3 ? scale.counts_per_force : scale.counts_per_torque; }

}  // namespace

std::size_t encode(const RdtRequest& request, std::uint8_t* out, std::size_t capacity) {
  if (capacity < kRdtRequestBytes) return 0;
  Writer io(out, kRdtRequestBytes);
  io(kRdtHeader);
  io(request.command);
  io(request.sample_count);
  return io.offset();
}

std::size_t encode(const RdtRecord& record, std::uint8_t* out, std::size_t capacity) {
  if (capacity < kRdtRecordBytes) return 0;
  Writer io(out, kRdtRecordBytes);
  record_fields(io, record);
  return io.offset();
}

DecodeStatus decode(const std::uint8_t* data, std::size_t size, RdtRequest& out) {
  const DecodeStatus framing = check_size(size, kRdtRequestBytes);
  if (framing != DecodeStatus::ok) return framing;
  Reader io(data, size);
  std::uint16_t header = 0;
  RdtRequest request;
  io(header);
  if (header != kRdtHeader) return DecodeStatus::wrong_id;
  io(request.command);
  io(request.sample_count);
  if (io.status() == DecodeStatus::ok) out = request;
  return io.status();
}

DecodeStatus decode(const std::uint8_t* data, std::size_t size, RdtRecord& out) {
  const DecodeStatus framing = check_size(size, kRdtRecordBytes);
  if (framing != DecodeStatus::ok) return framing;
  Reader io(data, size);
  RdtRecord record;
  record_fields(io, record);
  if (io.status() == DecodeStatus::ok) out = record;
  return io.status();
}

void validate(const RdtScale& scale) {
  for (const auto& [name, value] : {std::pair{"counts_per_force", scale.counts_per_force},
                                    std::pair{"counts_per_torque", scale.counts_per_torque}}) {
    if (!(std::isfinite(value) && value > 0.0))
      throw Error(std::string("F/T scale: ") + name + " must be positive and finite (got " + std::to_string(value) + ")");
  }
}

Vector6 wrench_from_counts(const std::array<std::int32_t, 6>& counts, const RdtScale& scale) {
  Vector6 w;
  for (int i = 0; i < 6; ++i) w[i] = counts[static_cast<std::size_t>(i)] / scale_of(i, scale);
  return w;
}

std::array<std::int32_t, 6> counts_from_wrench(const Vector6& wrench, const RdtScale& scale) {
  constexpr double lo = std::numeric_limits<std::int32_t>::min();
  constexpr double hi = std::numeric_limits<std::int32_t>::max();
  std::array<std::int32_t, 6> counts;
  for (int i = 0; i < 6; ++i) {
    const double c = std::round(wrench[i] * scale_of(i, scale));
    // Clamped before the cast (out-of-range float-to-int casts are undefined); NaN reads 0.
    counts[static_cast<std::size_t>(i)] = std::isnan(c) ? 0 : static_cast<std::int32_t>(std::clamp(c, lo, hi));
  }
  return counts;
}

}  // namespace reldyn::robot
