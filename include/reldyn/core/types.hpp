/// @file
/// Eigen types shared by every reldyn component.
///
/// Convention used everywhere: a 6-vector twist, acceleration or wrench is ordered
/// [linear; angular], and a 6 x n Jacobian has its linear rows first.
#pragma once

#include <Eigen/Core>

// The layout of reldyn's structs and the allocator of its Eigen heap blocks depend on Eigen's
// alignment, which by default follows the compiler's vector width (-mavx, -march). reldyn::core
// fixes both for itself and for every target linking it (src/core/CMakeLists.txt).
static_assert(EIGEN_MAX_STATIC_ALIGN_BYTES == 16 && EIGEN_MALLOC_ALREADY_ALIGNED,
              "reldyn is built with EIGEN_MAX_ALIGN_BYTES=16, EIGEN_MAX_STATIC_ALIGN_BYTES=16 and "
              "EIGEN_MALLOC_ALREADY_ALIGNED=1: link reldyn::core (or define all three) to use its headers");

namespace reldyn {

using Vector3 = Eigen::Vector3d;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix3 = Eigen::Matrix3d;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using VectorX = Eigen::VectorXd;
using MatrixX = Eigen::MatrixXd;
using Matrix6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using MatrixX6 = Eigen::Matrix<double, Eigen::Dynamic, 6>;

/// A rigid transform: `rotation` and `position` of a child frame in a parent frame.
struct Pose {
  Matrix3 rotation = Matrix3::Identity();
  Vector3 position = Vector3::Zero();
};

/// The inverse transform: parent in child.
inline Pose inverse(const Pose& p) {
  Pose out;
  out.rotation = p.rotation.transpose();
  out.position = -(out.rotation * p.position);
  return out;
}

/// Composition: (pose of b in a) * (pose of c in b) = pose of c in a.
inline Pose operator*(const Pose& a, const Pose& b) {
  Pose out;
  out.rotation = a.rotation * b.rotation;
  out.position = a.position + a.rotation * b.position;
  return out;
}

/// True when every entry is finite (none is ±inf or NaN). x · 0 is 0 for a finite x and NaN
/// otherwise, so the sum is 0 exactly when all are: a packed product and sum, where Eigen's
/// allFinite() tests entry by entry with a branch each (the control cycle checks its inputs and
/// outputs several times; docs/performance.md). Relies on IEEE arithmetic: reldyn is not built
/// with -ffast-math.
template <typename Derived>
bool all_finite(const Eigen::DenseBase<Derived>& x) {
  return (x.derived().array() * 0.0).sum() == 0.0;
}

/// Skew-symmetric matrix: skew(a) * b == a.cross(b).
inline Matrix3 skew(const Vector3& a) {
  Matrix3 s;
  s << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return s;
}

}  // namespace reldyn
