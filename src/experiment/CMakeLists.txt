# The experiment layer: scenario files to runs, shared by the simulator and the robot loop —
# the scenario loader, what it says about the world (plain data), the controller configuration
# of a run, its start configuration and targets, its log, statistics and metrics. No simulator,
# no OpenCV, no GL: the robot side links it.
add_library(reldyn_experiment
  scenario.cpp scenario_vision.cpp vision_task.cpp foam_marker.cpp camera_noise.cpp
  controller_configuration.cpp initial_configuration.cpp task_targets.cpp
  tick.cpp run_statistics.cpp run_targets.cpp run_log.cpp metrics.cpp contact_residual.cpp external_force_estimate.cpp
  arm_capsules.cpp)
target_link_libraries(reldyn_experiment PUBLIC reldyn_control reldyn_backends reldyn_vision_config
  PRIVATE reldyn_yaml reldyn_urdf reldyn_core_internal reldyn_warnings)
