/// @file
/// Experiment 1's task geometry (issue #15): from the two perceived spots on the chain to the
/// poses the task sequence (task_sequencer.hpp) drives the arms to. The chain lies on a stand the
/// lab knows (where its axis runs, its section, its mass); the foam tells where along it to grip
/// and where to start cleaning. The plan takes each spot's position along the chain from the
/// perception and everything across it from the fixture: the gripper must close on the chain's
/// axis, which the foam (on the top face, off-centre by a few mm, of unknown height) does not mark.
///
/// Frames: world = the frame the camera is calibrated in; {1} A's base; {2} A's tip (gripper
/// TCP); {3} B's tip (sponge). At the grip {2} has its origin on the chain's axis under the
/// gripping spot, z along the chain away from its gripped end, x down (−up), y = z × x. The tool
/// presses along `press` (a unit vector in {2}) on the face half_width from the axis.
#pragma once

#include <array>
#include <cstdarg>

#include "reldyn/core/arm_model.hpp"
#include "reldyn/core/types.hpp"

namespace reldyn {

/// A one-line message in a fixed buffer: the real-time path writes it without allocating.
struct Message {
  std::array<char, 240> text{};
  void set(const char* format, ...) __attribute__((format(printf, 2, 3)));
  void format(const char* format, va_list args) __attribute__((format(printf, 2, 0)));
  const char* c_str() const { return text.data(); }
  bool empty() const { return text[0] == '\0'; }
};

/// The chain on its stand, as the lab knows it (world frame).
struct ChainFixture {
  Vector3 gripped_end = Vector3::Zero();  ///< the chain's axis at its gripped end (m)
  Vector3 axis = -Vector3::UnitY();       ///< along the chain away from its gripped end (unit)
  Vector3 up = Vector3::UnitZ();          ///< outward normal of the marked (top) face (unit, ⟂ axis)
  double length = 0.5;                    ///< m
  double half_width = 0.015;              ///< from the axis to the marked face and to the wiped face (m)
  TipLoad load;                           ///< the chain as A's load when gripped at its very end ({2} as above)
  double max_spot_offset = 0.015;         ///< spots farther than this from the marked face's centre line are refused (m)
  double lift = 0.06;                     ///< A lifts the chain this far off the stand before the task (m)
};

/// Throws reldyn::Error (one line) naming the first bad field.
void check_fixture(const ChainFixture& chain);

/// Where the task sequence takes the arms.
struct TaskPlan {
  Pose grip;                      ///< {2} in {1} at the grip
  Pose reference;                 ///< {2} in {1} while the task runs (the chain lifted off the stand)
  Pose contact;                   ///< {3} in {2} where the tool meets the chain: the task's start
  Vector3 up = Vector3::UnitZ();  ///< in {1}: away from the stand (A's clearance and lift)
  TipLoad payload;                ///< the gripped chain as A's load ({2})
  double grip_along = 0.0, clean_along = 0.0;  ///< the spots along the chain from its gripped end (m)
};

/// Plans from the perceived spots (world, m). tool_axes: {3}'s orientation in {2} at contact.
/// Returns false, with `why` set, if a spot is off the chain (beyond its ends, or farther than
/// max_spot_offset from the marked face's centre line) or the cleaning spot is not farther along
/// the chain than the gripping spot.
bool plan_chain_task(const ChainFixture& chain, const Pose& base_A_in_world, const Matrix3& tool_axes,
                     const Vector3& press, const Vector3& grip_spot, const Vector3& clean_spot, TaskPlan& plan,
                     Message& why);

}  // namespace reldyn
