# The simulator: a scenario's runs on the plant — the runner (sensors → controller → torques →
# plant, ground truth → statistics, log, renders) and the simulator's side of Experiment 1 from
# the stand (camera frames to perception to the task sequencer).
add_library(reldyn_sim runner.cpp sequenced_task.cpp)
target_link_libraries(reldyn_sim PUBLIC reldyn_plant PRIVATE reldyn_vision reldyn_warnings)
