// The task sequence of Experiment 1 from the stand (issue #15) without a simulator: its parts
// (minimum-jerk paths, the guarded move's profile, contact detection, the plan from the spots,
// the free-motion law) and the sequencer on a robot that tracks its targets perfectly
// (kinematics only): the phases in order, the guarded move's speed bound, the force ramp from the
// force at contact, the hold when perception fails, and no heap allocation in step().
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "reldyn/backends/arm_backend.hpp"
#include "reldyn/control/task_sequencer.hpp"
#include "reldyn/core/error.hpp"
#include "test_support.hpp"

namespace reldyn {
namespace {

using ::testing::HasSubstr;

constexpr double kRate = 125.0, kDt = 1.0 / kRate;

// --- the parts --------------------------------------------------------------------------------

TEST(MinimumJerk, StartsAndEndsAtRestWithItsPeakSpeedInTheMiddle) {
  Pose a, b;
  b.position = Vector3(0.3, -0.1, 0.2);
  b.rotation = Eigen::AngleAxisd(0.6, Vector3(1, 2, 3).normalized()).toRotationMatrix();
  const double T = 2.0;
  const MinimumJerkPath path(a, b, T);
  CartesianSample s;
  for (double t : {-1.0, 0.0}) {
    path.sample(t, s);
    EXPECT_LT(s.pose.position.norm() + s.velocity.norm() + s.acceleration.norm(), 1e-12);
  }
  path.sample(T, s);
  EXPECT_LT((s.pose.position - b.position).norm() + (s.pose.rotation - b.rotation).norm() + s.velocity.norm() + s.acceleration.norm(), 1e-12);
  path.sample(0.5 * T, s);
  EXPECT_NEAR(s.velocity.head<3>().norm(), 1.875 * b.position.norm() / T, 1e-12);
  EXPECT_NEAR(s.velocity.tail<3>().norm(), 1.875 * 0.6 / T, 1e-12);
  // Velocity and acceleration are the time derivatives of the pose (central differences).
  const double h = 1e-5;
  for (double t : {0.3, 0.9, 1.7}) {
    CartesianSample before, after;
    path.sample(t - h, before);
    path.sample(t + h, after);
    path.sample(t, s);
    EXPECT_LT((s.velocity.head<3>() - (after.pose.position - before.pose.position) / (2 * h)).norm(), 1e-7);
    EXPECT_LT((s.acceleration.head<3>() - (after.velocity.head<3>() - before.velocity.head<3>()) / (2 * h)).norm(), 1e-6);
    const Matrix3 spin = (after.pose.rotation - before.pose.rotation) / (2 * h) * s.pose.rotation.transpose();
    EXPECT_LT((s.velocity.tail<3>() - Vector3(spin(2, 1), spin(0, 2), spin(1, 0))).norm(), 1e-6);
  }
  EXPECT_NEAR(MinimumJerkPath::duration(a, b, 0.1, 10.0, 0.5), 1.875 * b.position.norm() / 0.1, 1e-12);
  EXPECT_EQ(MinimumJerkPath::duration(a, a, 0.1, 0.1, 0.5), 0.5);
  EXPECT_THROW(MinimumJerkPath(a, b, 0.0), Error);
}

TEST(GuardedMove, SpeedRisesSmoothlyToItsBoundAndNeverExceedsIt) {
  const double v = 0.02, ramp = 0.2;
  double previous_speed = 0.0;
  for (double t = 0.0; t <= 2.0; t += 1e-3) {
    const MinimumJerk g = guarded_travel(t, v, ramp);
    EXPECT_LE(g.ds, v + 1e-15);
    EXPECT_GE(g.ds, previous_speed - 1e-15);  // never slows down
    previous_speed = g.ds;
    const double h = 1e-6;
    EXPECT_NEAR(g.ds, (guarded_travel(t + h, v, ramp).s - guarded_travel(t - h, v, ramp).s) / (2 * h), 1e-7) << t;
  }
  EXPECT_EQ(guarded_travel(2.0, v, ramp).ds, v);
  EXPECT_NEAR(guarded_travel(2.0, v, ramp).s, v * (2.0 - 0.5 * ramp), 1e-15);
  EXPECT_EQ(guarded_travel(-1.0, v, ramp).s, 0.0);
}

TEST(ContactDetector, NeedsTheForceAboveItsThresholdInEveryCycleOfTheDebounce) {
  ContactDetector detector(3.0, 0.024, kRate);  // 3 cycles at 125 Hz
  ASSERT_EQ(detector.cycles_needed(), 3);
  EXPECT_FALSE(detector.update(50.0));  // an impact spike of one cycle
  EXPECT_FALSE(detector.update(1.0));
  EXPECT_FALSE(detector.update(4.0));   // two cycles, then noise below the threshold
  EXPECT_FALSE(detector.update(4.0));
  EXPECT_FALSE(detector.update(2.9));
  EXPECT_FALSE(detector.update(3.5));
  EXPECT_FALSE(detector.update(3.5));
  EXPECT_TRUE(detector.update(3.5));    // the third cycle in a row
  EXPECT_TRUE(detector.update(3.5));
  detector.reset();
  EXPECT_FALSE(detector.detected());
  EXPECT_EQ(ContactDetector(3.0, 0.001, kRate).cycles_needed(), 1);  // at least one cycle
}

// --- the robot and its task ------------------------------------------------------------------

// The home of scenarios/chain_cleaning_vision.yaml (its initial configuration).
VectorX home() {
  VectorX q(14);
  q << -0.995966, -1.680900, 1.336370, -1.689140, -1.922210, -1.519860, 0.960150, 1.853050, -1.628750, 0.244455,
      1.969960, -0.267888, 1.953820, -1.401330;
  return q;
}

// The scenario's chain: its axis from (0.65, 0.25, 0.84) along −y, top face up; a 0.3 kg bar.
ChainFixture fixture() {
  ChainFixture c;
  c.gripped_end = Vector3(0.65, 0.25, 0.84);
  c.load.mass = 0.3;
  c.load.com = Vector3(0, 0, 0.25);
  c.load.inertia = Vector3(0.00625, 0.00625, 4.5e-5).asDiagonal();
  return c;
}

// A marked spot on the top face, `along` the chain.
Vector3 spot(double along) {
  const ChainFixture c = fixture();
  return c.gripped_end + along * c.axis + c.half_width * c.up;
}

HybridControllerConfig contact_law() {
  HybridControllerConfig c;
  c.rate_hz = kRate;
  c.position_axes = Vector3(1, 0, 1);
  c.kp << 800, 0, 800, 800, 800, 800;
  c.kv << 45, 0, 45, 45, 45, 45;
  c.kp_force << 0, 0.2, 0, 0, 0, 0;
  c.ki_force << 0, 5, 0, 0, 0, 0;
  c.posture_kp = VectorX::Constant(14, 25.0);
  c.posture_kd = VectorX::Constant(14, 10.0);
  c.absolute_task = true;
  c.absolute_kp << 300, 300, 300, 3, 3, 3;
  c.absolute_kd << 20, 20, 20, 0.1, 0.1, 0.1;
  return c;  // F/T frame = tool frame, no tool mass, no bias: the processed reading is the raw one
}

SequenceConfig sequence(const DualArmSetup& setup) {
  SequenceConfig c;
  c.chain = fixture();
  c.base_A_in_world = setup.arm_A.base_in_world;
  c.tool_axes << 1, 0, 0, 0, 0, 1, 0, -1, 0;  // columns x3 = x2, y3 = −z2, z3 = y2
  c.task_wrench << 0, 10, 0, 0, 0, 0;
  c.free_motion = free_motion_config(contact_law());
  return c;
}

// A robot that tracks the sequencer's targets perfectly: every cycle its joints move (damped
// least squares, to convergence) to put A's tip on the absolute target and B's tip on the
// relative target from there; dq is the step's rate.
class TrackingRobot {
 public:
  explicit TrackingRobot(const DualArmSetup& setup)
      : arms_(make_dual_arm(setup, ArmBackend::fast)), q_(home()), dq_(VectorX::Zero(14)) {}

  void follow(const AbsoluteTarget& a, const RelativeTarget& r) {
    const VectorX before = q_;
    const Pose tip_B = inverse(arms_.model().mounting()) * a.pose * Pose{r.rotation, r.position};
    reach(arms_.arm_A(), a.pose, q_.head(7));
    reach(arms_.arm_B(), tip_B, q_.tail(7));
    dq_ = (q_ - before) / kDt;
  }
  // {3} in {2} and A's tip in {1}, now.
  Pose relative() const { return inverse(tip(arms_.arm_A(), q_.head(7))) * mounted_B(); }
  Pose tip_A() const { return tip(arms_.arm_A(), q_.head(7)); }
  const VectorX& q() const { return q_; }
  const VectorX& dq() const { return dq_; }

 private:
  static Pose tip(const ArmModel& arm, const VectorX& q) {
    ArmModel& a = const_cast<ArmModel&>(arm);
    ArmTerms terms(a.dof());
    a.compute(q, VectorX::Zero(a.dof()), terms);
    return terms.tip;
  }
  Pose mounted_B() const { return arms_.model().mounting() * tip(arms_.arm_B(), q_.tail(7)); }
  static void reach(ArmModel& arm, const Pose& target, Eigen::Ref<VectorX> q) {
    ArmTerms terms(arm.dof());
    for (int it = 0; it < 20; ++it) {
      arm.compute(q, VectorX::Zero(arm.dof()), terms);
      Vector6 e;
      e << target.position - terms.tip.position, -orientation_error(terms.tip.rotation, target.rotation);
      if (e.norm() < 1e-10) return;
      const Matrix6 JJt = terms.jacobian * terms.jacobian.transpose() + 1e-8 * Matrix6::Identity();
      q += terms.jacobian.transpose() * JJt.ldlt().solve(e);
    }
  }
  DualArm arms_;
  VectorX q_, dq_;
};

// The raw F/T reading (sensor = tool frame, no tool mass) for a tool pressing `force` along
// relative y: f_R = −2R3 · reading.
FtReading pressing(double force, const Pose& relative) {
  FtReading ft;
  ft.force = -relative.rotation.transpose() * Vector3(0.0, force, 0.0);
  return ft;
}

class Sequence : public ::testing::Test {
 protected:
  Sequence()
      : setup_(load_dual_arm_setup(testing::reference_setup())),
        controller_(make_dual_arm(setup_, ArmBackend::fast), contact_law()),
        robot_(setup_) {}

  // A sinusoid along relative z, as the scenario's wiping.
  static WipingMotion wiping() {
    return [](double t, Vector6& offset, Vector6& velocity, Vector6& acceleration) {
      offset.setZero();
      velocity.setZero();
      acceleration.setZero();
      offset(2) = 0.12 * std::sin(1.26 * t);
      velocity(2) = 0.12 * 1.26 * std::cos(1.26 * t);
      acceleration(2) = -1.26 * 1.26 * offset(2);
    };
  }

  DualArmSetup setup_;
  HybridController controller_;
  TrackingRobot robot_;
};

// --- the sequence -----------------------------------------------------------------------------

TEST(ChainTask, PlansFromTheSpotsAndRefusesSpotsOffTheChain) {
  const DualArmSetup setup = load_dual_arm_setup(testing::reference_setup());
  const SequenceConfig c = sequence(setup);
  TaskPlan plan;
  Message why;
  ASSERT_TRUE(plan_chain_task(c.chain, c.base_A_in_world, c.tool_axes, Vector3::UnitY(), spot(0.05), spot(0.28), plan, why));
  EXPECT_NEAR(plan.grip_along, 0.05, 1e-12);
  EXPECT_NEAR(plan.clean_along, 0.28, 1e-12);
  const Pose grip_world = c.base_A_in_world * plan.grip;
  EXPECT_LT((grip_world.position - Vector3(0.65, 0.20, 0.84)).norm(), 1e-12);  // on the axis, under the spot
  EXPECT_LT((grip_world.rotation.col(0) - Vector3(0, 0, -1)).norm(), 1e-12);   // x down
  EXPECT_LT((grip_world.rotation.col(2) - Vector3(0, -1, 0)).norm(), 1e-12);   // z along the chain
  EXPECT_LT(((c.base_A_in_world * plan.reference).position - Vector3(0.65, 0.20, 0.90)).norm(), 1e-12);  // lifted
  EXPECT_LT((plan.contact.position - Vector3(0.0, -0.015, 0.23)).norm(), 1e-12);  // on the wiped face
  EXPECT_NEAR(plan.payload.com.z(), 0.20, 1e-12);                                  // the chain's middle
  EXPECT_FALSE(plan_chain_task(c.chain, c.base_A_in_world, c.tool_axes, Vector3::UnitY(), spot(0.05) + Vector3(0.03, 0, 0),
                               spot(0.28), plan, why));
  EXPECT_THAT(why.c_str(), HasSubstr("the gripping spot is 30.0 mm off the chain's marked face"));
  EXPECT_FALSE(plan_chain_task(c.chain, c.base_A_in_world, c.tool_axes, Vector3::UnitY(), spot(0.05), spot(0.62), plan, why));
  EXPECT_THAT(why.c_str(), HasSubstr("the cleaning spot is 0.620 m along the chain, outside its 0.500 m"));
}

TEST(ChainTask, FreeMotionLawControlsEveryAxisWithoutForceGains) {
  const HybridControllerConfig free = free_motion_config(contact_law());
  EXPECT_EQ(free.position_axes, Vector3::Ones());
  EXPECT_EQ(free.kp(1), 800.0);  // the force axis gets the position axes' gains
  EXPECT_EQ(free.kv(1), 45.0);
  EXPECT_TRUE(free.kp_force.isZero() && free.ki_force.isZero() && free.kd_force.isZero());
  EXPECT_TRUE(free.absolute_task);
}

TEST_F(Sequence, HoldsStillAndFailsClearlyWhenPerceptionFails) {
  TaskSequencer sequencer(controller_, sequence(setup_), wiping());
  sequencer.reset(0.0, robot_.q());
  const Pose start_A = robot_.tip_A(), start_relative = robot_.relative();
  SpotDetection none;
  none.error = "foam markers: found 1, expected 2 (a marker is out of view or occluded)";
  for (int k = 0; k < 4 * kRate; ++k) {  // frames at 31 Hz for 4 s
    sequencer.step(k * kDt, robot_.q(), robot_.dq(), FtReading{}, k % 4 == 0 ? &none : nullptr);
    const AbsoluteTarget& a = sequencer.absolute_target();
    const RelativeTarget& r = sequencer.relative_target();
    ASSERT_LT((a.pose.position - start_A.position).norm() + (a.pose.rotation - start_A.rotation).norm(), 1e-12) << k;
    ASSERT_LT((r.position - start_relative.position).norm() + (r.rotation - start_relative.rotation).norm(), 1e-12) << k;
    ASSERT_TRUE(a.velocity.isZero() && r.velocity.isZero() && r.wrench.isZero());
    robot_.follow(a, r);
  }
  EXPECT_EQ(sequencer.phase(), TaskPhase::failed);
  EXPECT_FALSE(sequencer.spots_confirmed());
  EXPECT_STREQ(sequencer.message(),
               "perception: no 3 consistent detections of both markers in 3.0 s (last: foam markers: found 1, expected 2 (a "
               "marker is out of view or occluded))");
  EXPECT_LT((robot_.q() - home()).norm(), 1e-9);
}

TEST_F(Sequence, NeedsConsecutiveConsistentDetections) {
  TaskSequencer sequencer(controller_, sequence(setup_), wiping());
  sequencer.reset(0.0, robot_.q());
  SpotDetection good, moved, bad;
  good.valid = moved.valid = true;
  good.grip = spot(0.05);
  good.clean = moved.clean = spot(0.28);
  moved.grip = spot(0.05) + Vector3(0.0, 0.0, 0.008);  // 8 mm off the others: a fluke
  bad.error = "foam markers: none in view";
  const SpotDetection* frames[] = {&good, &good, &bad, &good, &moved, &good, &good};
  double t = 0.0;
  for (const SpotDetection* d : frames) {
    sequencer.step(t += kDt, robot_.q(), robot_.dq(), FtReading{}, d);
    EXPECT_EQ(sequencer.phase(), TaskPhase::perceive);
  }
  sequencer.step(t += kDt, robot_.q(), robot_.dq(), FtReading{}, &good);  // the third in a row
  EXPECT_EQ(sequencer.phase(), TaskPhase::approach);
  EXPECT_LT((sequencer.grip_spot() - spot(0.05)).norm(), 1e-12);
}

TEST_F(Sequence, RunsEveryPhaseInOrderWithABoundedGuardedMoveAndNoForceStep) {
  const SequenceConfig config = sequence(setup_);
  TaskSequencer sequencer(controller_, config, wiping());
  sequencer.reset(0.0, robot_.q());
  SpotDetection seen;
  seen.valid = true;
  seen.grip = spot(0.05);
  seen.clean = spot(0.28);
  const double surface_stiffness = 1000.0;  // N/m: the sponge on the chain
  std::vector<TaskPhase> phases{sequencer.phase()};
  double max_guarded_speed = 0.0, min_height_above_grip = INFINITY, detected_at = NAN, ramp_start = NAN;
  std::uint64_t allocations = 0;
  double force = 0.0, fed_before = 0.0;  // the force fed this cycle and in the one before
  double worst_rate_error = 0.0;
  Vector3 previous_target = Vector3::Zero();
  TaskPhase previous_phase = sequencer.phase();
  for (int k = 0; k < 30 * kRate && sequencer.phase() != TaskPhase::wiping; ++k) {
    const bool frame = sequencer.wants_frames() && k % 4 == 0;
    const FtReading reading = pressing(force, robot_.relative());
    const std::uint64_t before = bench::allocation_count();
    sequencer.step(k * kDt, robot_.q(), robot_.dq(), reading, frame ? &seen : nullptr);
    allocations += bench::allocation_count() - before;
    if (sequencer.grip_requested()) sequencer.confirm_grip();
    const TaskPhase phase = sequencer.phase();
    const RelativeTarget& r = sequencer.relative_target();
    if (phase != phases.back()) {
      phases.push_back(phase);
      // The processed F/T is the controller's last cycle: the force fed one cycle before.
      if (phase == TaskPhase::contact) detected_at = fed_before, ramp_start = r.wrench(1);
    }
    if (phase == TaskPhase::tool_approach) max_guarded_speed = std::max(max_guarded_speed, r.velocity(1));
    if (phase == TaskPhase::approach && phases.back() == previous_phase) {  // the target's rate is its derivative
      worst_rate_error = std::max(worst_rate_error, (r.velocity.head<3>() - (r.position - previous_target) / kDt).norm());
    }
    previous_target = r.position;
    previous_phase = phase;
    if (phase == TaskPhase::approach) {
      const double height = (config.base_A_in_world * sequencer.absolute_target().pose).position.z();
      min_height_above_grip = std::min(min_height_above_grip, height - (config.base_A_in_world * sequencer.plan().grip).position.z());
    }
    robot_.follow(sequencer.absolute_target(), r);
    // The chain's wiped face is at the plan's contact pose; once the contact law runs, the force
    // follows its target (an ideal force loop: this test is about the sequence).
    const double penetration = robot_.relative().position.y() - sequencer.plan().contact.position.y();
    fed_before = force;
    force = phase == TaskPhase::contact || phase == TaskPhase::wiping ? r.wrench(1)
                                                                      : surface_stiffness * std::max(0.0, penetration);
  }
  const std::vector<TaskPhase> expected{TaskPhase::perceive, TaskPhase::approach,      TaskPhase::grip,    TaskPhase::lift,
                                        TaskPhase::tool_approach, TaskPhase::contact, TaskPhase::wiping};
  EXPECT_EQ(phases, expected) << sequencer.message();
  EXPECT_LT(worst_rate_error, 0.002);  // m/s: backward differences at 125 Hz of accelerations below 0.2 m/s²
  EXPECT_LE(max_guarded_speed, config.guarded_speed + 1e-12);
  EXPECT_GT(max_guarded_speed, 0.99 * config.guarded_speed);
  EXPECT_GE(min_height_above_grip, config.clearance - 1e-9);  // A stays above the clearance until it descends
  EXPECT_GE(detected_at, config.contact_threshold);
  EXPECT_LT(detected_at, config.contact_threshold + 0.5);  // as soon as the debounce allows
  EXPECT_NEAR(ramp_start, detected_at, 1e-9);              // f_d starts at the measured force: no step
  EXPECT_EQ(allocations, 0u) << "heap allocations in TaskSequencer::step()";
  EXPECT_GT(sequencer.wiping_time(), sequencer.contact_time() + config.force_ramp_s);
}

TEST_F(Sequence, AbortHoldsTheArmsWhereTheyAre) {
  TaskSequencer sequencer(controller_, sequence(setup_), wiping());
  sequencer.reset(0.0, robot_.q());
  SpotDetection seen;
  seen.valid = true;
  seen.grip = spot(0.05);
  seen.clean = spot(0.28);
  VectorX q;  // where the arms were when the sequencer last saw them
  for (int k = 0; k < 2 * kRate; ++k) {  // into the approach
    q = robot_.q();
    sequencer.step(k * kDt, robot_.q(), robot_.dq(), FtReading{}, &seen);
    robot_.follow(sequencer.absolute_target(), sequencer.relative_target());
  }
  ASSERT_EQ(sequencer.phase(), TaskPhase::approach);
  sequencer.abort("grip: the operator cannot attach the chain");
  EXPECT_EQ(sequencer.phase(), TaskPhase::failed);
  EXPECT_STREQ(sequencer.message(), "grip: the operator cannot attach the chain");
  for (int k = 0; k < kRate; ++k) {
    sequencer.step(2.0 + k * kDt, robot_.q(), VectorX::Zero(14), FtReading{}, nullptr);
    EXPECT_TRUE(sequencer.absolute_target().velocity.isZero() && sequencer.relative_target().velocity.isZero());
    robot_.follow(sequencer.absolute_target(), sequencer.relative_target());
  }
  EXPECT_LT((robot_.q() - q).norm(), 1e-6);
  EXPECT_THROW(sequencer.confirm_grip(), Error);  // nothing to attach
}

}  // namespace
}  // namespace reldyn
