find_package(GTest REQUIRED)
include(GoogleTest)

# Tests find the repository's models through this definition.
set(RELDYN_TEST_DEFS RELDYN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

function(reldyn_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_compile_definitions(${name} PRIVATE ${RELDYN_TEST_DEFS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main reldyn_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

reldyn_add_test(test_urdf_and_kdl SOURCES test_urdf_and_kdl.cpp
  LIBS reldyn_urdf reldyn_kdl reldyn_mujoco)
reldyn_add_test(test_relative_dynamics SOURCES test_relative_dynamics.cpp
  LIBS reldyn_setup)
reldyn_add_test(test_non_modular SOURCES test_non_modular.cpp non_modular_reference.cpp
  LIBS reldyn_setup ${orocos_kdl_LIBRARIES} ${KDL_PARSER_LIBRARY} PkgConfig::URDFDOM)
target_include_directories(test_non_modular PRIVATE ${orocos_kdl_INCLUDE_DIRS})
reldyn_add_test(test_setup SOURCES test_setup.cpp LIBS reldyn_setup)
reldyn_add_test(test_gravity_hold SOURCES test_gravity_hold.cpp LIBS reldyn_setup mujoco::mujoco)

# The CLI's contract and error handling, checked from outside with Debian's Python.
add_test(NAME cli COMMAND /usr/bin/python3 -m pytest -q ${CMAKE_CURRENT_SOURCE_DIR}/cli
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(cli PROPERTIES ENVIRONMENT "RELDYN_CLI=$<TARGET_FILE:reldyn_cli>")
