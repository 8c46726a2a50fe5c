cmake_minimum_required(VERSION 3.25)
project(reldyn VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# -O3 measurably beats -O2 on the control cycle (docs/performance.md).
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

option(RELDYN_BUILD_TESTS "Build the GoogleTest suite" ON)

add_library(reldyn_warnings INTERFACE)
target_compile_options(reldyn_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)

# ---- third-party packages (all from Debian, see scripts/install-deps.sh) -----------------
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)
find_package(orocos_kdl REQUIRED)
find_library(KDL_PARSER_LIBRARY kdl_parser REQUIRED)
find_package(mujoco 2.2 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# ---- components, innermost first -----------------------------------------------------------
add_subdirectory(src/core)
add_subdirectory(src/urdf)
add_subdirectory(src/kdl)
add_subdirectory(src/mujoco)
add_subdirectory(src/setup)
add_subdirectory(src/cli)

if(RELDYN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
