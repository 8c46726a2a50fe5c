#include "reldyn/control/arm_distance.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "control/block_product.hpp"
#include "core/kernel_clones.hpp"
#include "reldyn/core/error.hpp"

namespace reldyn {

// Where the shortcuts of first_link_frames() apply to a step (exactly, so that they change no bit).
StepShape step_shape(const LinkChain::Step& step) {
  StepShape shape;
  shape.plain_origin = step.origin.rotation == Matrix3::Identity();
  const Vector3& u = step.axis;
  for (int m = 0; m < 3; ++m) {
    if (std::abs(u(m)) == 1.0 && u((m + 1) % 3) == 0.0 && u((m + 2) % 3) == 0.0) shape.axis = m;
  }
  return shape;
}

namespace {

// R Rot(u, v) as R * AngleAxisd(v, u).toRotationMatrix() gives it, to the bit, for u the unit
// coordinate axis ±e_m: that matrix is c and ±s off e_m and (1 − c) + c on it, and its zeros drop
// out of the product, leaving two columns' sums and one scaling.
void rotate_about_axis(Matrix3& r, int m, double sign, double v) {
  constexpr int next[] = {1, 2, 0};
  const int i = next[m], j = next[i];
  double s, c;
  ::sincos(v, &s, &c);  // glibc's: sin and cos as std::sin and std::cos give them, in one call
  s *= sign;
  const Vector3 ri = r.col(i), rj = r.col(j);
  r.col(i) = ri * c + rj * s;
  r.col(j) = ri * -s + rj * c;
  r.col(m) *= (1.0 - c) + c;
}

// The link frames of the chain's first `steps` steps, with the steps' shapes (step_shape()'s, or
// none: found here).
void first_link_frames(const LinkChain& chain, const Eigen::Ref<const VectorX>& q, const StepShape* shapes,
                       Pose* frames, int steps) {
  Pose frame = chain.base;
  for (int k = 0; k < steps; ++k) {
    const LinkChain::Step& s = chain.steps[static_cast<std::size_t>(k)];
    const StepShape shape = shapes ? shapes[k] : step_shape(s);
    if (shape.plain_origin) {
      frame.position += frame.rotation * s.origin.position;
    } else {
      frame = frame * s.origin;
    }
    if (s.joint >= 0) {
      const double v = q(s.joint);
      if (s.prismatic) {
        frame.position += frame.rotation * (v * s.axis);
      } else if (shape.axis >= 0) {
        rotate_about_axis(frame.rotation, shape.axis, s.axis(shape.axis), v);
      } else {
        frame.rotation = frame.rotation * Eigen::AngleAxisd(v, s.axis).toRotationMatrix();
      }
    }
    frames[k] = frame;
  }
}

}  // namespace

void link_frames(const LinkChain& chain, const Eigen::Ref<const VectorX>& q, std::vector<Pose>& frames) {
  first_link_frames(chain, q, nullptr, frames.data(), static_cast<int>(chain.steps.size()));
}

// A joint's motion keeps its axis and its frame's origin: both are read from the child's frame.
void point_jacobian(const LinkChain& chain, const std::vector<Pose>& frames, int step, const Vector3& p,
                    Eigen::Ref<Matrix3X> jacobian) {
  jacobian.setZero();
  for (int k = 0; k <= step; ++k) {
    const LinkChain::Step& s = chain.steps[static_cast<std::size_t>(k)];
    if (s.joint < 0) continue;
    const Vector3 axis = frames[static_cast<std::size_t>(k)].rotation * s.axis;
    jacobian.col(s.joint) = s.prismatic ? axis : Vector3(axis.cross(p - frames[static_cast<std::size_t>(k)].position));
  }
}

// Ericson, Real-Time Collision Detection (2005), 5.1.9.
void closest_points(const Vector3& p0, const Vector3& p1, const Vector3& q0, const Vector3& q1, Vector3& c1,
                    Vector3& c2) {
  constexpr double eps = 1e-14;
  const Vector3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  if (a <= eps && e <= eps) {
    // both points
  } else if (a <= eps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= eps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > eps * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  c1 = p0 + s * d1;
  c2 = q0 + t * d2;
}

namespace {

std::vector<int> capsules_of(const ArmGeometry& g, const std::string& link) {
  std::vector<int> out;
  for (std::size_t i = 0; i < g.capsules.size(); ++i) {
    if (g.capsules[i].link == link) out.push_back(static_cast<int>(i));
  }
  return out;
}

int arm_of(const std::string& link) { return link.rfind("A:", 0) == 0 ? 0 : link.rfind("B:", 0) == 0 ? 1 : 2; }

void add_link_pair(const ArmGeometry& g, const std::string& a, const std::string& b,
                   std::vector<std::array<int, 2>>& out) {
  const std::vector<int> ca = capsules_of(g, a), cb = capsules_of(g, b);
  for (const auto& [name, list] : {std::pair{&a, &ca}, std::pair{&b, &cb}}) {
    if (list->empty())
      throw Error("controller: 'constraint_arm_distance_pairs': link '" + *name +
                  "' has no capsule (no such link, or no <collision> cylinder, sphere or box)");
  }
  if (arm_of(a) == arm_of(b))
    throw Error("controller: 'constraint_arm_distance_pairs': '" + a + "' and '" + b + "' are on the same body");
  for (int i : ca) {
    for (int j : cb) out.push_back({i, j});
  }
}

}  // namespace

std::vector<std::array<int, 2>> capsule_pairs(const ArmGeometry& g, const std::string& pairs) {
  std::vector<std::array<int, 2>> out;
  if (pairs == "auto") {
    for (const std::string& a : g.forearm_links[0]) {
      for (const std::string& b : g.forearm_links[1]) add_link_pair(g, a, b, out);
    }
    if (!capsules_of(g, "torso").empty()) {
      for (const auto& links : g.forearm_links) {
        for (const std::string& a : links) add_link_pair(g, a, "torso", out);
      }
    }
    return out;
  }
  std::stringstream list(pairs);
  std::string item;
  while (std::getline(list, item, ',')) {
    std::stringstream words(item);
    std::string a, b, extra;
    if (!(words >> a >> b) || (words >> extra))
      throw Error("controller: 'constraint_arm_distance_pairs' must be \"auto\" or \"LINK LINK, ...\", got '" + item +
                  "'");
    add_link_pair(g, a, b, out);
  }
  if (out.empty()) throw Error("controller: 'constraint_arm_distance_pairs' names no pair");
  return out;
}

ArmDistanceData::ArmDistanceData(const ArmGeometry& g, const std::string& pair_text)
    : pairs(capsule_pairs(g, pair_text)),
      jacobian_a(Matrix3X::Zero(3, g.chains[0].dof + g.chains[1].dof)),
      jacobian_b(Matrix3X::Zero(3, g.chains[0].dof + g.chains[1].dof)),
      distance(VectorX::Zero(static_cast<Eigen::Index>(pairs.size()))),
      gradient(MatrixX::Zero(static_cast<Eigen::Index>(pairs.size()), g.chains[0].dof + g.chains[1].dof)),
      free_acceleration(VectorX::Zero(g.chains[0].dof + g.chains[1].dof)),
      capsule_a(g.capsules.size()),
      capsule_b(g.capsules.size()),
      twice_centre(g.capsules.size()),
      point_a(pairs.size()),
      point_b(pairs.size()),
      normal(pairs.size()),
      needed(VectorX::Zero(static_cast<Eigen::Index>(pairs.size()))),
      row_of(pairs.size(), -1),
      acceleration(VectorX::Zero(g.chains[0].dof + g.chains[1].dof)),
      reach(VectorX::Zero(static_cast<Eigen::Index>(g.capsules.size()))),
      speed_bound(VectorX::Zero(static_cast<Eigen::Index>(g.capsules.size()))),
      acceleration_bound(VectorX::Zero(static_cast<Eigen::Index>(g.capsules.size()))),
      room(VectorX::Zero(static_cast<Eigen::Index>(pairs.size()))),
      distance_bound(VectorX::Zero(static_cast<Eigen::Index>(pairs.size()))),
      known(pairs.size(), 0),
      keep(pairs.size(), 0) {
  for (int arm = 0; arm < 2; ++arm) {
    const std::size_t steps = g.chains[arm].steps.size();
    frames[arm].resize(steps);
    for (auto* twist : {&twist_w, &twist_v, &velocity_w, &velocity_v}) (*twist)[arm].resize(steps);
    step_w[arm] = step_v[arm] = Matrix3X::Zero(3, static_cast<Eigen::Index>(steps));
    for (const LinkChain::Step& s : g.chains[arm].steps) step_shapes[arm].push_back(step_shape(s));
  }
  std::vector<char> used(g.capsules.size(), 0);
  for (const auto& pair : pairs) used[static_cast<std::size_t>(pair[0])] = used[static_cast<std::size_t>(pair[1])] = 1;
  for (std::size_t i = 0; i < g.capsules.size(); ++i) {
    const Capsule& c = g.capsules[i];
    reach(static_cast<Eigen::Index>(i)) = 0.5 * (c.b - c.a).norm() + c.radius;
    if (!used[i]) continue;
    capsules_used.push_back(static_cast<int>(i));
    if (c.arm == 2 || c.step < 0) continue;
    moving_capsules.push_back({static_cast<int>(i), c.arm, c.step});
    deepest_step[static_cast<std::size_t>(c.arm)] = std::max(deepest_step[static_cast<std::size_t>(c.arm)], c.step);
  }
}

namespace {

// A capsule's end points in {1}, and the Jacobian of a point on it (its arm's columns of `jacobian`).
void capsule_ends(const ArmGeometry& g, const ArmDistanceData& d, const Capsule& c, Vector3& a, Vector3& b) {
  if (c.arm == 2) {
    a = c.a;
    b = c.b;
    return;
  }
  const std::size_t arm = static_cast<std::size_t>(c.arm);
  const Pose& frame = c.step < 0 ? g.chains[arm].base : d.frames[arm][static_cast<std::size_t>(c.step)];
  a = frame.position + frame.rotation * c.a;
  b = frame.position + frame.rotation * c.b;
}

void capsule_point_jacobian(const ArmGeometry& g, const ArmDistanceData& d, const Capsule& c, const Vector3& p,
                            Matrix3X& jacobian) {
  jacobian.setZero();
  if (c.arm == 2) return;
  const int dof_A = g.chains[0].dof;
  const int first = c.arm == 0 ? 0 : dof_A;
  const LinkChain& chain = g.chains[static_cast<std::size_t>(c.arm)];
  point_jacobian(chain, d.frames[static_cast<std::size_t>(c.arm)], c.step, p, jacobian.middleCols(first, chain.dof));
}

}  // namespace

void arm_distances(const ArmGeometry& g, const Eigen::Ref<const VectorX>& q, ArmDistanceData& d) {
  const int dof_A = g.chains[0].dof;
  link_frames(g.chains[0], q.head(dof_A), d.frames[0]);
  link_frames(g.chains[1], q.tail(g.chains[1].dof), d.frames[1]);
  d.min_distance = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < d.pairs.size(); ++k) {
    const Capsule& ca = g.capsules[static_cast<std::size_t>(d.pairs[k][0])];
    const Capsule& cb = g.capsules[static_cast<std::size_t>(d.pairs[k][1])];
    Vector3 a0, a1, b0, b1, pa, pb;
    capsule_ends(g, d, ca, a0, a1);
    capsule_ends(g, d, cb, b0, b1);
    closest_points(a0, a1, b0, b1, pa, pb);
    const Vector3 between = pb - pa;
    const double centre = between.norm();
    const Eigen::Index row = static_cast<Eigen::Index>(k);
    d.distance(row) = centre - ca.radius - cb.radius;
    d.min_distance = std::min(d.min_distance, d.distance(row));
    if (!(centre > 1e-9)) {  // axes crossing: no direction to push along
      d.gradient.row(row).setZero();
      continue;
    }
    const Vector3 n = between / centre;
    capsule_point_jacobian(g, d, ca, pa, d.jacobian_a);
    capsule_point_jacobian(g, d, cb, pb, d.jacobian_b);
    d.jacobian_b -= d.jacobian_a;
    d.gradient.row(row).noalias() = n.transpose() * d.jacobian_b;
  }
}

void arm_distance_rows(const ArmGeometry& g, double min_m, double omega, const Eigen::Ref<const VectorX>& q,
                       const Eigen::Ref<const VectorX>& dq, const MatrixX& inverse_inertia,
                       const VectorX& free_acceleration, const VectorX& contact_torque, int row, qp::Problem& p,
                       ArmDistanceData& d) {
  arm_distances(g, q, d);
  block_product(inverse_inertia, g.chains[0].dof, contact_torque, d.free_acceleration);
  d.free_acceleration = free_acceleration - d.free_acceleration;
  const Eigen::Index pairs = static_cast<Eigen::Index>(d.pairs.size());
  p.A.middleRows(row, pairs).noalias() = d.gradient * inverse_inertia;
  d.active = 0;
  for (Eigen::Index k = 0; k < pairs; ++k) {
    const double rate = d.gradient.row(k).dot(dq);
    const double needed = -2.0 * omega * rate - omega * omega * (d.distance(k) - min_m);
    const double lower = needed - d.gradient.row(k).dot(d.free_acceleration);
    const bool crossing = d.gradient.row(k).isZero(0.0);
    p.lower(row + k) = crossing ? -std::numeric_limits<double>::infinity() : lower;
    p.upper(row + k) = std::numeric_limits<double>::infinity();
    d.active += !crossing && lower > 0.0;
  }
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Each step's columns W, V of J(p) = W × p + V per unit of its joint (ArmDistanceData::step_w,
// step_v), up to the deepest step: a revolute joint's column is axis × (p − o) = axis × p + o × axis.
void step_columns(const LinkChain& chain, const std::vector<Pose>& frames, int deepest, Matrix3X& w, Matrix3X& v) {
  for (int k = 0; k <= deepest; ++k) {
    const LinkChain::Step& s = chain.steps[static_cast<std::size_t>(k)];
    if (s.joint < 0) continue;
    const Pose& frame = frames[static_cast<std::size_t>(k)];
    const Vector3 axis = frame.rotation * s.axis;
    if (s.prismatic) {
      v.col(k) = axis;
    } else {
      w.col(k) = axis;
      v.col(k) = frame.position.cross(axis);
    }
  }
}

using Twists = std::array<std::vector<Vector3>, 2>;

// W, V of each step's link up to the deepest (ArmDistanceData::twist_w, twist_v), from
// step_columns(), for each of N joint vectors x[n] (A's joints, then B's) into w[n], v[n]: one
// pass over each arm's steps.
template <std::size_t N>
void twists(const ArmGeometry& g, const ArmDistanceData& d, const std::array<const double*, N>& x,
            const std::array<Twists*, N>& w, const std::array<Twists*, N>& v) {
  for (std::size_t arm = 0; arm < 2; ++arm) {
    const std::vector<LinkChain::Step>& steps = g.chains[arm].steps;
    const Eigen::Index first = arm == 0 ? 0 : g.chains[0].dof;
    std::array<Vector3, N> sum_w, sum_v;
    for (std::size_t n = 0; n < N; ++n) sum_w[n] = sum_v[n] = Vector3::Zero();
    for (int k = 0; k <= d.deepest_step[arm]; ++k) {
      const int joint = steps[static_cast<std::size_t>(k)].joint;
      for (std::size_t n = 0; n < N; ++n) {
        if (joint >= 0) {
          const double xj = x[n][first + joint];
          sum_w[n] += xj * d.step_w[arm].col(k);
          sum_v[n] += xj * d.step_v[arm].col(k);
        }
        (*w[n])[arm][static_cast<std::size_t>(k)] = sum_w[n];
        (*v[n])[arm][static_cast<std::size_t>(k)] = sum_v[n];
      }
    }
  }
}

// J(p) x of point p on capsule c, from twists().
Vector3 point_rate(const Twists& w, const Twists& v, const Capsule& c, const Vector3& p) {
  if (c.arm == 2 || c.step < 0) return Vector3::Zero();
  const std::size_t arm = static_cast<std::size_t>(c.arm), step = static_cast<std::size_t>(c.step);
  return w[arm][step].cross(p) + v[arm][step];
}

// ∇d x of pair k, from twists().
double pair_rate(const ArmGeometry& g, const ArmDistanceData& d, const Twists& w, const Twists& v, std::size_t k) {
  const Capsule& ca = g.capsules[static_cast<std::size_t>(d.pairs[k][0])];
  const Capsule& cb = g.capsules[static_cast<std::size_t>(d.pairs[k][1])];
  return d.normal[k].dot(point_rate(w, v, cb, d.point_b[k]) - point_rate(w, v, ca, d.point_a[k]));
}

// Slack of the bound's tests for rounding: relative 1e-9 of the sizes compared, far above the
// error of their sums (~1e-15 relative).
constexpr double kSlack = 1e-9;

// Per used capsule on a moving link, max |J(p) x| over its axis' ends (J(p) x is affine in p, its
// norm convex: the largest over the axis is at an end), raised by the slack: for each of N
// twists() w[n], v[n] into bound[n], in one pass over the capsules.
template <std::size_t N>
void capsule_rate_bounds(const ArmDistanceData& d, const std::array<const Twists*, N>& w,
                         const std::array<const Twists*, N>& v, const std::array<VectorX*, N>& bound) {
  for (const auto& [i, arm, step] : d.moving_capsules) {
    const Vector3& a = d.capsule_a[static_cast<std::size_t>(i)];
    const Vector3& b = d.capsule_b[static_cast<std::size_t>(i)];
    for (std::size_t n = 0; n < N; ++n) {
      const Vector3& W = (*w[n])[static_cast<std::size_t>(arm)][static_cast<std::size_t>(step)];
      const Vector3& V = (*v[n])[static_cast<std::size_t>(arm)][static_cast<std::size_t>(step)];
      const double largest = std::max((W.cross(a) + V).squaredNorm(), (W.cross(b) + V).squaredNorm());
      (*bound[n])(i) = std::sqrt(largest) * (1.0 + kSlack) + kSlack;
    }
  }
}

// Pair k's room from a lower bound `distance` of d: ω² (d − d_min) − 2ω (V_a + V_b), less the
// slack, is below −needed (ḋ ≥ −(V_a + V_b)); the row ∇d x ≥ needed holds wherever
// x_a + x_b < room, as ∇d x ≥ −(x_a + x_b).
double room_from_distance(double omega, double min_m, double speed_a, double speed_b, double distance) {
  const double gap = omega * omega * (distance - min_m);
  const double speeds = 2.0 * omega * (speed_a + speed_b);
  return gap - speeds - kSlack * (1.0 + std::abs(gap) + speeds);
}

double room_from_distance(const ArmDistanceData& d, std::size_t k, double distance) {
  return room_from_distance(d.omega, d.min_m, d.speed_bound(d.pairs[k][0]), d.speed_bound(d.pairs[k][1]), distance);
}

// Pair k's closest points, distance and normal (known 1) and its room from them; axes crossing:
// no direction to push along, no row (known 2, room +∞).
void pair_points(const ArmGeometry& g, std::size_t k, ArmDistanceData& d) {
  const std::size_t a = static_cast<std::size_t>(d.pairs[k][0]), b = static_cast<std::size_t>(d.pairs[k][1]);
  closest_points(d.capsule_a[a], d.capsule_b[a], d.capsule_a[b], d.capsule_b[b], d.point_a[k], d.point_b[k]);
  const Vector3 between = d.point_b[k] - d.point_a[k];
  const double centre = between.norm();
  const Eigen::Index i = static_cast<Eigen::Index>(k);
  d.distance(i) = centre - g.capsules[a].radius - g.capsules[b].radius;
  d.distance_bound(i) = d.distance(i);
  if (!(centre > 1e-9)) {
    d.normal[k].setZero();
    d.needed(i) = -kInf;
    d.room(i) = kInf;
    d.known[k] = 2;
    return;
  }
  d.normal[k] = between / centre;
  d.room(i) = d.bound ? room_from_distance(d, k, d.distance(i)) : -kInf;
  d.known[k] = 1;
}

// Pair k's right-hand side −2ω ḋ − ω² (d − d_min) (known 2) and its room −needed, from its points.
void pair_needed(const ArmGeometry& g, std::size_t k, ArmDistanceData& d) {
  const Eigen::Index i = static_cast<Eigen::Index>(k);
  d.needed(i) = -2.0 * d.omega * pair_rate(g, d, d.velocity_w, d.velocity_v, k) - d.omega * d.omega * (d.distance(i) - d.min_m);
  d.room(i) = d.bound ? -d.needed(i) - kSlack * (1.0 + std::abs(d.needed(i))) : -kInf;
  d.known[k] = 2;
}

// Whether the bound shows pair k's row holds at the acceleration of twist_w/v (whose capsules'
// rate bounds are acceleration_bound): computes what it needs to decide (the pair's points, then
// its right-hand side); false leaves the pair at known 2 for the exact test.
// The test of the room alone, inline in the pairs' loops (most pairs end there).
inline bool room_holds(const ArmDistanceData& d, std::size_t k) {
  const double* bound = d.acceleration_bound.data();
  const std::array<int, 2>& pair = d.pairs[k];
  return d.room.data()[k] > bound[pair[0]] + bound[pair[1]];
}

[[gnu::noinline]] bool bound_holds_after_more(const ArmGeometry& g, std::size_t k, ArmDistanceData& d) {
  const double x = d.acceleration_bound(d.pairs[k][0]) + d.acceleration_bound(d.pairs[k][1]);
  const Eigen::Index i = static_cast<Eigen::Index>(k);
  while (!(d.room(i) > x)) {
    if (d.known[k] == 2) return false;
    if (d.known[k] == 0)
      pair_points(g, k, d);
    else
      pair_needed(g, k, d);
  }
  return true;
}

bool bound_holds(const ArmGeometry& g, std::size_t k, ArmDistanceData& d) {
  return room_holds(d, k) || bound_holds_after_more(g, k, d);
}

// Every pair at known 0 (distance NaN): its room from the spheres about its capsules' axes,
// d ≥ |m_b − m_a| − R_a − R_b. Raw pointers and local scalars: the stores cannot then force
// reloads of d's members.
void pair_spheres(ArmDistanceData& d) {
  const std::array<int, 2>* pairs = d.pairs.data();
  const Vector3* twice_centre = d.twice_centre.data();
  const double* reach = d.reach.data();
  const double* speed = d.speed_bound.data();
  double* distance_bound = d.distance_bound.data();
  double* room = d.room.data();
  const double omega = d.omega, min_m = d.min_m;
  for (std::size_t k = 0; k < d.pairs.size(); ++k) {
    const int a = pairs[k][0], b = pairs[k][1];
    const Vector3 twice_between = twice_centre[b] - twice_centre[a];
    distance_bound[k] = 0.5 * twice_between.norm() - reach[a] - reach[b] - kSlack;
    room[k] = room_from_distance(omega, min_m, speed[a], speed[b], distance_bound[k]);
  }
  d.distance.setConstant(std::numeric_limits<double>::quiet_NaN());
  std::fill(d.known.begin(), d.known.end(), static_cast<unsigned char>(0));
}

// Pair k's entries of ∇d = nᵀ (J_b − J_a) in the columns of capsule c's arm, from step_columns():
// sign nᵀ J(p) of its point p, sign −1 for c the pair's first (exactly the entries of the
// difference: the other capsule is on another arm or the torso).
void gradient_of_capsule(const ArmGeometry& g, std::size_t k, const Capsule& c, const Vector3& p, double sign,
                         ArmDistanceData& d) {
  if (c.arm == 2) return;
  const std::size_t arm = static_cast<std::size_t>(c.arm);
  const Eigen::Index first = arm == 0 ? 0 : g.chains[0].dof;
  for (int j = 0; j <= c.step; ++j) {
    const LinkChain::Step& s = g.chains[arm].steps[static_cast<std::size_t>(j)];
    if (s.joint < 0) continue;
    const Vector3& o = d.frames[arm][static_cast<std::size_t>(j)].position;
    const Vector3 column = s.prismatic ? Vector3(d.step_v[arm].col(j)) : Vector3(d.step_w[arm].col(j).cross(p - o));
    d.gradient(static_cast<Eigen::Index>(k), first + s.joint) = sign * d.normal[k].dot(column);
  }
}

// Pair k's row: ∇d, the row ∇d A⁻¹ per arm's block.
void make_row(const ArmGeometry& g, std::size_t k, const MatrixX& inverse_inertia, int row, qp::Problem& p,
              ArmDistanceData& d) {
  const Eigen::Index i = static_cast<Eigen::Index>(k), r = row + i;
  d.gradient.row(i).setZero();
  gradient_of_capsule(g, k, g.capsules[static_cast<std::size_t>(d.pairs[k][0])], d.point_a[k], -1.0, d);
  gradient_of_capsule(g, k, g.capsules[static_cast<std::size_t>(d.pairs[k][1])], d.point_b[k], 1.0, d);
  const Eigen::Index nA = g.chains[0].dof, nB = g.chains[1].dof;
  if (nA == 7 && nB == 7) {  // fixed sizes: Eigen's run-time sized products cost more in their set-up than in the sums
    p.A.row(r).head<7>().noalias() = d.gradient.row(i).head<7>().lazyProduct(inverse_inertia.topLeftCorner<7, 7>());
    p.A.row(r).segment<7>(7).noalias() = d.gradient.row(i).segment<7>(7).lazyProduct(inverse_inertia.block<7, 7>(7, 7));
  } else {
    p.A.row(r).head(nA).noalias() = d.gradient.row(i).head(nA) * inverse_inertia.topLeftCorner(nA, nA);
    p.A.row(r).tail(nB).noalias() = d.gradient.row(i).tail(nB) * inverse_inertia.bottomRightCorner(nB, nB);
  }
  p.lower(r) = d.needed(i) - d.gradient.row(i).dot(d.free_acceleration);
  p.upper(r) = kInf;
  d.row_of[k] = static_cast<int>(r);
  ++d.rows;
}

// Pair k's closest points and right-hand side, however much the bound had computed (known 2);
// false where its axes cross (no direction to push along: no row).
bool pair_right_hand_side(const ArmGeometry& g, std::size_t k, ArmDistanceData& d) {
  if (d.known[k] == 0) pair_points(g, k, d);
  if (d.known[k] == 1) pair_needed(g, k, d);
  return std::isfinite(d.needed(static_cast<Eigen::Index>(k)));
}

// An absent row stays as the last drop or the problem's constructor left it (nothing else writes
// the distance rows): only a row of the last cycle is cleared.
void drop_row(std::size_t k, int row, qp::Problem& p, ArmDistanceData& d) {
  if (d.row_of[k] < 0) return;
  const Eigen::Index r = row + static_cast<Eigen::Index>(k);
  p.A.row(r).setZero();
  p.lower(r) = -kInf;
  p.upper(r) = kInf;
  d.row_of[k] = -1;
}

// The nearest pair's distance from `nearest`, that of the pairs whose distance is known: the
// closest points of each pair left at known 0 whose spheres could come nearer than the nearest found.
// With no distance known yet (the arms apart), the pair whose spheres come nearest goes first:
// the others' spheres then mostly stay beyond it.
void exact_min_distance(const ArmGeometry& g, ArmDistanceData& d, double nearest) {
  if (nearest == kInf && !d.pairs.empty()) {
    std::size_t first = 0;
    for (std::size_t k = 1; k < d.pairs.size(); ++k) {
      if (d.distance_bound(static_cast<Eigen::Index>(k)) < d.distance_bound(static_cast<Eigen::Index>(first))) first = k;
    }
    if (d.known[first] == 0) pair_points(g, first, d);
    nearest = d.distance(static_cast<Eigen::Index>(first));
  }
  for (std::size_t k = 0; k < d.pairs.size(); ++k) {
    if (d.known[k] > 0 || d.distance_bound(static_cast<Eigen::Index>(k)) > nearest) continue;
    pair_points(g, k, d);
    nearest = std::min(nearest, d.distance(static_cast<Eigen::Index>(k)));
  }
  d.min_distance = nearest;
}

}  // namespace

RELDYN_KERNEL void arm_distance_pairs(const ArmGeometry& g, double min_m, double omega, const Eigen::Ref<const VectorX>& q,
                        const Eigen::Ref<const VectorX>& dq, const MatrixX& inverse_inertia,
                        const VectorX& free_acceleration, const VectorX& contact_torque, int row, qp::Problem& p,
                        ArmDistanceData& d, bool bound) {
  d.min_m = min_m;
  d.omega = omega;
  d.bound = bound;
  for (std::size_t arm = 0; arm < 2; ++arm) {
    const LinkChain& chain = g.chains[arm];
    first_link_frames(chain, q.segment(arm == 0 ? 0 : g.chains[0].dof, chain.dof), d.step_shapes[arm].data(),
                      d.frames[arm].data(), d.deepest_step[arm] + 1);
    step_columns(chain, d.frames[arm], d.deepest_step[arm], d.step_w[arm], d.step_v[arm]);
  }
  for (int i : d.capsules_used) {
    const std::size_t c = static_cast<std::size_t>(i);
    capsule_ends(g, d, g.capsules[c], d.capsule_a[c], d.capsule_b[c]);
    d.twice_centre[c] = d.capsule_a[c] + d.capsule_b[c];
  }
  block_product(inverse_inertia, g.chains[0].dof, contact_torque, d.free_acceleration);
  d.free_acceleration = free_acceleration - d.free_acceleration;
  twists<2>(g, d, {dq.data(), d.free_acceleration.data()}, {&d.velocity_w, &d.twist_w}, {&d.velocity_v, &d.twist_v});
  if (bound) {
    capsule_rate_bounds<2>(d, {&d.velocity_w, &d.twist_w}, {&d.velocity_v, &d.twist_v},
                           {&d.speed_bound, &d.acceleration_bound});
  }
  d.active = d.rows = 0;
  if (bound) pair_spheres(d);
  double nearest = kInf;  // of the pairs whose distance is known
  for (std::size_t k = 0; k < d.pairs.size(); ++k) {
    if (!bound) {
      pair_points(g, k, d);
      if (d.known[k] == 1) pair_needed(g, k, d);
    }
    const bool kept = d.keep[k] && pair_right_hand_side(g, k, d);
    const bool violated =
        !bound_holds(g, k, d) && d.needed(static_cast<Eigen::Index>(k)) - pair_rate(g, d, d.twist_w, d.twist_v, k) > 0.0;
    d.active += violated;
    if (kept || violated) {
      make_row(g, k, inverse_inertia, row, p, d);
    } else {
      drop_row(k, row, p, d);
    }
    if (d.known[k] > 0) nearest = std::min(nearest, d.distance(static_cast<Eigen::Index>(k)));
  }
  exact_min_distance(g, d, nearest);
}

RELDYN_KERNEL int arm_distance_add_violated(const ArmGeometry& g, const VectorX& delta_tau, const MatrixX& inverse_inertia, int row,
                              qp::Problem& p, ArmDistanceData& d) {
  block_product(inverse_inertia, g.chains[0].dof, delta_tau, d.acceleration);
  d.acceleration += d.free_acceleration;
  twists<1>(g, d, {d.acceleration.data()}, {&d.twist_w}, {&d.twist_v});
  if (d.bound) capsule_rate_bounds<1>(d, {&d.twist_w}, {&d.twist_v}, {&d.acceleration_bound});
  int added = 0;
  for (std::size_t k = 0; k < d.pairs.size(); ++k) {
    if (d.row_of[k] >= 0 || bound_holds(g, k, d)) continue;
    const double needed = d.needed(static_cast<Eigen::Index>(k));
    // Violated beyond rounding: the solver's own tolerance is 1e-10 relative.
    if (pair_rate(g, d, d.twist_w, d.twist_v, k) < needed - 1e-9 * (1.0 + std::abs(needed))) {
      make_row(g, k, inverse_inertia, row, p, d);
      ++added;
    }
  }
  return added;
}

void pair_distances(const ArmGeometry& g, const ArmDistanceData& d, Eigen::Ref<VectorX> distance) {
  if (distance.size() != static_cast<Eigen::Index>(d.pairs.size()))
    throw Error("pair_distances: " + std::to_string(d.pairs.size()) + " pairs, got " + std::to_string(distance.size()) +
                " entries");
  for (std::size_t k = 0; k < d.pairs.size(); ++k) {
    const std::size_t a = static_cast<std::size_t>(d.pairs[k][0]), b = static_cast<std::size_t>(d.pairs[k][1]);
    Vector3 pa, pb;
    closest_points(d.capsule_a[a], d.capsule_b[a], d.capsule_a[b], d.capsule_b[b], pa, pb);
    distance(static_cast<Eigen::Index>(k)) = (pb - pa).norm() - g.capsules[a].radius - g.capsules[b].radius;
  }
}

}  // namespace reldyn
