# Simulation: the MuJoCo plant built from the combined URDF, scenarios and sweeps (their cases run
# in child processes, their results journal), the runner and its parts (sensors, targets, operator,
# statistics, log), metrics, renders, and the simulated RGB-D sensor (rgbd_camera, its noise model
# rgbd_sensor, foam_marker), and the KRC/F/T emulator of `reldyn emulate` (fri_emulator: the plant
# behind reldyn_robot_io's FRI and RDT endpoints).
find_package(OpenGL REQUIRED COMPONENTS EGL)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)
pkg_check_modules(PNG_SIM REQUIRED IMPORTED_TARGET libpng)
add_library(reldyn_sim
  mjcf.cpp scene.cpp drive.cpp plant.cpp
  scenario.cpp sweep.cpp sweep_run.cpp durable_file.cpp
  run_setup.cpp initial_configuration.cpp targets.cpp operator.cpp sensors.cpp tick.cpp run_statistics.cpp
  metrics.cpp run_log.cpp runner.cpp
  render.cpp headless_gl.cpp rgbd_camera.cpp rgbd_sensor.cpp foam_marker.cpp
  fri_emulator.cpp)
target_link_libraries(reldyn_sim PUBLIC reldyn_control reldyn_backends reldyn_vision reldyn_robot_io
  PRIVATE mujoco::mujoco nlohmann_json::nlohmann_json reldyn_yaml reldyn_urdf PkgConfig::TINYXML2 PkgConfig::PNG_SIM OpenGL::EGL ${OpenCV_LIBS}
  reldyn_warnings)
target_include_directories(reldyn_sim SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
