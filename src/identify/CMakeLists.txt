# Identification of the drive trains and payloads (docs/identification.md): the excitation and
# its joint-space tracking law, the least-squares estimator, the two passes and their retries
# (planned here, played by the simulator and the robot loop), the files it writes. Above the
# experiment layer, no simulator: the robot side links it; playing the excitation on the plant
# lives in reldyn_sim.
add_library(reldyn_identify excitation.cpp estimator.cpp identification_files.cpp two_pass.cpp)
target_link_libraries(reldyn_identify PUBLIC reldyn_experiment reldyn_backends
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json reldyn_warnings)
