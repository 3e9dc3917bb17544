/// @file
/// MapCentre: the point an iterative solver works relative to, so that a map far from its origin
/// costs no precision. In float a coordinate of 2000 m carries 1.2e-4 m of rounding, which a
/// Gauss-Newton step or a residual in map coordinates adds at every iteration; relative to the
/// landmarks' centroid the coordinates are metres, and p - centre is exact when p is within a
/// factor 2 of the centre (Sterbenz's lemma), so only the final pose is rounded once at its
/// map coordinates.
#pragma once

#include <comap/core/correspondence.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/types.hpp>

#include <cmath>
#include <cstddef>
#include <vector>

namespace comap {

/// A map point and the shift of map coordinates to and from it.
template <typename Scalar> struct MapCentre {
  Vector2<Scalar> point = Vector2<Scalar>::Zero();

  /// @brief The centroid of @p points (accumulated in double); the origin when there are none or
  /// the sum is not finite (the solvers' own checks then report the input).
  template <typename Points> static MapCentre centroidOf(const Points& points) {
    double x = 0.0, y = 0.0;
    std::size_t n = 0;
    for (const Vector2<Scalar>& p : points) {
      x += static_cast<double>(p.x());
      y += static_cast<double>(p.y());
      ++n;
    }
    MapCentre centre;
    if (n > 0 && std::isfinite(x) && std::isfinite(y)) {
      centre.point = Vector2<Scalar>(Scalar(x / static_cast<double>(n)), Scalar(y / static_cast<double>(n)));
    }
    return centre;
  }

  /// @brief The centroid of the correspondences' map positions.
  static MapCentre of(const std::vector<Correspondence<Scalar>>& correspondences) {
    std::vector<Vector2<Scalar>> points;
    points.reserve(correspondences.size());
    for (const auto& c : correspondences) points.push_back(c.p_map);
    return centroidOf(points);
  }

  /// @brief p - centre
  Vector2<Scalar> toLocal(const Vector2<Scalar>& p_map) const { return p_map - point; }
  /// @brief p + centre
  Vector2<Scalar> toMap(const Vector2<Scalar>& p_local) const { return p_local + point; }
  /// @brief The pose with its translation relative to the centre (heading unchanged).
  Pose2<Scalar> toLocal(const Pose2<Scalar>& T_map_robot) const {
    return {T_map_robot.x - point.x(), T_map_robot.y - point.y(), T_map_robot.heading};
  }
  Pose2<Scalar> toMap(const Pose2<Scalar>& T_local_robot) const {
    return {T_local_robot.x + point.x(), T_local_robot.y + point.y(), T_local_robot.heading};
  }
  /// @brief The correspondences with their map positions relative to the centre (covariances,
  /// being of differences, unchanged).
  std::vector<Correspondence<Scalar>> toLocal(std::vector<Correspondence<Scalar>> correspondences) const {
    for (auto& c : correspondences) c.p_map = toLocal(c.p_map);
    return correspondences;
  }
};

}  // namespace comap
