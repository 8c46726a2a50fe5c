# Arm backend for the control cycle: own recursive algorithms on the neutral URDF description.
add_library(reldyn_fast fast_arm.cpp)
target_link_libraries(reldyn_fast PUBLIC reldyn_core PRIVATE reldyn_urdf reldyn_core_internal reldyn_warnings)
