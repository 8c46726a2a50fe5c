# Arm backend on MuJoCo (a stand-alone arm loaded from the same URDF).
add_library(reldyn_mujoco mujoco_arm.cpp)
target_link_libraries(reldyn_mujoco PUBLIC reldyn_core PRIVATE reldyn_urdf mujoco::mujoco reldyn_warnings)
