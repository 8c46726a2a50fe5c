/// @file
/// RELDYN_KERNEL marks a function of the control cycle's hot path (an implementation detail of
/// reldyn's kernels, not part of its API). It is flattened: everything it calls is inlined into
/// it. In a default x86-64 build with GCC it is also compiled three times, for baseline x86-64,
/// for x86-64-v3 (AVX2, FMA) and for x86-64-v4 (AVX-512), and the dynamic loader binds the newest
/// clone the CPU can run (GCC's target_clones, through an ifunc). Eigen still uses its 16-byte
/// packets in every clone, so the data layout, and the order of every sum, is that of the
/// baseline build; the x86-64-v3 clone fuses multiplies and adds and uses three-operand
/// instructions, the x86-64-v4 clone has 32 vector registers instead of 16, so that the
/// flattened kernels spill less (on the bench's states it gives the x86-64-v3 clone's bits;
/// docs/performance.md).
/// A build for the building machine (RELDYN_NATIVE_ARCH, __AVX2__ defined) needs no clones, and
/// RELDYN_KERNEL_CLONES=OFF (RELDYN_NO_KERNEL_CLONES) gives every CPU the baseline code, and so
/// the same results to the last bit. kernel_clone() (build_info.hpp) says which clone runs.
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__ELF__) && !defined(__AVX2__) && \
    !defined(RELDYN_NO_KERNEL_CLONES)
#define RELDYN_KERNEL_CLONES 1
#define RELDYN_KERNEL [[gnu::flatten, gnu::target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")]]
#else
#define RELDYN_KERNEL_CLONES 0
#define RELDYN_KERNEL [[gnu::flatten]]
#endif
