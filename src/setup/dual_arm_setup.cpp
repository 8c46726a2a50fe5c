#include "reldyn/setup/dual_arm_setup.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "reldyn/core/error.hpp"
#include "reldyn/fast/fast_arm.hpp"
#include "reldyn/kdl/kdl_arm.hpp"
#include "reldyn/mujoco/mujoco_arm.hpp"

namespace reldyn {

namespace {

namespace fs = std::filesystem;

// Reads one setup file, naming the file and the key path in every error.
class SetupReader {
 public:
  explicit SetupReader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& problem) const {
    std::string message = file_ + ": " + (key.empty() ? "" : "'" + key + "' ") + problem;
    for (char& c : message) if (static_cast<unsigned char>(c) < 0x20) c = '?';  // one line, whatever the file says
    throw Error(message);
  }

  void require_map(const YAML::Node& node, const std::string& key,
                   const std::set<std::string>& allowed, const std::set<std::string>& required) const {
    if (!node.IsMap()) fail(key, "must be a mapping");
    for (const auto& item : node) {
      const std::string name = item.first.IsScalar() ? item.first.Scalar() : "<non-scalar key>";
      if (!item.first.IsScalar() || !allowed.count(name)) fail(join(key, name), "is not a known key");
    }
    for (const auto& name : required) {
      if (!node[name]) fail(join(key, name), "is missing");
    }
  }

  std::string string(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar() || node.as<std::string>().empty()) fail(key, "must be a non-empty string");
    return node.as<std::string>();
  }

  double number(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(key, "must be a number");
    double value = 0.0;
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, "must be a number, got '" + node.as<std::string>() + "'");
    }
    if (!std::isfinite(value)) fail(key, "must be finite, got '" + node.as<std::string>() + "'");
    return value;
  }

  Vector3 vector3(const YAML::Node& node, const std::string& key) const {
    if (!node.IsSequence() || node.size() != 3) fail(key, "must be a list of 3 numbers");
    Vector3 v;
    for (int i = 0; i < 3; ++i) v(i) = number(node[i], key + "[" + std::to_string(i) + "]");
    return v;
  }

  static std::string join(const std::string& a, const std::string& b) {
    return a.empty() ? b : a + "." + b;
  }

 private:
  std::string file_;
};

// URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll).
Matrix3 rotation_from_rpy(const Vector3& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Vector3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vector3::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Vector3::UnitX()))
      .toRotationMatrix();
}

ArmSetup read_arm(const SetupReader& reader, const YAML::Node& node, const std::string& key,
                  const fs::path& setup_dir) {
  reader.require_map(node, key, {"urdf", "base_link", "tip_link", "base_in_world"},
                     {"urdf", "base_link", "tip_link", "base_in_world"});
  ArmSetup arm;
  const fs::path urdf = reader.string(node["urdf"], key + ".urdf");
  arm.urdf = (urdf.is_absolute() ? urdf : (setup_dir / urdf).lexically_normal()).string();
  std::error_code exists_error;  // e.g. a name too long for the file system: not a file either
  if (!fs::is_regular_file(arm.urdf, exists_error)) reader.fail(key + ".urdf", "names '" + arm.urdf + "', which does not exist");
  arm.base_link = reader.string(node["base_link"], key + ".base_link");
  arm.tip_link = reader.string(node["tip_link"], key + ".tip_link");
  const std::string pose_key = key + ".base_in_world";
  const YAML::Node pose = node["base_in_world"];
  reader.require_map(pose, pose_key, {"position", "rpy"}, {"position", "rpy"});
  arm.base_in_world.position = reader.vector3(pose["position"], pose_key + ".position");
  arm.base_in_world.rotation = rotation_from_rpy(reader.vector3(pose["rpy"], pose_key + ".rpy"));
  return arm;
}

}  // namespace

Pose DualArmSetup::mounting() const {
  Pose m;
  m.rotation = arm_A.base_in_world.rotation.transpose() * arm_B.base_in_world.rotation;
  m.position = arm_A.base_in_world.rotation.transpose() *
               (arm_B.base_in_world.position - arm_A.base_in_world.position);
  return m;
}

Vector3 DualArmSetup::gravity_in_base(const ArmSetup& arm) const {
  return arm.base_in_world.rotation.transpose() * gravity_world;
}

DualArmSetup load_dual_arm_setup(const std::string& path) {
  std::error_code exists_error;
  if (!fs::is_regular_file(path, exists_error)) throw Error("cannot open setup file '" + path + "'");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    SetupReader(path).fail("", "malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  const SetupReader reader(path);
  reader.require_map(root, "", {"world", "arms"}, {"arms"});
  DualArmSetup setup;
  setup.path = path;
  if (root["world"]) {
    reader.require_map(root["world"], "world", {"gravity"}, {});
    if (root["world"]["gravity"]) setup.gravity_world = reader.vector3(root["world"]["gravity"], "world.gravity");
  }
  reader.require_map(root["arms"], "arms", {"A", "B"}, {"A", "B"});
  const fs::path dir = fs::path(path).parent_path();
  setup.arm_A = read_arm(reader, root["arms"]["A"], "arms.A", dir);
  setup.arm_B = read_arm(reader, root["arms"]["B"], "arms.B", dir);
  return setup;
}

std::unique_ptr<ArmModel> make_arm_model(const DualArmSetup& setup, const ArmSetup& arm,
                                         ArmBackend backend) {
  std::unique_ptr<ArmModel> model;
  switch (backend) {
    case ArmBackend::kdl:
      model = std::make_unique<KdlArm>(arm.urdf, arm.base_link, arm.tip_link);
      break;
    case ArmBackend::mujoco:
      model = std::make_unique<MujocoArm>(arm.urdf, arm.base_link, arm.tip_link);
      break;
    case ArmBackend::fast:
      model = std::make_unique<FastArm>(arm.urdf, arm.base_link, arm.tip_link);
      break;
  }
  model->set_gravity(setup.gravity_in_base(arm));
  return model;
}

DualArm make_dual_arm(const DualArmSetup& setup, ArmBackend backend) {
  return DualArm(make_arm_model(setup, setup.arm_A, backend),
                 make_arm_model(setup, setup.arm_B, backend), setup.mounting());
}

}  // namespace reldyn
