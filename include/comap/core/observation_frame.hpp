/// @file
/// Time-stamped values of a moving robot: the observations of one camera frame, and a pose
/// estimate at a time with its covariance.
#pragma once

#include <comap/core/observation.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/types.hpp>

#include <vector>

namespace comap {

/// What one robot saw at one instant: the observations of one camera frame (or one head sweep
/// fused), all taken at `time` [s].
template <typename Scalar> struct ObservationFrame {
  double time = 0.0;
  std::vector<Observation<Scalar>> observations;
};

/// A robot's estimated pose T_map_robot at `time` [s] with its 3x3 covariance over (x, y, heading)
/// in the map frame [m^2, rad^2].
template <typename Scalar> struct TimedPose {
  double time = 0.0;
  Pose2<Scalar> T_map_robot;
  Matrix3<Scalar> covariance = Matrix3<Scalar>::Zero();
};

}  // namespace comap
