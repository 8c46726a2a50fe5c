// A counting hook for heap allocations, for the benchmark and the no-allocation test. Linking
// allocation_counter.cpp into an executable interposes malloc, calloc, realloc, the aligned
// allocators and operator new (which reaches malloc) with versions that count each call and
// forward to glibc.
#pragma once

#include <cstdint>

namespace reldyn::bench {

// Allocation calls in this process so far (every thread).
std::uint64_t allocation_count();

}  // namespace reldyn::bench
