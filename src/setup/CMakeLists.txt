# Setup files (YAML): two arms, their mounting and gravity; the combined (non-modular) URDF.
add_library(reldyn_setup dual_arm_setup.cpp combined_urdf.cpp)
target_link_libraries(reldyn_setup PUBLIC reldyn_core
  PRIVATE reldyn_kdl reldyn_mujoco reldyn_fast yaml-cpp PkgConfig::TINYXML2 reldyn_warnings)
