#include "reldyn/kdl/kdl_arm.hpp"

#include <optional>

#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include "reldyn/core/error.hpp"
#include "reldyn/urdf/arm_description.hpp"

namespace reldyn {

namespace {

// Debian's KDL stores its Eigen data 16-byte aligned only: read and write it through unaligned
// maps so that code built with wider SIMD never takes Eigen's aligned paths on it.
using UnalignedVector = Eigen::Map<VectorX, Eigen::Unaligned>;
using ConstUnalignedVector = Eigen::Map<const VectorX, Eigen::Unaligned>;

KDL::Vector to_kdl(const Vector3& v) { return KDL::Vector(v.x(), v.y(), v.z()); }

Vector6 to_eigen(const KDL::Twist& t) {
  Vector6 v;
  v << t.vel.x(), t.vel.y(), t.vel.z(), t.rot.x(), t.rot.y(), t.rot.z();
  return v;
}

KDL::Chain load_chain(const ArmInfo& info) {
  KDL::Tree tree;
  if (!kdl_parser::treeFromFile(info.urdf_path, tree)) {
    throw Error("'" + info.urdf_path + "' is not a valid URDF (kdl_parser)");
  }
  KDL::Chain chain;
  if (!tree.getChain(info.base_link, info.tip_link, chain)) {
    throw Error(info.urdf_path + ": kdl_parser found no chain '" + info.base_link + " -> " +
                info.tip_link + "'");
  }
  if (chain.getNrOfJoints() != info.joint_names.size()) {
    throw Error(info.urdf_path + ": kdl_parser chain '" + info.base_link + " -> " +
                info.tip_link + "' has " + std::to_string(chain.getNrOfJoints()) +
                " joints, the URDF has " + std::to_string(info.joint_names.size()));
  }
  return chain;
}

}  // namespace

// KDL solvers keep a reference to the chain, so the chain lives here, declared first, and an
// Impl is never moved.
struct KdlArm::Impl {
  Impl(const KDL::Chain& chain_in, const Vector3& gravity)
      : chain(chain_in),
        fk(chain),
        jacobian_solver(chain),
        jdot_solver(chain),
        mass_solver(chain, KDL::Vector::Zero()),
        coriolis_solver(chain, KDL::Vector::Zero()),
        state(chain.getNrOfJoints()),
        zero(chain.getNrOfJoints()),
        torques(chain.getNrOfJoints()),
        jacobian(chain.getNrOfJoints()),
        inertia(chain.getNrOfJoints()),
        no_wrenches(chain.getNrOfSegments(), KDL::Wrench::Zero()) {
    jdot_solver.setRepresentation(KDL::ChainJntToJacDotSolver::HYBRID);
    set_gravity(gravity);
  }

  void set_gravity(const Vector3& gravity) { gravity_solver.emplace(chain, to_kdl(gravity)); }

  KDL::Chain chain;
  KDL::ChainFkSolverPos_recursive fk;
  KDL::ChainJntToJacSolver jacobian_solver;
  KDL::ChainJntToJacDotSolver jdot_solver;
  KDL::ChainDynParam mass_solver;
  // Two RNE passes (h without gravity, g at rest) are cheaper than ChainDynParam's
  // JntToCoriolis + JntToGravity; KDL fixes the gravity at construction, hence the optional.
  KDL::ChainIdSolver_RNE coriolis_solver;
  std::optional<KDL::ChainIdSolver_RNE> gravity_solver;

  KDL::JntArrayVel state;  // q and dq
  KDL::JntArray zero;
  KDL::JntArray torques;
  KDL::Frame tip;
  KDL::Jacobian jacobian;
  KDL::Twist jdot_qdot;
  KDL::JntSpaceInertiaMatrix inertia;
  KDL::Wrenches no_wrenches;
};

KdlArm::KdlArm(const std::string& urdf_path, const std::string& base_link,
               const std::string& tip_link) {
  info_ = load_arm_description(urdf_path, base_link, tip_link).info();
  impl_ = std::make_unique<Impl>(load_chain(info_), gravity_);
}

KdlArm::KdlArm(const KdlArm& other)
    : ArmModel(other), impl_(std::make_unique<Impl>(other.impl_->chain, other.gravity_)) {}

KdlArm::~KdlArm() = default;

std::unique_ptr<ArmModel> KdlArm::clone() const {
  return std::unique_ptr<ArmModel>(new KdlArm(*this));
}

void KdlArm::set_gravity(const Vector3& gravity_in_base) {
  ArmModel::set_gravity(gravity_in_base);
  impl_->set_gravity(gravity_in_base);
}

void KdlArm::compute(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq,
                     ArmTerms& out) {
  check_input(q, dq);
  const int n = dof();
  if (out.dof() != n) out.resize(n);
  Impl& k = *impl_;
  UnalignedVector(k.state.q.data.data(), n) = q;
  UnalignedVector(k.state.qdot.data.data(), n) = dq;

  // Every KDL solver here reports failure only for size mismatches, which cannot happen.
  k.fk.JntToCart(k.state.q, k.tip);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.tip.rotation(r, c) = k.tip.M(r, c);
    out.tip.position[r] = k.tip.p[r];
  }

  // KDL's Jacobian: base frame, reference point = chain end (tip origin), [linear; angular].
  k.jacobian_solver.JntToJac(k.state.q, k.jacobian);
  out.jacobian = Eigen::Map<const Matrix6X, Eigen::Unaligned>(k.jacobian.data.data(), 6, n);

  // HYBRID J̇q̇ = d/dt of the tip-origin twist at q̈ = 0: the classical acceleration.
  k.jdot_solver.JntToJacDot(k.state, k.jdot_qdot);
  out.jdot_qdot = to_eigen(k.jdot_qdot);

  k.mass_solver.JntToMass(k.state.q, k.inertia);
  out.inertia = Eigen::Map<const MatrixX, Eigen::Unaligned>(k.inertia.data.data(), n, n);

  k.coriolis_solver.CartToJnt(k.state.q, k.state.qdot, k.zero, k.no_wrenches, k.torques);
  out.coriolis = ConstUnalignedVector(k.torques.data.data(), n);
  k.gravity_solver->CartToJnt(k.state.q, k.zero, k.zero, k.no_wrenches, k.torques);
  out.gravity = ConstUnalignedVector(k.torques.data.data(), n);
}

}  // namespace reldyn
