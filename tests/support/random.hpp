/// @file
/// Seeded random poses, points and noise-free observations for property tests.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/correspondence.hpp>
#include <comap/core/observation.hpp>
#include <comap/core/pose2.hpp>

#include <random>
#include <vector>

namespace comap::test {

template <typename Scalar> Scalar uniform(std::mt19937& rng, double low, double high) {
  return static_cast<Scalar>(std::uniform_real_distribution<double>(low, high)(rng));
}

/// A pose in a 10 m square with any heading in (-pi, pi].
template <typename Scalar> Pose2<Scalar> randomPose2(std::mt19937& rng) {
  return {uniform<Scalar>(rng, -5.0, 5.0), uniform<Scalar>(rng, -5.0, 5.0),
          wrapAngle(uniform<Scalar>(rng, -3.14159265358979, 3.14159265358979))};
}

template <typename Scalar> Vector2<Scalar> randomPoint(std::mt19937& rng, double half_width = 5.0) {
  return {uniform<Scalar>(rng, -half_width, half_width), uniform<Scalar>(rng, -half_width, half_width)};
}

/// Exact correspondences of map points seen from T_map_robot, with covariance sigma^2 I.
template <typename Scalar>
std::vector<Correspondence<Scalar>> observeExactly(const Pose2<Scalar>& T_map_robot,
                                                   const std::vector<Vector2<Scalar>>& points_map,
                                                   Scalar sigma = Scalar(0.05)) {
  std::vector<Correspondence<Scalar>> correspondences;
  const Pose2<Scalar> T_robot_map = T_map_robot.inverse();
  LandmarkId id = 1;
  for (const auto& p_map : points_map) {
    Correspondence<Scalar> c;
    c.id = id++;
    c.p_map = p_map;
    c.p_robot = T_robot_map * p_map;
    c.cov_robot = sigma * sigma * Matrix2<Scalar>::Identity();
    correspondences.push_back(c);
  }
  return correspondences;
}

}  // namespace comap::test
