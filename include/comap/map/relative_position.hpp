/// @file
/// Where a map point (another robot, a goal) is as seen from a robot, and the study's phrasing of it.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/types.hpp>

#include <cmath>
#include <cstdio>
#include <string>

namespace comap {

/// A map point as seen from a robot.
template <typename Scalar> struct RelativePosition {
  Vector2<Scalar> p_robot = Vector2<Scalar>::Zero();     ///< (ahead, left) in the robot's own frame [m]
  Scalar distance = Scalar(0);                           ///< |p_robot| [m]
  Scalar bearing = Scalar(0);                            ///< atan2(left, ahead) [rad], (-pi, pi], > 0 to the left
  Vector2<Scalar> map_offset = Vector2<Scalar>::Zero();  ///< p_map - robot position, along the map axes [m]
  /// Covariance of p_robot when the estimator gives one (FixedLagSmoother::whereIs()), else zero.
  Matrix2<Scalar> covariance = Matrix2<Scalar>::Zero();
};

/// @brief p_robot = T_map_robot^-1 p_map, with distance, bearing and the map-axis offset.
template <typename Scalar>
RelativePosition<Scalar> relativePosition(const Pose2<Scalar>& T_map_robot, const Vector2<Scalar>& p_map) {
  RelativePosition<Scalar> relative;
  relative.p_robot = T_map_robot.inverse() * p_map;
  relative.distance = relative.p_robot.norm();
  relative.bearing = relative.distance > Scalar(0) ? std::atan2(relative.p_robot.y(), relative.p_robot.x()) : Scalar(0);
  relative.map_offset = p_map - T_map_robot.translation();
  return relative;
}

/// @brief "0.42 metres on my right, and 1.05 metres on my front", the study's sentence.
/// @note Like the study, this reads the offset along the MAP axes (x -> right, y -> front), which
/// is the robot's own right/front only when it faces +y, as both robots did in the study.
/// describeRelativePosition() gives the robot-frame answer.
template <typename Scalar> std::string studyPhrase(const RelativePosition<Scalar>& relative) {
  char text[160];
  const double dx = static_cast<double>(relative.map_offset.x());
  const double dy = static_cast<double>(relative.map_offset.y());
  std::snprintf(text, sizeof(text), "%.2f metres on my %s, and %.2f metres on my %s", std::fabs(dx),
                dx >= 0.0 ? "right" : "left", std::fabs(dy), dy >= 0.0 ? "front" : "back");
  return text;
}

/// @brief "1.05 m ahead and 0.42 m to my right (1.13 m away, bearing -21.8 deg)", in the robot frame.
template <typename Scalar> std::string describeRelativePosition(const RelativePosition<Scalar>& relative) {
  char text[200];
  const double ahead = static_cast<double>(relative.p_robot.x());
  const double left = static_cast<double>(relative.p_robot.y());
  std::snprintf(text, sizeof(text), "%.2f m %s and %.2f m to my %s (%.2f m away, bearing %.1f deg)",
                std::fabs(ahead), ahead >= 0.0 ? "ahead" : "behind", std::fabs(left), left >= 0.0 ? "left" : "right",
                static_cast<double>(relative.distance), static_cast<double>(relative.bearing) * 180.0 / pi<double>);
  return text;
}

}  // namespace comap
