#include <comap/core/angular_size.hpp>

#include "support/error_checks.hpp"
#include "support/geometry_oracles.hpp"
#include "support/random.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>

TEST_SUITE("angular_size") {
TEST_CASE_TEMPLATE("distanceFromAngularSize hand-worked values", Scalar, float, double) {
  const Scalar tol = comap::test::pick<Scalar>(1e-6, 1e-13);
  SUBCASE("a 0.155 m Naomark at 0.1 rad: 0.155 / (2 tan 0.05) = 1.548708118004286 m") {
    const auto d = comap::distanceFromAngularSize(Scalar(0.155), Scalar(0.1));
    REQUIRE(d);
    CHECK(*d == doctest::Approx(1.548708118004286).epsilon(tol));
  }
  SUBCASE("0.2 m at pi/3: 0.1 / tan(pi/6) = 0.1 sqrt(3) = 0.17320508075688773 m") {
    const auto d = comap::distanceFromAngularSize(Scalar(0.2), comap::pi<Scalar> / Scalar(3));
    REQUIRE(d);
    CHECK(*d == doctest::Approx(0.17320508075688773).epsilon(tol));
  }
  SUBCASE("a right angle: s / (2 tan(pi/4)) = s / 2") {
    const auto d = comap::distanceFromAngularSize(Scalar(0.5), comap::pi<Scalar> / Scalar(2));
    REQUIRE(d);
    CHECK(*d == doctest::Approx(0.25).epsilon(tol));
  }
  SUBCASE("an angle just below pi is accepted and gives a tiny positive distance") {
    const Scalar almost_pi = std::nextafter(comap::pi<Scalar>, Scalar(0));
    const auto d = comap::distanceFromAngularSize(Scalar(0.155), almost_pi);
    REQUIRE(d);
    CHECK(*d > Scalar(0));
    CHECK(*d < Scalar(1e-5));
  }
}

TEST_CASE_TEMPLATE("angularSizeFromDistance hand-worked values", Scalar, float, double) {
  const Scalar tol = comap::test::pick<Scalar>(1e-6, 1e-13);
  // 2 atan(0.155 / 2) = 0.15469079063402869
  const auto near_mark = comap::angularSizeFromDistance(Scalar(0.155), Scalar(1));
  REQUIRE(near_mark);
  CHECK(*near_mark == doctest::Approx(0.15469079063402869).epsilon(tol));
  // 2 atan(0.1 / 4) = 0.04998958723784032
  const auto far_mark = comap::angularSizeFromDistance(Scalar(0.1), Scalar(2));
  REQUIRE(far_mark);
  CHECK(*far_mark == doctest::Approx(0.04998958723784032).epsilon(tol));
  // At d = s / 2 the mark subtends 2 atan(1) = pi / 2.
  const auto right_angle = comap::angularSizeFromDistance(Scalar(0.5), Scalar(0.25));
  REQUIRE(right_angle);
  CHECK(*right_angle == doctest::Approx(1.5707963267948966).epsilon(tol));
}

TEST_CASE_TEMPLATE("distanceDerivativeByAngularSize hand-worked and against finite differences", Scalar, float,
                   double) {
  // -0.155 / (4 sin^2 0.05) = -15.512923127563727
  CHECK(comap::distanceDerivativeByAngularSize(Scalar(0.155), Scalar(0.1)) ==
        doctest::Approx(-15.512923127563727).epsilon(comap::test::pick<Scalar>(1e-5, 1e-12)));

  std::mt19937 rng(42);
  const double tol = sizeof(Scalar) >= 8 ? 1e-7 : 1e-5;
  for (int trial = 0; trial < 200; ++trial) {
    CAPTURE(trial);
    const double size = comap::test::uniform<double>(rng, 0.05, 0.5);
    const double angle = comap::test::uniform<double>(rng, 0.01, 2.5);
    const double step = 1e-6 * angle;
    const double numerical = (*comap::distanceFromAngularSize(size, angle + step) -
                              *comap::distanceFromAngularSize(size, angle - step)) /
                             (2.0 * step);
    const Scalar analytic =
        comap::distanceDerivativeByAngularSize(static_cast<Scalar>(size), static_cast<Scalar>(angle));
    CHECK(static_cast<double>(analytic) == doctest::Approx(numerical).epsilon(tol));
    CHECK(analytic < Scalar(0));  // a larger image means a nearer mark
  }
}

TEST_CASE_TEMPLATE("distance and angular size round trip", Scalar, float, double) {
  std::mt19937 rng(42);
  // Relative; the condition number a / sin(a) of d(a) stays below 4 on (0, 2.5].
  const Scalar tol = comap::test::pick<Scalar>(5e-6, 1e-13);
  for (int trial = 0; trial < 1000; ++trial) {
    CAPTURE(trial);
    const Scalar size = comap::test::uniform<Scalar>(rng, 0.05, 0.5);
    const Scalar distance = comap::test::uniform<Scalar>(rng, 0.1, 20.0);
    const Scalar angle = comap::test::uniform<Scalar>(rng, 0.001, 2.5);
    CAPTURE(size);
    CAPTURE(distance);
    CAPTURE(angle);

    const auto a = comap::angularSizeFromDistance(size, distance);
    REQUIRE(a);
    CHECK(*a > Scalar(0));
    CHECK(*a < comap::pi<Scalar>);
    const auto d_back = comap::distanceFromAngularSize(size, *a);
    REQUIRE(d_back);
    CHECK(*d_back == doctest::Approx(distance).epsilon(tol));

    const auto d = comap::distanceFromAngularSize(size, angle);
    REQUIRE(d);
    const auto a_back = comap::angularSizeFromDistance(size, *d);
    REQUIRE(a_back);
    CHECK(*a_back == doctest::Approx(angle).epsilon(tol));
  }
}

TEST_CASE_TEMPLATE("distanceFromAngularSize: far marks follow d ~ s / a and nearer marks look larger", Scalar, float,
                   double) {
  // d a / s = (a / 2) / tan(a / 2) = 1 - a^2 / 12 + ...: 1 - 8.3e-8 at a = 1e-3.
  const auto far_mark = comap::distanceFromAngularSize(Scalar(0.155), Scalar(1e-3));
  REQUIRE(far_mark);
  CHECK(std::abs(*far_mark * Scalar(1e-3) / Scalar(0.155) - Scalar(1)) <= comap::test::pick<Scalar>(1e-6, 1e-7));
  std::mt19937 rng(42);
  for (int trial = 0; trial < 200; ++trial) {
    CAPTURE(trial);
    const Scalar small = comap::test::uniform<Scalar>(rng, 0.01, 1.0);
    const Scalar large = small + comap::test::uniform<Scalar>(rng, 0.01, 1.0);
    const auto d_small = comap::distanceFromAngularSize(Scalar(0.155), small);
    const auto d_large = comap::distanceFromAngularSize(Scalar(0.155), large);
    REQUIRE(d_small);
    REQUIRE(d_large);
    CHECK(*d_large < *d_small);
  }
}

TEST_CASE_TEMPLATE("distanceFromAngularSize errors", Scalar, float, double) {
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  SUBCASE("kNonFiniteInput") {
    CHECK(comap::test::errorOf(comap::distanceFromAngularSize(nan, Scalar(0.1))) == comap::Error::kNonFiniteInput);
    CHECK(comap::test::errorOf(comap::distanceFromAngularSize(Scalar(0.155), nan)) == comap::Error::kNonFiniteInput);
    CHECK(comap::test::errorOf(comap::distanceFromAngularSize(inf, Scalar(0.1))) == comap::Error::kNonFiniteInput);
    CHECK(comap::test::errorOf(comap::distanceFromAngularSize(Scalar(0.155), -inf)) ==
          comap::Error::kNonFiniteInput);
    // Checked first: a bad size with a NaN angle reports the NaN.
    CHECK(comap::test::errorOf(comap::distanceFromAngularSize(Scalar(-1), nan)) == comap::Error::kNonFiniteInput);
  }
  SUBCASE("kInvalidSize") {
    CHECK(comap::test::errorOf(comap::distanceFromAngularSize(Scalar(0), Scalar(0.1))) == comap::Error::kInvalidSize);
    CHECK(comap::test::errorOf(comap::distanceFromAngularSize(Scalar(-0.155), Scalar(0.1))) ==
          comap::Error::kInvalidSize);
    // Checked before the angle.
    CHECK(comap::test::errorOf(comap::distanceFromAngularSize(Scalar(0), Scalar(0))) == comap::Error::kInvalidSize);
  }
  SUBCASE("kAngleOutOfRange") {
    for (const Scalar angle : {Scalar(0), Scalar(-0.1), comap::pi<Scalar>, Scalar(4)}) {
      CAPTURE(angle);
      CHECK(comap::test::errorOf(comap::distanceFromAngularSize(Scalar(0.155), angle)) ==
            comap::Error::kAngleOutOfRange);
    }
  }
}

TEST_CASE_TEMPLATE("angularSizeFromDistance errors", Scalar, float, double) {
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  SUBCASE("kNonFiniteInput") {
    CHECK(comap::test::errorOf(comap::angularSizeFromDistance(nan, Scalar(1))) == comap::Error::kNonFiniteInput);
    CHECK(comap::test::errorOf(comap::angularSizeFromDistance(Scalar(0.155), nan)) == comap::Error::kNonFiniteInput);
    CHECK(comap::test::errorOf(comap::angularSizeFromDistance(Scalar(0.155), inf)) == comap::Error::kNonFiniteInput);
  }
  SUBCASE("kInvalidSize") {
    CHECK(comap::test::errorOf(comap::angularSizeFromDistance(Scalar(0), Scalar(1))) == comap::Error::kInvalidSize);
    CHECK(comap::test::errorOf(comap::angularSizeFromDistance(Scalar(-0.1), Scalar(1))) ==
          comap::Error::kInvalidSize);
  }
  SUBCASE("kInvalidDistance") {
    CHECK(comap::test::errorOf(comap::angularSizeFromDistance(Scalar(0.155), Scalar(0))) ==
          comap::Error::kInvalidDistance);
    CHECK(comap::test::errorOf(comap::angularSizeFromDistance(Scalar(0.155), Scalar(-2))) ==
          comap::Error::kInvalidDistance);
  }
}
}
