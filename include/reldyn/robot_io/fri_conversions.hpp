/// @file
/// FRI's arrays in reldyn's conventions: double precision, 6-vectors [linear; angular] with the
/// angular part about x, y, z, and the Jacobian's rows in that order. FRI orders the angular part
/// about z, y, x (KUKA's A, B, C axes); these functions are the one place where it is reordered.
/// Narrowing to float rounds to nearest; values beyond float range become ±inf, which the
/// receiving decoder rejects.
#pragma once

#include <Eigen/Core>

#include "reldyn/core/types.hpp"
#include "reldyn/robot_io/fri_packet.hpp"

namespace reldyn::robot {

using Joint7 = Eigen::Matrix<double, kFriJoints, 1>;
using Matrix7 = Eigen::Matrix<double, kFriJoints, kFriJoints>;
using Jacobian67 = Eigen::Matrix<double, 6, kFriJoints>;

Joint7 joints_from_fri(const FriJoints& values);
FriJoints fri_from_joints(const Joint7& values);

/// The 7×7 mass matrix (row-major on the wire).
Matrix7 matrix_from_fri(const std::array<float, 49>& values);
std::array<float, 49> fri_from_matrix(const Matrix7& matrix);

/// 6×7 Jacobian, rows reordered from [x y z, about z, y, x] to [x y z, about x, y, z].
Jacobian67 jacobian_from_fri(const std::array<float, 42>& values);
std::array<float, 42> fri_from_jacobian(const Jacobian67& jacobian);

/// Wrench or twist, reordered from [x y z, about z, y, x] to [x y z, about x, y, z].
Vector6 vector_from_fri(const FriCartesian& values);
FriCartesian fri_from_vector(const Vector6& vector);

/// A 3×4 row-major frame [R | p].
Pose pose_from_fri(const FriFrame& values);
FriFrame fri_from_pose(const Pose& pose);

}  // namespace reldyn::robot
