/// @file
/// Small matrices and scale ranges written in double and converted to the scalar under test.
#pragma once

#include <comap/core/types.hpp>

#include <vector>

namespace comap::test {

/// The 2x2 matrix [a b; c d] in Scalar.
template <typename Scalar> Matrix2<Scalar> matrix2(double a, double b, double c, double d) {
  Matrix2<Scalar> m;
  m << static_cast<Scalar>(a), static_cast<Scalar>(b), static_cast<Scalar>(c), static_cast<Scalar>(d);
  return m;
}

/// Scales from 1e-30 to 1e30 in float, 1e-300 to 1e300 in double.
template <typename Scalar> std::vector<Scalar> extremeScales() {
  if (sizeof(Scalar) == sizeof(float)) return {Scalar(1e-30), Scalar(1e-12), Scalar(1), Scalar(1e12), Scalar(1e30)};
  return {Scalar(1e-300), Scalar(1e-30), Scalar(1), Scalar(1e30), Scalar(1e300)};
}

}  // namespace comap::test
