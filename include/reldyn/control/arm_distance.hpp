/// @file
/// The distance between the two arms (and each arm and the torso) as rows of the constrained law
/// (docs/constraints.md#distance-between-the-arms): capsules fitted to the links' collision
/// geometry, a kinematic chain per arm that gives each link's frame and the Jacobian of any point
/// on it (Eigen only, built once from the arm descriptions), the closest points of two capsules,
/// and, per capsule pair, one row on the joint accelerations
///
///   d̈ ≥ −2ω ḋ − ω² (d − d_min),   d̈ ≈ ∇d q̈,   ∇d = nᵀ (J_b − J_a)
///
/// (a second-order control barrier / velocity damper: critically damped, d stays ≥ d_min if it
/// starts there). Allocation-free after setup.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "reldyn/core/types.hpp"
#include "reldyn/qp/dense_qp.hpp"

namespace reldyn {

using Matrix3X = Eigen::Matrix<double, 3, Eigen::Dynamic>;

/// A serial arm's kinematics in the controller's frame {1} (A's base): from its base, one step per
/// URDF joint (fixed ones included), each giving the frame of the link it carries.
struct LinkChain {
  struct Step {
    Pose origin;                       ///< joint frame in the parent link's frame
    Vector3 axis = Vector3::UnitZ();   ///< unit axis in the joint frame
    int joint = -1;                    ///< index in the arm's q; −1: fixed
    bool prismatic = false;
    std::string link;                  ///< the URDF link it carries
  };
  Pose base;            ///< the arm's base frame in {1}
  std::vector<Step> steps;
  int dof = 0;
};

/// A capsule on a link: the points within `radius` of the segment a–b (link frame).
struct Capsule {
  int arm = 0;     ///< 0: A, 1: B, 2: fixed in {1} (the torso)
  int step = -1;   ///< the chain step whose link carries it; −1: the arm's base
  Vector3 a = Vector3::Zero(), b = Vector3::Zero();
  double radius = 0.0;
  std::string link;  ///< "A:lwr_link_4", "B:sponge", "torso"
};

/// Both arms' chains and every capsule; empty until filled from the arms' descriptions
/// (reldyn/experiment/arm_capsules.hpp).
struct ArmGeometry {
  std::array<LinkChain, 2> chains;
  std::vector<Capsule> capsules;
  /// The links "auto" pairs: the forearm and wrist links (from the middle moving joint on, tool
  /// links included) of each arm, per arm.
  std::array<std::vector<std::string>, 2> forearm_links;
  bool empty() const { return capsules.empty(); }
};

/// Each step's link frame in {1} for joint positions q of the chain's arm. frames.size() ==
/// chain.steps.size() (caller-sized). No allocation.
void link_frames(const LinkChain& chain, const Eigen::Ref<const VectorX>& q, std::vector<Pose>& frames);

/// Linear velocity Jacobian (3 x chain.dof, {1}) of the point p ({1} coordinates) moving with
/// step `step`'s link (−1: the base, J = 0), from link_frames()' frames. No allocation.
void point_jacobian(const LinkChain& chain, const std::vector<Pose>& frames, int step, const Vector3& p,
                    Eigen::Ref<Matrix3X> jacobian);

/// The closest points of segments p0–p1 and q0–q1: s, t in [0, 1] with c1 = p0 + s (p1 − p0),
/// c2 = q0 + t (q1 − q0). Degenerate segments (points) allowed.
void closest_points(const Vector3& p0, const Vector3& p1, const Vector3& q0, const Vector3& q1, Vector3& c1,
                    Vector3& c2);

/// The capsule pairs a `pairs` text names: "auto" (every forearm link of A with every forearm
/// link of B, and each arm's forearm links with the torso), or "LINK LINK, LINK LINK, ..." with
/// links named "A:name", "B:name" or "torso". Throws reldyn::Error naming an unknown link, a pair
/// within one arm, or a pair without capsules.
std::vector<std::array<int, 2>> capsule_pairs(const ArmGeometry& geometry, const std::string& pairs);

/// Where a chain step's frame needs fewer products (exactly: no bit changes): its origin has no
/// rotation, and its revolute joint turns about the coordinate axis `axis` (0-2; −1: another).
struct StepShape {
  bool plain_origin = false;
  int axis = -1;
};

/// The step's shape, by exact comparisons.
StepShape step_shape(const LinkChain::Step& step);

/// Per cycle: the distance rows' scratch and outputs, sized once.
struct ArmDistanceData {
  ArmDistanceData() = default;
  ArmDistanceData(const ArmGeometry& geometry, const std::string& pairs);
  std::vector<std::array<int, 2>> pairs;   ///< capsule indices
  /// Per arm and chain step, its link's frame (arm_distance_pairs(): up to deepest_step).
  std::array<std::vector<Pose>, 2> frames;
  Matrix3X jacobian_a, jacobian_b;         ///< 3 x (dof_A + dof_B)
  VectorX distance;                        ///< per pair, this cycle (m, surface to surface; arm_distance_pairs(): NaN where known is 0)
  MatrixX gradient;                        ///< pairs x n: ∇d per pair (0 where the axes cross; arm_distance_pairs(): of its rows only)
  VectorX free_acceleration;               ///< n: q̈_free of the rows
  double min_distance = 0.0;               ///< of all pairs, this cycle
  int active = 0;                          ///< pairs whose row the free acceleration violates, this cycle
  /// The law's pairs, this cycle (arm_distance_pairs()): per capsule its ends in {1} and their sum
  /// (twice its axis' midpoint); per pair the closest points, the unit normal, the row's right-hand
  /// side −2ω ḋ − ω² (d − min_m) (where known is 2), and whether the pair is a row of the QP
  /// (row_of: its row, −1 if none).
  std::vector<Vector3> capsule_a, capsule_b, twice_centre;
  std::vector<Vector3> point_a, point_b, normal;
  VectorX needed;
  std::vector<int> row_of;
  int rows = 0;                            ///< pairs that are rows this cycle
  VectorX acceleration;                    ///< scratch: q̈_free + A⁻¹ δτ
  /// Per arm and chain step up to deepest_step: Σ axis_j x_j and Σ o_j × axis_j x_j over the joints
  /// up to it, so that J(p) x = W × p + V for a point p on the step's link: of the acceleration
  /// being checked (twist_*), and of q̇ (velocity_*).
  std::array<std::vector<Vector3>, 2> twist_w, twist_v, velocity_w, velocity_v;
  /// Per arm and chain step up to deepest_step, this cycle (arm_distance_pairs()): its joint's
  /// column of J(p) = W × p + V per unit of the joint, as the columns W, V (revolute: the axis in
  /// {1} and o × axis; prismatic: 0 and the axis; fixed: 0, 0).
  std::array<Matrix3X, 2> step_w, step_v;
  /// Per arm and chain step, its step_shape().
  std::array<std::vector<StepShape>, 2> step_shapes;
  /// Per arm, the deepest chain step a capsule of some pair sits on (−1: none).
  std::array<int, 2> deepest_step = {-1, -1};
  /// The capsules of some pair on a moving link, as {capsule, arm, step} (the others' rate bounds
  /// stay 0).
  std::vector<std::array<int, 3>> moving_capsules;
  /// The bound that rules a pair out before its closest points (arm_distance_pairs()): per capsule
  /// its reach (half its axis plus its radius: the sphere about the axis' midpoint that holds it)
  /// and, this cycle, the largest |J(p) q̇| and |J(p) x| of a point p on its axis (at one of its
  /// ends: J(p) x is affine in p) for q̇ and for the acceleration being checked.
  VectorX reach, speed_bound, acceleration_bound;
  std::vector<int> capsules_used;          ///< the capsules of some pair
  /// Per pair, this cycle: its room, a lower bound of −needed (from distance_bound and the
  /// capsules' speed bounds, or −needed itself): its row holds at any acceleration whose two
  /// capsules' bounds sum to less (−∞ without the bound, +∞ where the axes cross); a lower bound
  /// of its distance (the spheres', or the distance); and what is known of it: 0 only the bound
  /// (distance NaN), 1 its closest points, distance and normal, 2 also its right-hand side.
  VectorX room, distance_bound;
  std::vector<unsigned char> known;
  /// Per pair, the caller's: a row of the QP this cycle whatever its barrier (where its axes do not
  /// cross). The law sets the pairs whose rows its last solution held active, so that the
  /// solver's reuse of that active set finds them: a row that does not bind changes no solution.
  std::vector<unsigned char> keep;
  bool bound = true;                       ///< this cycle's arm_distance_pairs() used the bound
  double min_m = 0.0, omega = 1.0;         ///< this cycle's barrier
};

/// Surface-to-surface distances and their gradients of every pair at q (A's joints, then B's).
/// No allocation.
void arm_distances(const ArmGeometry& geometry, const Eigen::Ref<const VectorX>& q, ArmDistanceData& data);

/// The law's distance rows without a row per pair (docs/constraints.md#distance-between-the-arms):
/// a pair is a row of the QP only where its barrier binds. arm_distance_pairs() computes the
/// pairs' distances, normals and right-hand sides from one pass of link frames per arm, and makes
/// rows [row, row + pairs) of `problem` of the pairs whose row the free acceleration violates
/// (q̈_free as in arm_distance_rows()); the others' rows are absent (sides ±infinity, zero row).
/// After a solve, arm_distance_add_violated() checks every absent pair's row at the solution's
/// joint accelerations and makes rows of those it violates: when it adds none, the solution is the
/// one with every pair a row. With `bound`, a pair is first checked against a conservative bound
/// (per capsule a sphere and the largest speed and acceleration of its axis' points): where the
/// bound proves its row holds, neither its closest points nor its rates are computed (known < 2),
/// and it gets the same rows as without. min_distance is exact either way (the pairs the spheres
/// cannot put beyond the nearest pair found get their closest points); data.distance is NaN for
/// the pairs left at known 0 (pair_distances() gives every pair's). No allocation.
void arm_distance_pairs(const ArmGeometry& geometry, double min_m, double omega, const Eigen::Ref<const VectorX>& q,
                        const Eigen::Ref<const VectorX>& dq, const MatrixX& inverse_inertia,
                        const VectorX& free_acceleration, const VectorX& contact_torque, int row, qp::Problem& problem,
                        ArmDistanceData& data, bool bound = true);

/// Every pair's surface-to-surface distance at the state of the last arm_distance_pairs() (from
/// its capsule ends: off the cycle's path, for reports). distance.size() == pairs. No allocation.
void pair_distances(const ArmGeometry& geometry, const ArmDistanceData& data, Eigen::Ref<VectorX> distance);

/// Makes rows of the absent pairs whose row the solution δτ violates (at q̈_free + A⁻¹ δτ, A⁻¹
/// block-diagonal per arm); returns how many.
int arm_distance_add_violated(const ArmGeometry& geometry, const VectorX& delta_tau, const MatrixX& inverse_inertia,
                              int row, qp::Problem& problem, ArmDistanceData& data);

/// The rows [row, row + pairs) of `problem`, in δτ: ∇d A⁻¹ δτ ≥ −2ω ḋ − ω² (d − min_m) − ∇d q̈_free,
/// q̈_free = free_acceleration (q̈ of the unconstrained torques) − A⁻¹ contact_torque (what the
/// measured contact takes of them). No allocation.
void arm_distance_rows(const ArmGeometry& geometry, double min_m, double omega, const Eigen::Ref<const VectorX>& q,
                       const Eigen::Ref<const VectorX>& dq, const MatrixX& inverse_inertia,
                       const VectorX& free_acceleration, const VectorX& contact_torque, int row, qp::Problem& problem,
                       ArmDistanceData& data);

}  // namespace reldyn
