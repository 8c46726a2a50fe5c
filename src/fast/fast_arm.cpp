#include "reldyn/fast/fast_arm.hpp"

#include <array>
#include <cmath>
#include <type_traits>
#include <vector>

#include <Eigen/Geometry>

#include "reldyn/core/error.hpp"
#include "core/kernel_clones.hpp"
#include "reldyn/urdf/arm_description.hpp"
#include "core/two_lanes.hpp"

namespace reldyn {

namespace {

template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Mat3 = Eigen::Matrix<T, 3, 3>;

// A symmetric 3x3 matrix (a rotational inertia) by its six distinct entries: the backward pass
// turns and sums one per body, and the full 3x3 products did the off-diagonal work twice.
template <typename T = double>
struct Symmetric3 {
  T xx, yy, zz, xy, xz, yz;

  static Symmetric3 zero() { return {T(0.0), T(0.0), T(0.0), T(0.0), T(0.0), T(0.0)}; }
  static Symmetric3 of(const Mat3<T>& m) { return {m(0, 0), m(1, 1), m(2, 2), m(0, 1), m(0, 2), m(1, 2)}; }
  Mat3<T> full() const {
    Mat3<T> m;
    m << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    return m;
  }

  // R S Rᵀ: X = R S, then the upper triangle of X Rᵀ.
  Symmetric3 rotated(const Mat3<T>& R) const {
    Mat3<T> X;
    for (int r = 0; r < 3; ++r) {
      X(r, 0) = R(r, 0) * xx + R(r, 1) * xy + R(r, 2) * xz;
      X(r, 1) = R(r, 0) * xy + R(r, 1) * yy + R(r, 2) * yz;
      X(r, 2) = R(r, 0) * xz + R(r, 1) * yz + R(r, 2) * zz;
    }
    const auto entry = [&](int r, int c) { return X(r, 0) * R(c, 0) + X(r, 1) * R(c, 1) + X(r, 2) * R(c, 2); };
    return {entry(0, 0), entry(1, 1), entry(2, 2), entry(0, 1), entry(0, 2), entry(1, 2)};
  }

  // += m (|c|² I − c cᵀ): a point mass m at c (parallel axes).
  void add_point_mass(const T& m, const Vec3<T>& c) {
    const Vec3<T> mc = m * c;
    xx += mc(1) * c(1) + mc(2) * c(2);
    yy += mc(0) * c(0) + mc(2) * c(2);
    zz += mc(0) * c(0) + mc(1) * c(1);
    xy -= mc(0) * c(1);
    xz -= mc(0) * c(2);
    yz -= mc(1) * c(2);
  }

  Symmetric3& operator+=(const Symmetric3& o) {
    xx += o.xx, yy += o.yy, zz += o.zz, xy += o.xy, xz += o.xz, yz += o.yz;
    return *this;
  }

  // Through the full matrix, as Eigen's lazy 3x3 product: a Vec3 built from three sums made the
  // double kernel store three scalars that the next sum loaded as one 16-byte packet, a stalled
  // store-to-load forwarding that took 11 % of the one-arm backward pass.
  Vec3<T> operator*(const Vec3<T>& v) const { return full() * v; }
};

// One moving joint and the rigid body it carries (its child link plus every fixed link up to
// the next moving joint), in the body frame B: the joint frame rotated so that the axis is z.
// T is double for one arm, TwoLanes for two arms computed in lockstep (two_lanes.hpp).
template <typename T = double>
struct Joint {
  Mat3<T> rotation = Mat3<T>::Identity();  // B at q = 0 in the parent body's B (or the base)
  // Most URDF frames turn by multiples of 90°, so `rotation` is often a signed permutation:
  // column c is sign[c] times unit vector source[c] (source[0] < 0: it is not one).
  std::array<int, 3> source{-1, -1, -1};
  Vec3<T> sign = Vec3<T>::Zero();
  Vec3<T> position = Vec3<T>::Zero();
  bool prismatic = false;
  T mass = 0.0;
  Vec3<T> com = Vec3<T>::Zero();           // in B
  Symmetric3<T> rotational = Symmetric3<T>::zero();  // about the COM, B axes
};

// Per-body quantities of one compute(), all in the base frame.
template <typename T>
struct BodyState {
  Mat3<T> rotation;
  Vec3<T> position;
  Vec3<T> omega, alpha, acceleration;  // angular velocity/acceleration, origin acceleration at q̈ = 0
  Vec3<T> s_angular, s_linear;         // motion subspace about the base origin [ω; v_O] per unit q̇
  T sine, cosine;                      // of a revolute joint's q
};

struct ChainModel {
  std::vector<Joint<>> joints;
  Pose tip;  // tip link frame in the last body's B
};

Pose compose(const Pose& a, const Pose& b) {
  Pose c;
  c.rotation = a.rotation * b.rotation;
  c.position = a.position + a.rotation * b.position;
  return c;
}

// Adds a link's inertia, given in a frame `link_in_body` of the body, to the body's.
void add_inertia(Joint<>& body, const Pose& link_in_body, const BodyInertia& link) {
  if (!(link.mass > 0.0)) return;
  const Vector3 com = link_in_body.rotation * link.com + link_in_body.position;
  const Matrix3 rotational = link_in_body.rotation * link.rotational * link_in_body.rotation.transpose();
  const double mass = body.mass + link.mass;
  const Vector3 total_com = (body.mass * body.com + link.mass * com) / mass;
  // Parallel axes: move both inertias to the common COM.
  const auto shift = [](double m, const Vector3& d) {
    return Matrix3(m * (d.squaredNorm() * Matrix3::Identity() - d * d.transpose()));
  };
  body.rotational = Symmetric3<>::of(body.rotational.full() + shift(body.mass, body.com - total_com) + rotational +
                                      shift(link.mass, com - total_com));
  body.mass = mass;
  body.com = total_com;
}

// Fills joint.source and joint.sign where joint.rotation is a signed permutation to 1e-12 (the
// entries it rounds are the 1e-16 leftovers of cos(π/2) and of turning axes onto z).
void find_signed_permutation(Joint<>& joint) {
  constexpr double kTolerance = 1e-12;
  std::array<int, 3> source{};
  Vector3 sign;
  for (int c = 0; c < 3; ++c) {
    Eigen::Index row;
    const double largest = joint.rotation.col(c).cwiseAbs().maxCoeff(&row);
    if (std::abs(largest - 1.0) > kTolerance || joint.rotation.col(c).squaredNorm() - 1.0 > kTolerance) return;
    source[static_cast<std::size_t>(c)] = static_cast<int>(row);
    sign(c) = joint.rotation(row, c) > 0.0 ? 1.0 : -1.0;
  }
  joint.source = source;
  joint.sign = sign;
}

ChainModel build_chain(const ArmDescription& description) {
  ChainModel chain;
  Pose frame;  // the current link's frame in the last body's B (the base frame before any joint)
  for (const ChainJoint& joint : description.joints) {
    frame = compose(frame, joint.origin);
    if (joint.type != JointType::fixed) {
      const Matrix3 axis_frame =
          Eigen::Quaterniond::FromTwoVectors(Vector3::UnitZ(), joint.axis).toRotationMatrix();
      Joint<> body;
      body.rotation = frame.rotation * axis_frame;
      body.position = frame.position;
      body.prismatic = joint.type == JointType::prismatic;
      chain.joints.push_back(body);
      frame = Pose{axis_frame.transpose(), Vector3::Zero()};  // URDF link frame = B rotated back
    }
    // Links before the first moving joint are part of the base and carry no load.
    if (!chain.joints.empty()) add_inertia(chain.joints.back(), frame, joint.child_inertia);
  }
  if (chain.joints.empty()) {
    throw Error(description.urdf_path + ": chain '" + description.base_link + " -> " +
                description.tip_link + "' has no moving joint");
  }
  chain.tip = frame;
  for (Joint<>& joint : chain.joints) find_signed_permutation(joint);
  return chain;
}

// Per-body storage: a fixed-size array for up to MaxDof bodies, a vector sized at construction
// for Eigen::Dynamic.
template <int MaxDof, typename T>
struct StorageOf {
  using type = std::array<T, static_cast<std::size_t>(MaxDof)>;
};
template <typename T>
struct StorageOf<Eigen::Dynamic, T> {
  using type = std::vector<T>;
};
template <int MaxDof, typename T>
using Storage = typename StorageOf<MaxDof, T>::type;

}  // namespace

// One arm's joint state for the kernel.
struct ArmInput {
  const double* q;
  const double* dq;
};

class FastArm::Kernel {
 public:
  virtual ~Kernel() = default;
  virtual std::unique_ptr<Kernel> clone() const = 0;
  virtual void compute(const ArmInput& in, const Vector3& gravity, ArmTerms& out) = 0;
  /// The chain this kernel was built from (for pairing two arms).
  virtual const ChainModel& chain() const = 0;
};

/// Two arms of the same joint structure in lockstep, one TwoLanes lane each.
class FastArm::PairKernel {
 public:
  virtual ~PairKernel() = default;
  virtual void compute(const ArmInput& in_A, const Vector3& gravity_A, ArmTerms& out_A, const ArmInput& in_B,
                       const Vector3& gravity_B, ArmTerms& out_B) = 0;
};

namespace {

// The recursive algorithms for the scalar T (double: one arm; TwoLanes: two arms, in lanes 0
// and 1). Inputs and outputs are per arm; everything in between is in T.
template <int MaxDof, typename T>
class Recursion {
 public:
  static constexpr int kLanes = lane_count<T>;

  explicit Recursion(const std::array<const ChainModel*, kLanes>& chains) : dof_(static_cast<int>(chains[0]->joints.size())) {
    if constexpr (MaxDof == Eigen::Dynamic) {
      joints_.resize(chains[0]->joints.size());
      states_.resize(chains[0]->joints.size());
      if constexpr (kLanes > 1) inertia_.resize(dof_, dof_);
    }
    // Lane k of every constant is arm k's value.
    const auto zip = [&chains](auto member) {
      return [&chains, member](Eigen::Index r, Eigen::Index c) {
        T value;
        for (int k = 0; k < kLanes; ++k) set_lane(value, k, member(*chains[k])(r, c));
        return value;
      };
    };
    for (int i = 0; i < dof_; ++i) {
      const auto at = [i](const ChainModel& chain) -> const Joint<>& { return chain.joints[static_cast<std::size_t>(i)]; };
      Joint<T>& joint = joints_[i];
      joint.rotation = Mat3<T>::NullaryExpr(3, 3, zip([&](const ChainModel& c) { return at(c).rotation; }));
      joint.position = Vec3<T>::NullaryExpr(3, 1, zip([&](const ChainModel& c) { return at(c).position; }));
      joint.com = Vec3<T>::NullaryExpr(3, 1, zip([&](const ChainModel& c) { return at(c).com; }));
      joint.rotational = Symmetric3<T>::of(Mat3<T>::NullaryExpr(3, 3, zip([&](const ChainModel& c) { return at(c).rotational.full(); })));
      for (int k = 0; k < kLanes; ++k) set_lane(joint.mass, k, at(*chains[k]).mass);
      joint.prismatic = at(*chains[0]).prismatic;
      // A signed permutation in lockstep only if it permutes alike in every lane.
      bool same_source = true;
      for (int k = 0; k < kLanes; ++k) same_source = same_source && at(*chains[k]).source == at(*chains[0]).source;
      if (same_source && at(*chains[0]).source[0] >= 0) {
        joint.source = at(*chains[0]).source;
        joint.sign = Vec3<T>::NullaryExpr(3, 1, zip([&](const ChainModel& c) { return at(c).sign; }));
      }
    }
    tip_rotation_ = Mat3<T>::NullaryExpr(3, 3, zip([](const ChainModel& c) { return c.tip.rotation; }));
    tip_position_ = Vec3<T>::NullaryExpr(3, 1, zip([](const ChainModel& c) { return c.tip.position; }));
  }

  void compute(const std::array<ArmInput, kLanes>& in, const std::array<const Vector3*, kLanes>& gravity,
               const std::array<ArmTerms*, kLanes>& out) {
    forward_pass(in, out);
    backward_pass(gravity, out);
  }

 private:
  // Writes a 3-vector (or a column block) of T into each arm's output.
  template <typename Dst, typename Src>
  static void scatter(const std::array<ArmTerms*, kLanes>& out, Dst dst, const Eigen::MatrixBase<Src>& value) {
    for (int k = 0; k < kLanes; ++k) dst(*out[k]) = value.unaryExpr([k](const T& x) { return lane(x, k); });
  }

  // Pose, velocity and acceleration at q̈ = 0 of every body, then the tip terms. A kernel
  // (kernel_clones.hpp); flattened also because with TwoLanes GCC's inliner otherwise leaves some
  // of Eigen's 3x3 products as calls.
  RELDYN_KERNEL void forward_pass(const std::array<ArmInput, kLanes>& in, const std::array<ArmTerms*, kLanes>& out) {
    // The base: at rest, unrotated. Each body reads its parent's state in place (a local copy of
    // the parent's rotation per body cost a store-forwarding stall per joint).
    BodyState<T> base;
    base.rotation.setIdentity();
    base.position.setZero();
    base.omega.setZero();
    base.alpha.setZero();
    base.acceleration.setZero();
    const auto joint_value = [&in](const double* ArmInput::*values, int i) {  // q or q̇ of joint i
      T value;
      for (int k = 0; k < kLanes; ++k) set_lane(value, k, (in[k].*values)[i]);
      return value;
    };
    // Every joint's sine and cosine before the bodies: independent chains, one per joint, that the
    // core overlaps. Inside the loop each one's latency lay on the path from a body to the next.
    for (int i = 0; i < dof_; ++i) {
      if (!joints_[i].prismatic) sin_cos(joint_value(&ArmInput::q, i), states_[i].sine, states_[i].cosine);
    }
    for (int i = 0; i < dof_; ++i) {
      const Joint<T>& joint = joints_[i];
      const BodyState<T>& parent = i == 0 ? base : states_[i - 1];
      BodyState<T>& s = states_[i];
      const T dq = joint_value(&ArmInput::dq, i);
      Mat3<T> frame;  // the body at q = 0
      if (joint.source[0] >= 0) {
        for (int c = 0; c < 3; ++c) frame.col(c) = joint.sign(c) * parent.rotation.col(joint.source[c]);
      } else {
        frame.noalias() = parent.rotation * joint.rotation;
      }
      const Vec3<T> z = frame.col(2);
      Vec3<T> delta = parent.rotation * joint.position;
      if (joint.prismatic) {
        s.rotation = frame;
        delta += joint_value(&ArmInput::q, i) * z;
      } else {
        s.rotation.col(0) = s.cosine * frame.col(0) + s.sine * frame.col(1);
        s.rotation.col(1) = s.cosine * frame.col(1) - s.sine * frame.col(0);
        s.rotation.col(2) = z;
      }
      s.position = parent.position + delta;
      // Rigid transport from the parent's origin: a = a_p + α_p × δ + ω_p × (ω_p × δ).
      s.acceleration = parent.acceleration + parent.alpha.cross(delta) + parent.omega.cross(parent.omega.cross(delta));
      const Vec3<T> z_dq = dq * z;
      if (joint.prismatic) {
        s.omega = parent.omega;
        s.alpha = parent.alpha;
        s.acceleration += T(2.0) * parent.omega.cross(z_dq);  // Coriolis of the sliding origin
        s.s_angular.setZero();
        s.s_linear = z;
      } else {
        s.omega = parent.omega + z_dq;
        s.alpha = parent.alpha + parent.omega.cross(z_dq);
        s.s_angular = z;
        s.s_linear = s.position.cross(z);
      }
    }
    const BodyState<T>& last = states_[dof_ - 1];
    const Mat3<T>& R = last.rotation;
    const Vec3<T>& omega = last.omega;
    const Vec3<T>& alpha = last.alpha;
    const Vec3<T> delta = R * tip_position_;
    const Mat3<T> tip_rotation = R * tip_rotation_;
    const Vec3<T> tip = last.position + delta;
    const Vec3<T> tip_acceleration = last.acceleration + alpha.cross(delta) + omega.cross(omega.cross(delta));
    scatter(out, [](ArmTerms& o) -> Matrix3& { return o.tip.rotation; }, tip_rotation);
    scatter(out, [](ArmTerms& o) -> Vector3& { return o.tip.position; }, tip);
    scatter(out, [](ArmTerms& o) { return o.jdot_qdot.head<3>(); }, tip_acceleration);
    scatter(out, [](ArmTerms& o) { return o.jdot_qdot.tail<3>(); }, alpha);
    for (int i = 0; i < dof_; ++i) {
      const BodyState<T>& s = states_[i];
      const Vec3<T> linear = s.s_linear + s.s_angular.cross(tip);
      scatter(out, [i](ArmTerms& o) { return o.jacobian.col(i).head<3>(); }, linear);
      scatter(out, [i](ArmTerms& o) { return o.jacobian.col(i).tail<3>(); }, s.s_angular);
    }
  }

  // From the tip down: composite inertia of the subtree (mass, first moment, rotational inertia
  // about the base origin) for A and g, and the subtree's Newton–Euler wrench for h. For two
  // arms the columns of A go to a buffer of T first and to the outputs in one sweep at the end:
  // with the stores into both arms' matrices inside the loop, the paired control cycle was no
  // faster than two single runs (docs/performance.md).
  RELDYN_KERNEL void backward_pass(const std::array<const Vector3*, kLanes>& gravity_in, const std::array<ArmTerms*, kLanes>& out) {
    Vec3<T> gravity;
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < kLanes; ++k) set_lane(gravity(r), k, (*gravity_in[k])(r));
    }
    T mass = 0.0;
    Vec3<T> first_moment = Vec3<T>::Zero();
    Symmetric3<T> inertia_origin = Symmetric3<T>::zero();
    Vec3<T> force = Vec3<T>::Zero(), moment = Vec3<T>::Zero();  // moment about the base origin
    for (int i = dof_ - 1; i >= 0; --i) {
      const Joint<T>& joint = joints_[i];
      const BodyState<T>& s = states_[i];
      const Symmetric3<T> rotational = joint.rotational.rotated(s.rotation);
      const Vec3<T> lever = s.rotation * joint.com;
      const Vec3<T> com = s.position + lever;
      mass += joint.mass;
      first_moment += joint.mass * com;
      inertia_origin += rotational;
      inertia_origin.add_point_mass(joint.mass, com);

      // Newton–Euler at q̈ = 0 without gravity.
      const Vec3<T> com_acc = s.acceleration + s.alpha.cross(lever) + s.omega.cross(s.omega.cross(lever));
      const Vec3<T> body_force = joint.mass * com_acc;
      force += body_force;
      moment += rotational * s.alpha + s.omega.cross(rotational * s.omega) + com.cross(body_force);
      const T coriolis = s.s_angular.dot(moment) + s.s_linear.dot(force);

      // Holding the subtree against gravity: wrench [h × (−g); −M g] about the origin.
      const T gravity_torque = s.s_angular.dot(first_moment.cross(-gravity)) - mass * s.s_linear.dot(gravity);
      for (int k = 0; k < kLanes; ++k) {
        out[k]->coriolis[i] = lane(coriolis, k);
        out[k]->gravity[i] = lane(gravity_torque, k);
      }

      // Composite-inertia column: f = I_c S_i, A(j, i) = S_jᵀ f for j ≤ i.
      const Vec3<T> f_moment = inertia_origin * s.s_angular + first_moment.cross(s.s_linear);
      const Vec3<T> f_force = mass * s.s_linear - first_moment.cross(s.s_angular);
      for (int j = 0; j <= i; ++j) {
        const T a = states_[j].s_angular.dot(f_moment) + states_[j].s_linear.dot(f_force);
        if constexpr (kLanes == 1) {  // one arm: straight into A, the buffer pays only for two
          out[0]->inertia(j, i) = out[0]->inertia(i, j) = a;
        } else {
          inertia_(j, i) = a;
        }
      }
    }
    if constexpr (kLanes > 1) {  // each arm's A in one sweep (the upper triangle, mirrored)
      for (int k = 0; k < kLanes; ++k) {
        MatrixX& A = out[k]->inertia;
        for (int i = 0; i < dof_; ++i) {
          for (int j = 0; j <= i; ++j) A(j, i) = A(i, j) = lane(inertia_(j, i), k);
        }
      }
    }
  }

  int dof_;
  Mat3<T> tip_rotation_;
  Vec3<T> tip_position_;
  Storage<MaxDof, Joint<T>> joints_;
  Storage<MaxDof, BodyState<T>> states_;
  // Upper triangle of A for two arms (lanes: arms); one arm writes A directly and holds none.
  struct NoBuffer {};
  std::conditional_t<(kLanes > 1), Eigen::Matrix<T, MaxDof, MaxDof>, NoBuffer> inertia_;
};

template <int MaxDof>
class KernelImpl final : public FastArm::Kernel {
 public:
  explicit KernelImpl(const ChainModel& chain) : chain_(chain), recursion_({&chain_}) {}

  std::unique_ptr<FastArm::Kernel> clone() const override { return std::make_unique<KernelImpl>(*this); }
  const ChainModel& chain() const override { return chain_; }
  void compute(const ArmInput& in, const Vector3& gravity, ArmTerms& out) override {
    recursion_.compute({in}, {&gravity}, {&out});
  }

 private:
  ChainModel chain_;
  Recursion<MaxDof, double> recursion_;
};

template <int MaxDof>
class PairKernelImpl final : public FastArm::PairKernel {
 public:
  PairKernelImpl(const ChainModel& chain_A, const ChainModel& chain_B) : recursion_({&chain_A, &chain_B}) {}
  void compute(const ArmInput& in_A, const Vector3& gravity_A, ArmTerms& out_A, const ArmInput& in_B,
               const Vector3& gravity_B, ArmTerms& out_B) override {
    recursion_.compute({in_A, in_B}, {&gravity_A, &gravity_B}, {&out_A, &out_B});
  }

 private:
  Recursion<MaxDof, TwoLanes> recursion_;
};

bool fits_fixed_storage(const ChainModel& chain) {
  return chain.joints.size() <= static_cast<std::size_t>(FastArm::kMaxFixedDof);
}

std::unique_ptr<FastArm::Kernel> make_kernel(const ChainModel& chain) {
  if (fits_fixed_storage(chain)) return std::make_unique<KernelImpl<FastArm::kMaxFixedDof>>(chain);
  return std::make_unique<KernelImpl<Eigen::Dynamic>>(chain);
}

// Two chains run in lockstep when every joint has the same type, and only then.
bool same_structure(const ChainModel& a, const ChainModel& b) {
  if (a.joints.size() != b.joints.size()) return false;
  for (std::size_t i = 0; i < a.joints.size(); ++i) {
    if (a.joints[i].prismatic != b.joints[i].prismatic) return false;
  }
  return true;
}

std::unique_ptr<FastArm::PairKernel> make_pair_kernel(const ChainModel& a, const ChainModel& b) {
  if (!same_structure(a, b)) return nullptr;
  if (fits_fixed_storage(a)) return std::make_unique<PairKernelImpl<FastArm::kMaxFixedDof>>(a, b);
  return std::make_unique<PairKernelImpl<Eigen::Dynamic>>(a, b);
}

}  // namespace

FastArm::FastArm(const std::string& urdf_path, const std::string& base_link, const std::string& tip_link)
    : FastArm(load_arm_description(urdf_path, base_link, tip_link)) {}

FastArm::FastArm(const ArmDescription& description) : kernel_(make_kernel(build_chain(description))) {
  info_ = description.info();
}

// A copy is paired with nothing: its partner would be the original's.
FastArm::FastArm(const FastArm& other) : ArmModel(other), kernel_(other.kernel_->clone()) {}

FastArm::~FastArm() = default;

std::unique_ptr<ArmModel> FastArm::clone() const { return std::unique_ptr<ArmModel>(new FastArm(*this)); }

void FastArm::compute(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq, ArmTerms& out) {
  check_input(q, dq);
  if (out.dof() != dof()) out.resize(dof());
  kernel_->compute({q.data(), dq.data()}, gravity_, out);
}

void FastArm::pair_with(const ArmModel& other) {
  const auto* partner = dynamic_cast<const FastArm*>(&other);
  pair_kernel_ = partner == nullptr ? nullptr : make_pair_kernel(kernel_->chain(), partner->kernel_->chain());
  partner_ = pair_kernel_ == nullptr ? nullptr : partner;
}

void FastArm::compute_with(ArmModel& other, const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq,
                           ArmTerms& out, const Eigen::Ref<const VectorX>& q_other,
                           const Eigen::Ref<const VectorX>& dq_other, ArmTerms& out_other) {
  if (&other != partner_) {
    ArmModel::compute_with(other, q, dq, out, q_other, dq_other, out_other);
    return;
  }
  auto& partner = static_cast<FastArm&>(other);
  check_input(q, dq);
  partner.check_input(q_other, dq_other);
  if (out.dof() != dof()) out.resize(dof());
  if (out_other.dof() != partner.dof()) out_other.resize(partner.dof());
  pair_kernel_->compute({q.data(), dq.data()}, gravity_, out, {q_other.data(), dq_other.data()}, partner.gravity_,
                        out_other);
}

}  // namespace reldyn
