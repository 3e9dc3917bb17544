#include <comap/core/known_landmarks.hpp>

#include "support/error_checks.hpp"

#include <doctest/doctest.h>

#include <limits>

namespace test = comap::test;

TEST_SUITE("known_landmarks") {
TEST_CASE_TEMPLATE("KnownLandmarks keeps landmarks in insertion order and finds them by id", Scalar, float,
                   double) {
  comap::KnownLandmarks<Scalar> known;
  CHECK(known.empty());
  CHECK(known.size() == 0);
  comap::Matrix2<Scalar> covariance;
  covariance << Scalar(0.04), Scalar(0.01), Scalar(0.01), Scalar(0.09);
  REQUIRE(known.add(64, comap::Vector2<Scalar>(Scalar(1.5), Scalar(-0.25))));
  REQUIRE(known.add(7, comap::Vector2<Scalar>(Scalar(-2), Scalar(3)), covariance));
  REQUIRE(known.add(112, comap::Vector2<Scalar>(Scalar(0), Scalar(0.5))));

  CHECK_FALSE(known.empty());
  CHECK(known.size() == 3);
  REQUIRE(known.all().size() == 3);
  CHECK(known.all()[0].id == 64);
  CHECK(known.all()[1].id == 7);
  CHECK(known.all()[2].id == 112);

  const comap::KnownLandmark<Scalar>* landmark = known.find(7);
  REQUIRE(landmark != nullptr);
  CHECK(landmark->id == 7);
  CHECK(landmark->p_map == comap::Vector2<Scalar>(Scalar(-2), Scalar(3)));
  CHECK(landmark->covariance == covariance);

  const comap::KnownLandmark<Scalar>* surveyed = known.find(64);
  REQUIRE(surveyed != nullptr);
  CHECK(surveyed->p_map == comap::Vector2<Scalar>(Scalar(1.5), Scalar(-0.25)));
  CHECK(surveyed->covariance.isZero(Scalar(0)));

  CHECK(known.contains(112));
  CHECK_FALSE(known.contains(8));
  CHECK(known.find(8) == nullptr);
}

TEST_CASE_TEMPLATE("KnownLandmarks::add rejects bad input and adds nothing", Scalar, float, double) {
  comap::KnownLandmarks<Scalar> known;
  REQUIRE(known.add(1, comap::Vector2<Scalar>(Scalar(1), Scalar(2))));
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  const Scalar inf = std::numeric_limits<Scalar>::infinity();

  SUBCASE("kInvalidId: id 0 means no mark to NAOqi") {
    CHECK(test::errorOf(known.add(0, comap::Vector2<Scalar>(Scalar(5), Scalar(5)))) == comap::Error::kInvalidId);
    CHECK(known.find(0) == nullptr);
  }
  SUBCASE("kDuplicateId") {
    const comap::Status status = known.add(1, comap::Vector2<Scalar>(Scalar(5), Scalar(5)));
    REQUIRE_FALSE(status);
    CHECK(test::errorOf(status) == comap::Error::kDuplicateId);
    REQUIRE(known.find(1) != nullptr);
    CHECK(known.find(1)->p_map == comap::Vector2<Scalar>(Scalar(1), Scalar(2)));
  }
  SUBCASE("kNonFiniteInput") {
    const comap::Status nan_point = known.add(2, comap::Vector2<Scalar>(nan, Scalar(0)));
    REQUIRE_FALSE(nan_point);
    CHECK(test::errorOf(nan_point) == comap::Error::kNonFiniteInput);
    comap::Matrix2<Scalar> infinite = comap::Matrix2<Scalar>::Identity();
    infinite(1, 1) = inf;
    const comap::Status inf_covariance = known.add(3, comap::Vector2<Scalar>(Scalar(0), Scalar(0)), infinite);
    REQUIRE_FALSE(inf_covariance);
    CHECK(test::errorOf(inf_covariance) == comap::Error::kNonFiniteInput);
    CHECK_FALSE(known.contains(2));
    CHECK_FALSE(known.contains(3));
  }
  SUBCASE("kInvalidCovariance") {
    comap::Matrix2<Scalar> indefinite;
    indefinite << Scalar(1), Scalar(2), Scalar(2), Scalar(1);  // eigenvalues 3 and -1
    const comap::Status not_definite = known.add(4, comap::Vector2<Scalar>(Scalar(0), Scalar(0)), indefinite);
    REQUIRE_FALSE(not_definite);
    CHECK(test::errorOf(not_definite) == comap::Error::kInvalidCovariance);
    comap::Matrix2<Scalar> asymmetric;
    asymmetric << Scalar(1), Scalar(0.5), Scalar(0), Scalar(1);
    const comap::Status not_symmetric = known.add(5, comap::Vector2<Scalar>(Scalar(0), Scalar(0)), asymmetric);
    REQUIRE_FALSE(not_symmetric);
    CHECK(test::errorOf(not_symmetric) == comap::Error::kInvalidCovariance);
    CHECK_FALSE(known.contains(4));
    CHECK_FALSE(known.contains(5));
  }
  CHECK(known.size() == 1);
  CHECK(known.all().size() == 1);
}
}
