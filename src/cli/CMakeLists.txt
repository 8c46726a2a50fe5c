# The `reldyn` command line tool: one file per subcommand.
add_executable(reldyn_cli main.cpp cli_common.cpp terms_command.cpp bench_command.cpp sim_command.cpp sweep_command.cpp
  robot_command.cpp emulate_command.cpp)
set_target_properties(reldyn_cli PROPERTIES OUTPUT_NAME reldyn RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(reldyn_cli PRIVATE reldyn_backends reldyn_bench reldyn_sim reldyn_robot CLI11::CLI11 nlohmann_json::nlohmann_json
  reldyn_warnings)
target_compile_definitions(reldyn_cli PRIVATE RELDYN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
