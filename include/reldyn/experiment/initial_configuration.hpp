/// @file
/// Where a run starts: the joint configuration that places the scenario's {2} and {3}.
#pragma once

#include "reldyn/experiment/scenario.hpp"

namespace reldyn::experiment {

/// Initial joint configuration (both arms) placing {2} and {3} as the scenario says, from the
/// controller's own arm models (inverse kinematics, deterministic).
VectorX initial_configuration(const Scenario& scenario);

}  // namespace reldyn::experiment
