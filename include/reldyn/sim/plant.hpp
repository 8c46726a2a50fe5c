/// @file
/// The simulated dual arm: a MuJoCo 2.2 world built from the setup's combined URDF (the same arm
/// descriptions the controller's stand-alone models are built from), with joint torque motors,
/// the F/T sensor and a compliant sponge on the tool arm, and the task objects (a bar held by the
/// reference arm's gripper, or a cabinet with two hinged doors). Any pair of arms: the plant is
/// sized from the setup, joint names and limits come from the arm descriptions.
///
/// The plant offers a controller what a real robot offers (joint positions and velocities, the
/// raw F/T reading, a torque input); everything else (poses, contact wrench, door angles) is
/// ground truth for metrics, disturbances and tests. MuJoCo's types stay inside the library.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "reldyn/core/arm_model.hpp"
#include "reldyn/core/types.hpp"
#include "reldyn/setup/dual_arm_setup.hpp"

namespace reldyn::sim {

/// A rigid bar held by A's gripper (Experiment 1).
struct ChainOptions {
  bool enabled = false;
  double mass = 0.3;          ///< kg
  double length = 0.5;        ///< along {2} z, from z_start (m)
  double z_start = 0.03;      ///< m
  double half_width = 0.015;  ///< square section; the wiped face is at y = −half_width in {2}

  /// As a load on A's tip (the plant's body and the controller's load data): a solid bar.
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

/// Two hinged doors in a vertical plane (Experiment 2).
struct CabinetOptions {
  bool enabled = false;
  Vector3 door_plane_point = Vector3(0.6, 0.0, 0.9);  ///< world: centre of the doors' closed plane
  double door_width = 0.35;         ///< each door, m; A's door on +y, B's door on −y
  double door_height = 0.6;         ///< m
  double handle_offset = 0.05;      ///< handle stands off the door towards the robot (−x), m
  double hinge_damping = 2.0;       ///< N·m·s/rad
  double door_B_stiffness = 200.0;  ///< N·m/rad spring holding B's door shut (it also rests on a stop)
};

/// Factors on the setup's drive-train values: the plant's truth, unknown to the controller.
struct DriveScale {
  double armature = 1.0, viscous = 1.0, coulomb = 1.0, joint_stiffness = 1.0;
};

/// The robot's own controller between the PC's commands and the drives (the KUKA KRC in FRI
/// joint-impedance mode): τ_d = τ_add + K_j (q_cmd − q) − D_j q̇ + g_KRC(q), evaluated at rate_hz,
/// with τ_add the PC's torque command held (zero-order) from latency_cycles control cycles after
/// the measurement it answers. D_j = 2 d sqrt(K_j M_jj(q)) with M the KRC's link-only mass
/// matrix; K_j = 0 (the default) is torque control, in which the KRC adds only gravity.
struct RobotControllerOptions {
  int latency_cycles = 1;     ///< FRI: the answer to a measurement acts from the next cycle
  double rate_hz = 1000.0;    ///< the KRC's joint-impedance rate
  double stiffness = 0.0;     ///< K_j, N·m/rad, every joint
  double damping = 0.7;       ///< normalised d (0..1)
  bool command_start = false; ///< q_cmd: the start configuration (true) or the last measured q
  bool gravity = true;        ///< the KRC compensates gravity (its link model + load data)
};

struct PlantOptions {
  double timestep = 0.001;       ///< s
  double joint_damping = 0.0;    ///< N·m·s/rad on every arm joint (not known to the controller)
  double sponge_friction = 0.2;
  std::string contact_solref = "0.1 1";
  std::string contact_solimp = "0.3 0.3 0.001 0.5 2";
  std::string sensor_body = "sponge";     ///< F/T measures the wrench between this link (B) and its parent
  std::string tool_geom_link = "sponge";  ///< B's link that gets the ellipsoid sponge geom
  Vector3 sponge_semi_axes = Vector3(0.05, 0.035, 0.035);
  Vector3 sponge_centre = Vector3(0.0, 0.0, 0.035);  ///< in the sponge link
  /// The F/T sensor's offset [force; torque] in its frame, added to every reading (a real sensor's
  /// zero drifts; the controller's ft_bias removes it).
  Vector6 ft_offset = Vector6::Zero();
  ChainOptions chain;
  CabinetOptions cabinet;
  /// The arms' drive trains from the setup (armature, friction, elastic joints and their torque
  /// loops) and the robot's controller; false: ideal rigid joints driven by perfect torque
  /// sources, each command applied at once.
  bool drive = false;
  DriveScale drive_scale;
  double viscous = -1.0;  ///< >= 0: this viscous friction (N·m·s/rad) on every joint instead of the setup's
  double coulomb = -1.0;  ///< >= 0: this Coulomb friction (N·m) on every joint instead of the setup's
  RobotControllerOptions robot_controller;
};

/// Which arm a link belongs to.
enum class Arm { A, B };

/// The tool's contact with the task surfaces, ground truth.
struct ToolContact {
  Vector3 force_world = Vector3::Zero();  ///< wrench the sponge applies to the surfaces, world frame (N)
  double normal_force = 0.0;              ///< sum of the contacts' normal forces (N)
  bool in_contact = false;
};

class Plant {
 public:
  /// Builds the world; throws reldyn::Error for a model MuJoCo cannot load or a missing link.
  Plant(const DualArmSetup& setup, const PlantOptions& options);
  ~Plant();
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  int dof() const;    ///< both arms' joints
  int dof_A() const;  ///< arm A's joints (the first ones of q)
  /// "A.<joint>" / "B.<joint>", in q order.
  const std::vector<std::string>& joint_names() const;
  const std::string& mjcf() const;  ///< the MJCF the plant was built from
  double timestep() const;

  /// Joint state, arm A's joints first. Sizes are checked.
  void set_state(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq);
  void joint_state(Eigen::Ref<VectorX> q, Eigen::Ref<VectorX> dq) const;
  /// The PC's torque command: into the motors at once (clamped to the URDF effort limits), or,
  /// with the drive train, to the robot's controller (see RobotControllerOptions) — then call it
  /// once per control cycle, as FRI answers once per measurement.
  void set_torque(const Eigen::Ref<const VectorX>& tau);
  /// The same for one arm's joints only (the other arm's command stays): each KRC of a dual arm
  /// applies its own FRI answers, on its own cycle. Call it once per cycle of that arm.
  void set_torque(Arm arm, const Eigen::Ref<const VectorX>& tau);
  /// Holds the current configuration still, as a robot does before it is commanded: motor
  /// torques balance gravity (the elastic joints deflected accordingly), pending commands are
  /// the hold command (zero with the KRC's gravity compensation), and the sensors read the static state.
  void hold_still();
  /// The joint torque sensors: the torque each gear transmits to its link (for rigid joints the
  /// motor torque).
  void joint_torques(Eigen::Ref<VectorX> tau) const;
  /// The raw F/T reading in the sensor frame (the `sensor_body` frame): wrench the tool side
  /// receives from everything but the sensor (contact + its own weight + inertial), i.e. the
  /// environment on the tool plus the tool's weight, plus PlantOptions::ft_offset.
  void ft_reading(Vector3& force, Vector3& torque) const;

  /// Operator disturbances: clear, then add forces at world points of bodies.
  void clear_external();
  void apply_external(int body, const Vector3& force, const Vector3& point);
  /// A body's id (for apply_external / body_position): `link` of arm A or B, or a task body.
  int body_id(Arm arm, const std::string& link) const;
  int body_id(const std::string& name) const;
  int gripper_body() const;  ///< A's tip link
  Vector3 body_position(int body) const;  ///< world frame

  void step();
  /// Recomputes positions, sensors and contacts for the current state without stepping.
  void forward();
  double time() const;

  // Ground truth.
  Pose gripper_pose() const;       ///< {2} (A's tip) in the world
  Pose tool_pose() const;          ///< {3} (B's tip) in the world
  Pose sensor_pose() const;        ///< the F/T frame in the world
  Pose relative_pose() const;      ///< {3} in {2}: the relative task's true pose
  Vector3 gripper_velocity() const;  ///< linear velocity of {2}'s origin, world frame
  ToolContact tool_contact() const;
  MatrixX joint_inertia() const;   ///< dof x dof, from mj_fullM
  VectorX bias_forces() const;     ///< h + g of the plant
  /// After set_state: (re)anchors the gripper–handle connection at the current gripper position.
  void attach_handle();
  double door_angle(int door) const;  ///< rad, 0 = closed; 0 without a cabinet

  struct Impl;

 private:
  friend struct PlantAccess;  // the renderer's way to MuJoCo's model and data (src/sim/plant_impl.hpp)
  std::unique_ptr<Impl> impl_;
};

}  // namespace reldyn::sim
