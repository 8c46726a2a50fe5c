#include "reldyn/core/build_info.hpp"

#include <Eigen/Core>

#include "core/kernel_clones.hpp"
#include "reldyn_git_revision.hpp"

namespace reldyn {

const char* core_instruction_sets() { return Eigen::SimdInstructionSetsInUse(); }

// The same tests, in the same order, as the loader's resolver for the clones of RELDYN_KERNEL.
const char* kernel_clone() {
#if RELDYN_KERNEL_CLONES
  if (__builtin_cpu_supports("x86-64-v4")) return "x86-64-v4";
  return __builtin_cpu_supports("x86-64-v3") ? "x86-64-v3" : "x86-64";
#else
  return "none";
#endif
}

const char* version() { return RELDYN_VERSION; }

const char* git_revision() { return RELDYN_GIT_REVISION; }

}  // namespace reldyn
