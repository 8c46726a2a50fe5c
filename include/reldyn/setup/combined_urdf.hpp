// The whole dual arm as one URDF tree (world -> torso mounts -> arm A and arm B), generated
// from the same arm URDFs and mounting as the setup: the non-modular model of the paper's
// Appendix A, used to verify the modular dynamics and to build the simulated plant.
#pragma once

#include <string>

#include "reldyn/setup/dual_arm_setup.hpp"

namespace reldyn {

// Prefixes applied to every link and joint name of arm A and arm B.
inline constexpr const char* kCombinedPrefixA = "A_";
inline constexpr const char* kCombinedPrefixB = "B_";

// URDF text with a root link "world", fixed joints "A_mount"/"B_mount" placing each arm's
// base_link at its base_in_world, and each arm's links and joints renamed with its prefix.
// Links outside an arm's base_link subtree are dropped. Throws reldyn::Error.
std::string combined_urdf(const DualArmSetup& setup);

}  // namespace reldyn
