/// @file
/// Fixed-size views of reldyn's dynamic storage, for the kernels of the control cycle.
///
/// ArmTerms and the workspaces keep Eigen's dynamic storage (any arm size), but a 6 x 7 product
/// through a dynamic-size expression goes through Eigen's general kernels (run-time sizes,
/// blocking, a call per product). The kernels map the storage with compile-time sizes for the
/// common 7 + 7 dual arm, where Eigen unrolls and vectorises, and with Dynamic otherwise; the
/// arithmetic is the same either way.
///
///   with_arm_sizes(nA, nB, [&](auto a, auto b) { kernel<decltype(a)::value, decltype(b)::value>(...); });
#pragma once

#include <type_traits>

#include "reldyn/core/types.hpp"

namespace reldyn::fixed_size {

template <int R, int C>
using ConstMap = Eigen::Map<const Eigen::Matrix<double, R, C>>;
template <int R, int C>
using MutableMap = Eigen::Map<Eigen::Matrix<double, R, C>>;

/// a + b, or Dynamic if either is.
constexpr int sum_of(int a, int b) { return a == Eigen::Dynamic || b == Eigen::Dynamic ? Eigen::Dynamic : a + b; }

template <int Size>
using Dim = std::integral_constant<int, Size>;

/// Calls f(Dim<nA>{}, Dim<nB>{}) with fixed sizes where a specialisation exists (7 + 7), else
/// f(Dim<Dynamic>{}, Dim<Dynamic>{}).
template <typename F>
void with_arm_sizes(int nA, int nB, F&& f) {
  if (nA == 7 && nB == 7) {
    f(Dim<7>{}, Dim<7>{});
  } else {
    f(Dim<Eigen::Dynamic>{}, Dim<Eigen::Dynamic>{});
  }
}

}  // namespace reldyn::fixed_size
