// libFuzzer target: the ATI RDT decoders (record, as the robot side receives it; request, as an
// emulated sensor receives it) on arbitrary bytes.
//
// Contract checked: no crash or out-of-bounds read for any input (ASan, UBSan); an accepted
// record or request encodes back to exactly its input bytes; a record's wrench is finite.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "reldyn/robot_io/rdt_packet.hpp"

namespace {

template <class Packet, std::size_t bytes>
void check_round_trip(const std::uint8_t* data, std::size_t size, Packet& packet) {
  std::uint8_t again[bytes];
  if (size != bytes || encode(packet, again, sizeof again) != bytes || std::memcmp(data, again, bytes) != 0) {
    std::fprintf(stderr, "decoded RDT datagram does not encode back to its bytes\n");
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace reldyn::robot;
  RdtRecord record;
  if (decode(data, size, record) == DecodeStatus::ok) {
    check_round_trip<RdtRecord, kRdtRecordBytes>(data, size, record);
    if (!wrench_from_counts(record.counts, RdtScale{}).allFinite()) std::abort();
  }
  RdtRequest request;
  if (decode(data, size, request) == DecodeStatus::ok) check_round_trip<RdtRequest, kRdtRequestBytes>(data, size, request);
  return 0;
}
