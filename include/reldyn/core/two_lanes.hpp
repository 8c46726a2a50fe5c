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
inline TwoLanes square_root(const TwoLanes& x) { return TwoLanes(std::sqrt(x.lane[0]), std::sqrt(x.lane[1])); }

inline void sin_cos(double x, double& s, double& c) {
  s = std::sin(x);
  c = std::cos(x);
}
inline void sin_cos(const TwoLanes& x, TwoLanes& s, TwoLanes& c) {
  sin_cos(x.lane[0], s.lane[0], c.lane[0]);
  sin_cos(x.lane[1], s.lane[1], c.lane[1]);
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
