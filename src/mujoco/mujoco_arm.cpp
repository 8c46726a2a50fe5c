#include "reldyn/mujoco/mujoco_arm.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include <Eigen/Geometry>
#include <mujoco/mujoco.h>

#include "reldyn/core/error.hpp"
#include "reldyn/urdf/arm_description.hpp"

namespace reldyn {

namespace {

int body_id(const mjModel* model, const std::string& name, const std::string& path) {
  const int id = mj_name2id(model, mjOBJ_BODY, name.c_str());
  if (id < 0) {
    throw Error(path + ": MuJoCo has no body for link '" + name +
                "' (MuJoCo fuses fixed links into their parent unless the URDF says "
                "<mujoco><compiler fusestatic=\"false\"/></mujoco>)");
  }
  return id;
}

}  // namespace

struct MujocoArm::Impl {
  Impl(mjModel* model_in, std::vector<int> qpos_in, std::vector<int> dof_in, int tip)
      : model(model_in),
        data(mj_makeData(model)),
        qpos_adr(std::move(qpos_in)),
        dof_adr(std::move(dof_in)),
        tip_body(tip),
        full_inertia(static_cast<std::size_t>(model->nv * model->nv)),
        jacp(static_cast<std::size_t>(3 * model->nv)),
        jacr(static_cast<std::size_t>(3 * model->nv)),
        bias(static_cast<std::size_t>(model->nv)) {
    // The bodies from the root down to the tip, root first: the tip's acceleration only
    // accumulates along them.
    for (int b = tip_body; b > 0; b = model->body_parentid[b]) tip_path.push_back(b);
    std::reverse(tip_path.begin(), tip_path.end());
  }
  ~Impl() {
    mj_deleteData(data);
    mj_deleteModel(model);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  mjModel* model;
  mjData* data;
  std::vector<int> qpos_adr, dof_adr;  // of the chain's moving joints, in chain order
  int tip_body;
  std::vector<int> tip_path;  // bodies world (excluded) -> tip
  // Row-major MuJoCo scratch, nv wide.
  std::vector<mjtNum> full_inertia, jacp, jacr, bias;
};

MujocoArm::MujocoArm(const std::string& urdf_path, const std::string& base_link,
                     const std::string& tip_link) {
  const ArmDescription description = load_arm_description(urdf_path, base_link, tip_link);
  info_ = description.info();

  char error[1000] = "";
  mjModel* model = mj_loadXML(urdf_path.c_str(), nullptr, error, sizeof(error));
  if (!model) {
    std::string message = error;
    std::replace(message.begin(), message.end(), '\n', ' ');  // reldyn errors are one line
    throw Error(urdf_path + ": MuJoCo cannot load it: " + message);
  }
  // Owns `model` until the Impl takes it.
  std::unique_ptr<mjModel, void (*)(mjModel*)> guard(model, mj_deleteModel);

  // Base frame = MuJoCo world frame only if the base is the URDF root (welded at the origin).
  // MuJoCo fuses a static root link (no joint, e.g. massless) into its world body.
  const int base = description.base_is_root && mj_name2id(model, mjOBJ_BODY, base_link.c_str()) < 0
                       ? 0
                       : body_id(model, base_link, urdf_path);
  if (model->body_parentid[base] != 0 || model->body_jntnum[base] != 0) {
    throw Error(urdf_path + ": MuJoCo backend needs base link '" + base_link +
                "' to be the URDF root");
  }

  std::vector<int> qpos_adr, dof_adr;
  for (const ChainJoint& joint : description.joints) {
    if (joint.type == JointType::fixed) continue;
    const int id = mj_name2id(model, mjOBJ_JOINT, joint.name.c_str());
    const int expected = joint.type == JointType::revolute ? mjJNT_HINGE : mjJNT_SLIDE;
    if (id < 0 || model->jnt_type[id] != expected) {
      throw Error(urdf_path + ": MuJoCo has no matching joint for '" + joint.name + "'");
    }
    // Rotor inertia would enter A; the URDF cannot hold one, so MuJoCo must not invent one.
    if (model->dof_armature[model->jnt_dofadr[id]] != 0.0) {
      throw Error(urdf_path + ": MuJoCo gives joint '" + joint.name + "' an armature");
    }
    qpos_adr.push_back(model->jnt_qposadr[id]);
    dof_adr.push_back(model->jnt_dofadr[id]);
  }

  // The arm is the chain base -> tip, as the description and the other backends see it:
  // bodies off that path (below the tip, side branches) must not add inertia here.
  std::vector<bool> on_chain(static_cast<std::size_t>(model->nbody), false);
  on_chain[static_cast<std::size_t>(base)] = true;
  for (const ChainJoint& joint : description.joints) {
    on_chain[static_cast<std::size_t>(body_id(model, joint.child_link, urdf_path))] = true;
  }
  bool pruned = false;
  for (int b = 1; b < model->nbody; ++b) {
    if (on_chain[static_cast<std::size_t>(b)]) continue;
    model->body_mass[b] = 0.0;
    std::fill_n(model->body_inertia + 3 * b, 3, 0.0);
    pruned = true;
  }
  // MuJoCo gives a link without <inertial> the mass of its geometry (inertiafromgeom); the URDF,
  // and the other backends, give it none. The moving part of the arm must weigh the same.
  {
    double described = 0.0, loaded = 0.0;
    bool moving = false;
    for (const ChainJoint& joint : description.joints) {
      moving = moving || joint.type != JointType::fixed;
      if (moving) described += joint.child_inertia.mass;
    }
    for (int b = 1; b < model->nbody; ++b) {
      if (on_chain[static_cast<std::size_t>(b)]) {
        // bodies at or below the first moving body: those with a joint or a moving ancestor
        int a = b;
        bool below = false;
        while (a > 0 && !below) {
          below = model->body_jntnum[a] > 0;
          a = model->body_parentid[a];
        }
        if (below) loaded += model->body_mass[b];
      }
    }
    if (std::abs(loaded - described) > 1e-9 * std::max(1.0, described)) {
      throw Error(urdf_path + ": MuJoCo's moving bodies weigh " + std::to_string(loaded) + " kg, the URDF's " +
                  std::to_string(described) +
                  " kg (a link without <inertial> but with geometry gets the geometry's mass in MuJoCo): "
                  "give every link an <inertial> or use the kdl or fast backend");
    }
  }
  const int tip = body_id(model, tip_link, urdf_path);
  // MuJoCo's own gravity stays zero: h comes from mj_rne without it, and g from the arm's
  // gravity_ in compute().
  mju_zero3(model->opt.gravity);
  impl_ = std::make_unique<Impl>(guard.release(), std::move(qpos_adr), std::move(dof_adr), tip);
  if (pruned) mj_setConst(impl_->model, impl_->data);  // refresh subtree masses (g uses them)
}

MujocoArm::MujocoArm(const MujocoArm& other)
    : ArmModel(other),
      impl_(std::make_unique<Impl>(mj_copyModel(nullptr, other.impl_->model),
                                   other.impl_->qpos_adr, other.impl_->dof_adr,
                                   other.impl_->tip_body)) {}

MujocoArm::~MujocoArm() = default;

std::unique_ptr<ArmModel> MujocoArm::clone() const {
  return std::unique_ptr<ArmModel>(new MujocoArm(*this));
}

// The gravity stays in ArmModel (MuJoCo's opt.gravity stays zero): compute() uses it only for g.
void MujocoArm::set_gravity(const Vector3& gravity_in_base) {
  ArmModel::set_gravity(gravity_in_base);
}

void MujocoArm::compute(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq,
                        ArmTerms& out) {
  check_input(q, dq);
  const int n = dof();
  if (out.dof() != n) out.resize(n);
  Impl& k = *impl_;
  mjModel* m = k.model;
  mjData* d = k.data;
  using RowMajor3X = Eigen::Matrix<mjtNum, 3, Eigen::Dynamic, Eigen::RowMajor>;
  using RowMajorXX = Eigen::Matrix<mjtNum, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  for (int i = 0; i < n; ++i) {
    d->qpos[k.qpos_adr[static_cast<std::size_t>(i)]] = q[i];
  }
  // qvel of dofs off the chain stays zero from mj_makeData; qacc is not used (mj_rne without
  // the acceleration term, cacc formed below).

  mj_kinematics(m, d);
  mj_comPos(m, d);
  // Body frame origin = URDF link origin (xipos would be the COM); world = base frame.
  out.tip.position = Eigen::Map<const Vector3>(d->xpos + 3 * k.tip_body);
  out.tip.rotation = Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>>(
      d->xmat + 9 * k.tip_body);

  mj_crb(m, d);
  mj_fullM(m, k.full_inertia.data(), d->qM);
  const Eigen::Map<const RowMajorXX> full_inertia(k.full_inertia.data(), m->nv, m->nv);

  mj_jacBody(m, d, k.jacp.data(), k.jacr.data(), k.tip_body);
  const Eigen::Map<const RowMajor3X> jacp(k.jacp.data(), 3, m->nv);
  const Eigen::Map<const RowMajor3X> jacr(k.jacr.data(), 3, m->nv);

  // g needs no velocity pass: the gravity torque of a joint is that of its subtree's weight,
  // M_s gravity at the subtree COM c_s, so g_i = -cdof_i . [(c_s - c_0) x M_s gravity; M_s gravity]
  // (cdof is [angular; linear] about the root's subtree COM c_0, as in mj_rne); what mj_rne
  // gives at q̇ = 0, without its body-by-body passes.
  for (int i = 0; i < n; ++i) {
    const int dof = k.dof_adr[static_cast<std::size_t>(i)];
    const int body = m->dof_bodyid[dof];
    const Vector3 weight = m->body_subtreemass[body] * gravity_;
    const Vector3 lever = Eigen::Map<const Vector3>(d->subtree_com + 3 * body) -
                          Eigen::Map<const Vector3>(d->subtree_com + 3 * m->body_rootid[body]);
    const Eigen::Map<const Vector6> cdof(d->cdof + 6 * dof);
    out.gravity[i] = -(cdof.head<3>().dot(lever.cross(weight)) + cdof.tail<3>().dot(weight));
  }

  // h: bias forces at dq (opt.gravity is zero), the one velocity-dependent pass.
  for (int i = 0; i < n; ++i) d->qvel[k.dof_adr[static_cast<std::size_t>(i)]] = dq[i];
  mj_comVel(m, d);
  mj_rne(m, d, 0, k.bias.data());
  for (int i = 0; i < n; ++i) out.coriolis[i] = k.bias[static_cast<std::size_t>(k.dof_adr[i])];

  // J̇q̇: the tip body's acceleration at q̈ = 0 without gravity (MuJoCo 2.2 has no mj_jacDot).
  // That is cacc as mj_rnePostConstraint computes it (cacc = cacc_parent + cdof_dot q̇ from a
  // resting world), summed here only along the bodies above the tip: the rest of that call
  // (external, contact and constraint forces, cfrc_int of every body) is not needed.
  // mj_objectAcceleration reads only the tip's cacc and cvel and returns [angular; linear] in
  // the world frame, converted from MuJoCo's spatial (subtree-com based) acceleration to the
  // classical one of the point; that point is the body frame origin for mjOBJ_XBODY
  // (mjOBJ_BODY would give the COM's).
  Vector6 tip_cacc = Vector6::Zero();
  for (const int body : k.tip_path) {
    const int adr = m->body_dofadr[body];
    for (int j = 0; j < m->body_dofnum[body]; ++j) {
      tip_cacc += d->qvel[adr + j] * Eigen::Map<const Vector6>(d->cdof_dot + 6 * (adr + j));
    }
  }
  Eigen::Map<Vector6>(d->cacc + 6 * k.tip_body) = tip_cacc;
  mjtNum acceleration[6];
  mj_objectAcceleration(m, d, mjOBJ_XBODY, k.tip_body, acceleration, 0);
  out.jdot_qdot << acceleration[3], acceleration[4], acceleration[5], acceleration[0],
      acceleration[1], acceleration[2];

  for (int c = 0; c < n; ++c) {
    const int dc = k.dof_adr[static_cast<std::size_t>(c)];
    out.jacobian.col(c) << jacp.col(dc), jacr.col(dc);
    for (int r = 0; r < n; ++r) {
      out.inertia(r, c) = full_inertia(k.dof_adr[static_cast<std::size_t>(r)], dc);
    }
  }
}

}  // namespace reldyn

// The entry point reldyn_backends looks up when it loads this library on demand
// (src/backends/arm_backend.cpp), so that programs that never ask for the MuJoCo backend (the
// robot side) do not link MuJoCo. May throw reldyn::Error, like the constructor.
extern "C" [[gnu::visibility("default")]] void reldyn_make_mujoco_arm(const std::string& urdf_path,
                                                                    const std::string& base_link,
                                                                    const std::string& tip_link,
                                                                    std::unique_ptr<reldyn::ArmModel>& out) {
  out = std::make_unique<reldyn::MujocoArm>(urdf_path, base_link, tip_link);
}
