// The functions the real-time loop and the emulator call every cycle must not touch the heap:
// the counting hook (bench/allocation_counter.cpp, linked into this test) counts every malloc
// and operator new while they run, after construction and one warm-up pass.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "allocation_counter.hpp"
#include "reldyn/robot_io/fri_conversions.hpp"
#include "reldyn/robot_io/fri_packet.hpp"
#include "reldyn/robot_io/krc_state_machine.hpp"
#include "reldyn/robot_io/latency_histogram.hpp"
#include "reldyn/robot_io/rdt_packet.hpp"
#include "reldyn/robot_io/sequence_tracker.hpp"
#include "reldyn/robot_io/spsc_ring.hpp"
#include "reldyn/robot_io/udp_endpoint.hpp"
#include "reldyn/robot_io/watchdog.hpp"
#include "robot/fri_samples.hpp"
#include "robot/watchdog_samples.hpp"

namespace reldyn::testing {
namespace {

using namespace reldyn::robot;

// Runs `pass` twice (warm-up, then counted) and returns the allocations of the second pass.
template <class Pass>
std::uint64_t allocations_of(Pass pass) {
  pass();
  const std::uint64_t before = bench::allocation_count();
  pass();
  return bench::allocation_count() - before;
}

TEST(RobotNoAllocation, CounterSeesAllocations) {
  EXPECT_GE(allocations_of([] { std::vector<int> v(100); v[1] = 2; }), 1u);
}

TEST(RobotNoAllocation, Codecs) {
  const FriMeasurement measurement = sample_measurement();
  const FriCommand command = sample_command();
  std::uint8_t buffer[1024];
  FriMeasurement m;
  FriCommand c;
  RdtRecord record;
  RdtRequest request;
  int ok = 0;
  EXPECT_EQ(allocations_of([&] {
              for (int i = 0; i < 1000; ++i) {
                ok += decode(buffer, encode(measurement, buffer, sizeof buffer), m) == DecodeStatus::ok;
                ok += decode(buffer, encode(command, buffer, sizeof buffer), c) == DecodeStatus::ok;
                ok += decode(buffer, 100, m) != DecodeStatus::ok;  // the rejected path too
                std::memset(buffer + 300, 0xff, 4);  // a NaN joint damping
                ok += decode(buffer, kFriCommandBytes, c) == DecodeStatus::non_finite;
                ok += decode(buffer, encode(RdtRecord{}, buffer, sizeof buffer), record) == DecodeStatus::ok;
                ok += decode(buffer, encode(RdtRequest{}, buffer, sizeof buffer), request) == DecodeStatus::ok;
                const Vector6 w = wrench_from_counts(record.counts, RdtScale{});
                ok += counts_from_wrench(w, RdtScale{})[0] == 0;
              }
            }),
            0u);
  EXPECT_EQ(ok, 2 * 1000 * 7);
}

TEST(RobotNoAllocation, Conversions) {
  const FriMeasurement measurement = sample_measurement();
  double sink = 0.0;
  EXPECT_EQ(allocations_of([&] {
              for (int i = 0; i < 1000; ++i) {
                const Matrix7 mass = matrix_from_fri(measurement.data.mass_matrix);
                const Jacobian67 j = jacobian_from_fri(measurement.data.jacobian);
                const Joint7 q = joints_from_fri(measurement.data.measured_joint_position);
                const Pose pose = pose_from_fri(measurement.data.measured_frame);
                FriCommand command;
                command.joint_torque = fri_from_joints(mass * q);
                command.tcp_wrench = fri_from_vector(j * q);
                sink += command.joint_torque[0] + pose.position[0];
              }
            }),
            0u);
  EXPECT_NE(sink, 0.0);
}

TEST(RobotNoAllocation, EndpointReceiveAndSend) {
  const Ipv4Endpoint loopback = parse_ipv4_endpoint("127.0.0.1");
  UdpEndpoint a({loopback, {loopback}, 2048});
  UdpEndpoint b({loopback, {loopback}, 2048});
  UdpEndpoint stranger({loopback, {loopback}, 2048});
  UdpEndpoint c({loopback, {b.local()}, 2048});  // accepts only b
  std::uint8_t packet[kFriMeasurementBytes];
  encode(sample_measurement(), packet, sizeof packet);
  Datagram d;
  FriMeasurement m;
  int received = 0;
  EXPECT_EQ(allocations_of([&] {
              for (int i = 0; i < 200; ++i) {
                a.send(b.local(), packet, sizeof packet);
                received += b.receive(1'000'000'000, d) && decode(d.data, d.size, m) == DecodeStatus::ok;
                stranger.send(c.local(), packet, sizeof packet);  // dropped on the way
                b.send(c.local(), packet, 10);
                received += c.receive(1'000'000'000, d);
                if (decode(d.data, d.size, m) != DecodeStatus::ok) c.count_malformed(DecodeStatus::truncated);
              }
              received += a.receive(0, d);  // nothing queued: the timeout path
            }),
            0u);
  EXPECT_EQ(received, 2 * 200 * 2);
  EXPECT_EQ(c.counters().dropped_unknown_peer, 400u);
}

struct LogRecord {
  double time;
  double torque[14];
};

TEST(RobotNoAllocation, RingHistogramSequenceWatchdogAndKrc) {
  SpscRing<LogRecord> ring(64);
  LatencyHistogram histogram;
  FriSequenceTracker tracker;
  KrcStateMachine krc{KrcConfig{}};
  WatchdogConfig config = lwr_watchdog_config();
  config.ramp_down_s = 0.05;
  Watchdog warm_up(config), counted(config);  // one per pass: each goes monitor → stopped
  Watchdog* watchdogs[2] = {&warm_up, &counted};
  std::size_t pass = 0;
  EXPECT_EQ(allocations_of([&] {
              Watchdog& watchdog = *watchdogs[pass++];
              LogRecord record{};
              for (int i = 0; i < 1000; ++i) {
                const double t = 0.008 * i;
                record.time = t;
                if (!ring.try_push(record)) ring.try_pop(record);  // full after 64: overflow path too
                histogram.add(i * 1013);
                tracker.on_measurement({static_cast<std::uint16_t>(i * 3 % 65536), 0});
                tracker.answer_header();
                const KrcCycle& cycle = krc.begin_cycle(t);
                krc.on_command({static_cast<std::uint16_t>(i), cycle.header.send_sequence}, t + 0.001);
                const FriInterfaceState state = krc.interface_state(t);
                record.torque[0] = state.answer_rate;
                WatchdogInput in = healthy_input(t);
                if (i > 400) in.arms[1].measurement_age_cycles = i - 400;  // a fault, a ramp, a stop
                watchdog.update(in);
              }
              record.torque[1] = static_cast<double>(histogram.summary().p99);
            }),
            0u);
  EXPECT_EQ(counted.output().state, WatchdogState::stopped);
  EXPECT_TRUE(counted.output().fault);
  EXPECT_GT(ring.overflows(), 0u);
}

}  // namespace
}  // namespace reldyn::testing
