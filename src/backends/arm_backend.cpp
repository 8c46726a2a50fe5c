#include "reldyn/backends/arm_backend.hpp"

#include <dlfcn.h>

#include <filesystem>
#include <string>

#include "reldyn/core/error.hpp"
#include "reldyn/fast/fast_arm.hpp"
#include "reldyn/kdl/kdl_arm.hpp"

namespace reldyn {

namespace {

using MakeMujocoArm = void (*)(const std::string&, const std::string&, const std::string&, std::unique_ptr<ArmModel>&);

// The MuJoCo backend lives in its own library, loaded the first time it is asked for: from the
// folder of this library (build tree and install prefix alike), else through the loader's search
// path. Programs that never ask for it (reldyn-robot) then carry no MuJoCo.
MakeMujocoArm load_mujoco_backend() {
  Dl_info self{};
  std::string tried;
  void* library = nullptr;
  if (dladdr(reinterpret_cast<void*>(&load_mujoco_backend), &self) && self.dli_fname) {
    const std::string beside = (std::filesystem::path(self.dli_fname).parent_path() / "libreldyn_mujoco.so").string();
    library = dlopen(beside.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!library) tried = dlerror();
  }
  if (!library) library = dlopen("libreldyn_mujoco.so", RTLD_NOW | RTLD_LOCAL);
  if (!library) {
    const char* reason = dlerror();
    throw Error("the MuJoCo arm backend (libreldyn_mujoco.so) cannot be loaded: " +
                std::string(tried.empty() ? (reason ? reason : "not found") : tried));
  }
  auto* make = reinterpret_cast<MakeMujocoArm>(dlsym(library, "reldyn_make_mujoco_arm"));
  if (!make) throw Error("libreldyn_mujoco.so has no reldyn_make_mujoco_arm: a mismatched reldyn installation");
  return make;
}

std::unique_ptr<ArmModel> make_mujoco_arm(const ArmSetup& arm) {
  static const MakeMujocoArm make = load_mujoco_backend();
  std::unique_ptr<ArmModel> model;
  make(arm.urdf, arm.base_link, arm.tip_link, model);
  return model;
}

}  // namespace

std::unique_ptr<ArmModel> make_arm_model(const DualArmSetup& setup, const ArmSetup& arm, ArmBackend backend) {
  std::unique_ptr<ArmModel> model;
  switch (backend) {
    case ArmBackend::kdl:
      model = std::make_unique<KdlArm>(arm.urdf, arm.base_link, arm.tip_link);
      break;
    case ArmBackend::mujoco:
      model = make_mujoco_arm(arm);
      break;
    case ArmBackend::fast:
      model = std::make_unique<FastArm>(arm.urdf, arm.base_link, arm.tip_link);
      break;
  }
  model->set_gravity(setup.gravity_in_base(arm));
  return model;
}

DualArm make_dual_arm(const DualArmSetup& setup, ArmBackend backend) {
  return DualArm(make_arm_model(setup, setup.arm_A, backend), make_arm_model(setup, setup.arm_B, backend),
                 setup.mounting());
}

}  // namespace reldyn
