# Arm models from a setup file with a chosen backend (fast, KDL, MuJoCo). The MuJoCo backend is
# loaded on demand (dlopen), so that linking reldyn_backends does not link MuJoCo; it is built
# first, so that the library is there to load.
add_library(reldyn_backends arm_backend.cpp terms_report.cpp)
target_link_libraries(reldyn_backends PUBLIC reldyn_setup PRIVATE reldyn_fast reldyn_kdl ${CMAKE_DL_LIBS} reldyn_warnings)
add_dependencies(reldyn_backends reldyn_mujoco)
