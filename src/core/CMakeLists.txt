# core: Eigen only.
add_library(reldyn_core
  arm_model.cpp
  build_info.cpp
  relative_dynamics.cpp
  dual_arm.cpp)
target_include_directories(reldyn_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(reldyn_core PUBLIC Eigen3::Eigen PRIVATE reldyn_warnings)
target_include_directories(reldyn_core PRIVATE ${PROJECT_SOURCE_DIR}/src)
# The version and the git revision for `reldyn --version` (build_info.hpp): the revision is
# read at every build, not at configure time, so that it follows commits.
set(RELDYN_GENERATED_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_target(reldyn_git_revision
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -DOUTPUT=${RELDYN_GENERATED_DIR}/reldyn_git_revision.hpp -P ${PROJECT_SOURCE_DIR}/cmake/git_revision.cmake
  BYPRODUCTS ${RELDYN_GENERATED_DIR}/reldyn_git_revision.hpp
  VERBATIM)
add_dependencies(reldyn_core reldyn_git_revision)
target_include_directories(reldyn_core PRIVATE ${RELDYN_GENERATED_DIR})
# Eigen's alignment follows the widest vector the compiler may use (16 bytes with SSE2, 32 with
# AVX, 64 with AVX-512): for fixed-size members, which changes the layout of every struct holding
# them, and for heap blocks, which above 16 bytes come from its own allocator instead of malloc,
# so that a block allocated on one side and freed on the other corrupts the heap. One setting for
# reldyn and everything built against it keeps both the same whatever the -march of either
# (RELDYN_NATIVE_ARCH; tests/install builds its consumer without it): 16 bytes, and malloc, which
# returns 16-byte aligned blocks on the 64-bit platforms reldyn builds on. Wider loads are then
# unaligned ones.
target_compile_definitions(reldyn_core PUBLIC
  EIGEN_MAX_ALIGN_BYTES=16 EIGEN_MAX_STATIC_ALIGN_BYTES=16 EIGEN_MALLOC_ALREADY_ALIGNED=1)

# The kernels' implementation helpers (src/core/*.hpp: kernel clones, fixed-size dispatch, the
# two-lane scalar, the log's component names), for reldyn's own libraries and tests only: not
# installed, not API.
add_library(reldyn_core_internal INTERFACE)
target_include_directories(reldyn_core_internal INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>)
target_link_libraries(reldyn_core_internal INTERFACE reldyn_core)
