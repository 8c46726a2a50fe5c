// The simulated dual arm: a MuJoCo 2.2 world built from the setup's combined URDF (the same arm
// descriptions the controller's stand-alone models are built from), with joint torque motors,
// the F/T sensor and a compliant sponge on the tool arm, and the task objects (a bar held by the
// reference arm's gripper, or a cabinet with two hinged doors).
//
// The plant exposes only what a real robot offers a controller: joint positions/velocities, the
// F/T reading, and a torque input. Everything else (poses, contact state, inertia) is for logging,
// disturbances and tests.
#pragma once

#include <memory>
#include <string>

#include "reldyn/core/arm_model.hpp"
#include "reldyn/core/types.hpp"
#include "reldyn/setup/dual_arm_setup.hpp"

struct mjModel_;
struct mjData_;

namespace reldyn::sim {

struct ChainOptions {       // a rigid bar held by A's gripper (Experiment 1)
  bool enabled = false;
  double mass = 0.3;        // kg
  double length = 0.5;      // along {2} z, from z_start
  double z_start = 0.03;
  double half_width = 0.015;  // square section; the wiped face is at y = −half_width in {2}

  // As a load on A's tip (the plant's body and the controller's load data): a solid bar.
  TipLoad load() const {
    TipLoad l;
    l.mass = mass;
    l.com = Vector3(0.0, 0.0, z_start + 0.5 * length);
    const double long_axis = mass * length * length / 12.0;
    const double section = mass * (2 * half_width) * (2 * half_width) / 6.0;
    l.inertia = Vector3(long_axis, long_axis, section).asDiagonal();
    return l;
  }
};

struct CabinetOptions {     // two hinged doors in a vertical plane (Experiment 2)
  bool enabled = false;
  Vector3 door_plane_point = Vector3(0.6, 0.0, 0.9);  // world: centre of the doors' closed plane
  double door_width = 0.35;   // each door, m; A's door on +y, B's door on −y
  double door_height = 0.6;
  double handle_offset = 0.05;  // handle stands off the door towards the robot (−x)
  double hinge_damping = 2.0;   // N·m·s/rad
  double door_B_stiffness = 200.0;  // N·m/rad spring holding B's door shut (it also rests on a stop)
};

struct PlantOptions {
  double timestep = 0.001;
  double joint_damping = 0.0;   // N·m·s/rad on every arm joint (not known to the controller)
  double sponge_friction = 0.2;
  std::string contact_solref = "0.1 1";
  std::string contact_solimp = "0.3 0.3 0.001 0.5 2";
  std::string sensor_body = "sponge";   // F/T measures the wrench between this link (B) and its parent
  std::string tool_geom_link = "sponge";  // B's link that gets the ellipsoid sponge geom
  Vector3 sponge_semi_axes = Vector3(0.05, 0.035, 0.035);
  Vector3 sponge_centre = Vector3(0.0, 0.0, 0.035);  // in the sponge link
  ChainOptions chain;
  CabinetOptions cabinet;
  int render_width = 640, render_height = 400;
};

class Plant {
 public:
  Plant(const DualArmSetup& setup, const PlantOptions& options);
  ~Plant();
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  int dof() const { return 14; }
  mjModel_* model() const { return model_; }
  mjData_* data() const { return data_; }
  const std::string& mjcf() const { return mjcf_; }

  // Joint state (A's 7 joints then B's).
  void set_state(const VectorX& q, const VectorX& dq);
  void joint_state(Eigen::Ref<VectorX> q, Eigen::Ref<VectorX> dq) const;
  void set_torque(const Eigen::Ref<const VectorX>& tau);  // into the motors (clamped by ctrlrange)
  // The raw F/T reading in the sensor frame (the `sensor_body` frame): wrench the tool side
  // receives from everything but the sensor (contact + its own weight + inertial), i.e. the
  // environment on the tool plus the tool's weight.
  void ft_reading(Vector3& force, Vector3& torque) const;

  // Operator disturbances: clears, then adds a force at a world point of a body.
  void clear_external();
  void apply_external(const std::string& body, const Vector3& force, const Vector3& point);
  void apply_external(int body, const Vector3& force, const Vector3& point);  // body id
  void step();
  double time() const;

  // For logging and tests.
  Pose site_pose(const std::string& site) const;   // "gripper_tcp", "sponge_tcp", "ft"
  Vector3 site_velocity(const std::string& site) const;
  // The same by id (no name look-up: for per-step use); site_id throws on an unknown name.
  int site_id(const std::string& site) const;
  Pose site_pose(int site) const;
  Vector3 site_velocity(int site) const;
  int sponge_geom() const { return sponge_geom_; }
  bool tool_in_contact() const;
  double contact_normal_force() const;
  MatrixX joint_inertia() const;  // 14 x 14 from mj_fullM
  VectorX bias_forces() const;    // qfrc_bias (h + g) of the plant
  int body_id(const std::string& name) const;
  // After set_state: (re)anchors the gripper–handle connection at the current gripper position.
  void attach_handle();
  double door_angle(int door) const;  // rad, 0 = closed

 private:
  std::string build_mjcf(const DualArmSetup& setup);
  PlantOptions options_;
  std::string mjcf_;
  mjModel_* model_ = nullptr;
  mjData_* data_ = nullptr;
  int qadr_[14], dadr_[14];
  int sensor_force_adr_ = -1, sensor_torque_adr_ = -1;
  int sponge_geom_ = -1;
  int handle_eq_ = -1;
  int door_joint_[2] = {-1, -1};
};

}  // namespace reldyn::sim
