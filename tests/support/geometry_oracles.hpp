/// @file
/// Independent oracles for the geometry tests: ALMath's rotation matrices written out by hand,
/// 4x4 homogeneous matrices, central finite differences, and per-scalar tolerances.
#pragma once

#include <comap/core/types.hpp>

#include <cmath>

namespace comap::test {

/// A tolerance chosen per scalar type: @p for_float for float, @p for_double for double.
template <typename Scalar> Scalar pick(double for_float, double for_double) {
  return static_cast<Scalar>(sizeof(Scalar) >= 8 ? for_double : for_float);
}

/// ALMath fromRotX: [[1, 0, 0], [0, c, -s], [0, s, c]].
template <typename Scalar> Matrix3<Scalar> rotX(Scalar angle) {
  const Scalar c = std::cos(angle);
  const Scalar s = std::sin(angle);
  Matrix3<Scalar> r;
  r << Scalar(1), Scalar(0), Scalar(0),
       Scalar(0), c, -s,
       Scalar(0), s, c;
  return r;
}

/// ALMath fromRotY: [[c, 0, s], [0, 1, 0], [-s, 0, c]].
template <typename Scalar> Matrix3<Scalar> rotY(Scalar angle) {
  const Scalar c = std::cos(angle);
  const Scalar s = std::sin(angle);
  Matrix3<Scalar> r;
  r << c, Scalar(0), s,
       Scalar(0), Scalar(1), Scalar(0),
       -s, Scalar(0), c;
  return r;
}

/// ALMath fromRotZ: [[c, -s, 0], [s, c, 0], [0, 0, 1]].
template <typename Scalar> Matrix3<Scalar> rotZ(Scalar angle) {
  const Scalar c = std::cos(angle);
  const Scalar s = std::sin(angle);
  Matrix3<Scalar> r;
  r << c, -s, Scalar(0),
       s, c, Scalar(0),
       Scalar(0), Scalar(0), Scalar(1);
  return r;
}

/// The 4x4 homogeneous matrix [R t; 0 0 0 1].
template <typename Scalar>
Matrix4<Scalar> homogeneous(const Matrix3<Scalar>& rotation, const Vector3<Scalar>& translation) {
  Matrix4<Scalar> m = Matrix4<Scalar>::Identity();
  m.template topLeftCorner<3, 3>() = rotation;
  m.template topRightCorner<3, 1>() = translation;
  return m;
}

/// ALMath Transform(x, y, z): a pure translation as a 4x4 matrix.
template <typename Scalar> Matrix4<Scalar> translation4(Scalar x, Scalar y, Scalar z) {
  return homogeneous<Scalar>(Matrix3<Scalar>::Identity(), Vector3<Scalar>(x, y, z));
}

}  // namespace comap::test
