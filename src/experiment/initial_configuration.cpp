// The run's initial joint configuration, by inverse kinematics on the controller's own models.
#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <iomanip>
#include <limits>
#include <random>
#include <sstream>

#include "reldyn/core/error.hpp"
#include "reldyn/experiment/initial_configuration.hpp"
#include "reldyn/experiment/controller_configuration.hpp"

namespace reldyn::experiment {

namespace {

// Random joint positions within 0.6 of the limits (seeded).
VectorX random_start(const JointLimits& lim, std::mt19937& rng) {
  VectorX q(lim.lower.size());
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    std::uniform_real_distribution<double> u(0.6 * lim.lower(i), 0.6 * lim.upper(i));
    q(i) = u(rng);
  }
  return q;
}

// Damped least squares from q towards the target pose, drawn to the middle of the range in J's
// null space for the first half; returns the final pose error.
double descend(ArmModel& arm, const Pose& target, VectorX& q, ArmTerms& terms) {
  const JointLimits& lim = arm.info().limits;
  const VectorX zero = VectorX::Zero(arm.dof());
  double err = 1e9;
  for (int it = 0; it < 400; ++it) {
    arm.compute(q, zero, terms);
    Vector6 e;
    e.head<3>() = target.position - terms.tip.position;
    e.tail<3>() = -orientation_error(terms.tip.rotation, target.rotation);
    err = e.norm();
    if (err < 1e-9) break;
    const MatrixX& J = terms.jacobian;
    const Matrix6 JJt = J * J.transpose() + 1e-4 * Matrix6::Identity();
    VectorX dq = J.transpose() * JJt.ldlt().solve(e);
    if (it < 200) {
      const VectorX mid = -0.1 * q;
      dq += mid - J.transpose() * JJt.ldlt().solve(J * mid);
    }
    q += std::min(1.0, 0.3 / dq.cwiseAbs().maxCoeff()) * dq;
    q = q.cwiseMax(0.95 * lim.lower).cwiseMin(0.95 * lim.upper);
  }
  return err;
}

// Distance from the joint limits (fraction of the range) plus half the smallest singular value.
double score(ArmModel& arm, const VectorX& q, ArmTerms& terms) {
  const JointLimits& lim = arm.info().limits;
  const double margin = ((q - lim.lower).cwiseMin(lim.upper - q).array() / (lim.upper - lim.lower).array()).minCoeff();
  arm.compute(q, VectorX::Zero(arm.dof()), terms);
  return margin + 0.5 * Eigen::JacobiSVD<MatrixX>(terms.jacobian).singularValues().minCoeff();
}

std::string text(double v, int precision = 3) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(precision) << v;
  return out.str();
}

// Why the closest attempt missed: its residual and the joint nearest its limit there.
[[noreturn]] void unreachable(ArmModel& arm, const Pose& target, const Pose& target_world, const std::string& which,
                              const std::string& key, const VectorX& q, ArmTerms& terms) {
  arm.compute(q, VectorX::Zero(arm.dof()), terms);
  const double position_error = (target.position - terms.tip.position).norm();
  const double angle_error = Eigen::AngleAxisd(terms.tip.rotation.transpose() * target.rotation).angle() * 180.0 / M_PI;
  const JointLimits& lim = arm.info().limits;
  Eigen::Index nearest = 0;
  double margin = std::numeric_limits<double>::infinity();
  bool upper = false;
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    for (const bool up : {false, true}) {
      const double m = up ? lim.upper(i) - q(i) : q(i) - lim.lower(i);
      if (m < margin) {
        margin = m;
        nearest = i;
        upper = up;
      }
    }
  }
  const Vector3& p = target_world.position;
  throw Error("initial pose of arm " + which + " (" + arm.info().tip_link + " at [" + text(p.x()) + ", " + text(p.y()) +
              ", " + text(p.z()) + "] m in the world, " + key + ") is not reachable: the closest of 60 inverse-kinematics " +
              "attempts misses it by " + text(1000.0 * position_error, 1) + " mm and " + text(angle_error, 1) +
              "°, joint '" + arm.info().joint_names[static_cast<std::size_t>(nearest)] + "' " + text(margin) +
              " rad from its " + (upper ? "upper" : "lower") + " limit (" + text(upper ? lim.upper(nearest) : lim.lower(nearest)) +
              " rad)");
}

// The best of 60 seeded IK attempts for one arm's tip pose in its base frame.
VectorX solve_ik(ArmModel& arm, const Pose& target, const Pose& target_world, const std::string& which,
                 const std::string& key) {
  ArmTerms terms(arm.dof());
  std::mt19937 rng(12345);
  VectorX best, closest;
  double best_score = -1e9, closest_error = std::numeric_limits<double>::infinity();
  for (int attempt = 0; attempt < 60; ++attempt) {
    VectorX q = random_start(arm.info().limits, rng);
    const double error = descend(arm, target, q, terms);
    if (error < closest_error) {
      closest_error = error;
      closest = q;
    }
    if (error > 1e-6) continue;
    const double sc = score(arm, q, terms);
    if (sc > best_score) {
      best_score = sc;
      best = q;
    }
  }
  if (best.size() == 0) unreachable(arm, target, target_world, which, key, closest, terms);
  return best;
}

}  // namespace

VectorX initial_configuration(const Scenario& s) {
  const DualArmSetup setup = load_dual_arm_setup(s.setup_path);
  DualArm arm = make_dual_arm(setup, ArmBackend::fast);
  const Pose tool_in_world = s.gripper_in_world * s.relative_initial;
  VectorX q(arm.dof());
  q << solve_ik(arm.arm_A(), inverse(setup.arm_A.base_in_world) * s.gripper_in_world, s.gripper_in_world, "A",
                "initial.gripper"),
      solve_ik(arm.arm_B(), inverse(setup.arm_B.base_in_world) * tool_in_world, tool_in_world, "B",
               "initial.gripper * initial.relative");
  return q;
}

}  // namespace reldyn::experiment
