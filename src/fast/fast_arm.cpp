#include "reldyn/fast/fast_arm.hpp"

#include <array>
#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "reldyn/core/error.hpp"
#include "reldyn/urdf/arm_description.hpp"

namespace reldyn {

namespace {

// One moving joint and the rigid body it carries (its child link plus every fixed link up to
// the next moving joint), in the body frame B: the joint frame rotated so that the axis is z.
struct Joint {
  Matrix3 rotation = Matrix3::Identity();  // B at q = 0 in the parent body's B (or the base)
  Vector3 position = Vector3::Zero();
  bool prismatic = false;
  double mass = 0.0;
  Vector3 com = Vector3::Zero();           // in B
  Matrix3 rotational = Matrix3::Zero();    // about the COM, B axes
};

// Per-body quantities of one compute(), all in the base frame.
struct BodyState {
  Matrix3 rotation;
  Vector3 position;
  Vector3 omega, alpha, acceleration;  // angular velocity/acceleration, origin acceleration at q̈ = 0
  Vector3 s_angular, s_linear;         // motion subspace about the base origin [ω; v_O] per unit q̇
};

struct ChainModel {
  std::vector<Joint> joints;
  Pose tip;  // tip link frame in the last body's B
};

Pose compose(const Pose& a, const Pose& b) {
  Pose c;
  c.rotation = a.rotation * b.rotation;
  c.position = a.position + a.rotation * b.position;
  return c;
}

// Adds a link's inertia, given in a frame `link_in_body` of the body, to the body's.
void add_inertia(Joint& body, const Pose& link_in_body, const BodyInertia& link) {
  if (!(link.mass > 0.0)) return;
  const Vector3 com = link_in_body.rotation * link.com + link_in_body.position;
  const Matrix3 rotational = link_in_body.rotation * link.rotational * link_in_body.rotation.transpose();
  const double mass = body.mass + link.mass;
  const Vector3 total_com = (body.mass * body.com + link.mass * com) / mass;
  // Parallel axes: move both inertias to the common COM.
  const auto shift = [](double m, const Vector3& d) {
    return Matrix3(m * (d.squaredNorm() * Matrix3::Identity() - d * d.transpose()));
  };
  body.rotational += shift(body.mass, body.com - total_com) + rotational + shift(link.mass, com - total_com);
  body.mass = mass;
  body.com = total_com;
}

ChainModel build_chain(const ArmDescription& description) {
  ChainModel chain;
  Pose frame;  // the current link's frame in the last body's B (the base frame before any joint)
  for (const ChainJoint& joint : description.joints) {
    frame = compose(frame, joint.origin);
    if (joint.type != JointType::fixed) {
      const Matrix3 axis_frame =
          Eigen::Quaterniond::FromTwoVectors(Vector3::UnitZ(), joint.axis).toRotationMatrix();
      Joint body;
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

class FastArm::Kernel {
 public:
  virtual ~Kernel() = default;
  virtual std::unique_ptr<Kernel> clone() const = 0;
  virtual void compute(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq,
                       const Vector3& gravity, ArmTerms& out) = 0;
};

namespace {

template <int MaxDof>
class KernelImpl final : public FastArm::Kernel {
 public:
  explicit KernelImpl(const ChainModel& chain) : dof_(static_cast<int>(chain.joints.size())), tip_(chain.tip) {
    if constexpr (MaxDof == Eigen::Dynamic) {
      joints_.resize(chain.joints.size());
      states_.resize(chain.joints.size());
    }
    for (int i = 0; i < dof_; ++i) joints_[i] = chain.joints[static_cast<std::size_t>(i)];
  }

  std::unique_ptr<FastArm::Kernel> clone() const override { return std::make_unique<KernelImpl>(*this); }

  void compute(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq,
               const Vector3& gravity, ArmTerms& out) override {
    forward_pass(q, dq, out);
    backward_pass(gravity, out);
  }

 private:
  // Pose, velocity and acceleration at q̈ = 0 of every body, then the tip terms.
  void forward_pass(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq, ArmTerms& out) {
    // The base: at rest, unrotated. Each body reads its parent's state in place (a local copy of
    // the parent's rotation per body cost a store-forwarding stall per joint).
    BodyState base;
    base.rotation.setIdentity();
    base.position.setZero();
    base.omega.setZero();
    base.alpha.setZero();
    base.acceleration.setZero();
    for (int i = 0; i < dof_; ++i) {
      const Joint& joint = joints_[i];
      const BodyState& parent = i == 0 ? base : states_[i - 1];
      BodyState& s = states_[i];
      const Matrix3 frame = parent.rotation * joint.rotation;  // the body at q = 0
      const Vector3 z = frame.col(2);
      Vector3 delta = parent.rotation * joint.position;
      if (joint.prismatic) {
        s.rotation = frame;
        delta += q[i] * z;
      } else {
        const double c = std::cos(q[i]), sn = std::sin(q[i]);
        s.rotation.col(0) = c * frame.col(0) + sn * frame.col(1);
        s.rotation.col(1) = c * frame.col(1) - sn * frame.col(0);
        s.rotation.col(2) = z;
      }
      s.position = parent.position + delta;
      // Rigid transport from the parent's origin: a = a_p + α_p × δ + ω_p × (ω_p × δ).
      s.acceleration = parent.acceleration + parent.alpha.cross(delta) + parent.omega.cross(parent.omega.cross(delta));
      const Vector3 z_dq = dq[i] * z;
      if (joint.prismatic) {
        s.omega = parent.omega;
        s.alpha = parent.alpha;
        s.acceleration += 2.0 * parent.omega.cross(z_dq);  // Coriolis of the sliding origin
        s.s_angular.setZero();
        s.s_linear = z;
      } else {
        s.omega = parent.omega + z_dq;
        s.alpha = parent.alpha + parent.omega.cross(z_dq);
        s.s_angular = z;
        s.s_linear = s.position.cross(z);
      }
    }
    const BodyState& last = states_[dof_ - 1];
    const Matrix3& R = last.rotation;
    const Vector3& p = last.position;
    const Vector3& omega = last.omega;
    const Vector3& alpha = last.alpha;
    const Vector3& acc = last.acceleration;
    const Vector3 delta = R * tip_.position;
    out.tip.rotation.noalias() = R * tip_.rotation;
    out.tip.position = p + delta;
    out.jdot_qdot.head<3>() = acc + alpha.cross(delta) + omega.cross(omega.cross(delta));
    out.jdot_qdot.tail<3>() = alpha;
    for (int i = 0; i < dof_; ++i) {
      const BodyState& s = states_[i];
      out.jacobian.col(i).head<3>() = s.s_linear + s.s_angular.cross(out.tip.position);
      out.jacobian.col(i).tail<3>() = s.s_angular;
    }
  }

  // From the tip down: composite inertia of the subtree (mass, first moment, rotational inertia
  // about the base origin) for A and g, and the subtree's Newton–Euler wrench for h.
  void backward_pass(const Vector3& gravity, ArmTerms& out) {
    double mass = 0.0;
    Vector3 first_moment = Vector3::Zero();
    Matrix3 inertia_origin = Matrix3::Zero();
    Vector3 force = Vector3::Zero(), moment = Vector3::Zero();  // moment about the base origin
    for (int i = dof_ - 1; i >= 0; --i) {
      const Joint& joint = joints_[i];
      const BodyState& s = states_[i];
      const Matrix3 rotational = s.rotation * joint.rotational * s.rotation.transpose();
      const Vector3 lever = s.rotation * joint.com;
      const Vector3 com = s.position + lever;
      mass += joint.mass;
      first_moment += joint.mass * com;
      inertia_origin += rotational;
      inertia_origin.noalias() += joint.mass * (com.squaredNorm() * Matrix3::Identity() - com * com.transpose());

      // Newton–Euler at q̈ = 0 without gravity.
      const Vector3 com_acc = s.acceleration + s.alpha.cross(lever) + s.omega.cross(s.omega.cross(lever));
      const Vector3 body_force = joint.mass * com_acc;
      force += body_force;
      moment += rotational * s.alpha + s.omega.cross(rotational * s.omega) + com.cross(body_force);
      out.coriolis[i] = s.s_angular.dot(moment) + s.s_linear.dot(force);

      // Holding the subtree against gravity: wrench [h × (−g); −M g] about the origin.
      out.gravity[i] = s.s_angular.dot(first_moment.cross(-gravity)) - mass * s.s_linear.dot(gravity);

      // Composite-inertia column: f = I_c S_i, A(j, i) = S_jᵀ f for j ≤ i.
      const Vector3 f_moment = inertia_origin * s.s_angular + first_moment.cross(s.s_linear);
      const Vector3 f_force = mass * s.s_linear - first_moment.cross(s.s_angular);
      for (int j = 0; j <= i; ++j) {
        const double a = states_[j].s_angular.dot(f_moment) + states_[j].s_linear.dot(f_force);
        out.inertia(j, i) = a;
        out.inertia(i, j) = a;
      }
    }
  }

  int dof_;
  Pose tip_;
  Storage<MaxDof, Joint> joints_;
  Storage<MaxDof, BodyState> states_;
};

std::unique_ptr<FastArm::Kernel> make_kernel(const ChainModel& chain) {
  if (chain.joints.size() <= static_cast<std::size_t>(FastArm::kMaxFixedDof)) {
    return std::make_unique<KernelImpl<FastArm::kMaxFixedDof>>(chain);
  }
  return std::make_unique<KernelImpl<Eigen::Dynamic>>(chain);
}

}  // namespace

FastArm::FastArm(const std::string& urdf_path, const std::string& base_link, const std::string& tip_link)
    : FastArm(load_arm_description(urdf_path, base_link, tip_link)) {}

FastArm::FastArm(const ArmDescription& description) : kernel_(make_kernel(build_chain(description))) {
  info_ = description.info();
}

FastArm::FastArm(const FastArm& other) : ArmModel(other), kernel_(other.kernel_->clone()) {}

FastArm::~FastArm() = default;

std::unique_ptr<ArmModel> FastArm::clone() const { return std::unique_ptr<ArmModel>(new FastArm(*this)); }

void FastArm::compute(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq, ArmTerms& out) {
  check_input(q, dq);
  if (out.dof() != dof()) out.resize(dof());
  kernel_->compute(q, dq, gravity_, out);
}

}  // namespace reldyn
