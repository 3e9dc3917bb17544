/// @file
/// Correspondences seen by a range-bearing sensor, for solver tests.
#pragma once

#include <comap/core/correspondence.hpp>
#include <comap/core/observation.hpp>
#include <comap/core/pose2.hpp>

#include <cmath>
#include <random>
#include <vector>

namespace comap::test {

/// Correspondences (ids 1, 2, ...) of @p points_map seen from @p truth by a range-bearing sensor
/// (sigma_range [m], sigma_bearing [rad]); noise-free when @p rng is null. The covariance is that
/// of Observation::fromRangeBearing at the measured range and bearing: long along the ray.
template <typename Scalar>
std::vector<Correspondence<Scalar>> observeRangeBearing(const Pose2<Scalar>& truth,
                                                        const std::vector<Vector2<Scalar>>& points_map,
                                                        Scalar sigma_range, Scalar sigma_bearing,
                                                        std::mt19937* rng = nullptr) {
  std::normal_distribution<double> gaussian(0.0, 1.0);
  std::vector<Correspondence<Scalar>> correspondences;
  const Pose2<Scalar> T_robot_map = truth.inverse();
  LandmarkId id = 1;
  for (const auto& p_map : points_map) {
    const Vector2<Scalar> p_robot = T_robot_map * p_map;
    Scalar range = p_robot.norm();
    Scalar bearing = std::atan2(p_robot.y(), p_robot.x());
    if (rng != nullptr) {
      range += sigma_range * static_cast<Scalar>(gaussian(*rng));
      bearing += sigma_bearing * static_cast<Scalar>(gaussian(*rng));
    }
    const auto observation = Observation<Scalar>::fromRangeBearing(id, range, bearing, sigma_range, sigma_bearing);
    Correspondence<Scalar> c;
    c.id = id++;
    c.p_robot = observation.p_robot;
    c.cov_robot = observation.covariance;
    c.p_map = p_map;
    correspondences.push_back(c);
  }
  return correspondences;
}

}  // namespace comap::test
