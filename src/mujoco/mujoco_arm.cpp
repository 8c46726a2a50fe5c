#include "reldyn/mujoco/mujoco_arm.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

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
        bias(static_cast<std::size_t>(model->nv)) {}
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
  impl_ = std::make_unique<Impl>(guard.release(), std::move(qpos_adr), std::move(dof_adr), tip);
  if (pruned) mj_setConst(impl_->model, impl_->data);  // refresh subtree masses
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

// The gravity stays in ArmModel: compute() writes it into opt.gravity only for g.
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
  mju_zero(d->qvel, m->nv);
  mju_zero(d->qacc, m->nv);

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

  // g: bias forces at rest with the arm's gravity.
  mj_comVel(m, d);
  mju_copy3(m->opt.gravity, gravity_.data());
  mj_rne(m, d, 0, k.bias.data());
  for (int i = 0; i < n; ++i) out.gravity[i] = k.bias[static_cast<std::size_t>(k.dof_adr[i])];

  // h: bias forces at dq without gravity.
  for (int i = 0; i < n; ++i) d->qvel[k.dof_adr[static_cast<std::size_t>(i)]] = dq[i];
  mj_comVel(m, d);
  mju_zero3(m->opt.gravity);
  mj_rne(m, d, 0, k.bias.data());
  for (int i = 0; i < n; ++i) out.coriolis[i] = k.bias[static_cast<std::size_t>(k.dof_adr[i])];

  // J̇q̇: body accelerations at q̈ = 0 without gravity (MuJoCo 2.2 has no mj_jacDot).
  // mj_objectAcceleration returns [angular; linear] in the world frame, already converted from
  // MuJoCo's spatial (subtree-com based) acceleration to the classical one of the point; that
  // point is the body frame origin for mjOBJ_XBODY (mjOBJ_BODY would give the COM's).
  mj_rnePostConstraint(m, d);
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
