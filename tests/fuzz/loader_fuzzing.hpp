// What the loader fuzz targets (fuzz_setup, fuzz_scenario, fuzz_robot_config) share: a private
// folder for the input file, writing each input to it, and the contract on reldyn::Error's
// message (one non-empty line: the CLI prints it after "reldyn: error: ").
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace reldyn::fuzzing {

// /dev/shm/reldyn-fuzz-TARGET-PID, created.
inline std::filesystem::path private_folder(const std::string& target) {
  const std::filesystem::path dir =
      std::filesystem::path("/dev/shm") / ("reldyn-fuzz-" + target + "-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

inline void write_input(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

inline void one_line_or_abort(const std::string& message) {
  if (message.empty() || message.find('\n') != std::string::npos || message.find('\r') != std::string::npos) {
    std::fprintf(stderr, "reldyn::Error message is not one non-empty line: [%s]\n", message.c_str());
    std::abort();
  }
}

}  // namespace reldyn::fuzzing
