/// @file
/// Well-separated random landmarks, noise-free observations and a numerical Jacobian for tests.
#pragma once

#include <comap/core/observation.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/types.hpp>

#include "support/random.hpp"

#include <random>
#include <vector>

namespace comap::test {

/// The point (x, y) in @p Scalar, from double literals.
template <typename Scalar> Vector2<Scalar> point(double x, double y) {
  return {static_cast<Scalar>(x), static_cast<Scalar>(y)};
}

/// The pose (x, y, heading) in @p Scalar, from double literals.
template <typename Scalar> Pose2<Scalar> pose(double x, double y, double heading) {
  return {static_cast<Scalar>(x), static_cast<Scalar>(y), static_cast<Scalar>(heading)};
}

/// @p count random points in a 10 m square, every two at least @p min_separation [m] apart.
template <typename Scalar>
std::vector<Vector2<Scalar>> separatedPoints(std::mt19937& rng, int count, double min_separation = 0.5) {
  std::vector<Vector2<Scalar>> points;
  while (static_cast<int>(points.size()) < count) {
    const Vector2<Scalar> candidate = randomPoint<Scalar>(rng);
    bool far_enough = true;
    for (const auto& point : points) {
      if ((point - candidate).template cast<double>().norm() < min_separation) far_enough = false;
    }
    if (far_enough) points.push_back(candidate);
  }
  return points;
}

/// The noise-free observation (robot frame, covariance sigma^2 I) of map point @p p_map from @p T_map_robot.
template <typename Scalar>
Observation<Scalar> observePoint(const Pose2<Scalar>& T_map_robot, LandmarkId id, const Vector2<Scalar>& p_map,
                                 Scalar sigma) {
  return Observation<Scalar>::fromPoint(id, T_map_robot.inverse() * p_map, sigma);
}

/// @brief Central-difference Jacobian (Rows x Cols) of @p f at @p x with step @p step, in double.
template <int Rows, int Cols, typename Function>
Eigen::Matrix<double, Rows, Cols> numericalJacobian(const Function& f, const Eigen::Matrix<double, Cols, 1>& x,
                                                    double step = 1e-6) {
  Eigen::Matrix<double, Rows, Cols> jacobian;
  for (int k = 0; k < Cols; ++k) {
    Eigen::Matrix<double, Cols, 1> plus = x;
    Eigen::Matrix<double, Cols, 1> minus = x;
    plus(k) += step;
    minus(k) -= step;
    jacobian.col(k) = (f(plus) - f(minus)) / (2.0 * step);
  }
  return jacobian;
}

}  // namespace comap::test
