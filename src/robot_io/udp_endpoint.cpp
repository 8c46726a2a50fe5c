#include "reldyn/robot_io/udp_endpoint.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "reldyn/core/error.hpp"
#include "reldyn/robot_io/monotonic_clock.hpp"

namespace reldyn::robot {

namespace {

sockaddr_in to_sockaddr(const Ipv4Endpoint& endpoint) {
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(endpoint.address);
  address.sin_port = htons(endpoint.port);
  return address;
}

Ipv4Endpoint from_sockaddr(const sockaddr_in& address) {
  return {ntohl(address.sin_addr.s_addr), ntohs(address.sin_port)};
}

[[noreturn]] void fail_socket(const std::string& what, const Ipv4Endpoint& local) {
  throw Error("udp " + to_string(local) + ": " + what + ": " + std::strerror(errno));
}

}  // namespace

Ipv4Endpoint parse_ipv4_endpoint(const std::string& text) {
  const auto fail = [&](const char* why) -> Ipv4Endpoint {
    throw Error("bad IPv4 endpoint '" + text + "': " + why + " (expected A.B.C.D or A.B.C.D:PORT)");
  };
  const std::size_t colon = text.find(':');
  const std::string host = text.substr(0, colon);
  in_addr address{};
  if (inet_pton(AF_INET, host.c_str(), &address) != 1) return fail("not a numeric IPv4 address");
  Ipv4Endpoint endpoint{ntohl(address.s_addr), 0};
  if (colon == std::string::npos) return endpoint;
  const std::string port = text.substr(colon + 1);
  if (port.empty() || port.size() > 5 || !std::all_of(port.begin(), port.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return fail("port is not a number");
  const unsigned long value = std::stoul(port);
  if (value > 65535) return fail("port beyond 65535");
  endpoint.port = static_cast<std::uint16_t>(value);
  return endpoint;
}

std::string to_string(const Ipv4Endpoint& endpoint) {
  const std::uint32_t a = endpoint.address;
  return std::to_string(a >> 24) + "." + std::to_string((a >> 16) & 0xff) + "." + std::to_string((a >> 8) & 0xff) + "." +
         std::to_string(a & 0xff) + ":" + std::to_string(endpoint.port);
}

bool matches(const Ipv4Endpoint& filter, const Ipv4Endpoint& source) {
  return filter.address == source.address && (filter.port == 0 || filter.port == source.port);
}

UdpEndpoint::UdpEndpoint(const UdpEndpointConfig& config)
    : local_(config.local), peers_(config.peers), buffer_(config.max_datagram_bytes) {
  if (peers_.empty()) throw Error("udp " + to_string(local_) + ": no peer configured (every datagram would be dropped)");
  if (buffer_.empty()) throw Error("udp " + to_string(local_) + ": max_datagram_bytes must be positive");
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) fail_socket("socket", local_);
  const sockaddr_in address = to_sockaddr(local_);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    const int saved = errno;
    ::close(fd_);
    errno = saved;
    fail_socket("cannot bind", local_);
  }
  sockaddr_in bound{};
  socklen_t length = sizeof bound;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &length);
  local_ = from_sockaddr(bound);
}

UdpEndpoint::~UdpEndpoint() { ::close(fd_); }

bool UdpEndpoint::allowed(const Ipv4Endpoint& source) const {
  for (const Ipv4Endpoint& peer : peers_)
    if (matches(peer, source)) return true;
  return false;
}

UdpEndpoint::ReadResult UdpEndpoint::read_one(Datagram& out) {
  sockaddr_in source{};
  socklen_t length = sizeof source;
  // MSG_TRUNC: the return value is the datagram's real length, so an oversized one is noticed.
  const ssize_t n = ::recvfrom(fd_, buffer_.data(), buffer_.size(), MSG_TRUNC,
                               reinterpret_cast<sockaddr*>(&source), &length);
  if (n < 0) {
    if (errno == EINTR) return ReadResult::dropped;  // read again
    if (errno != EAGAIN && errno != EWOULDBLOCK) ++counters_.receive_errors;
    return ReadResult::empty;  // wait in ppoll: a persistent error cannot spin the caller
  }
  ++counters_.received;
  const Ipv4Endpoint from = from_sockaddr(source);
  if (!allowed(from)) {
    ++counters_.dropped_unknown_peer;
    return ReadResult::dropped;
  }
  if (static_cast<std::size_t>(n) > buffer_.size()) {
    count_malformed(DecodeStatus::oversized);
    return ReadResult::dropped;
  }
  ++counters_.accepted;
  out = {buffer_.data(), static_cast<std::size_t>(n), from, monotonic_ns()};
  return ReadResult::accepted;
}

bool UdpEndpoint::receive(std::int64_t timeout_ns, Datagram& out) {
  const std::int64_t deadline = monotonic_ns() + std::max<std::int64_t>(timeout_ns, 0);
  // Dropped datagrams are read on past the deadline only this many times: a flood from an
  // unknown source cannot hold the caller, and a zero timeout still skips a few of them.
  int reads_past_deadline = 64;
  for (;;) {
    const ReadResult result = read_one(out);
    if (result == ReadResult::accepted) return true;
    const std::int64_t remaining = deadline - monotonic_ns();
    if (result == ReadResult::dropped) {
      if (remaining > 0 || --reads_past_deadline > 0) continue;
      return false;
    }
    if (remaining <= 0) return false;
    pollfd wait{fd_, POLLIN, 0};
    const timespec timeout{static_cast<time_t>(remaining / 1'000'000'000), static_cast<long>(remaining % 1'000'000'000)};
    ::ppoll(&wait, 1, &timeout, nullptr);
  }
}

bool UdpEndpoint::send(const Ipv4Endpoint& destination, const std::uint8_t* data, std::size_t size) {
  const sockaddr_in address = to_sockaddr(destination);
  const ssize_t n = ::sendto(fd_, data, size, MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&address), sizeof address);
  if (n < 0 || static_cast<std::size_t>(n) != size) {
    ++counters_.send_errors;
    return false;
  }
  ++counters_.sent;
  return true;
}

bool wait_readable(UdpEndpoint* const* endpoints, std::size_t count, std::int64_t timeout_ns) {
  if (count > kMaxWaitEndpoints) throw Error("udp: waiting on more than " + std::to_string(kMaxWaitEndpoints) + " endpoints at once");
  pollfd wait[kMaxWaitEndpoints];
  for (std::size_t i = 0; i < count; ++i) wait[i] = {endpoints[i]->fd_, POLLIN, 0};
  const std::int64_t t = std::max<std::int64_t>(timeout_ns, 0);
  const timespec timeout{static_cast<time_t>(t / 1'000'000'000), static_cast<long>(t % 1'000'000'000)};
  return ::ppoll(wait, count, &timeout, nullptr) > 0;
}

void UdpEndpoint::count_malformed(DecodeStatus status) {
  const auto index = static_cast<std::size_t>(status);
  if (status != DecodeStatus::ok && index < kDecodeStatusCount) ++counters_.malformed[index];
}

}  // namespace reldyn::robot
