#include <comap/angles.hpp>

#include <doctest/doctest.h>

TEST_SUITE("angles") {
TEST_CASE_TEMPLATE("wrapAngle maps pi to pi and -pi to pi", Scalar, float, double) {
  CHECK(comap::wrapAngle(comap::pi<Scalar>) == comap::pi<Scalar>);
  CHECK(comap::wrapAngle(-comap::pi<Scalar>) == comap::pi<Scalar>);
}
}
