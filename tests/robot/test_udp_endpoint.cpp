// UdpEndpoint on 127.0.0.1 only, with ephemeral ports; every wait is bounded.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "reldyn/core/error.hpp"
#include "reldyn/robot_io/monotonic_clock.hpp"
#include "reldyn/robot_io/udp_endpoint.hpp"

namespace reldyn::testing {
namespace {

using namespace reldyn::robot;

constexpr std::int64_t kMs = 1'000'000;
const Ipv4Endpoint kLoopback = parse_ipv4_endpoint("127.0.0.1");

// An endpoint on 127.0.0.1 with an ephemeral port, accepting the given peers.
UdpEndpointConfig loopback(std::vector<Ipv4Endpoint> peers, std::size_t max_bytes = 2048) {
  return {kLoopback, std::move(peers), max_bytes};
}

// A sender on its own ephemeral port (it accepts nothing it does not need).
struct Sender {
  UdpEndpoint endpoint{loopback({parse_ipv4_endpoint("127.0.0.1:9")})};
  bool send(const UdpEndpoint& to, const std::string& text) {
    return endpoint.send(to.local(), reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
  }
};

std::string text_of(const Datagram& d) { return std::string(reinterpret_cast<const char*>(d.data), d.size); }

TEST(UdpEndpoint, ParsesAndPrintsEndpoints) {
  const Ipv4Endpoint krc = parse_ipv4_endpoint("192.168.10.20:49938");
  EXPECT_EQ(krc.address, 0xc0a80a14u);
  EXPECT_EQ(krc.port, 49938);
  EXPECT_EQ(to_string(krc), "192.168.10.20:49938");
  EXPECT_EQ(parse_ipv4_endpoint("10.0.0.1").port, 0);
  for (const char* bad : {"", "localhost:1", "1.2.3:4", "1.2.3.4:", "1.2.3.4:65536", "1.2.3.4:12a", "1.2.3.4:-1",
                          "256.1.1.1:1", "1.2.3.4:1:2"}) {
    try {
      parse_ipv4_endpoint(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("'") + bad + "'"), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  }
}

TEST(UdpEndpoint, PeerFilters) {
  const Ipv4Endpoint source = parse_ipv4_endpoint("10.0.0.5:3000");
  EXPECT_TRUE(matches(parse_ipv4_endpoint("10.0.0.5:3000"), source));
  EXPECT_TRUE(matches(parse_ipv4_endpoint("10.0.0.5"), source));  // address only
  EXPECT_FALSE(matches(parse_ipv4_endpoint("10.0.0.5:3001"), source));
  EXPECT_FALSE(matches(parse_ipv4_endpoint("10.0.0.6"), source));
}

TEST(UdpEndpoint, AcceptsTheConfiguredPeerAndDropsOthers) {
  Sender known, unknown;
  UdpEndpoint receiver(loopback({known.endpoint.local()}));
  ASSERT_TRUE(unknown.send(receiver, "intruder"));
  ASSERT_TRUE(known.send(receiver, "hello"));
  Datagram d;
  const std::int64_t before = monotonic_ns();
  ASSERT_TRUE(receiver.receive(1000 * kMs, d));
  EXPECT_EQ(text_of(d), "hello");  // the intruder's datagram, sent first, was skipped
  EXPECT_EQ(d.source, known.endpoint.local());
  EXPECT_GE(d.received_ns, before);
  EXPECT_LE(d.received_ns, monotonic_ns());
  const EndpointCounters& c = receiver.counters();
  EXPECT_EQ(c.received, 2u);
  EXPECT_EQ(c.accepted, 1u);
  EXPECT_EQ(c.dropped_unknown_peer, 1u);
  EXPECT_EQ(known.endpoint.counters().sent, 1u);
}

TEST(UdpEndpoint, AddressOnlyPeerAcceptsAnyPortOfThatAddress) {
  Sender a, b;
  UdpEndpoint receiver(loopback({kLoopback}));
  ASSERT_TRUE(a.send(receiver, "a"));
  ASSERT_TRUE(b.send(receiver, "b"));
  Datagram d;
  ASSERT_TRUE(receiver.receive(1000 * kMs, d));
  EXPECT_EQ(text_of(d), "a");
  ASSERT_TRUE(receiver.receive(1000 * kMs, d));
  EXPECT_EQ(text_of(d), "b");
  EXPECT_EQ(receiver.counters().dropped_unknown_peer, 0u);
}

TEST(UdpEndpoint, OtherAddressIsDropped) {
  Sender s;
  UdpEndpoint receiver(loopback({parse_ipv4_endpoint("10.11.12.13")}));  // never contacted
  ASSERT_TRUE(s.send(receiver, "x"));
  Datagram d;
  EXPECT_FALSE(receiver.receive(100 * kMs, d));
  EXPECT_EQ(receiver.counters().received, 1u);
  EXPECT_EQ(receiver.counters().dropped_unknown_peer, 1u);
  EXPECT_EQ(receiver.counters().accepted, 0u);
}

TEST(UdpEndpoint, OversizedDatagramIsCountedAsMalformed) {
  Sender s;
  UdpEndpoint receiver(loopback({s.endpoint.local()}, 16));
  ASSERT_TRUE(s.send(receiver, std::string(17, 'x')));
  ASSERT_TRUE(s.send(receiver, std::string(16, 'y')));
  Datagram d;
  ASSERT_TRUE(receiver.receive(1000 * kMs, d));
  EXPECT_EQ(text_of(d), std::string(16, 'y'));
  EXPECT_EQ(receiver.counters().malformed[static_cast<std::size_t>(DecodeStatus::oversized)], 1u);
  EXPECT_EQ(receiver.counters().accepted, 1u);
}

TEST(UdpEndpoint, CountsMalformedByReason) {
  UdpEndpoint e(loopback({kLoopback}));
  e.count_malformed(DecodeStatus::wrong_id);
  e.count_malformed(DecodeStatus::wrong_id);
  e.count_malformed(DecodeStatus::non_finite);
  e.count_malformed(DecodeStatus::ok);  // not a malformation
  const auto& m = e.counters().malformed;
  EXPECT_EQ(m[static_cast<std::size_t>(DecodeStatus::wrong_id)], 2u);
  EXPECT_EQ(m[static_cast<std::size_t>(DecodeStatus::non_finite)], 1u);
  EXPECT_EQ(m[static_cast<std::size_t>(DecodeStatus::ok)], 0u);
}

TEST(UdpEndpoint, TimesOutWhenNothingArrives) {
  UdpEndpoint e(loopback({kLoopback}));
  Datagram d;
  const std::int64_t start = monotonic_ns();
  EXPECT_FALSE(e.receive(30 * kMs, d));
  const std::int64_t waited = monotonic_ns() - start;
  EXPECT_GE(waited, 30 * kMs);
  EXPECT_LT(waited, 5000 * kMs);  // bounded; the machine may be busy
  EXPECT_FALSE(e.receive(0, d));  // a zero timeout only looks
}

TEST(UdpEndpoint, AFloodFromAnUnknownPeerDoesNotHoldTheCaller) {
  Sender flood;
  UdpEndpoint receiver(loopback({parse_ipv4_endpoint("127.0.0.1:9")}));
  for (int i = 0; i < 300; ++i) ASSERT_TRUE(flood.send(receiver, "junk"));
  Datagram d;
  EXPECT_FALSE(receiver.receive(0, d));
  EXPECT_GE(receiver.counters().dropped_unknown_peer, 60u);  // it skips a bounded number, then returns
  EXPECT_LT(receiver.counters().dropped_unknown_peer, 300u);
}

TEST(UdpEndpoint, ConfigurationErrorsAreOneLine) {
  UdpEndpoint first(loopback({kLoopback}));
  UdpEndpointConfig taken = loopback({kLoopback});
  taken.local = first.local();
  for (const UdpEndpointConfig& config : {taken, loopback({}), loopback({kLoopback}, 0)}) {
    try {
      UdpEndpoint e(config);
      ADD_FAILURE() << "constructed";
    } catch (const Error& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.find('\n'), std::string::npos);
      EXPECT_NE(message.find("udp 127.0.0.1:"), std::string::npos) << message;
    }
  }
}

}  // namespace
}  // namespace reldyn::testing
