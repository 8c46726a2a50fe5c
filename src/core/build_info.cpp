#include "reldyn/core/build_info.hpp"

#include <Eigen/Core>

namespace reldyn {

const char* core_instruction_sets() { return Eigen::SimdInstructionSetsInUse(); }

}  // namespace reldyn
