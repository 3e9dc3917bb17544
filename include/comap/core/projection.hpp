/// @file
/// Projection of robot-frame landmarks into the map, with covariance propagation.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/measurement.hpp>
#include <comap/core/observation.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/pose_estimate.hpp>
#include <comap/core/types.hpp>

namespace comap {

/// @brief The study's Eqs. 12-13 (with y0 in the second, as its code has it):
/// x = cos h xn - sin h yn + x0,  y = sin h xn + cos h yn + y0.
template <typename Scalar> Vector2<Scalar> projectToMap(const Pose2<Scalar>& T_map_robot, const Vector2<Scalar>& p_robot) {
  return T_map_robot * p_robot;
}

/// A landmark placed in the map by one robot; an oriented one with its yaw in the map.
template <typename Scalar> struct MappedLandmark {
  LandmarkId id = 0;
  Vector2<Scalar> p_map = Vector2<Scalar>::Zero();
  Matrix2<Scalar> covariance = Matrix2<Scalar>::Zero();  ///< [m^2], map frame
  bool oriented = false;
  Scalar yaw = Scalar(0);           ///< [rad], map frame
  Scalar yaw_variance = Scalar(0);  ///< [rad^2]
};

/// @brief m = R l + t with Cov(m) = R (cov_l + J cov_pose J^T) R^T, J = de / d(pose) of
/// pointResidual at (pose, m, l): the inverse of the measurement model, whose Jacobians give
/// dm / d(pose) = -(de / dm)^-1 J = [I_2 | R S l] (notes/estimation.md, section 3.4; first order,
/// pose and observation errors independent). An oriented observation's yaw goes to the map as
/// wrap(heading + yaw) with variance yaw_variance + Var(heading) (its correlation with the
/// position, through the heading, is not kept).
template <typename Scalar>
MappedLandmark<Scalar> projectToMap(const PoseEstimate<Scalar>& estimate, const Observation<Scalar>& observation) {
  MappedLandmark<Scalar> mapped;
  mapped.id = observation.id;
  mapped.p_map = estimate.T_map_robot * observation.p_robot;
  const PointResidual<Scalar> residual = pointResidual(estimate.T_map_robot, mapped.p_map, observation.p_robot);
  const Matrix2<Scalar> robot_frame = observation.covariance + congruence(residual.d_pose, estimate.cov_pose);
  const Matrix2<Scalar> rotation = residual.d_point.transpose();  // R
  mapped.covariance = congruence(rotation, robot_frame);
  if (observation.oriented) {
    mapped.oriented = true;
    mapped.yaw = wrapAngle(estimate.T_map_robot.heading + observation.yaw);
    mapped.yaw_variance = observation.yaw_variance + estimate.cov_pose(2, 2);
  }
  return mapped;
}

}  // namespace comap

#ifdef COMAP_CORE_INSTANCE
namespace comap {
COMAP_CORE_INSTANCE MappedLandmark<float> projectToMap(const PoseEstimate<float>&, const Observation<float>&);
COMAP_CORE_INSTANCE MappedLandmark<double> projectToMap(const PoseEstimate<double>&, const Observation<double>&);
}  // namespace comap
#endif
