# The robot loop of `reldyn robot` / `reldyn-robot`: a scenario configuration's controller on two
# FRI connections and an RDT F/T stream, with the watchdog, statistics and the log
# (docs/robot.md). It reads the scenario through the experiment layer, so that a tuned scenario
# configuration runs as is; it links no simulator, OpenCV or GL (tests/robot/test_robot_links.py).
# The configuration loader's objects are built apart (YAML reader and robot_io only), so that its
# fuzzer builds on its own; they are part of reldyn_robot_loop.
add_library(reldyn_robot_config OBJECT robot_config.cpp)
target_link_libraries(reldyn_robot_config PUBLIC reldyn_robot_io PRIVATE reldyn_yaml reldyn_warnings)

add_library(reldyn_robot_loop $<TARGET_OBJECTS:reldyn_robot_config>
  arm_link.cpp collision_monitor.cpp ft_link.cpp hand_statistics.cpp task_statistics.cpp robot_log.cpp robot_loop.cpp excitation_player.cpp)
target_include_directories(reldyn_robot_loop PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(reldyn_robot_loop PUBLIC reldyn_robot_io reldyn_identify
  PRIVATE reldyn_yaml reldyn_experiment reldyn_core_internal reldyn_warnings)
