// libFuzzer target: the setup-file loader (load_dual_arm_setup) on arbitrary bytes.
//
// Contract checked: the loader either returns a setup or throws reldyn::Error whose message is
// one line (the CLI prints it after "reldyn: error: "). Any other exception escaping (YAML::
// Exception, std::filesystem::filesystem_error, std::bad_alloc, ...) terminates the process and
// libFuzzer reports it, as it does for crashes, sanitizer reports, hangs and leaks.
//
// The input is written to a file in a private directory under /dev/shm that also holds
// symlinks to the repository's models, so that seeds naming lwr4_gripper.urdf etc. reach the
// whole loader. Build and run: docs/reliability.md.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "loader_fuzzing.hpp"
#include "reldyn/core/error.hpp"
#include "reldyn/backends/arm_backend.hpp"

namespace {

namespace fs = std::filesystem;

std::string g_input;  // the file every input is written to

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const fs::path dir = reldyn::fuzzing::private_folder("setup");
  for (const auto& entry : fs::directory_iterator(fs::path(RELDYN_SOURCE_DIR) / "models")) {
    if (entry.path().extension() != ".urdf") continue;
    std::error_code ec;
    fs::create_symlink(entry.path(), dir / entry.path().filename(), ec);
  }
  g_input = (dir / "setup.yaml").string();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  reldyn::fuzzing::write_input(g_input, data, size);
  try {
    const reldyn::DualArmSetup setup = reldyn::load_dual_arm_setup(g_input);
    // A loaded setup must be usable: finite poses and gravity.
    if (!setup.mounting().rotation.allFinite() || !setup.mounting().position.allFinite() ||
        !setup.gravity_in_base(setup.arm_A).allFinite()) {
      std::fprintf(stderr, "setup loaded with non-finite values\n");
      std::abort();
    }
  } catch (const reldyn::Error& e) {
    reldyn::fuzzing::one_line_or_abort(e.what());
  }
  return 0;
}
