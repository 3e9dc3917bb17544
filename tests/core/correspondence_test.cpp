#include <comap/core/correspondence.hpp>

#include "support/error_checks.hpp"

#include <doctest/doctest.h>

#include <limits>
#include <vector>

namespace test = comap::test;

namespace {

template <typename Scalar> comap::Correspondence<Scalar> validCorrespondence() {
  comap::Correspondence<Scalar> c;
  c.id = 3;
  c.p_robot = comap::Vector2<Scalar>(Scalar(1), Scalar(0.5));
  c.cov_robot = Scalar(0.01) * comap::Matrix2<Scalar>::Identity();
  c.p_map = comap::Vector2<Scalar>(Scalar(2), Scalar(-1));
  c.cov_map = comap::Matrix2<Scalar>::Zero();
  return c;
}

}  // namespace

TEST_SUITE("correspondence") {
TEST_CASE_TEMPLATE("checkCorrespondence accepts a surveyed and an uncertain map point", Scalar, float, double) {
  comap::Correspondence<Scalar> c = validCorrespondence<Scalar>();
  CHECK(comap::checkCorrespondence(c));
  c.cov_map << Scalar(0.02), Scalar(0.005), Scalar(0.005), Scalar(0.03);
  CHECK(comap::checkCorrespondence(c));
}

TEST_CASE_TEMPLATE("checkCorrespondence reports each error", Scalar, float, double) {
  comap::Correspondence<Scalar> c = validCorrespondence<Scalar>();
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  const Scalar inf = std::numeric_limits<Scalar>::infinity();

  SUBCASE("kNonFiniteInput") {
    SUBCASE("NaN in p_robot") { c.p_robot.y() = nan; }
    SUBCASE("Inf in p_map") { c.p_map.x() = -inf; }
    SUBCASE("NaN in cov_map") { c.cov_map(0, 1) = nan; }
    SUBCASE("Inf in cov_robot") { c.cov_robot(1, 1) = inf; }
    const comap::Status status = comap::checkCorrespondence(c);
    REQUIRE_FALSE(status);
    CHECK(test::errorOf(status) == comap::Error::kNonFiniteInput);
  }
  SUBCASE("kInvalidCovariance") {
    SUBCASE("cov_robot zero") { c.cov_robot.setZero(); }
    SUBCASE("cov_robot negative") { c.cov_robot = -c.cov_robot; }
    SUBCASE("cov_map nonzero and singular") { c.cov_map << Scalar(1), Scalar(1), Scalar(1), Scalar(1); }
    const comap::Status status = comap::checkCorrespondence(c);
    REQUIRE_FALSE(status);
    CHECK(test::errorOf(status) == comap::Error::kInvalidCovariance);
  }
}

TEST_CASE_TEMPLATE("associate splits observations into known and unknown, in order", Scalar, float, double) {
  comap::KnownLandmarks<Scalar> known;
  comap::Matrix2<Scalar> cov_map;
  cov_map << Scalar(0.02), Scalar(0), Scalar(0), Scalar(0.03);
  REQUIRE(known.add(10, comap::Vector2<Scalar>(Scalar(1), Scalar(2))));
  REQUIRE(known.add(20, comap::Vector2<Scalar>(Scalar(-3), Scalar(4)), cov_map));

  comap::Matrix2<Scalar> cov_robot;
  cov_robot << Scalar(0.05), Scalar(0.01), Scalar(0.01), Scalar(0.06);
  const std::vector<comap::Observation<Scalar>> observations = {
      comap::Observation<Scalar>::fromPoint(30, comap::Vector2<Scalar>(Scalar(0.1), Scalar(0.2)), Scalar(0.1)),
      comap::Observation<Scalar>::fromPoint(20, comap::Vector2<Scalar>(Scalar(0.3), Scalar(0.4)), cov_robot),
      comap::Observation<Scalar>::fromPoint(40, comap::Vector2<Scalar>(Scalar(0.5), Scalar(0.6)), Scalar(0.2)),
      comap::Observation<Scalar>::fromPoint(10, comap::Vector2<Scalar>(Scalar(0.7), Scalar(0.8)), Scalar(0.3)),
  };
  const comap::Association<Scalar> association = comap::associate(known, observations);

  REQUIRE(association.known.size() == 2);
  CHECK(association.known[0].id == 20);
  CHECK(association.known[0].p_robot == observations[1].p_robot);
  CHECK(association.known[0].cov_robot == cov_robot);
  CHECK(association.known[0].p_map == comap::Vector2<Scalar>(Scalar(-3), Scalar(4)));
  CHECK(association.known[0].cov_map == cov_map);
  CHECK(association.known[1].id == 10);
  CHECK(association.known[1].p_robot == observations[3].p_robot);
  CHECK(association.known[1].p_map == comap::Vector2<Scalar>(Scalar(1), Scalar(2)));
  CHECK(association.known[1].cov_map.isZero(Scalar(0)));

  REQUIRE(association.unknown.size() == 2);
  CHECK(association.unknown[0].id == 30);
  CHECK(association.unknown[0].p_robot == observations[0].p_robot);
  CHECK(association.unknown[1].id == 40);
  CHECK(association.unknown[1].covariance == observations[2].covariance);
}

TEST_CASE_TEMPLATE("associate with no known landmarks leaves every observation unknown", Scalar, float, double) {
  const comap::KnownLandmarks<Scalar> known;
  const std::vector<comap::Observation<Scalar>> observations = {
      comap::Observation<Scalar>::fromPoint(1, comap::Vector2<Scalar>(Scalar(1), Scalar(0)), Scalar(0.1)),
      comap::Observation<Scalar>::fromPoint(2, comap::Vector2<Scalar>(Scalar(0), Scalar(1)), Scalar(0.1)),
  };
  const comap::Association<Scalar> association = comap::associate(known, observations);
  CHECK(association.known.empty());
  REQUIRE(association.unknown.size() == 2);
  CHECK(association.unknown[0].id == 1);
  CHECK(association.unknown[1].id == 2);
}
}
