# libFuzzer targets (configure with -DRELDYN_FUZZ=ON and clang; docs/reliability.md):
#   fuzz_setup     load_dual_arm_setup on arbitrary bytes (seed corpus: corpus/setup)
#   fuzz_scenario  load_scenario on arbitrary bytes (seed corpus: corpus/scenario)
#   fuzz_fri_measurement, fuzz_fri_command, fuzz_rdt   the robot interface's packet decoders
#                  (seed corpora: corpus/fri_measurement, corpus/fri_command, corpus/rdt; robot.dict)
#   fuzz_robot_config  load_robot_config on arbitrary bytes (corpus/robot_config; robot_config.dict)
# The root CMakeLists adds -fsanitize=address,undefined,fuzzer-no-link to every target in a
# fuzz build; the fuzz targets link the libFuzzer driver.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "RELDYN_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
endif()

function(reldyn_add_fuzzer name source)
  add_executable(${name} ${source})
  target_compile_definitions(${name} PRIVATE RELDYN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${ARGN})
endfunction()

reldyn_add_fuzzer(fuzz_setup fuzz_setup.cpp reldyn_setup)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_scenario.cpp)
  reldyn_add_fuzzer(fuzz_scenario fuzz_scenario.cpp reldyn_experiment reldyn_setup)
endif()
reldyn_add_fuzzer(fuzz_fri_measurement fuzz_fri_measurement.cpp reldyn_robot_io)
reldyn_add_fuzzer(fuzz_fri_command fuzz_fri_command.cpp reldyn_robot_io)
reldyn_add_fuzzer(fuzz_rdt fuzz_rdt.cpp reldyn_robot_io)
reldyn_add_fuzzer(fuzz_robot_config fuzz_robot_config.cpp reldyn_robot_config)
