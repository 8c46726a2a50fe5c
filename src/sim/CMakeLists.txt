# The simulator: a scenario's runs on the plant — the runner (sensors → controller → torques →
# plant, ground truth → statistics, log, renders) and the simulator's side of Experiment 1 from
# the stand (camera frames to perception to the task sequencer), and the runs' browser replays
# (the recorder and the writer of replay_data.js).
add_library(reldyn_sim runner.cpp sequenced_task.cpp replay_recorder.cpp replay.cpp)
target_link_libraries(reldyn_sim PUBLIC reldyn_plant PRIVATE reldyn_vision reldyn_files reldyn_warnings)
