/// @file
/// Camera -> robot chaining as ALMath does it, and a Naomark's position in the robot frame.
#pragma once

#include <comap/core/result.hpp>
#include <comap/core/small_matrix.hpp>
#include <comap/core/types.hpp>

#include <cmath>
#include <cstddef>

namespace comap {

/// @brief ALMath's Transform::from3DRotation(wx, wy, wz) = Rz(wz) * Ry(wy) * Rx(wx) [rad], multiplied
/// out: [cz cy, cz sy sx - sz cx, cz sy cx + sz sx; sz cy, sz sy sx + cz cx, sz sy cx - cz sx;
/// -sy, cy sx, cy cx].
template <typename Scalar> Matrix3<Scalar> from3DRotation(Scalar wx, Scalar wy, Scalar wz) {
  static_assert(detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  const Scalar cx = std::cos(wx), sx = std::sin(wx), cy = std::cos(wy), sy = std::sin(wy);
  const Scalar cz = std::cos(wz), sz = std::sin(wz);
  Matrix3<Scalar> rotation;
  rotation << cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx,  //
      sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx,          //
      -sy, cy * sx, cy * cx;
  return rotation;
}

/// @brief ALMath's transformFromPosition6D: T = [Rz(wz) Ry(wy) Rx(wx) | (x, y, z)], e.g. NAOqi's
/// CameraPoseInFrameRobot [x, y, z, wx, wy, wz] turned into T_robot_camera.
template <typename Scalar>
Isometry3<Scalar> transformFromPosition6D(Scalar x, Scalar y, Scalar z, Scalar wx, Scalar wy, Scalar wz) {
  Isometry3<Scalar> transform = Isometry3<Scalar>::Identity();
  transform.linear() = from3DRotation(wx, wy, wz);
  transform.translation() = Vector3<Scalar>(x, y, z);
  return transform;
}

/// Tolerance on |R^T R - I| and on the last row for transforms read from float data (ALMath: 1e-4).
template <typename Scalar> inline constexpr Scalar kRigidTransformTolerance = Scalar(1e-3);

/// @brief A 4x4 row-major transform of 16 numbers, as ALMotion::getTransform(name, space, sensors)
/// returns it ("line by line"), to an isometry. The rotation is re-orthonormalized.
/// @param values any contiguous container of 16 numbers (std::vector<float>, std::array<double, 16>)
/// @return kInvalidTransform for a size other than 16, a last row other than 0 0 0 1 or a rotation
/// off orthonormal by more than kRigidTransformTolerance; kNonFiniteInput for NaN/Inf
template <typename Scalar, typename Container>
Result<Isometry3<Scalar>> transformFromRowMajor(const Container& values) {
  static_assert(detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  if (values.size() != std::size_t(16)) return Error::kInvalidTransform;
  Matrix4<Scalar> m;
  for (Eigen::Index row = 0; row < 4; ++row) {
    for (Eigen::Index col = 0; col < 4; ++col) {
      m(row, col) = static_cast<Scalar>(values[static_cast<std::size_t>(4 * row + col)]);
    }
  }
  if (!m.allFinite()) return Error::kNonFiniteInput;
  const Scalar tolerance = kRigidTransformTolerance<Scalar>;
  const Eigen::Matrix<Scalar, 1, 4> last_row(Scalar(0), Scalar(0), Scalar(0), Scalar(1));
  if ((m.row(3) - last_row).cwiseAbs().maxCoeff() > tolerance) return Error::kInvalidTransform;
  const Matrix3<Scalar> rotation = m.template topLeftCorner<3, 3>();
  const Matrix3<Scalar> gram = rotation.transpose() * rotation - Matrix3<Scalar>::Identity();
  if (gram.cwiseAbs().maxCoeff() > tolerance || rotation.determinant() <= Scalar(0)) {
    return Error::kInvalidTransform;
  }
  Isometry3<Scalar> transform = Isometry3<Scalar>::Identity();
  transform.linear() = Eigen::Quaternion<Scalar>(rotation).normalized().toRotationMatrix();
  transform.translation() = m.template topRightCorner<3, 1>();
  return transform;
}

/// @brief Unit direction to a mark seen at camera angles (alpha, beta) in the camera frame
/// (x optical axis, y left, z up): u = (cos b cos a, cos b sin a, -sin b), i.e. the x column of
/// from3DRotation(0, beta, alpha). alpha > 0: left of the axis; beta > 0: below it.
template <typename Scalar> Vector3<Scalar> directionInCamera(Scalar alpha, Scalar beta) {
  const Scalar cb = std::cos(beta);
  return {cb * std::cos(alpha), cb * std::sin(alpha), -std::sin(beta)};
}

/// @brief The study's chain (its Eq. 6, NAOqi's landmark-localization example):
/// p_robot = T_robot_camera * from3DRotation(0, beta, alpha) * Trans(d, 0, 0) * 0
///         = T_robot_camera * (d * directionInCamera(alpha, beta)).
/// Keep .head<2>() for the 2-D map (x forward, y left).
template <typename Scalar>
Vector3<Scalar> landmarkInRobot(const Isometry3<Scalar>& T_robot_camera, Scalar distance, Scalar alpha,
                                Scalar beta) {
  const Matrix3<Scalar> rotation = T_robot_camera.linear();
  const Vector3<Scalar> along = product(rotation, Vector3<Scalar>(distance * directionInCamera(alpha, beta)));
  const Vector3<Scalar> translation = T_robot_camera.translation();
  return {along.x() + translation.x(), along.y() + translation.y(), along.z() + translation.z()};
}

}  // namespace comap
