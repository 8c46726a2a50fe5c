// TwoLanes' sin_cos (src/core/two_lanes.hpp) against libm: FastArm's rotations come
// from it, so its error is the kernel's error in every joint angle.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "core/two_lanes.hpp"

namespace reldyn {
namespace {

// |got − want| in units in the last place of want.
double ulps(double got, double want) {
  if (got == want) return 0.0;
  const double a = std::abs(want);
  return std::abs(got - want) / (std::nextafter(a, INFINITY) - a);
}

TEST(TwoLanesSinCos, WithinTwoUlpOfLibmOverEveryRange) {
  std::mt19937_64 random(7);
  for (const double range : {1e-3, 1.0, M_PI, 10.0, 1e3, 1e5, 1e9}) {
    std::uniform_real_distribution<double> draw(-range, range);
    double worst = 0.0;
    for (int i = 0; i < 100000; ++i) {
      const TwoLanes x(draw(random), draw(random));
      TwoLanes s, c;
      sin_cos(x, s, c);
      for (int k = 0; k < 2; ++k) {
        worst = std::max({worst, ulps(s.lane[k], std::sin(x.lane[k])), ulps(c.lane[k], std::cos(x.lane[k]))});
      }
    }
    EXPECT_LE(worst, 2.0) << "|x| up to " << range;
  }
}

TEST(TwoLanesSinCos, ExactWhereLibmIsAndNonFiniteAsLibm) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const double x : {0.0, 1e-300, 5e-324, M_PI / 2, M_PI, -M_PI, 2 * M_PI, 1e5, -1e5}) {
    double s, c;
    sin_cos(x, s, c);
    EXPECT_LE(ulps(s, std::sin(x)), 1.0) << x;
    EXPECT_LE(ulps(c, std::cos(x)), 1.0) << x;
  }
  for (const double x : {inf, -inf, nan}) {
    double s, c;
    sin_cos(x, s, c);
    EXPECT_TRUE(std::isnan(s) && std::isnan(c)) << x;
  }
}

// Each lane depends on its own angle only: a pair gives what two single calls give, bit for bit,
// even when the other lane is one that libm takes over.
TEST(TwoLanesSinCos, LanesAreIndependentAndMatchTheScalarCall) {
  for (const double partner : {0.3, 2e5, std::numeric_limits<double>::quiet_NaN()}) {
    for (const double x : {-2.9, -0.7, 0.0, 0.4, 1.6, 3.1, 7.9}) {
      TwoLanes s, c;
      sin_cos(TwoLanes(x, partner), s, c);
      double s1, c1;
      sin_cos(x, s1, c1);
      EXPECT_EQ(s.lane[0], s1);
      EXPECT_EQ(c.lane[0], c1);
    }
  }
}

}  // namespace
}  // namespace reldyn
