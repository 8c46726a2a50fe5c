# Robot I/O: the FRI and ATI RDT codecs, UDP endpoints, the watchdog and the KRC emulation's state
# machine, lock-free logging and statistics. reldyn_core (Eigen) and POSIX only: no simulator,
# no controller, so the lab PC's loop and the emulator both build on it.
find_package(Threads REQUIRED)
add_library(reldyn_robot_io
  decode_status.cpp
  fri_packet.cpp
  fri_conversions.cpp
  rdt_packet.cpp
  udp_endpoint.cpp
  latency_histogram.cpp
  sequence_tracker.cpp
  watchdog.cpp
  krc_state_machine.cpp
  realtime.cpp)
target_link_libraries(reldyn_robot_io PUBLIC reldyn_core Threads::Threads PRIVATE reldyn_warnings)
