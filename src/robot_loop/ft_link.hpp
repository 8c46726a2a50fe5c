// The ATI Net F/T over RDT as the robot loop sees it: asks the sensor to stream, keeps its newest
// record in N and N·m (sensor frame, the wrench the environment applies to the tool, as the
// controller's raw input wants it) and counts records. Used by one thread; no allocation after
// construction. Internal to reldyn_robot_loop.
#pragma once

#include <cstdint>

#include "arm_link.hpp"
#include "reldyn/control/hybrid_controller.hpp"
#include "reldyn/robot_loop/robot_config.hpp"

namespace reldyn::robot {

class FtLink {
 public:
  explicit FtLink(const FtLinkConfig& config);

  // Asks for endless real-time streaming, again every `retry_ns` while no record arrives (the
  // request is one UDP datagram and may be lost; a sensor that restarted needs it again).
  void keep_streaming(std::int64_t now_ns);
  // Asks the sensor to stop streaming (at the end of a run).
  void stop_streaming();
  // Reads one queued datagram; a record becomes the newest reading, anything else is counted,
  // noted as a rejection and dropped.
  Received receive();

  UdpEndpoint& endpoint() { return endpoint_; }
  const UdpEndpoint& endpoint() const { return endpoint_; }
  bool has_sample() const { return samples_ > 0; }
  const reldyn::FtReading& reading() const { return reading_; }  // the controller's raw F/T input
  std::uint32_t status() const { return status_; }
  std::int64_t received_ns() const { return received_ns_; }
  std::uint64_t samples() const { return samples_; }
  const Rejections& rejections() const { return rejections_; }

 private:
  void request(RdtCommand command);

  FtLinkConfig config_;
  UdpEndpoint endpoint_;
  reldyn::FtReading reading_;
  std::uint32_t status_ = 0;
  std::int64_t received_ns_ = 0, requested_ns_ = 0;
  std::uint64_t samples_ = 0;
  Rejections rejections_;
};

}  // namespace reldyn::robot
