/// @file
/// Test tolerances per scalar type.
#pragma once

namespace comap::test {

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
