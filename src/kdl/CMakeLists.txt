# Arm backend on orocos-kdl + kdl_parser.
add_library(reldyn_kdl kdl_arm.cpp)
target_include_directories(reldyn_kdl PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(reldyn_kdl PUBLIC reldyn_core
  PRIVATE reldyn_urdf ${orocos_kdl_LIBRARIES} ${KDL_PARSER_LIBRARY} PkgConfig::URDFDOM reldyn_warnings)
