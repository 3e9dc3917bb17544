/// @file
/// Comparisons used across the tests.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/pose2.hpp>

#include <cmath>

namespace comap::test {

/// Poses equal to within tol in position [m] and heading [rad, compared on the circle].
template <typename Scalar> bool near(const Pose2<Scalar>& a, const Pose2<Scalar>& b, Scalar tol) {
  return std::abs(a.x - b.x) <= tol && std::abs(a.y - b.y) <= tol &&
         std::abs(wrapAngle(a.heading - b.heading)) <= tol;
}

template <typename Derived, typename Other>
bool near(const Eigen::MatrixBase<Derived>& a, const Eigen::MatrixBase<Other>& b, typename Derived::Scalar tol) {
  return (a - b).cwiseAbs().maxCoeff() <= tol;
}

}  // namespace comap::test
