/// @file
/// Test tolerances per scalar type.
#pragma once

#include <Eigen/Core>

namespace comap::test {

/// max |actual - expected| / max |expected|, in double whatever the scalar of @p actual.
template <typename Derived>
double relativeError(const Eigen::MatrixBase<Derived>& actual, const Eigen::Matrix3d& expected) {
  return (actual.template cast<double>() - expected).cwiseAbs().maxCoeff() / expected.cwiseAbs().maxCoeff();
}

/// The relative agreement two exact computations of a 3x3 covariance reach in @p Scalar.
template <typename Scalar> double relativeTolerance() { return sizeof(Scalar) >= 8 ? 1e-9 : 2e-3; }

template <typename Scalar> struct Tolerance;

template <> struct Tolerance<float> {
  static constexpr float kTight = 1e-5f;   ///< a few float roundings on O(1) values
  static constexpr float kPose = 2e-4f;    ///< pose recovered from noise-free metre-scale data
};

template <> struct Tolerance<double> {
  static constexpr double kTight = 1e-12;
  static constexpr double kPose = 1e-9;
};

}  // namespace comap::test
