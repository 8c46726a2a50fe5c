#include "reldyn/sim/plant.hpp"

#include <mujoco/mujoco.h>
#include <tinyxml2.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "reldyn/core/error.hpp"
#include "reldyn/setup/combined_urdf.hpp"

namespace reldyn::sim {

namespace {

using tinyxml2::XMLDocument;
using tinyxml2::XMLElement;

std::string fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof(b), "%.10g", v);
  return b;
}
std::string fmt(const Vector3& v) { return fmt(v.x()) + " " + fmt(v.y()) + " " + fmt(v.z()); }

// A temporary file holding `text`, removed on destruction.
struct TempFile {
  std::string path;
  explicit TempFile(const std::string& suffix, const std::string& text = "") {
    char name[] = "/tmp/reldyn_plant_XXXXXX";
    const int fd = mkstemp(name);
    if (fd < 0) throw Error("cannot create a temporary file in /tmp");
    close(fd);
    std::remove(name);
    path = std::string(name) + suffix;
    std::ofstream(path) << text;
  }
  ~TempFile() { std::remove(path.c_str()); }
};

XMLElement* child(XMLDocument& doc, XMLElement* parent, const char* name, bool front = false) {
  XMLElement* e = parent->FirstChildElement(name);
  if (!e) {
    e = doc.NewElement(name);
    if (front) parent->InsertFirstChild(e); else parent->InsertEndChild(e);
  }
  return e;
}

XMLElement* find_body(XMLElement* root, const std::string& name) {
  for (XMLElement* b = root->FirstChildElement("body"); b; b = b->NextSiblingElement("body")) {
    if (b->Attribute("name") && name == b->Attribute("name")) return b;
    if (XMLElement* f = find_body(b, name)) return f;
  }
  return nullptr;
}

void for_each(XMLElement* root, const char* tag, void (*fn)(XMLElement*, void*), void* user) {
  for (XMLElement* e = root->FirstChildElement(); e; e = e->NextSiblingElement()) {
    if (std::string(e->Name()) == tag) fn(e, user);
    for_each(e, tag, fn, user);
  }
}

XMLElement* add(XMLDocument& doc, XMLElement* parent, const char* tag,
                std::initializer_list<std::pair<const char*, std::string>> attributes) {
  XMLElement* e = doc.NewElement(tag);
  for (const auto& [k, v] : attributes) e->SetAttribute(k, v.c_str());
  parent->InsertEndChild(e);
  return e;
}

}  // namespace

std::string Plant::build_mjcf(const DualArmSetup& setup) {
  // 1. The combined URDF through MuJoCo's own importer, saved back as MJCF.
  const TempFile urdf(".urdf", combined_urdf(setup));
  char error[1000] = "";
  mjModel* m0 = mj_loadXML(urdf.path.c_str(), nullptr, error, sizeof(error));
  if (!m0) throw Error(std::string("MuJoCo cannot load the combined URDF: ") + error);
  const TempFile saved(".xml");
  const int ok = mj_saveLastXML(saved.path.c_str(), m0, error, sizeof(error));
  mj_deleteModel(m0);
  if (!ok) throw Error(std::string("MuJoCo cannot save the combined model: ") + error);

  XMLDocument doc;
  if (doc.LoadFile(saved.path.c_str()) != tinyxml2::XML_SUCCESS) throw Error("cannot parse MuJoCo's MJCF");
  XMLElement* root = doc.FirstChildElement("mujoco");
  XMLElement* world = root->FirstChildElement("worldbody");

  // 2. Physics options (docs/reference: elliptic cones, 1 ms, compliant contacts).
  XMLElement* compiler = child(doc, root, "compiler", true);
  compiler->SetAttribute("inertiafromgeom", "false");
  XMLElement* option = child(doc, root, "option");
  option->SetAttribute("timestep", fmt(options_.timestep).c_str());
  option->SetAttribute("cone", "elliptic");
  option->SetAttribute("gravity", fmt(setup.gravity_world).c_str());
  XMLElement* size = child(doc, root, "size");
  size->SetAttribute("njmax", 1000);
  size->SetAttribute("nconmax", 200);
  XMLElement* visual = child(doc, root, "visual");
  add(doc, visual, "global", {{"offwidth", "1280"}, {"offheight", "720"}});
  add(doc, visual, "quality", {{"shadowsize", "2048"}});

  // Arm geoms never collide (only the sponge and the task surfaces do); joints get damping.
  for_each(world, "geom", [](XMLElement* g, void*) {
    g->SetAttribute("contype", 0);
    g->SetAttribute("conaffinity", 0);
    if (!g->Attribute("group")) g->SetAttribute("group", 1);
    if (!g->Attribute("rgba")) g->SetAttribute("rgba", "0.85 0.45 0.1 1");
  }, nullptr);
  double damping = options_.joint_damping;
  for_each(world, "joint", [](XMLElement* j, void* u) {
    j->SetAttribute("damping", fmt(*static_cast<double*>(u)).c_str());
  }, &damping);

  const std::string surface_params_solref = options_.contact_solref;
  const std::string friction = fmt(options_.sponge_friction) + " 0.005 0.0001";
  auto contact_surface = [&](XMLElement* g) {
    g->SetAttribute("contype", 0);
    g->SetAttribute("conaffinity", 1);
    g->SetAttribute("condim", 3);
    g->SetAttribute("friction", friction.c_str());
    g->SetAttribute("solref", options_.contact_solref.c_str());
    g->SetAttribute("solimp", options_.contact_solimp.c_str());
  };

  // 3. Scene dressing (visual only).
  add(doc, world, "light", {{"pos", "1.5 0.5 3"}, {"dir", "-0.4 -0.1 -1"}, {"diffuse", "0.8 0.8 0.8"}, {"castshadow", "true"}});
  add(doc, world, "light", {{"pos", "-1 -1 3"}, {"dir", "0.3 0.3 -1"}, {"diffuse", "0.3 0.3 0.3"}, {"castshadow", "false"}});
  add(doc, world, "geom", {{"name", "floor"}, {"type", "plane"}, {"size", "3 3 0.1"}, {"rgba", "0.55 0.58 0.62 1"}, {"contype", "0"}, {"conaffinity", "0"}});
  add(doc, world, "geom", {{"name", "torso"}, {"type", "box"}, {"pos", "-0.12 0 0.97"}, {"size", "0.1 0.16 0.12"}, {"rgba", "0.3 0.3 0.35 1"}, {"contype", "0"}, {"conaffinity", "0"}});
  add(doc, world, "geom", {{"name", "pillar"}, {"type", "cylinder"}, {"pos", "-0.12 0 0.43"}, {"size", "0.06 0.43"}, {"rgba", "0.3 0.3 0.35 1"}, {"contype", "0"}, {"conaffinity", "0"}});
  add(doc, world, "camera", {{"name", "front"}, {"pos", "1.9 -0.35 1.45"}, {"xyaxes", "0.18 0.98 0 -0.3 0.06 0.95"}, {"fovy", "45"}});
  add(doc, world, "camera", {{"name", "side"}, {"pos", "0.6 -1.8 1.4"}, {"xyaxes", "1 0 0 0 0.3 0.95"}, {"fovy", "45"}});

  // 4. Tool arm: F/T site, sponge; reference arm: TCP site.
  XMLElement* a_tcp = find_body(world, std::string(kCombinedPrefixA) + setup.arm_A.tip_link);
  XMLElement* b_tcp = find_body(world, std::string(kCombinedPrefixB) + setup.arm_B.tip_link);
  XMLElement* b_sensor = find_body(world, std::string(kCombinedPrefixB) + options_.sensor_body);
  XMLElement* b_tool = find_body(world, std::string(kCombinedPrefixB) + options_.tool_geom_link);
  if (!a_tcp || !b_tcp || !b_sensor || !b_tool) throw Error("plant: tip, sensor or tool link not found in the combined model");
  add(doc, a_tcp, "site", {{"name", "gripper_tcp"}, {"size", "0.005"}, {"rgba", "0 1 0 1"}});
  add(doc, b_tcp, "site", {{"name", "sponge_tcp"}, {"size", "0.005"}, {"rgba", "0 0 1 1"}});
  add(doc, b_sensor, "site", {{"name", "ft"}, {"size", "0.004"}});
  XMLElement* sponge = add(doc, b_tool, "geom", {{"name", "sponge_geom"}, {"type", "ellipsoid"},
      {"size", fmt(options_.sponge_semi_axes)}, {"pos", fmt(options_.sponge_centre)}, {"rgba", "0.95 0.85 0.2 1"}});
  contact_surface(sponge);
  sponge->SetAttribute("contype", 1);
  sponge->SetAttribute("conaffinity", 0);

  // 5. Task objects.
  if (options_.chain.enabled) {
    const ChainOptions& c = options_.chain;
    const TipLoad load = c.load();
    XMLElement* bar = add(doc, a_tcp, "body", {{"name", "chain"}, {"pos", fmt(load.com)}});
    add(doc, bar, "inertial", {{"pos", "0 0 0"}, {"mass", fmt(std::max(c.mass, 1e-9))},
        {"diaginertia", fmt(Vector3((load.inertia.diagonal().array() + 1e-9).matrix()))}});
    XMLElement* g = add(doc, bar, "geom", {{"name", "chain_surface"}, {"type", "box"},
        {"size", fmt(Vector3(c.half_width, c.half_width, 0.5 * c.length))}, {"rgba", "0.5 0.5 0.55 0.35"}, {"group", "2"}});
    contact_surface(g);
    // Visible chain links along the bar.
    const int links = static_cast<int>(c.length / 0.035);
    for (int k = 0; k < links; ++k) {
      const double z = -0.5 * c.length + (k + 0.5) * c.length / links;
      add(doc, bar, "geom", {{"type", "box"}, {"pos", fmt(Vector3(0, 0, z))},
          {"size", k % 2 ? fmt(Vector3(0.004, 0.013, 0.02)) : fmt(Vector3(0.013, 0.004, 0.02))},
          {"rgba", "0.7 0.7 0.72 1"}, {"contype", "0"}, {"conaffinity", "0"}});
    }
  }
  if (options_.cabinet.enabled) {
    // "front" looks at the cabinet's back: this one looks over the robot's shoulder at the doors.
    add(doc, world, "camera", {{"name", "cabinet"}, {"pos", "-0.7 -0.9 1.9"}, {"xyaxes", "0.562 -0.827 0 0.440 0.299 0.847"}, {"fovy", "50"}});
    const CabinetOptions& c = options_.cabinet;
    const double t = 0.02, w = c.door_width, h = c.door_height;
    const Vector3& p = c.door_plane_point;
    add(doc, world, "geom", {{"name", "carcass"}, {"type", "box"}, {"pos", fmt(Vector3(p.x() + t + 0.2, p.y(), p.z()))},
        {"size", fmt(Vector3(0.2, w + 0.02, 0.5 * h + 0.02))}, {"rgba", "0.55 0.4 0.25 1"}, {"contype", "0"}, {"conaffinity", "0"}});
    add(doc, world, "geom", {{"name", "cabinet_leg"}, {"type", "box"}, {"pos", fmt(Vector3(p.x() + t + 0.2, p.y(), 0.5 * (p.z() - 0.5 * h)))},
        {"size", fmt(Vector3(0.18, w, 0.5 * (p.z() - 0.5 * h) - 0.01))}, {"rgba", "0.45 0.32 0.2 1"}, {"contype", "0"}, {"conaffinity", "0"}});
    // Door A (reference arm's door, +y side, hinge on its outer edge, opens towards −x: θ < 0).
    XMLElement* da = add(doc, world, "body", {{"name", "door_A"}, {"pos", fmt(Vector3(p.x(), p.y() + w, p.z()))}});
    add(doc, da, "inertial", {{"pos", fmt(Vector3(0.5 * t, -0.5 * w, 0))}, {"mass", "2"}, {"diaginertia", "0.08 0.06 0.02"}});
    add(doc, da, "joint", {{"name", "door_A_hinge"}, {"type", "hinge"}, {"axis", "0 0 1"}, {"limited", "true"},
        {"range", "-1.7 0"}, {"damping", fmt(c.hinge_damping)}});
    add(doc, da, "geom", {{"type", "box"}, {"pos", fmt(Vector3(0.5 * t, -0.5 * w, 0))}, {"size", fmt(Vector3(0.5 * t, 0.5 * w - 0.002, 0.5 * h))},
        {"rgba", "0.75 0.6 0.4 1"}, {"contype", "0"}, {"conaffinity", "0"}});
    add(doc, da, "geom", {{"type", "capsule"}, {"fromto", fmt(Vector3(-c.handle_offset, -(w - 0.05), -0.08)) + " " + fmt(Vector3(-c.handle_offset, -(w - 0.05), 0.08))},
        {"size", "0.008"}, {"rgba", "0.2 0.2 0.2 1"}, {"contype", "0"}, {"conaffinity", "0"}});
    // Door B (the wiped one, −y side), shut against its stop at θ = 0 by a spring; opens towards −x: θ > 0.
    XMLElement* db = add(doc, world, "body", {{"name", "door_B"}, {"pos", fmt(Vector3(p.x(), p.y() - w, p.z()))}});
    add(doc, db, "inertial", {{"pos", fmt(Vector3(0.5 * t, 0.5 * w, 0))}, {"mass", "2"}, {"diaginertia", "0.08 0.06 0.02"}});
    add(doc, db, "joint", {{"name", "door_B_hinge"}, {"type", "hinge"}, {"axis", "0 0 1"}, {"limited", "true"},
        {"range", "0 1.7"}, {"damping", fmt(c.hinge_damping)}, {"stiffness", fmt(c.door_B_stiffness)}});
    XMLElement* g = add(doc, db, "geom", {{"name", "door_B_surface"}, {"type", "box"}, {"pos", fmt(Vector3(0.5 * t, 0.5 * w, 0))},
        {"size", fmt(Vector3(0.5 * t, 0.5 * w - 0.002, 0.5 * h))}, {"rgba", "0.8 0.65 0.45 1"}});
    contact_surface(g);
    XMLElement* eq = child(doc, root, "equality");
    add(doc, eq, "connect", {{"name", "handle"}, {"body1", std::string(kCombinedPrefixA) + setup.arm_A.tip_link},
        {"body2", "door_A"}, {"anchor", "0 0 0"}, {"solref", "0.02 1"}});
  }

  // 6. Joint torque motors (limits from the arm descriptions) and the F/T sensor.
  XMLElement* actuator = child(doc, root, "actuator");
  for (const auto& [prefix, arm] : {std::pair{kCombinedPrefixA, &setup.arm_A}, std::pair{kCombinedPrefixB, &setup.arm_B}}) {
    const auto model = make_arm_model(setup, *arm, ArmBackend::kdl);
    for (int i = 0; i < model->dof(); ++i) {
      const std::string joint = std::string(prefix) + model->info().joint_names[i];
      const double lim = model->info().limits.effort(i);
      add(doc, actuator, "motor", {{"name", "motor_" + joint}, {"joint", joint}, {"ctrllimited", "true"},
          {"ctrlrange", fmt(-lim) + " " + fmt(lim)}});
    }
  }
  XMLElement* sensor = child(doc, root, "sensor");
  add(doc, sensor, "force", {{"name", "ft_force"}, {"site", "ft"}});
  add(doc, sensor, "torque", {{"name", "ft_torque"}, {"site", "ft"}});

  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

Plant::Plant(const DualArmSetup& setup, const PlantOptions& options) : options_(options) {
  mjcf_ = build_mjcf(setup);
  const TempFile file(".xml", mjcf_);
  char error[1000] = "";
  model_ = mj_loadXML(file.path.c_str(), nullptr, error, sizeof(error));
  if (!model_) throw Error(std::string("MuJoCo cannot load the plant: ") + error);
  data_ = mj_makeData(model_);
  int k = 0;
  for (const auto& [prefix, arm] : {std::pair{kCombinedPrefixA, &setup.arm_A}, std::pair{kCombinedPrefixB, &setup.arm_B}}) {
    const auto model = make_arm_model(setup, *arm, ArmBackend::kdl);
    if (model->dof() != 7) throw Error("plant: expects two 7-joint arms");
    for (const std::string& name : model->info().joint_names) {
      const int j = mj_name2id(model_, mjOBJ_JOINT, (std::string(prefix) + name).c_str());
      if (j < 0) throw Error("plant: joint " + name + " missing");
      qadr_[k] = model_->jnt_qposadr[j];
      dadr_[k] = model_->jnt_dofadr[j];
      ++k;
    }
  }
  sensor_force_adr_ = model_->sensor_adr[mj_name2id(model_, mjOBJ_SENSOR, "ft_force")];
  sensor_torque_adr_ = model_->sensor_adr[mj_name2id(model_, mjOBJ_SENSOR, "ft_torque")];
  sponge_geom_ = mj_name2id(model_, mjOBJ_GEOM, "sponge_geom");
  handle_eq_ = mj_name2id(model_, mjOBJ_EQUALITY, "handle");
  door_joint_[0] = mj_name2id(model_, mjOBJ_JOINT, "door_A_hinge");
  door_joint_[1] = mj_name2id(model_, mjOBJ_JOINT, "door_B_hinge");
  mj_forward(model_, data_);
}

Plant::~Plant() {
  if (data_) mj_deleteData(data_);
  if (model_) mj_deleteModel(model_);
}

void Plant::set_state(const VectorX& q, const VectorX& dq) {
  for (int i = 0; i < 14; ++i) {
    data_->qpos[qadr_[i]] = q(i);
    data_->qvel[dadr_[i]] = dq(i);
  }
  mj_forward(model_, data_);
}

void Plant::joint_state(Eigen::Ref<VectorX> q, Eigen::Ref<VectorX> dq) const {
  for (int i = 0; i < 14; ++i) {
    q(i) = data_->qpos[qadr_[i]];
    dq(i) = data_->qvel[dadr_[i]];
  }
}

void Plant::set_torque(const Eigen::Ref<const VectorX>& tau) {
  for (int i = 0; i < 14; ++i) data_->ctrl[i] = tau(i);
}

void Plant::ft_reading(Vector3& force, Vector3& torque) const {
  // MuJoCo's force/torque sensors give the wrench the parent body (the sensor) exerts on the
  // site's body (the tool), about the site, in the site frame: at rest in free air that is the
  // tool's weight, upwards (checked). Its negative is the wrench of everything else on the tool:
  // contact + the tool's weight (+ inertial terms when it accelerates), as plant.hpp states.
  for (int i = 0; i < 3; ++i) {
    force(i) = -data_->sensordata[sensor_force_adr_ + i];
    torque(i) = -data_->sensordata[sensor_torque_adr_ + i];
  }
}

void Plant::clear_external() { mju_zero(data_->qfrc_applied, model_->nv); }

void Plant::apply_external(const std::string& body, const Vector3& force, const Vector3& point) {
  apply_external(body_id(body), force, point);
}

void Plant::apply_external(int b, const Vector3& force, const Vector3& point) {
  mjtNum f[3] = {force.x(), force.y(), force.z()}, t[3] = {0, 0, 0}, p[3] = {point.x(), point.y(), point.z()};
  mj_applyFT(model_, data_, f, t, p, b, data_->qfrc_applied);
}

void Plant::step() { mj_step(model_, data_); }
double Plant::time() const { return data_->time; }

int Plant::body_id(const std::string& name) const {
  const int b = mj_name2id(model_, mjOBJ_BODY, name.c_str());
  if (b < 0) throw Error("plant: no body '" + name + "'");
  return b;
}

int Plant::site_id(const std::string& site) const {
  const int s = mj_name2id(model_, mjOBJ_SITE, site.c_str());
  if (s < 0) throw Error("plant: no site '" + site + "'");
  return s;
}

Pose Plant::site_pose(const std::string& site) const { return site_pose(site_id(site)); }

Pose Plant::site_pose(int s) const {
  Pose p;
  for (int i = 0; i < 3; ++i) {
    p.position(i) = data_->site_xpos[3 * s + i];
    for (int j = 0; j < 3; ++j) p.rotation(i, j) = data_->site_xmat[9 * s + 3 * i + j];
  }
  return p;
}

Vector3 Plant::site_velocity(const std::string& site) const { return site_velocity(site_id(site)); }

Vector3 Plant::site_velocity(int s) const {
  mjtNum v[6];
  mj_objectVelocity(model_, data_, mjOBJ_SITE, s, v, 0);
  return Vector3(v[3], v[4], v[5]);
}

bool Plant::tool_in_contact() const { return contact_normal_force() > 1e-6; }

double Plant::contact_normal_force() const {
  double total = 0.0;
  for (int i = 0; i < data_->ncon; ++i) {
    const mjContact& c = data_->contact[i];
    if (c.geom1 != sponge_geom_ && c.geom2 != sponge_geom_) continue;
    mjtNum f[6];
    mj_contactForce(model_, data_, i, f);
    total += f[0];
  }
  return total;
}

MatrixX Plant::joint_inertia() const {
  MatrixX full(model_->nv, model_->nv);
  Eigen::Matrix<mjtNum, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> M(model_->nv, model_->nv);
  mj_fullM(model_, M.data(), data_->qM);
  MatrixX out(14, 14);
  for (int i = 0; i < 14; ++i)
    for (int j = 0; j < 14; ++j) out(i, j) = M(dadr_[i], dadr_[j]);
  return out;
}

VectorX Plant::bias_forces() const {
  VectorX out(14);
  for (int i = 0; i < 14; ++i) out(i) = data_->qfrc_bias[dadr_[i]];
  return out;
}

void Plant::attach_handle() {
  if (handle_eq_ < 0) return;
  mj_forward(model_, data_);
  const int g = model_->eq_obj1id[handle_eq_];
  const int door = model_->eq_obj2id[handle_eq_];
  // Anchor on body2 (eq_data[3..5]): the gripper TCP expressed in the door frame.
  Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> R(data_->xmat + 9 * door);
  const Vector3 pg(data_->xpos[3 * g], data_->xpos[3 * g + 1], data_->xpos[3 * g + 2]);
  const Vector3 pd(data_->xpos[3 * door], data_->xpos[3 * door + 1], data_->xpos[3 * door + 2]);
  const Vector3 local = R.transpose() * (pg - pd);
  for (int i = 0; i < 3; ++i) {
    model_->eq_data[mjNEQDATA * handle_eq_ + i] = 0.0;
    model_->eq_data[mjNEQDATA * handle_eq_ + 3 + i] = local(i);
  }
  mj_forward(model_, data_);
}

double Plant::door_angle(int door) const {
  const int j = door_joint_[door == 0 ? 0 : 1];
  return j < 0 ? 0.0 : data_->qpos[model_->jnt_qposadr[j]];
}

}  // namespace reldyn::sim
