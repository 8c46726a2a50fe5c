/// @file
/// TwoLanes: a scalar that holds two doubles and computes both at once, lane 0 for arm A and
/// lane 1 for arm B. It is a scalar type for Eigen (NumTraits below), so that code written for
/// double also runs two arms in lockstep, each addition, multiplication or division one packed
/// SSE2/AVX instruction for both arms where two separate runs need two scalar ones. Used by
/// FastArm's recursions (two arms of the same joint structure) and by the operational space's
/// factorisations (two arms of the same size); an implementation detail of those kernels, not
/// part of reldyn's API.
#pragma once

#include <cmath>
#include <cstring>

#include <Eigen/Core>

namespace reldyn {

struct TwoLanes {
  // A GCC/Clang vector type: the compiler keeps the pair in one SIMD register and emits one
  // packed instruction per operation. A plain double[2] was left scalar (two instructions).
  using Pair = double __attribute__((vector_size(16)));
  Pair lane;

  TwoLanes() = default;
  TwoLanes(double both) : lane{both, both} {}  // implicit: constants are the same in both lanes
  TwoLanes(double a, double b) : lane{a, b} {}
  explicit TwoLanes(Pair p) : lane(p) {}

  TwoLanes& operator+=(const TwoLanes& o) {
    lane += o.lane;
    return *this;
  }
  TwoLanes& operator-=(const TwoLanes& o) {
    lane -= o.lane;
    return *this;
  }
  TwoLanes& operator*=(const TwoLanes& o) {
    lane *= o.lane;
    return *this;
  }
  TwoLanes& operator/=(const TwoLanes& o) {
    lane /= o.lane;
    return *this;
  }
};

inline TwoLanes operator+(TwoLanes a, const TwoLanes& b) { return a += b; }
inline TwoLanes operator-(TwoLanes a, const TwoLanes& b) { return a -= b; }
inline TwoLanes operator*(TwoLanes a, const TwoLanes& b) { return a *= b; }
inline TwoLanes operator/(TwoLanes a, const TwoLanes& b) { return a /= b; }
inline TwoLanes operator-(const TwoLanes& a) { return TwoLanes(-a.lane); }

/// The number of arms a kernel scalar carries, and one arm's value of it.
template <typename T>
constexpr int lane_count = 1;
template <>
inline constexpr int lane_count<TwoLanes> = 2;

inline double lane(double x, int) { return x; }
inline double lane(const TwoLanes& x, int k) { return x.lane[k]; }
inline void set_lane(double& x, int, double value) { x = value; }
inline void set_lane(TwoLanes& x, int k, double value) { x.lane[k] = value; }

/// Whether x > 0 in every lane (false for NaN).
inline bool positive(double x) { return x > 0.0; }
inline bool positive(const TwoLanes& x) { return x.lane[0] > 0.0 && x.lane[1] > 0.0; }

inline double square_root(double x) { return std::sqrt(x); }
// Through Eigen's packet square root: one packed instruction for both lanes.
inline TwoLanes square_root(const TwoLanes& x) {
  Eigen::Array2d both;
  std::memcpy(both.data(), &x.lane, sizeof x.lane);
  both = both.sqrt();
  TwoLanes out;
  std::memcpy(&out.lane, both.data(), sizeof out.lane);
  return out;
}

/// sin x and cos x of both lanes at once, within 2 ulp of std::sin and std::cos (tests/test_two_lanes.cpp).
/// Calls to libm took a tenth of the control cycle, and each one made the kernel spill its vector
/// registers; this is one packed instruction per step for both arms. x = k π/2 + r with k the
/// nearest integer and |r| ≤ π/4; π/2 is split into three parts (Cody and Waite) whose first two
/// have 33 significant bits, so that k times them is exact for |k| < 2²⁰. sin r and cos r are their
/// Taylor series, cut where the next term is below 10⁻¹⁷ on |r| ≤ π/4; k mod 4 picks which of them,
/// and which sign, is sin x and cos x. A lane beyond |x| = 10⁵ (or infinite, or NaN) goes to libm.
inline void sin_cos(const TwoLanes& x, TwoLanes& s, TwoLanes& c) {
  using Bits = long long __attribute__((vector_size(16)));
  // Adding 1.5 · 2⁵² rounds to an integer, which then sits in the low bits of the sum.
  const TwoLanes shifter = 0x1.8p52;
  const TwoLanes shifted = x * 0x1.45f306dc9c883p-1 + shifter;  // x · 2/π + 1.5 · 2⁵²
  const TwoLanes k = shifted - shifter;
  const TwoLanes r = ((x - k * 0x1.921fb544p+0) - k * 0x1.0b4611a6p-34) - k * 0x1.3198a2e037073p-69;
  const TwoLanes z = r * r;
  // sin r = r − r³/3! + … − r¹⁷/17!,  cos r = 1 − r²/2! + … + r¹⁶/16!
  TwoLanes sin_r = 1.0 / 355687428096000.0;
  for (const double a : {-1.0 / 1307674368000.0, 1.0 / 6227020800.0, -1.0 / 39916800.0, 1.0 / 362880.0,
                         -1.0 / 5040.0, 1.0 / 120.0, -1.0 / 6.0})
    sin_r = sin_r * z + a;
  sin_r = r + r * z * sin_r;
  TwoLanes cos_r = 1.0 / 20922789888000.0;
  for (const double a : {-1.0 / 87178291200.0, 1.0 / 479001600.0, -1.0 / 3628800.0, 1.0 / 40320.0,
                         -1.0 / 720.0, 1.0 / 24.0})
    cos_r = cos_r * z + a;
  cos_r = TwoLanes(1.0) - TwoLanes(0.5) * z + z * z * cos_r;
  // k mod 4 = 0, 1, 2, 3: (sin x, cos x) = (sin r, cos r), (cos r, −sin r), (−sin r, −cos r), (−cos r, sin r).
  const Bits quadrant = __builtin_bit_cast(Bits, shifted.lane) & 3;
  const Bits odd = (quadrant & 1) != 0;
  const TwoLanes::Pair sin_x = odd ? cos_r.lane : sin_r.lane;
  const TwoLanes::Pair cos_x = odd ? sin_r.lane : cos_r.lane;
  s.lane = (quadrant & 2) != 0 ? -sin_x : sin_x;
  c.lane = ((quadrant + 1) & 2) != 0 ? -cos_x : cos_x;
  for (int lane = 0; lane < 2; ++lane) {
    if (!(std::abs(x.lane[lane]) <= 1e5)) {
      s.lane[lane] = std::sin(x.lane[lane]);
      c.lane[lane] = std::cos(x.lane[lane]);
    }
  }
}

/// The same for one value (lane 0 of the pair: the same instructions, and the same results).
inline void sin_cos(double x, double& s, double& c) {
  TwoLanes both_s, both_c;
  sin_cos(TwoLanes(x), both_s, both_c);
  s = both_s.lane[0];
  c = both_c.lane[0];
}

}  // namespace reldyn

namespace Eigen {

// Only what the kernel's products, sums, dots and cross products ask of a scalar.
template <>
struct NumTraits<reldyn::TwoLanes> : NumTraits<double> {
  using Real = reldyn::TwoLanes;
  using NonInteger = reldyn::TwoLanes;
  using Nested = reldyn::TwoLanes;
  using Literal = reldyn::TwoLanes;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 0, ReadCost = 1, AddCost = 1, MulCost = 1 };
};

}  // namespace Eigen
