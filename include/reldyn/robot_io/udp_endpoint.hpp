/// @file
/// A UDP socket bound to one local IPv4 address and port that accepts datagrams only from the
/// peers its configuration names; anything else is read, dropped and counted. Non-blocking, with
/// waits through ppoll on CLOCK_MONOTONIC deadlines. After construction, receive and send do not
/// allocate: the receive buffer is preallocated and datagrams are handed out as views into it.
/// One thread uses an endpoint (the counters are plain integers).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "reldyn/robot_io/decode_status.hpp"

namespace reldyn::robot {

struct Ipv4Endpoint {
  std::uint32_t address = 0;  ///< host byte order; 0 = any local address (for binding)
  std::uint16_t port = 0;     ///< 0: any port (peer filter), an ephemeral port (binding)
  bool operator==(const Ipv4Endpoint& other) const { return address == other.address && port == other.port; }
};

/// "192.168.0.10:49938", or "192.168.0.10" for port 0. Numeric IPv4 only; throws reldyn::Error
/// naming the text otherwise.
Ipv4Endpoint parse_ipv4_endpoint(const std::string& text);
std::string to_string(const Ipv4Endpoint& endpoint);  ///< "192.168.0.10:49938"

/// A peer filter matches a source with its address and, unless the filter's port is 0, its port.
bool matches(const Ipv4Endpoint& filter, const Ipv4Endpoint& source);

struct UdpEndpointConfig {
  Ipv4Endpoint local;                ///< where to bind
  std::vector<Ipv4Endpoint> peers;   ///< accepted sources (at least one)
  std::size_t max_datagram_bytes = 2048;  ///< longer datagrams are dropped as `oversized`
};

struct EndpointCounters {
  std::uint64_t received = 0;              ///< datagrams read from the socket
  std::uint64_t accepted = 0;              ///< handed out by receive()
  std::uint64_t dropped_unknown_peer = 0;  ///< from a source no peer filter matches
  std::uint64_t receive_errors = 0;        ///< recvfrom failures other than "nothing to read"
  std::uint64_t sent = 0;
  std::uint64_t send_errors = 0;           ///< sendto failed or sent less (e.g. the buffer full)
  std::array<std::uint64_t, kDecodeStatusCount> malformed{};  ///< by DecodeStatus; [ok] stays 0
};

/// A received datagram: a view into the endpoint's buffer, valid until the next receive().
struct Datagram {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
  Ipv4Endpoint source;
  std::int64_t received_ns = 0;  ///< monotonic_ns() right after it was read
};

class UdpEndpoint;

/// Waits up to `timeout_ns` until one of `count` endpoints (at most kMaxWaitEndpoints) has a
/// datagram queued, or a signal arrives: one thread serving several sockets then drains each
/// with receive(0). False on timeout or signal. No allocation.
inline constexpr std::size_t kMaxWaitEndpoints = 8;
bool wait_readable(UdpEndpoint* const* endpoints, std::size_t count, std::int64_t timeout_ns);

class UdpEndpoint {
 public:
  /// Opens and binds the socket; throws reldyn::Error (one line) on a bad configuration or when
  /// the address cannot be bound.
  explicit UdpEndpoint(const UdpEndpointConfig& config);
  ~UdpEndpoint();
  UdpEndpoint(const UdpEndpoint&) = delete;
  UdpEndpoint& operator=(const UdpEndpoint&) = delete;

  /// Waits up to `timeout_ns` (0: only what is already queued) for a datagram from a configured
  /// peer; datagrams from others, or too long, are dropped and counted on the way. False on timeout.
  bool receive(std::int64_t timeout_ns, Datagram& out);
  /// Sends without blocking; false (and counted) when the kernel did not take all of it.
  bool send(const Ipv4Endpoint& destination, const std::uint8_t* data, std::size_t size);

  /// The decoder's verdict on an accepted datagram it rejected.
  void count_malformed(DecodeStatus status);

  const EndpointCounters& counters() const { return counters_; }
  Ipv4Endpoint local() const { return local_; }  // with the bound port when configured as 0

 private:
  enum class ReadResult { accepted, dropped, empty };
  ReadResult read_one(Datagram& out);
  bool allowed(const Ipv4Endpoint& source) const;

  friend bool wait_readable(UdpEndpoint* const* endpoints, std::size_t count, std::int64_t timeout_ns);
  int fd_ = -1;
  Ipv4Endpoint local_;
  std::vector<Ipv4Endpoint> peers_;
  std::vector<std::uint8_t> buffer_;
  EndpointCounters counters_;
};

}  // namespace reldyn::robot
