#include <comap/core/types.hpp>

#include <doctest/doctest.h>

#include <type_traits>

TEST_SUITE("types") {
TEST_CASE_TEMPLATE("the aliases are fixed-size Eigen types of the scalar", Scalar, float, double) {
  static_assert(std::is_same_v<typename comap::Vector2<Scalar>::Scalar, Scalar>);
  CHECK(comap::Vector2<Scalar>::RowsAtCompileTime == 2);
  CHECK(comap::Vector3<Scalar>::RowsAtCompileTime == 3);
  CHECK(comap::Matrix2<Scalar>::ColsAtCompileTime == 2);
  CHECK(comap::Matrix3<Scalar>::ColsAtCompileTime == 3);
  CHECK(comap::Matrix4<Scalar>::ColsAtCompileTime == 4);
  // Isometry2 composes as a rigid motion: a quarter turn twice is a half turn.
  comap::Isometry2<Scalar> quarter = comap::Isometry2<Scalar>::Identity();
  quarter.linear() << Scalar(0), Scalar(-1), Scalar(1), Scalar(0);
  const comap::Vector2<Scalar> p = (quarter * quarter) * comap::Vector2<Scalar>(Scalar(1), Scalar(2));
  CHECK(p.x() == Scalar(-1));
  CHECK(p.y() == Scalar(-2));
  CHECK(comap::detail::kIsSupportedScalar<Scalar>);
  CHECK_FALSE(comap::detail::kIsSupportedScalar<int>);
}
}
