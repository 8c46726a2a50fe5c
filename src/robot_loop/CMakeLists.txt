# The robot loop of `reldyn robot`: a scenario configuration's controller on two FRI connections
# and an RDT F/T stream, with the watchdog, statistics and the log (docs/robot.md). It reuses
# reldyn_sim's scenario loader, controller configuration and task targets, so that a tuned
# scenario configuration runs as is; the loop itself has no plant and no MuJoCo.
# The configuration loader's objects are built apart (YAML reader and robot_io only), so that its
# fuzzer builds without the simulator; they are part of reldyn_robot.
add_library(reldyn_robot_config OBJECT robot_config.cpp)
target_link_libraries(reldyn_robot_config PUBLIC reldyn_robot_io PRIVATE reldyn_yaml reldyn_warnings)

add_library(reldyn_robot $<TARGET_OBJECTS:reldyn_robot_config>
  arm_link.cpp ft_link.cpp task_statistics.cpp robot_log.cpp robot_loop.cpp)
target_include_directories(reldyn_robot PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(reldyn_robot PUBLIC reldyn_robot_io PRIVATE reldyn_yaml reldyn_control reldyn_sim reldyn_warnings)
