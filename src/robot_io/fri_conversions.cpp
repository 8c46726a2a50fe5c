#include "reldyn/robot_io/fri_conversions.hpp"

namespace reldyn::robot {

namespace {

// Row r of reldyn's 6-vector is row kFriRow[r] of FRI's: the angular rows come in reverse order.
constexpr int kFriRow[6] = {0, 1, 2, 5, 4, 3};

}  // namespace

Joint7 joints_from_fri(const FriJoints& values) {
  Joint7 q;
  for (int i = 0; i < kFriJoints; ++i) q[i] = values[static_cast<std::size_t>(i)];
  return q;
}

FriJoints fri_from_joints(const Joint7& values) {
  FriJoints out;
  for (int i = 0; i < kFriJoints; ++i) out[static_cast<std::size_t>(i)] = static_cast<float>(values[i]);
  return out;
}

Matrix7 matrix_from_fri(const std::array<float, 49>& values) {
  Matrix7 m;
  for (int r = 0; r < kFriJoints; ++r)
    for (int c = 0; c < kFriJoints; ++c) m(r, c) = values[static_cast<std::size_t>(r * kFriJoints + c)];
  return m;
}

std::array<float, 49> fri_from_matrix(const Matrix7& matrix) {
  std::array<float, 49> out;
  for (int r = 0; r < kFriJoints; ++r)
    for (int c = 0; c < kFriJoints; ++c) out[static_cast<std::size_t>(r * kFriJoints + c)] = static_cast<float>(matrix(r, c));
  return out;
}

Jacobian67 jacobian_from_fri(const std::array<float, 42>& values) {
  Jacobian67 j;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < kFriJoints; ++c) j(r, c) = values[static_cast<std::size_t>(kFriRow[r] * kFriJoints + c)];
  return j;
}

std::array<float, 42> fri_from_jacobian(const Jacobian67& jacobian) {
  std::array<float, 42> out;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < kFriJoints; ++c)
      out[static_cast<std::size_t>(kFriRow[r] * kFriJoints + c)] = static_cast<float>(jacobian(r, c));
  return out;
}

Vector6 vector_from_fri(const FriCartesian& values) {
  Vector6 v;
  for (int r = 0; r < 6; ++r) v[r] = values[static_cast<std::size_t>(kFriRow[r])];
  return v;
}

FriCartesian fri_from_vector(const Vector6& vector) {
  FriCartesian out;
  for (int r = 0; r < 6; ++r) out[static_cast<std::size_t>(kFriRow[r])] = static_cast<float>(vector[r]);
  return out;
}

Pose pose_from_fri(const FriFrame& values) {
  Pose pose;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) pose.rotation(r, c) = values[static_cast<std::size_t>(4 * r + c)];
    pose.position[r] = values[static_cast<std::size_t>(4 * r + 3)];
  }
  return pose;
}

FriFrame fri_from_pose(const Pose& pose) {
  FriFrame out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out[static_cast<std::size_t>(4 * r + c)] = static_cast<float>(pose.rotation(r, c));
    out[static_cast<std::size_t>(4 * r + 3)] = static_cast<float>(pose.position[r]);
  }
  return out;
}

}  // namespace reldyn::robot
