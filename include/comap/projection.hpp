/// @file
/// Projection of robot-frame landmarks into the map, with covariance propagation.
#pragma once

#include <comap/observation.hpp>
#include <comap/pose2.hpp>
#include <comap/pose_estimate.hpp>
#include <comap/types.hpp>

namespace comap {

/// @brief The study's Eqs. 12-13 (with y0 in the second, as its code has it):
/// x = cos h xn - sin h yn + x0,  y = sin h xn + cos h yn + y0.
template <typename Scalar> Vector2<Scalar> projectToMap(const Pose2<Scalar>& T_map_robot, const Vector2<Scalar>& p_robot) {
  return T_map_robot * p_robot;
}

/// A landmark placed in the map by one robot.
template <typename Scalar> struct MappedLandmark {
  LandmarkId id = 0;
  Vector2<Scalar> p_map = Vector2<Scalar>::Zero();
  Matrix2<Scalar> covariance = Matrix2<Scalar>::Zero();  ///< [m^2], map frame
};

/// @brief m = R l + t with Cov(m) = R cov_l R^T + J cov_pose J^T, J = [I_2 | R S l]
/// (notes/estimation.md, section 3.4; first order, pose and observation errors independent).
template <typename Scalar>
MappedLandmark<Scalar> projectToMap(const PoseEstimate<Scalar>& estimate, const Observation<Scalar>& observation) {
  const Matrix2<Scalar> rotation = estimate.T_map_robot.rotation();
  const Vector2<Scalar> rotated = rotation * observation.p_robot;
  const Eigen::Matrix<Scalar, 2, 3> jacobian = mapPointJacobian(rotated);
  MappedLandmark<Scalar> mapped;
  mapped.id = observation.id;
  mapped.p_map = rotated + estimate.T_map_robot.translation();
  mapped.covariance = rotation * observation.covariance * rotation.transpose() +
                      jacobian * estimate.cov_pose * jacobian.transpose();
  mapped.covariance = Scalar(0.5) * (mapped.covariance + mapped.covariance.transpose()).eval();
  return mapped;
}

}  // namespace comap
