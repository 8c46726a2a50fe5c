// Which clone of the control cycle's kernels runs (src/core/kernel_clones.hpp). ctest
// runs this natively and again under qemu's emulation of two older CPUs, with
// RELDYN_EXPECTED_KERNEL_CLONE naming the clone each must pick (x86-64-v3 for a Haswell, x86-64
// for a Westmere): the runs of the kernels' tests under the same emulations then test those
// clones, not the one this machine would pick.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "reldyn/core/build_info.hpp"
#include "core/kernel_clones.hpp"

namespace reldyn {
namespace {

TEST(KernelClone, IsTheOneExpected) {
  const std::string clone = kernel_clone();
  if (!RELDYN_KERNEL_CLONES) {  // this build's flags: the libraries' kernels have no clones either
    EXPECT_EQ(clone, "none");
  } else if (const char* expected = std::getenv("RELDYN_EXPECTED_KERNEL_CLONE")) {
    EXPECT_EQ(clone, expected);
  } else {
    EXPECT_TRUE(clone == "x86-64-v4" || clone == "x86-64-v3" || clone == "x86-64") << clone;
  }
}

}  // namespace
}  // namespace reldyn
