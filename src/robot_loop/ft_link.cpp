#include "ft_link.hpp"

#include "reldyn/robot_io/monotonic_clock.hpp"

namespace reldyn::robot {

namespace {

constexpr std::int64_t kRetryNs = 500'000'000;  // a stream that has not (re)started in 0.5 s is asked again

}  // namespace

FtLink::FtLink(const FtLinkConfig& config)
    : config_(config), endpoint_(UdpEndpointConfig{config.local, {config.sensor}, 2048}) {
  validate(config_.scale);
}

void FtLink::request(RdtCommand command) {
  std::uint8_t bytes[kRdtRequestBytes];
  const std::size_t size = encode(RdtRequest{command, 0}, bytes, sizeof bytes);
  endpoint_.send(config_.sensor, bytes, size);
}

void FtLink::keep_streaming(std::int64_t now_ns) {
  const bool flowing = samples_ > 0 && now_ns - received_ns_ < kRetryNs;
  if (flowing || (requested_ns_ != 0 && now_ns - requested_ns_ < kRetryNs)) return;
  request(RdtCommand::start_realtime);
  requested_ns_ = now_ns;
}

void FtLink::stop_streaming() { request(RdtCommand::stop_streaming); }

Received FtLink::receive() {
  Datagram datagram;
  const bool got = endpoint_.receive(0, datagram);
  rejections_.note_oversized(endpoint_);
  if (!got) return Received::nothing;
  RdtRecord record;
  const DecodeStatus status = decode(datagram.data, datagram.size, record);
  if (status != DecodeStatus::ok) {
    endpoint_.count_malformed(status);
    rejections_.reject(describe(status));
    return Received::dropped;
  }
  rejections_.accept();
  const Vector6 wrench = wrench_from_counts(record.counts, config_.scale);
  reading_.force = wrench.head<3>();
  reading_.torque = wrench.tail<3>();
  status_ = record.status;
  received_ns_ = datagram.received_ns;
  ++samples_;
  return Received::data;
}

}  // namespace reldyn::robot
