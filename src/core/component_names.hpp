/// @file
/// How logs name the entries of a vector: one convention for the simulator's log and the robot
/// loop's, in the [linear; angular] order of reldyn/core/types.hpp.
#pragma once

#include <string>
#include <vector>

namespace reldyn {

/// The kind of a logged quantity, which decides the names of its entries.
enum class Components {
  scalar,  ///< one entry: "base"
  joints,  ///< arm A's joints then arm B's: base_A1 ... base_An, base_B1 ... base_Bm
  xyz,     ///< base_x, base_y, base_z
  twist,   ///< base_x, base_y, base_z, base_rx, base_ry, base_rz ([linear; angular])
};

/// How many entries a quantity of kind `kind` has, for arms of dof_A and dof_B joints.
constexpr int component_count(Components kind, int dof_A, int dof_B) {
  return kind == Components::joints ? dof_A + dof_B : kind == Components::xyz ? 3 : kind == Components::twist ? 6 : 1;
}

/// The names of the entries of `base`, of kind `kind`, for arms of dof_A and dof_B joints.
inline std::vector<std::string> component_names(const std::string& base, Components kind, int dof_A, int dof_B) {
  std::vector<std::string> names;
  switch (kind) {
    case Components::scalar: names.push_back(base); break;
    case Components::joints:
      for (int i = 0; i < dof_A; ++i) names.push_back(base + "_A" + std::to_string(i + 1));
      for (int i = 0; i < dof_B; ++i) names.push_back(base + "_B" + std::to_string(i + 1));
      break;
    case Components::xyz:
      for (const char* a : {"x", "y", "z"}) names.push_back(base + "_" + a);
      break;
    case Components::twist:
      for (const char* a : {"x", "y", "z", "rx", "ry", "rz"}) names.push_back(base + "_" + a);
      break;
  }
  return names;
}

}  // namespace reldyn
