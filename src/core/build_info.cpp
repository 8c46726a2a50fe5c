#include "reldyn/core/build_info.hpp"

#include <Eigen/Core>

#include "reldyn/core/kernel_clones.hpp"

namespace reldyn {

const char* core_instruction_sets() { return Eigen::SimdInstructionSetsInUse(); }

// The same test as the loader's resolver for target_clones("arch=x86-64-v3", "default").
const char* kernel_clone() {
#if RELDYN_KERNEL_CLONES
  return __builtin_cpu_supports("x86-64-v3") ? "x86-64-v3" : "x86-64";
#else
  return "none";
#endif
}

}  // namespace reldyn
