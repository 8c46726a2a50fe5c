/// @file
/// The plant's visible world as plain data, for drawing it elsewhere (the browser replay,
/// docs/replay.md): every MuJoCo body with its primitive geoms in MuJoCo's conventions (the same
/// shapes the renders draw), which arm it belongs to, whether it moves, and the moving bodies'
/// world poses at the plant's current state. No MuJoCo types.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "reldyn/plant/plant.hpp"

namespace reldyn::sim {

/// The arms' colours in the renders and the replay (sRGB, 0-1): A blue-grey, B orange.
inline constexpr std::array<double, 3> kArmColorA{0.435, 0.525, 0.651};
inline constexpr std::array<double, 3> kArmColorB{0.91, 0.514, 0.227};

/// A geom in its body's frame. `type`: "plane", "sphere", "capsule", "ellipsoid", "cylinder" or
/// "box" (a mesh is given as its bounding box); `size` as MuJoCo's geom_size (box: half-sizes;
/// capsule, cylinder: radius, half-length along z; ...).
struct SceneGeom {
  std::string type;
  std::array<double, 3> size{}, pos{};
  std::array<double, 4> quat{1, 0, 0, 0};  ///< w, x, y, z
  std::array<double, 4> rgba{0.5, 0.5, 0.5, 1};
  bool tool = false;  ///< the sponge (the geom whose contact the plant reports)
};

struct SceneBody {
  std::string name;   ///< MuJoCo's body name ("world" for body 0; arm links prefixed A_ / B_)
  int id = 0;         ///< the plant's body id (Plant::body_id)
  char arm = 0;       ///< 'A', 'B' or 0 (torso, floor, chain, stand, doors)
  bool moving = false;  ///< false: welded to the world, `pose` holds its pose
  std::array<double, 7> pose{0, 0, 0, 1, 0, 0, 0};  ///< world x, y, z, qw, qx, qy, qz (static bodies)
  std::vector<SceneGeom> geoms;  ///< visible ones (the renders' geom groups), duplicates dropped
};

/// A tip frame ({2}: A's gripper TCP, {3}: B's sponge TCP): its body (an index into `bodies`)
/// and its pose in that body's frame.
struct SceneTip {
  int body = 0;
  std::array<double, 3> pos{};
  std::array<double, 4> quat{1, 0, 0, 0};
};

struct SceneGeometry {
  std::vector<SceneBody> bodies;  ///< MuJoCo's order (parents first); "world" first
  int moving_count = 0;
  SceneTip tip_A, tip_B;
};

/// The plant's bodies and geoms, static bodies posed at the current state.
SceneGeometry scene_geometry(const Plant& plant);

/// The world poses of `geometry`'s moving bodies at the plant's current state, 7 numbers each
/// (x, y, z, qw, qx, qy, qz) in their order, into out[0 .. 7 * moving_count). No allocation.
void moving_body_poses(const Plant& plant, const SceneGeometry& geometry, double* out);

}  // namespace reldyn::sim
