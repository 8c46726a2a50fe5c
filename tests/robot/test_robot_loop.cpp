// The robot loop against scripted KRCs and a scripted sensor on 127.0.0.1 (robot_rig.hpp): when
// it commands, how it stops, what it counts, and that serving a cycle never touches the heap.
#include <gtest/gtest.h>

#include <unistd.h>

#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "allocation_counter.hpp"
#include "arm_link.hpp"
#include "excitation_player.hpp"
#include "robot/robot_rig.hpp"

namespace reldyn::testing {
namespace {

using namespace reldyn::robot;

double max_abs(const FriJoints& values) {
  double m = 0.0;
  for (float v : values) m = std::max(m, std::abs(static_cast<double>(v)));
  return m;
}

// Cycles until the watchdog is commanding and the ramp up is over.
void start_commanding(RobotRig& rig) {
  for (int i = 0; i < 500 && rig.state() != WatchdogState::commanding; ++i) rig.cycle();
  ASSERT_EQ(rig.state(), WatchdogState::commanding) << rig.loop.watchdog().output().reason;
  rig.run(30);  // 60 ms: past the 20 ms ramp up
}

TEST(VelocityEstimator, DifferencesOverTheKrcSampleInterval) {
  VelocityEstimator plain(0.008, 0.0);
  Joint7 q = Joint7::Zero();
  plain.add(q, 1);
  EXPECT_EQ(plain.velocity(), Joint7::Zero());
  q(2) = 0.004;
  plain.add(q, 1);
  EXPECT_NEAR(plain.velocity()(2), 0.5, 1e-12);
  q(2) = 0.012;  // one packet lost: two cycles since the last sample
  plain.add(q, 2);
  EXPECT_NEAR(plain.velocity()(2), 0.5, 1e-12);

  VelocityEstimator smoothed(0.008, 5.0);  // α = 1 − exp(−2π · 5 · 0.008) = 0.2222
  Joint7 p = Joint7::Zero();
  smoothed.add(p, 1);
  p(0) = 0.008;
  smoothed.add(p, 1);
  EXPECT_NEAR(smoothed.velocity()(0), 1.0 - std::exp(-2 * M_PI * 5 * 0.008), 1e-12);
}

// velocity_estimate: second_order on the robot: exact for a constant acceleration, also across a
// lost packet (unequal intervals), where the backward difference lags by half an interval.
TEST(VelocityEstimator, SecondOrderIsExactForAConstantAcceleration) {
  const double T = 0.008, a = 3.0, v0 = 0.2;
  VelocityEstimator second(T, 0.0, true), plain(T, 0.0);
  const auto position = [&](double t) { return v0 * t + 0.5 * a * t * t; };
  int k = 0;
  for (const int steps : {1, 1, 1, 2, 1, 3, 1}) {
    k += steps;
    Joint7 q = Joint7::Zero();
    q(4) = position(k * T);
    second.add(q, steps);
    plain.add(q, steps);
  }
  EXPECT_NEAR(second.velocity()(4), v0 + a * k * T, 1e-9);
  EXPECT_GT(std::abs(plain.velocity()(4) - (v0 + a * k * T)), 0.5 * a * T * 0.99);
}

TEST(RobotLoop, CommandsOnlyOnceBothArmsAndTheSensorAreHealthy) {
  RobotRig rig;
  rig.arm_alive[1] = false;
  rig.run(50);
  for (int i = 0; i < 50 && !rig.answered[0]; ++i) rig.cycle();  // a cycle the machine did not hold up
  EXPECT_EQ(rig.state(), WatchdogState::monitor);
  EXPECT_STREQ(rig.loop.watchdog().output().reason, "arm B: no measurement yet");
  ASSERT_TRUE(rig.answered[0]);  // A is answered all the same, with zero torque
  EXPECT_EQ(max_abs(rig.answers[0].joint_torque), 0.0);
  EXPECT_GE(rig.sensor.start_requests, 1u);

  rig.arm_alive[1] = true;
  rig.krc[1]->measurement.interface.quality = FriQuality::bad;
  rig.run(20);
  EXPECT_EQ(rig.state(), WatchdogState::monitor);
  EXPECT_STREQ(rig.loop.watchdog().output().reason, "arm B: FRI quality bad, below ok");

  rig.krc[1]->measurement.interface.quality = FriQuality::ok;
  start_commanding(rig);
  for (int i = 0; i < 50 && !(rig.answered[0] && rig.answered[1]); ++i) rig.cycle();  // a cycle the machine did not hold up
  ASSERT_TRUE(rig.answered[0] && rig.answered[1]);
  for (const FriCommand& c : rig.answers) {
    EXPECT_EQ(c.flags, kFriCmdJointPosition | kFriCmdJointTorque | kFriCmdJointStiffness | kFriCmdJointDamping);
    EXPECT_EQ(c.joint_stiffness[0], 0.0f);
    EXPECT_FLOAT_EQ(c.joint_damping[6], 0.7f);
    EXPECT_EQ(c.krl.bools & 1, 0);
  }
  EXPECT_GT(max_abs(rig.answers[1].joint_torque), 0.01);  // the force target ramps up against a constant reading
}

TEST(RobotLoop, ADeadArmRampsTheTorquesToZeroAndStops) {
  RobotRig rig;
  start_commanding(rig);
  const double before = max_abs(rig.answers[0].joint_torque);
  ASSERT_GT(before, 0.0);
  rig.arm_alive[1] = false;
  const std::int64_t dead_ns = monotonic_ns();
  const std::int64_t limit_ns = rig.config.timing.max_measurement_age_cycles * 2'000'000LL;
  for (int i = 0; i < 500 && rig.state() == WatchdogState::commanding; ++i) rig.cycle();
  // An age beyond the limit is the fault: B's last measurement came at most a cycle before it died,
  // and the age is checked every cycle (the slack is a loaded machine holding the test up).
  const std::int64_t detected_ns = monotonic_ns() - dead_ns;
  EXPECT_GE(detected_ns, limit_ns - 2'000'000);
  EXPECT_LE(detected_ns, limit_ns + 3 * 2'000'000 + 100'000'000);
  std::vector<double> torque_A;  // A's answers while the ramp runs
  EXPECT_EQ(rig.state(), WatchdogState::ramping_down);
  EXPECT_TRUE(rig.loop.watchdog().output().fault);
  EXPECT_NE(std::string(rig.loop.watchdog().output().reason).find("arm B: no measurement for"), std::string::npos);
  while (rig.cycle()) {
    if (rig.answered[0]) torque_A.push_back(max_abs(rig.answers[0].joint_torque));
  }
  ASSERT_GE(torque_A.size(), 15u);  // 40 ms of ramp at 2 ms, then up to 100 ms of zero torque
  EXPECT_GT(torque_A.front(), 0.0);  // the ramp starts from the torques frozen at the fault
  for (std::size_t i = 1; i < torque_A.size(); ++i) EXPECT_LE(torque_A[i], torque_A[i - 1] + 1e-6) << i;
  EXPECT_EQ(torque_A.back(), 0.0);
  EXPECT_EQ(rig.answers[0].krl.bools & 1, 1);  // $FRI_FRM_BOOL[1]: stopped
  const RobotRunStatistics s = rig.loop.finish();
  EXPECT_TRUE(s.fault);
  EXPECT_NE(s.stopped_by.find("arm B: no measurement for"), std::string::npos);
  rig.sensor.read_requests();
  EXPECT_EQ(rig.sensor.stop_requests, 1u);
  EXPECT_EQ(rig.sensor.start_requests, 1u);
}

TEST(RobotLoop, AStaleSensorIsAFault) {
  RobotRig rig;
  start_commanding(rig);
  rig.sensor_alive = false;
  rig.run(80);  // 160 ms: beyond the 100 ms limit
  EXPECT_NE(rig.state(), WatchdogState::commanding);
  EXPECT_NE(std::string(rig.loop.watchdog().output().reason).find("F/T: newest sample"), std::string::npos);
}

TEST(RobotLoop, KrcLeavingCommandModeIsAFault) {
  RobotRig rig;
  start_commanding(rig);
  rig.krc[0]->measurement.interface.state = FriState::monitor;
  for (int i = 0; i < 20 && rig.state() == WatchdogState::commanding; ++i) rig.cycle();
  EXPECT_EQ(rig.state(), WatchdogState::ramping_down);
  EXPECT_STREQ(rig.loop.watchdog().output().reason, "arm A: KRC not in command mode (FRI state monitor)");
}

TEST(RobotLoop, MalformedDatagramsAreCountedAndIgnored) {
  RobotRig rig;
  start_commanding(rig);
  // From each KRC's own socket (an accepted peer): a command where a measurement belongs, a
  // truncated and an oversized measurement, a wrong packetSize field, a NaN, garbage.
  std::uint8_t good[kFriMeasurementBytes + 8];
  const std::size_t size = encode(rig.krc[0]->measurement, good, sizeof good);
  std::uint8_t command[kFriCommandBytes];
  const std::size_t command_size = encode(FriCommand{}, command, sizeof command);
  std::uint8_t bad_size[kFriMeasurementBytes], nan[kFriMeasurementBytes], garbage[500];
  std::memcpy(bad_size, good, size);
  bad_size[4] ^= 0x01;
  std::memcpy(nan, good, size);
  std::memset(nan + 216, 0xff, 4);  // measured joint position 1
  for (std::size_t i = 0; i < sizeof garbage; ++i) garbage[i] = static_cast<std::uint8_t>(i * 37 + 11);
  for (int round = 0; round < 10; ++round) {
    for (const auto& k : rig.krc) {
      k->endpoint.send(k->robot_pc, command, command_size);
      k->endpoint.send(k->robot_pc, good, 100);
      k->endpoint.send(k->robot_pc, good, size + 4);
      k->endpoint.send(k->robot_pc, bad_size, size);
      k->endpoint.send(k->robot_pc, nan, size);
      k->endpoint.send(k->robot_pc, garbage, sizeof garbage);
    }
    rig.sensor.endpoint.send(rig.loop.ft().endpoint().local(), garbage, 7);
    rig.sensor.endpoint.send(rig.loop.ft().endpoint().local(), garbage, 40);
    rig.cycle();
  }
  rig.run(10);
  EXPECT_EQ(rig.state(), WatchdogState::commanding) << rig.loop.watchdog().output().reason;
  for (int a = 0; a < 2; ++a) {
    const EndpointCounters& c = rig.loop.link(a).endpoint().counters();
    EXPECT_EQ(c.malformed[static_cast<std::size_t>(DecodeStatus::wrong_id)], 20u);  // the command; the garbage's id
    EXPECT_EQ(c.malformed[static_cast<std::size_t>(DecodeStatus::truncated)], 10u);
    EXPECT_EQ(c.malformed[static_cast<std::size_t>(DecodeStatus::oversized)], 10u);
    EXPECT_EQ(c.malformed[static_cast<std::size_t>(DecodeStatus::wrong_size_field)], 10u);
    EXPECT_EQ(c.malformed[static_cast<std::size_t>(DecodeStatus::non_finite)], 10u);
  }
  const EndpointCounters& ft = rig.loop.ft().endpoint().counters();
  EXPECT_EQ(ft.malformed[static_cast<std::size_t>(DecodeStatus::truncated)], 10u);
  EXPECT_EQ(ft.malformed[static_cast<std::size_t>(DecodeStatus::oversized)], 10u);
}

// Every measurement B sends is rejected in one way: the stop says how, not only that none came.
struct RejectionCase {
  const char* name;
  Corruption corruption;
  const char* cause;
};

class RobotLoopRejection : public ::testing::TestWithParam<RejectionCase> {};

TEST_P(RobotLoopRejection, TheStopNamesTheLastRejectionsCause) {
  RobotRig rig;
  start_commanding(rig);
  rig.krc[1]->corrupt = GetParam().corruption;
  for (int i = 0; i < 500 && rig.state() == WatchdogState::commanding; ++i) rig.cycle();
  EXPECT_EQ(rig.state(), WatchdogState::ramping_down);
  EXPECT_TRUE(rig.loop.watchdog().output().fault);
  rig.run(500);
  const RobotRunStatistics s = rig.loop.finish();
  EXPECT_TRUE(s.fault);
  const std::string prefix = "arm B: no valid measurement for ";
  EXPECT_EQ(s.stopped_by.rfind(prefix, 0), 0u) << s.stopped_by;
  const std::string suffix = std::string(" datagrams rejected since, the last: ") + GetParam().cause;
  ASSERT_GE(s.stopped_by.size(), suffix.size());
  EXPECT_EQ(s.stopped_by.substr(s.stopped_by.size() - suffix.size()), suffix) << s.stopped_by;
  EXPECT_TRUE(s.never_answered.empty());
  EXPECT_FALSE(s.no_answer);
}

INSTANTIATE_TEST_SUITE_P(
    Causes, RobotLoopRejection,
    ::testing::Values(RejectionCase{"WrongId", Corruption::wrong_id, "wrong datagram id"},
                      RejectionCase{"ShortPacket", Corruption::short_packet, "short packet (truncated)"},
                      RejectionCase{"NonFinite", Corruption::non_finite, "non-finite value (NaN or infinite)"},
                      RejectionCase{"BadState", Corruption::bad_state,
                                    "bad state value (an FRI state, quality or control, or an RDT command, out of range)"},
                      RejectionCase{"Backwards", Corruption::backwards, "sequence counter ran backwards"}),
    [](const ::testing::TestParamInfo<RejectionCase>& p) { return std::string(p.param.name); });

TEST(RobotLoop, ACounterJumpingAheadIsCountedNotAFault) {
  RobotRig rig;
  start_commanding(rig);
  rig.krc[0]->next_step = 10;  // nine measurements skipped at once
  rig.run(20);
  rig.krc[0]->next_step = 3;   // two: a gap, not a jump
  rig.run(20);
  EXPECT_EQ(rig.state(), WatchdogState::commanding) << rig.loop.watchdog().output().reason;
  const RobotRunStatistics s = rig.loop.finish();
  EXPECT_EQ(s.arms[0].sequence.jumps, 1u);
  EXPECT_EQ(s.arms[0].sequence.largest_step, 10u);
  EXPECT_EQ(s.arms[0].sequence.lost, 9u + 2u);
  EXPECT_EQ(s.arms[1].sequence.jumps, 0u);
  EXPECT_EQ(s.arms[1].sequence.largest_step, 1u);
}

// Nothing answers: the wait ends at the duration (not the 5 s start timeout), the stop names
// every silent link and is not a fault.
TEST(RobotLoop, NoAnswerWaitsAtMostTheDurationAndNamesTheSilentLinks) {
  RobotRunOptions options;
  options.duration_s = 0.3;
  const std::int64_t begin_ns = monotonic_ns();  // before the loop's own start
  RobotRig rig(rig_config(), options);
  rig.arm_alive = {false, false};
  rig.sensor_alive = false;
  rig.run(5000);  // 10 s at most
  const double waited_s = 1e-9 * static_cast<double>(monotonic_ns() - begin_ns);
  EXPECT_GE(waited_s, 0.3);
  EXPECT_LT(waited_s, 2.5);  // far below the start timeout, with room for a loaded machine
  const RobotRunStatistics s = rig.loop.finish();
  EXPECT_TRUE(s.no_answer);
  EXPECT_FALSE(s.fault);
  EXPECT_EQ(s.signal, 0);
  EXPECT_EQ(s.never_answered, (std::vector<std::string>{"A", "B", "ft"}));
  EXPECT_EQ(s.task.samples, 0u);
  const auto local = [&](int arm) { return to_string(rig.loop.link(arm).endpoint().local()); };
  EXPECT_EQ(s.stopped_by, "no answer within 0.3 s from arm A (KRC 127.0.0.1 to " + local(0) + "), arm B (KRC 127.0.0.1 to " +
                              local(1) + ") and the F/T sensor (" + to_string(rig.sensor.endpoint.local()) + ")");
}

TEST(RobotLoop, NoAnswerFromOneArmNamesItAndTheSourcesDropped) {
  RobotConfig config = rig_config();
  config.timing.start_timeout_s = 0.5;
  config.arms[1].krc = parse_ipv4_endpoint("127.0.0.1:9");  // B's KRC sends from another port
  RobotRig rig(config);
  rig.run(500);
  const RobotRunStatistics s = rig.loop.finish();
  EXPECT_TRUE(s.no_answer);
  EXPECT_EQ(s.never_answered, (std::vector<std::string>{"B"}));
  const std::string expected = "no answer within 0.5 s from arm B (KRC 127.0.0.1:9 to " + to_string(rig.loop.link(1).endpoint().local()) + ") [";
  EXPECT_EQ(s.stopped_by.rfind(expected, 0), 0u) << s.stopped_by;
  EXPECT_NE(s.stopped_by.find(" datagrams from other sources dropped]"), std::string::npos) << s.stopped_by;
  EXPECT_GT(s.arms[0].cycles, 0u);  // A was answered all the while
}

TEST(RobotLoop, AnotherSourceIsDroppedAndCounted) {
  RobotConfig config = rig_config();
  config.arms[1].krc = parse_ipv4_endpoint("127.0.0.1:9");  // only that port of the KRC's host
  RobotRig rig(config);
  rig.run(20);
  EXPECT_FALSE(rig.loop.link(1).has_measurement());
  EXPECT_GE(rig.loop.link(1).endpoint().counters().dropped_unknown_peer, 15u);
  EXPECT_STREQ(rig.loop.watchdog().output().reason, "arm B: no measurement yet");
}

TEST(RobotLoop, TheDurationEndsTheRunNormally) {
  RobotRunOptions options;
  options.duration_s = 0.1;
  RobotRig rig(rig_config(), options);
  start_commanding(rig);
  const int cycles = rig.run(500);
  EXPECT_LT(cycles, 200);  // 0.1 s of commanding, the ramp and 0.1 s of linger at most
  const RobotRunStatistics s = rig.loop.finish();
  EXPECT_TRUE(s.stopped_by.empty()) << s.stopped_by;
  EXPECT_FALSE(s.fault);
  EXPECT_GE(s.commanded_s, 0.098);
  EXPECT_LE(s.commanded_s, 0.2);  // the stop is checked every cycle (and the machine may hold the test up)
  EXPECT_GT(s.arms[0].cycles, 50u);
  EXPECT_EQ(s.arms[0].sequence.lost, 0u);
}

TEST(RobotLoop, ASignalStopsLikeAStopRequest) {
  std::atomic<int> signal{0};
  RobotRunOptions options;
  options.signal = &signal;
  RobotRig rig(rig_config(), options);
  start_commanding(rig);
  signal = SIGINT;
  for (int i = 0; i < 20 && rig.state() == WatchdogState::commanding; ++i) rig.cycle();
  EXPECT_EQ(rig.state(), WatchdogState::ramping_down);
  EXPECT_FALSE(rig.loop.watchdog().output().fault);
  // Once stopped, a KRC that leaves command mode is released at once (no stop_timeout wait).
  rig.run(30);
  EXPECT_EQ(rig.state(), WatchdogState::stopped);
  for (auto& k : rig.krc) k->measurement.interface.state = FriState::monitor;
  EXPECT_LE(rig.run(100), 10);  // not the 50 cycles of stop_timeout_s
  const RobotRunStatistics s = rig.loop.finish();
  EXPECT_EQ(s.stopped_by, "interrupted (SIGINT)");
  EXPECT_EQ(s.signal, SIGINT);
  EXPECT_FALSE(s.fault);
}

TEST(RobotLoop, NotReadyInTimeIsAFault) {
  RobotConfig config = rig_config();
  config.timing.start_timeout_s = 0.3;  // all three links answer within: not the no-answer stop
  RobotRig rig(config);
  rig.krc[0]->measurement.robot.power = 0x3f;
  rig.run(500);
  const RobotRunStatistics s = rig.loop.finish();
  EXPECT_TRUE(s.fault);
  EXPECT_FALSE(s.no_answer);
  EXPECT_EQ(s.stopped_by, "not ready after 0.3 s: arm A: drives off (power bits 0x3f)");
}

TEST(RobotLoop, AnFriCycleOtherThanConfiguredStops) {
  RobotRig rig;
  rig.krc[1]->measurement.interface.measurement_period_s = 0.004f;
  rig.run(100);
  const RobotRunStatistics s = rig.loop.finish();
  EXPECT_TRUE(s.fault);
  EXPECT_EQ(s.stopped_by, "arm B: the KRC's FRI cycle is 4 ms, cycle_ms says 2");
}

TEST(RobotLoop, ADryRunNeverCommands) {
  RobotRunOptions options;
  options.dry_run = true;
  RobotRig rig(rig_config(), options);
  rig.run(20);
  rig.sensor.record.counts[1] = 5'000'000;  // someone pushes the sponge: 5 N after the bias was taken
  rig.run(80);
  EXPECT_EQ(rig.state(), WatchdogState::monitor);
  EXPECT_STREQ(rig.loop.watchdog().output().reason, "commanding not allowed (monitor only)");
  EXPECT_EQ(max_abs(rig.answers[1].joint_torque), 0.0);
  EXPECT_GT(rig.loop.controller().data().tau.cwiseAbs().maxCoeff(), 0.0);  // the controller runs all the same
}

TEST(RobotLoop, KrcTermsReplaceTheModelsInertiaAndGravity) {
  RobotConfig config = rig_config();
  config.arms[1].model = ModelSource::krc;
  RobotRig rig(config);
  FriRobotData& data = rig.krc[1]->measurement.data;
  for (float& m : data.mass_matrix) m *= 2.0f;  // a KRC whose model is twice as heavy
  for (float& g : data.gravity) g += 1.0f;
  start_commanding(rig);
  const HybridController& c = rig.loop.controller();
  Matrix7 expected = matrix_from_fri(data.mass_matrix);  // plus the drives' armature the configuration models
  const VectorX& armature = c.model().config().joint_armature;
  if (armature.size() == 14) expected.diagonal() += armature.tail<7>();
  EXPECT_TRUE(c.arm_B_terms().inertia.isApprox(expected, 1e-12));
  EXPECT_TRUE(c.arm_B_terms().gravity.isApprox(joints_from_fri(data.gravity), 1e-12));
  const Matrix7 model_inertia = matrix_from_fri(rig.krc[0]->measurement.data.mass_matrix);
  EXPECT_FALSE(c.arm_A_terms().inertia.isApprox(model_inertia * 2.0, 1e-3));  // A keeps reldyn's model
}

// chain_cleaning (its setup's path made absolute) with `from` replaced by `to`.
std::string scenario_with(const std::string& from, const std::string& to, const std::string& tag) {
  std::ifstream in(source_path("scenarios/chain_cleaning.yaml"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto put = [&text](const std::string& a, const std::string& b) {
    const std::size_t at = text.find(a);
    EXPECT_NE(at, std::string::npos) << a;
    if (at != std::string::npos) text.replace(at, a.size(), b);
  };
  put("setup: ../models/dual_lwr4.yaml", "setup: " + source_path("models/dual_lwr4.yaml"));
  put(from, to);
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("reldyn_rig_" + tag + "_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(path) << text;
  return path.string();
}

// chain_cleaning with its default configuration's collision_reaction set to `kind`.
std::string scenario_with_reaction(const std::string& kind) {
  return scenario_with("\n  default:\n", "\n  default:\n    collision_reaction: " + kind + "\n", "reaction");
}

// A person's force on A's still gripper as its joint torque sensors read it (msrJntTrq −= J_Aᵀ f):
// the hand's estimate reads f, and A's absolute target gives way along it at
// (|f| − kYieldDeadbandN) / yield_damping (the simulator's respond_to_external_forces); with
// yield_damping 0 it holds. The scripted KRCs do not move the arms: only the target moves.
void expect_the_hand_answered(bool yield) {
  RobotConfig config = rig_config();
  if (!yield) config.scenario_path = scenario_with("yield_damping: 50", "yield_damping: 0", "held");
  RobotRig rig(config);
  start_commanding(rig);
  rig.run(50);
  ASSERT_EQ(rig.state(), WatchdogState::commanding) << rig.loop.watchdog().output().reason;
  const Vector3 f_before = rig.loop.collision().hand().gripper_force();
  const Vector3 yield_before = rig.loop.yield_offset();
  const Vector3 f(0.0, 20.0, -8.0);  // A's base
  const VectorX torque = rig.loop.controller().arm_A_terms().jacobian.topRows<3>().transpose() * f;
  for (Eigen::Index i = 0; i < 7; ++i) rig.krc[0]->measurement.data.measured_torque[i] -= static_cast<float>(torque(i));
  rig.run(100);  // the observer settles (a 6.7 ms lag)
  const Vector3 f_after = rig.loop.collision().hand().gripper_force();
  std::printf("hand estimate before (%.3f, %.3f, %.3f), after (%.3f, %.3f, %.3f) N\n", f_before.x(), f_before.y(),
              f_before.z(), f_after.x(), f_after.y(), f_after.z());
  EXPECT_LT((f_after - f_before - f).norm(), 0.05 * f.norm());
  const Vector3 yield_start = rig.loop.yield_offset();
  const int cycles = rig.run(200);
  const Vector3 moved = rig.loop.yield_offset() - yield_start;
  if (!yield) {
    EXPECT_EQ(rig.loop.yield_offset(), Vector3::Zero());
    EXPECT_EQ(yield_before, Vector3::Zero());
    return;
  }
  // At most one measurement of A per 2 ms cycle; a loaded machine may lose some.
  const double expected = cycles * 0.002 * (f_after.norm() - experiment::kYieldDeadbandN) / 50.0;
  std::printf("yield over %d cycles: %.4f m (at most %.4f)\n", cycles, moved.norm(), expected);
  EXPECT_GT(moved.dot(f_after) / (moved.norm() * f_after.norm()), 0.999);
  EXPECT_LE(moved.norm(), 1.02 * expected);
  EXPECT_GE(moved.norm(), 0.5 * expected);
}

TEST(RobotLoop, AForceOnAsGripperMovesItsTargetWithAYieldDamping) { expect_the_hand_answered(true); }
TEST(RobotLoop, AForceOnAsGripperDoesNotMoveItsTargetWithoutOne) { expect_the_hand_answered(false); }

// A torque the still arm's model does not explain, stepping onto B's joint 4 (FRI msrJntTrq):
// the observer sees it, the detector raises the alarm on B, joint 4, and the configured reaction
// (stop: τ = −A k_d q̇ without g, zero for a still arm) replaces the controller's torques from
// that cycle on — without allocating.
TEST(RobotLoop, AnUnexplainedTorqueStepIsACollisionAndTheReactionTakesOver) {
  RobotConfig config = rig_config();
  config.scenario_path = scenario_with_reaction("stop");
  RobotRig rig(config);
  start_commanding(rig);
  rig.run(50);
  ASSERT_EQ(rig.state(), WatchdogState::commanding) << rig.loop.watchdog().output().reason;
  EXPECT_EQ(rig.loop.collision().statistics().alarms, 0);  // the static payload torque is not a collision
  EXPECT_GT(max_abs(rig.answers[1].joint_torque), 0.01);
  rig.krc[1]->measurement.data.measured_torque[3] += 20.0f;
  const std::uint64_t before = bench::allocation_count();
  // Within a few cycles; a test thread held up by a loaded machine delivers its measurements late
  // and in bursts (a gap pauses the detector while the observer restarts), hence up to 300.
  for (int i = 0; i < 300 && rig.loop.collision().statistics().alarms == 0; ++i) rig.cycle();
  rig.run(10);
  const std::uint64_t allocations = bench::allocation_count() - before;
  EXPECT_EQ(allocations, 0u);
  const CollisionStatistics c = rig.loop.collision().statistics();
  EXPECT_EQ(c.alarms, 1);
  EXPECT_EQ(c.arm, 1);
  EXPECT_EQ(c.joint, 4);
  EXPECT_EQ(rig.state(), WatchdogState::commanding);
  for (const FriCommand& answer : rig.answers) EXPECT_EQ(max_abs(answer.joint_torque), 0.0);
  const RobotRunStatistics s = rig.loop.finish();
  EXPECT_EQ(s.collision.reaction, "stop");
  EXPECT_GE(s.collision.reacted_s, s.collision.detected_s);
  EXPECT_LE(s.collision.reacted_s, s.collision.detected_s + 0.002);
}

TEST(RobotLoop, ServingACycleDoesNotAllocate) {
  RobotConfig config = rig_config();
  config.log_path = "/dev/null";  // the log writer's thread formats rows all the while
  config.arms[0].model = ModelSource::krc;
  RobotRig rig(config);
  start_commanding(rig);
  rig.run(20);
  const std::uint64_t before = bench::allocation_count();
  rig.run(100);
  const std::uint64_t allocations = bench::allocation_count() - before;
  EXPECT_EQ(rig.state(), WatchdogState::commanding);
  EXPECT_EQ(allocations, 0u);
}

// Both arms at their excitation's centre (q order).
VectorX excitation_centres(const DualArmSetup& setup) {
  VectorX q0(14);
  for (int a = 0; a < 2; ++a) {
    const auto model = make_arm_model(setup, a == 0 ? setup.arm_A : setup.arm_B, ArmBackend::fast);
    q0.segment<7>(7 * a) = identify::excitation_centre(model->info().limits);
  }
  return q0;
}

// --identify (excitation_player.hpp): hold, move and excitation through step() and record()
// allocate nothing, rows follow the KRC's sequence counter, and row k pairs msrJntPos of cycle k
// with the answer to cycle k − 1 plus FRI's gravity torques; a lost measurement is filled in and marked.
// One pass (no first pass): done once between_passes() (the fitting thread's work) took it.
TEST(ExcitationPlayer, RecordsByTheSequenceWithoutAllocating) {
  const DualArmSetup setup = load_dual_arm_setup(source_path("models/dual_lwr4.yaml"));
  RobotIdentificationOptions o;
  o.excitation.duration_s = 2.0;
  o.excitation.fade_s = 0.4;
  o.excitation.amplitude = 0.1;  // the arms below move little: a tracking error below the runaway's 0.2 rad
  o.first.duration_s = 0.0;
  const double cycle = 0.008;
  ExcitationPlayer player(setup, TipLoad{}, true, o, cycle, 0.1);
  const VectorX q0 = excitation_centres(setup);
  player.start(q0);
  constexpr int kLost = 400;  // arm B misses this measurement
  FriMeasurement m;
  JointValues tau{}, sent{};
  std::uint64_t allocations = 0;
  for (int i = 0; i < 2000 && !player.done(); ++i) {
    const auto seq = static_cast<std::uint16_t>(65200 + i);  // FRI's 16-bit counter wraps during the excitation
    const std::uint64_t before = bench::allocation_count();
    for (int arm = 0; arm < 2; ++arm) {
      if (arm == 1 && i == kLost) continue;
      const Joint7 q = q0.segment<7>(7 * arm) + Joint7::Constant(1e-5 * i);
      m.data.measured_joint_position = fri_from_joints(q);
      m.data.gravity = fri_from_joints(Joint7::Constant(2.0));
      player.step(arm, i * cycle, seq, q, Joint7::Zero(), tau);
      sent.fill(0.5 * i);
      player.record(arm, seq, m, Joint7::Zero(), sent);
    }
    allocations += bench::allocation_count() - before;
    player.between_passes();
  }
  EXPECT_EQ(allocations, 0u);
  ASSERT_TRUE(player.done());
  const RobotIdentificationRecord r = player.result();
  EXPECT_TRUE(r.complete);
  ASSERT_EQ(r.passes.size(), 1u);
  EXPECT_EQ(r.passes[0].outcome, "completed");
  EXPECT_EQ(r.missing_rows[0], 0u);
  EXPECT_EQ(r.missing_rows[1], 1u);
  const long rows = static_cast<long>(2.0 / cycle) + 1;  // the excitation's rows, less the first (no answer before it)
  for (int arm = 0; arm < 2; ++arm) {
    const identify::ArmRecording& rec = r.arms[static_cast<std::size_t>(arm)];
    ASSERT_EQ(rec.q.rows(), rows - 1);
    EXPECT_DOUBLE_EQ(rec.period_s, cycle);
    // Row k is cycle first + 1 + k: q grew by 1e-5 per cycle, the answer to the previous cycle was 0.5 × its number.
    const double estimate = (rec.q(0, 0) - q0(7 * arm)) / 1e-5 - 1;  // msrJntPos is a float
    const double first = std::round(estimate);
    EXPECT_NEAR(estimate, first, 0.05);
    EXPECT_GT(first, 300);  // after the hold and the move
    for (Eigen::Index k = 0; k < rec.q.rows(); ++k) {
      EXPECT_NEAR(rec.q(k, 3) - q0(7 * arm + 3), 1e-5 * (first + 1 + k), 1e-6) << "arm " << arm << " row " << k;
      const double answer = first + k == kLost && arm == 1 ? first + k - 1 : first + k;  // the KRC keeps the last answer
      EXPECT_NEAR(rec.tau(k, 3), 0.5 * answer + 2.0, 1e-9) << "arm " << arm << " row " << k;
      // The fit leaves out the rows about a filled-in sample: only the lost one is marked.
      ASSERT_EQ(rec.filled_in.size(), static_cast<std::size_t>(rec.q.rows()));
      EXPECT_EQ(rec.filled_in[static_cast<std::size_t>(k)], arm == 1 && first + 1 + k == kLost) << "arm " << arm << " row " << k;
    }
  }
}

// The passes of `reldyn identify` through the player: the first pass recorded, fitted off the
// real-time calls; the full pass, whose runaway (the arms held still while the full excitation
// asks for 0.5 rad) brings both arms back to the centre and is retried at the next share, first
// pass again; after the last share, as the held arms' first fits failed, the last resort at full
// bandwidth (its first fit holding the joints that did not move), whose runaway ends the sequence
// with the reason. step() and record() allocate nothing all the while.
TEST(ExcitationPlayer, PlaysBothPassesAndRetriesARunaway) {
  const DualArmSetup setup = load_dual_arm_setup(source_path("models/dual_lwr4.yaml"));
  RobotIdentificationOptions o;
  o.excitation.duration_s = 3.0;
  o.excitation.fade_s = 0.4;
  o.first.duration_s = 1.5;
  o.retry_bandwidth_shares = {0.6};
  const double cycle = 0.008;
  ExcitationPlayer player(setup, TipLoad{}, true, o, cycle, 0.1);
  const VectorX q0 = excitation_centres(setup);
  player.start(q0);
  FriMeasurement m;
  JointValues tau{}, sent{};
  std::uint64_t allocations = 0;
  std::vector<std::string> lines;
  int i = 0;
  for (; i < 5000 && !player.failure() && !player.done(); ++i) {
    const auto seq = static_cast<std::uint16_t>(i);
    const std::uint64_t before = bench::allocation_count();
    for (int arm = 0; arm < 2; ++arm) {
      const Joint7 q = q0.segment<7>(7 * arm);
      m.data.measured_joint_position = fri_from_joints(q);
      player.step(arm, i * cycle, seq, q, Joint7::Zero(), tau);
      for (double t : tau) ASSERT_TRUE(std::isfinite(t));
      sent = tau;
      player.record(arm, seq, m, Joint7::Zero(), sent);
    }
    allocations += bench::allocation_count() - before;
    if (const auto line = player.between_passes()) lines.push_back(*line);
  }
  EXPECT_EQ(allocations, 0u);
  ASSERT_NE(player.failure(), nullptr) << "after " << i << " cycles";
  EXPECT_FALSE(player.done());
  const std::string failure = player.failure();
  EXPECT_NE(failure.find("ran away"), std::string::npos) << failure;
  EXPECT_EQ(failure.find("of the tracker's bandwidth"), std::string::npos) << failure;  // the last resort's full bandwidth
  const RobotIdentificationRecord r = player.result();
  EXPECT_FALSE(r.complete);
  ASSERT_EQ(r.passes.size(), 6u);
  const char* outcomes[] = {"completed", "ran away", "completed", "ran away", "completed", "ran away"};
  const double shares[] = {0.6, 1.0, 0.36, 0.6, 0.6, 1.0};
  for (std::size_t k = 0; k < 6; ++k) {
    EXPECT_EQ(r.passes[k].outcome, outcomes[k]) << k;
    EXPECT_EQ(r.passes[k].first, k % 2 == 0) << k;
    EXPECT_NEAR(r.passes[k].bandwidth_share, shares[k], 1e-12) << k;
    EXPECT_EQ(r.passes[k].attempt, static_cast<int>(k / 2)) << k;
  }
  EXPECT_NEAR(r.passes[0].duration_s, 1.5, 1e-12);
  EXPECT_NEAR(r.passes[0].amplitude_rad, 0.3 * 0.5, 1e-12);
  EXPECT_GT(r.passes[1].max_tracking_error_rad, identify::kRunawayErrorRad);
  // first pass recorded, the retry, first pass recorded, the last resort, first pass recorded (the
  // last runaway is the failure)
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_NE(lines[0].find("first pass recorded"), std::string::npos) << lines[0];
  EXPECT_NE(lines[1].find("again at 0.6 of the tracker's bandwidth"), std::string::npos) << lines[1];
  EXPECT_NE(lines[3].find("again at the full bandwidth, the first fit holding the joints"), std::string::npos) << lines[3];
  // Here no joint moved at all: the held fit has no rows either, and the last resort's full pass is
  // tracked with the nominal model (PassSequence's own test has a held fit).
  EXPECT_FALSE(r.passes[5].fitted[0] || r.passes[5].fitted[1]);
}

}  // namespace
}  // namespace reldyn::testing
