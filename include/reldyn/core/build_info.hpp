/// @file
/// How the core was compiled, for benchmark reports (timings mean little without it) and
/// `reldyn --version`.
#pragma once

namespace reldyn {

/// The vector instruction sets the core library was compiled for, as Eigen lists them: "SSE,
/// SSE2" for a default x86-64 build, more with RELDYN_NATIVE_ARCH=ON (docs/performance.md).
const char* core_instruction_sets();

/// Which clone of the control cycle's kernels (src/core/kernel_clones.hpp) this CPU
/// runs: "x86-64-v4" (AVX-512), "x86-64-v3" (AVX2, FMA) or "x86-64" (baseline) in a build with
/// kernel clones, "none" in a build without them (RELDYN_KERNEL_CLONES=OFF, RELDYN_NATIVE_ARCH=ON,
/// other compilers).
const char* kernel_clone();

/// reldyn's version, "MAJOR.MINOR.PATCH" (the CMake project's).
const char* version();

/// `git describe --always --dirty` of the source tree at build time, "unknown" for a source tree
/// that is not a git checkout (a tarball) or a build without git.
const char* git_revision();

}  // namespace reldyn
