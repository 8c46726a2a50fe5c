// The distance between the arms (reldyn/control/arm_distance.hpp): the links' chain against a
// backend's tip pose and Jacobian and its shortcuts against the plain products, the distance's
// gradient against finite differences, the closest points of segments, the constrained law
// unchanged while no distance row is active, and the plant's arm–arm contacts where the capsules
// overlap.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "cycle_bench.hpp"
#include "reldyn/backends/arm_backend.hpp"
#include "reldyn/core/error.hpp"
#include "reldyn/experiment/arm_capsules.hpp"
#include "reldyn/plant/plant.hpp"
#include "test_support.hpp"

namespace reldyn {
namespace {

using testing::reference_setup;

VectorX random_q(std::mt19937& rng, const JointLimits& limits, double fraction) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  VectorX q(limits.lower.size());
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    const double mid = 0.5 * (limits.lower(i) + limits.upper(i)), half = 0.5 * (limits.upper(i) - limits.lower(i));
    q(i) = mid + fraction * half * unit(rng);
  }
  return q;
}

TEST(ArmDistance, ChainMatchesTheBackendsTipPoseAndJacobian) {
  const DualArmSetup setup = load_dual_arm_setup(reference_setup());
  DualArm arms = make_dual_arm(setup, ArmBackend::kdl);
  const ArmGeometry g = experiment::arm_geometry(setup);
  std::mt19937 rng(7);
  const JointLimits limits = joint_limits(arms);
  ArmTerms terms(7);
  for (int trial = 0; trial < 20; ++trial) {
    const VectorX q = random_q(rng, limits, 0.9);
    for (int arm = 0; arm < 2; ++arm) {
      const LinkChain& chain = g.chains[static_cast<std::size_t>(arm)];
      std::vector<Pose> frames(chain.steps.size());
      link_frames(chain, q.segment(7 * arm, 7), frames);
      (arm == 0 ? arms.arm_A() : arms.arm_B()).compute(q.segment(7 * arm, 7), VectorX::Zero(7), terms);
      const Pose tip = chain.base * terms.tip;  // the backend's tip is in its own base
      const Pose& mine = frames.back();
      EXPECT_LE((mine.position - tip.position).norm(), 1e-12);
      EXPECT_LE((mine.rotation - tip.rotation).cwiseAbs().maxCoeff(), 1e-12);
      Matrix3X J(3, 7);
      point_jacobian(chain, frames, static_cast<int>(chain.steps.size()) - 1, mine.position, J);
      const Matrix3X expected = chain.base.rotation * terms.jacobian.topRows(3);
      EXPECT_LE((J - expected).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

// link_frames() skips the products a coordinate axis or an origin without rotation make trivial:
// its frames are those of the plain composition with AngleAxis to the bit, about every axis kind.
TEST(ArmDistance, ChainShortcutsChangeNoBit) {
  LinkChain chain;
  chain.base.rotation = Eigen::AngleAxisd(0.4, Vector3(1, 2, 3).normalized()).toRotationMatrix();
  chain.base.position = Vector3(0.1, -0.2, 0.3);
  const Vector3 axes[] = {Vector3::UnitX(), -Vector3::UnitX(), Vector3::UnitY(), -Vector3::UnitY(), Vector3::UnitZ(),
                          -Vector3::UnitZ(), Vector3(0.6, 0.0, 0.8), Vector3::UnitZ()};
  for (int k = 0; k < 8; ++k) {
    LinkChain::Step s;
    s.origin.position = Vector3(0.01 * k, 0.2, -0.1 * k);
    if (k % 3 == 1) s.origin.rotation = Eigen::AngleAxisd(0.3 * k, Vector3(1, -1, 2).normalized()).toRotationMatrix();
    s.axis = axes[k];
    s.joint = k == 5 ? -1 : chain.dof++;
    s.prismatic = k == 7;
    chain.steps.push_back(s);
  }
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-3.0, 3.0);
  std::vector<Pose> frames(chain.steps.size());
  for (int trial = 0; trial < 50; ++trial) {
    VectorX q(chain.dof);
    for (Eigen::Index i = 0; i < q.size(); ++i) q(i) = angle(rng);
    link_frames(chain, q, frames);
    Pose frame = chain.base;
    for (std::size_t k = 0; k < chain.steps.size(); ++k) {
      const LinkChain::Step& s = chain.steps[k];
      frame = frame * s.origin;
      if (s.joint >= 0 && s.prismatic) frame.position += frame.rotation * (q(s.joint) * s.axis);
      if (s.joint >= 0 && !s.prismatic)
        frame.rotation = frame.rotation * Eigen::AngleAxisd(q(s.joint), s.axis).toRotationMatrix();
      EXPECT_TRUE(frames[k].rotation == frame.rotation && frames[k].position == frame.position) << "step " << k;
    }
  }
}

TEST(ArmDistance, ClosestPointsOfSegments) {
  Vector3 c1, c2;
  // Crossing at right angles, 1 apart in z.
  closest_points(Vector3(-1, 0, 0), Vector3(1, 0, 0), Vector3(0.3, -1, 1), Vector3(0.3, 1, 1), c1, c2);
  EXPECT_LE((c1 - Vector3(0.3, 0, 0)).norm(), 1e-15);
  EXPECT_LE((c2 - Vector3(0.3, 0, 1)).norm(), 1e-15);
  // Parallel, overlapping: any pair at distance 0.5 will do.
  closest_points(Vector3(0, 0, 0), Vector3(1, 0, 0), Vector3(0.5, 0.5, 0), Vector3(2, 0.5, 0), c1, c2);
  EXPECT_NEAR((c1 - c2).norm(), 0.5, 1e-15);
  // End to end, and a point against a segment.
  closest_points(Vector3(0, 0, 0), Vector3(1, 0, 0), Vector3(2, 1, 0), Vector3(3, 1, 0), c1, c2);
  EXPECT_LE((c1 - Vector3(1, 0, 0)).norm() + (c2 - Vector3(2, 1, 0)).norm(), 1e-15);
  closest_points(Vector3(0.5, 2, 0), Vector3(0.5, 2, 0), Vector3(0, 0, 0), Vector3(1, 0, 0), c1, c2);
  EXPECT_LE((c2 - Vector3(0.5, 0, 0)).norm(), 1e-15);
}

TEST(ArmDistance, GradientMatchesFiniteDifferences) {
  const DualArmSetup setup = load_dual_arm_setup(reference_setup());
  DualArm arms = make_dual_arm(setup, ArmBackend::fast);
  const ArmGeometry g = experiment::arm_geometry(setup);
  ArmDistanceData d(g, "auto"), probe(g, "auto");
  ASSERT_GE(d.pairs.size(), 10u);
  std::printf("%zu capsules, %zu auto capsule pairs\n", g.capsules.size(), d.pairs.size());
  std::mt19937 rng(11);
  const JointLimits limits = joint_limits(arms);
  const double h = 1e-6;
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const VectorX q = random_q(rng, limits, 0.9);
    arm_distances(g, q, d);
    for (Eigen::Index j = 0; j < q.size(); ++j) {
      VectorX qp = q, qm = q;
      qp(j) += h;
      qm(j) -= h;
      arm_distances(g, qp, probe);
      const VectorX up = probe.distance;
      arm_distances(g, qm, probe);
      const VectorX fd = (up - probe.distance) / (2.0 * h);
      for (Eigen::Index k = 0; k < fd.size(); ++k) worst = std::max(worst, std::abs(fd(k) - d.gradient(k, j)));
    }
  }
  // The closest points move along the segments; the distance's derivative does not see it
  // (they are extremal), but a pair switching end points inside ±h would: none at these q.
  EXPECT_LE(worst, 1e-6);
}

TEST(ArmDistance, PairsNamesAndErrors) {
  const ArmGeometry g = experiment::arm_geometry(load_dual_arm_setup(reference_setup()));
  EXPECT_EQ(capsule_pairs(g, "A:lwr_link_5 B:lwr_link_5").size(), 1u);
  EXPECT_EQ(capsule_pairs(g, "A:lwr_link_6 B:lwr_link_5, A:lwr_link_4 torso").size(), 3u);  // link 6: sphere + cylinder
  EXPECT_THROW(capsule_pairs(g, "A:lwr_link_5 A:lwr_link_3"), Error);
  EXPECT_THROW(capsule_pairs(g, "A:elbow B:lwr_link_5"), Error);
  EXPECT_THROW(capsule_pairs(g, "A:lwr_link_5"), Error);
}

TEST(ArmDistance, ConstrainedLawUnchangedWithoutAnActiveDistanceRow) {
  const DualArmSetup setup = load_dual_arm_setup(reference_setup());
  DualArm arms = make_dual_arm(setup, ArmBackend::fast);
  const std::vector<bench::CycleInput> inputs = bench::bench_inputs(arms, 64);
  const HybridControllerConfig plain = bench::bench_controller_config(arms);
  HybridControllerConfig with_distance = plain;
  with_distance.constraints.arm_distance = true;
  with_distance.constraints.geometry = experiment::arm_geometry(setup);
  HybridController free_law(arms, plain), constrained(arms, with_distance);
  int inactive = 0, active = 0;
  for (const bench::CycleInput& in : inputs) {
    free_law.reset(in.q);
    constrained.reset(in.q);
    const VectorX tau = free_law.step(in.q, in.dq, in.ft, in.target, &in.absolute);
    const VectorX tau_c = constrained.step(in.q, in.dq, in.ft, in.target, &in.absolute);
    const ConstraintData& k = constrained.data().constraints;
    if (k.arm_distance.active > 0) {
      ++active;
      EXPECT_GT((tau - tau_c).cwiseAbs().maxCoeff(), 1e-9) << "an active distance row must change the torques";
      continue;
    }
    ++inactive;
    EXPECT_EQ(k.status, qp::Status::optimal);
    EXPECT_LE((tau - tau_c).cwiseAbs().maxCoeff(), 1e-9);
  }
  std::printf("%d of %zu bench states with no active distance row, %d with one\n", inactive, inputs.size(), active);
  EXPECT_GE(inactive, 16);
}

// The law makes rows only of the pairs whose barrier binds; with every pair a row the torques are
// the same (bench states: random q, q̇ and F/T readings, every limit family on, pairs from 0.16 m
// to 0.47 m apart, some rows violated by the free acceleration and most not).
TEST(ArmDistance, OnlyBindingPairsAsRowsGiveTheTorquesOfEveryPair) {
  const DualArmSetup setup = load_dual_arm_setup(reference_setup());
  DualArm arms = make_dual_arm(setup, ArmBackend::fast);
  const std::vector<bench::CycleInput> inputs = bench::bench_inputs(arms, 64);
  const HybridControllerConfig selected = bench::bench_constrained_config(arms, setup);
  HybridControllerConfig every = selected;
  every.constraints.arm_distance_every_pair = true;
  HybridController law(arms, selected), reference(arms, every);
  int with_rows = 0, without_rows = 0, least_violation = 0;
  int absent = 0, added_after_a_solve = 0;
  double worst = 0.0;
  for (const bench::CycleInput& in : inputs) {
    law.reset(in.q);
    reference.reset(in.q);
    const VectorX tau = law.step(in.q, in.dq, in.ft, in.target, &in.absolute);
    const VectorX tau_every = reference.step(in.q, in.dq, in.ft, in.target, &in.absolute);
    const ConstraintData& k = law.data().constraints;
    ASSERT_EQ(k.status, reference.data().constraints.status);
    EXPECT_EQ(k.arm_distance.active, reference.data().constraints.arm_distance.active);
    absent += static_cast<int>(k.arm_distance.pairs.size()) - k.arm_distance.rows;
    added_after_a_solve += k.arm_distance.rows > k.arm_distance.active;  // a solution violated an absent row
    (k.arm_distance.rows > 0 ? with_rows : without_rows) += 1;
    const double difference = (tau - tau_every).cwiseAbs().maxCoeff();
    if (k.status == qp::Status::least_violation) {
      // The elastic problem's ρ = 10⁶ mean(diag H) conditions it: its solutions agree to 1e-4 N·m.
      ++least_violation;
      EXPECT_LE(difference, 1e-4);
      continue;
    }
    ASSERT_EQ(k.status, qp::Status::optimal);
    EXPECT_LE(difference, 1e-9);
    worst = std::max(worst, difference);
  }
  std::printf("%d states with distance rows (%d with a row added after a solve), %d without, %d least-violation; %.1f "
              "of %zu pairs no row per state; largest difference %.2e N m\n",
              with_rows, added_after_a_solve, without_rows, least_violation, absent / 64.0,
              law.data().constraints.arm_distance.pairs.size(), worst);
  EXPECT_GE(with_rows, 16);
  EXPECT_GE(without_rows, 8);
  EXPECT_GE(absent, 64 * 40);
  EXPECT_GE(added_after_a_solve, 1);
}

// States where the arms' nearest capsules are 5–8 cm apart and closing at 0.3–1 m/s (q̇ along
// that pair's −∇d, plus ±0.1 rad/s per joint), drawn from random configurations.
std::vector<bench::CycleInput> near_contact_inputs(DualArm& arms, const ArmGeometry& g, int count) {
  std::mt19937 rng(29);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), share(0.0, 1.0);
  const JointLimits limits = joint_limits(arms);
  ArmDistanceData d(g, "auto");
  DualArmData data = arms.make_data();
  std::vector<bench::CycleInput> inputs;
  for (int trial = 0; trial < 400000 && static_cast<int>(inputs.size()) < count; ++trial) {
    bench::CycleInput in;
    in.q = random_q(rng, limits, 0.9);
    arm_distances(g, in.q, d);
    if (!(d.min_distance > 0.05 && d.min_distance < 0.08)) continue;
    Eigen::Index nearest = 0;
    d.distance.minCoeff(&nearest);
    const VectorX gradient = d.gradient.row(nearest).transpose();
    in.dq = -(0.3 + 0.7 * share(rng)) * gradient / gradient.squaredNorm();
    in.dq += 0.1 * VectorX::NullaryExpr(in.q.size(), [&] { return unit(rng); });
    try {
      arms.compute(in.q, in.dq, OperationalSpaceOptions{}, data);
    } catch (const Error&) {
      continue;  // the relative task is singular here
    }
    in.ft.force = Vector3(unit(rng), unit(rng), 10.0 + unit(rng));
    bench::set_targets_near(in, data, 0.01, rng);
    inputs.push_back(in);
  }
  return inputs;
}

// The bound that rules pairs out before their closest points and rates never rules out a pair
// whose row binds: the law with it gives the torques, statuses, iterations and rows of the law
// without it, on the bench's near-limit states (warm-started in order, as the bench runs them),
// its random states and states with the arms 5–8 cm apart and closing fast; min_distance stays
// exact, and pair_distances() gives every pair's.
TEST(ArmDistance, BoundRulesOutOnlyPairsThatCannotBind) {
  const DualArmSetup setup = load_dual_arm_setup(reference_setup());
  DualArm arms = make_dual_arm(setup, ArmBackend::fast);
  const HybridControllerConfig bounded = bench::bench_constrained_config(arms, setup);
  HybridControllerConfig exact = bounded;
  exact.constraints.arm_distance_bound = false;
  const ArmGeometry& g = bounded.constraints.geometry;
  HybridController drawing(arms, bounded);
  int drawn = 0;
  const std::vector<bench::CycleInput> near_limit = bench::near_limit_inputs(arms, drawing, 64, &drawn);
  const std::vector<bench::CycleInput> random = bench::bench_inputs(arms, 64);
  const std::vector<bench::CycleInput> near_contact = near_contact_inputs(arms, g, 48);
  ASSERT_EQ(near_contact.size(), 48u);
  ArmDistanceData reference(g, "auto");
  VectorX every(static_cast<Eigen::Index>(reference.pairs.size()));
  const struct {
    const char* name;
    const std::vector<bench::CycleInput>* inputs;
    bool warm;
  } sets[] = {{"near-limit", &near_limit, true}, {"random", &random, false}, {"near-contact", &near_contact, false}};
  for (const auto& set : sets) {
    HybridController law(arms, bounded), reference_law(arms, exact);
    law.reset(set.inputs->front().q);
    reference_law.reset(set.inputs->front().q);
    long ruled_out = 0, no_rate = 0, pairs = 0, rows = 0, added = 0;
    for (const bench::CycleInput& in : *set.inputs) {
      if (!set.warm) {
        law.reset(in.q);
        reference_law.reset(in.q);
      }
      if (in.posture.size() > 0) {
        law.set_posture(in.posture);
        reference_law.set_posture(in.posture);
      }
      const VectorX tau = law.step(in.q, in.dq, in.ft, in.target, &in.absolute);
      const VectorX tau_exact = reference_law.step(in.q, in.dq, in.ft, in.target, &in.absolute);
      const ConstraintData& k = law.data().constraints;
      const ConstraintData& r = reference_law.data().constraints;
      ASSERT_EQ(k.status, r.status) << set.name;
      EXPECT_LE((tau - tau_exact).cwiseAbs().maxCoeff(), 1e-12) << set.name;
      EXPECT_EQ(k.iterations, r.iterations) << set.name;
      EXPECT_EQ(k.active, r.active) << set.name;
      EXPECT_EQ(k.arm_distance.active, r.arm_distance.active) << set.name;
      EXPECT_EQ(k.arm_distance.rows, r.arm_distance.rows) << set.name;
      EXPECT_EQ(k.arm_distance.row_of, r.arm_distance.row_of) << set.name;
      // Exact distances: the nearest pair's, and every pair's on request.
      arm_distances(g, in.q, reference);
      EXPECT_EQ(k.arm_distance.min_distance, reference.min_distance) << set.name;
      pair_distances(g, k.arm_distance, every);
      EXPECT_LE((every - reference.distance).cwiseAbs().maxCoeff(), 1e-15) << set.name;
      for (unsigned char known : k.arm_distance.known) {
        ruled_out += known == 0;
        no_rate += known < 2;
      }
      pairs += static_cast<long>(k.arm_distance.pairs.size());
      rows += k.arm_distance.rows;
      added += k.arm_distance.rows > k.arm_distance.active;
    }
    const double states = static_cast<double>(set.inputs->size());
    std::printf("%s: %zu states, per state %.1f of %zu pairs ruled out (at the end of the cycle) before their closest points, %.1f "
                "before their rates, %.2f rows (%ld states with a row added after a solve)\n",
                set.name, set.inputs->size(), ruled_out / states, reference.pairs.size(), no_rate / states, rows / states,
                added);
    EXPECT_GT(ruled_out, 0) << set.name << ": the bound rules pairs out";
    if (set.inputs == &near_limit) {
      EXPECT_GT(no_rate, pairs / 2) << "the bench's states: the bound rules out most pairs";
    }
    if (set.inputs == &near_contact) {
      EXPECT_GE(rows, static_cast<long>(states)) << "near contact the rows bind";
    }
  }
}

TEST(ArmDistance, ArmDistanceNeedsTheCapsules) {
  DualArm arms = make_dual_arm(load_dual_arm_setup(reference_setup()), ArmBackend::fast);
  HybridControllerConfig c = bench::bench_controller_config(arms);
  c.constraints.arm_distance = true;  // no geometry
  EXPECT_THROW(HybridController(arms, c), Error);
}

// Pairs text of every link of A with every link of B, and (torso) the forearm links with the torso.
std::string all_pairs(const ArmGeometry& g, bool torso) {
  std::vector<std::string> links[2];
  for (const Capsule& c : g.capsules) {
    if (c.arm < 2 && std::find(links[c.arm].begin(), links[c.arm].end(), c.link) == links[c.arm].end())
      links[c.arm].push_back(c.link);
  }
  std::string text;
  for (const std::string& a : links[0]) {
    for (const std::string& b : links[1]) text += (text.empty() ? "" : ", ") + a + " " + b;
  }
  if (torso) {
    for (const auto& arm : g.forearm_links) {
      for (const std::string& a : arm) text += ", " + a + " torso";
    }
  }
  return text;
}

// Where two links' capsules overlap deeply the plant's cylinders touch; where every capsule is
// apart, no contact.
TEST(ArmDistance, PlantSeesTheArmsTouch) {
  const DualArmSetup setup = load_dual_arm_setup(reference_setup());
  sim::Plant plant(setup, experiment::PlantOptions{});
  const ArmGeometry g = experiment::arm_geometry(setup);
  ArmDistanceData d(g, all_pairs(g, false)), clearance(g, all_pairs(g, true));
  DualArm arms = make_dual_arm(setup, ArmBackend::fast);
  std::mt19937 rng(3);
  const JointLimits limits = joint_limits(arms);
  int touching = 0, apart = 0;
  for (int trial = 0; trial < 40000 && (touching < 5 || apart < 5); ++trial) {
    const VectorX q = random_q(rng, limits, 0.9);
    arm_distances(g, q, d);
    arm_distances(g, q, clearance);
    const bool deep = d.min_distance < -0.06, clear = clearance.min_distance > 0.03;
    if (!deep && !clear) continue;
    plant.set_state(q, VectorX::Zero(q.size()));
    plant.forward();
    if (deep && touching < 5) {
      ++touching;
      EXPECT_GT(plant.arm_contacts(), 0) << "capsules " << d.min_distance << " m apart";
    }
    if (clear && apart < 5) {
      ++apart;
      EXPECT_EQ(plant.arm_contacts(), 0) << "capsules " << d.min_distance << " m apart (they cover the links)";
    }
  }
  EXPECT_EQ(touching, 5);
  EXPECT_EQ(apart, 5);
}

}  // namespace
}  // namespace reldyn
