# core: Eigen only.
add_library(reldyn_core
  arm_model.cpp
  relative_dynamics.cpp
  dual_arm.cpp)
target_include_directories(reldyn_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(reldyn_core PUBLIC Eigen3::Eigen PRIVATE reldyn_warnings)
