/// @file
/// How the core was compiled, for benchmark reports: timings mean little without it.
#pragma once

namespace reldyn {

/// The vector instruction sets the core library was compiled for, as Eigen lists them: "SSE,
/// SSE2" for a default x86-64 build, more with RELDYN_NATIVE_ARCH=ON (docs/performance.md).
const char* core_instruction_sets();

}  // namespace reldyn
