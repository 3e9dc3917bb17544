#include <comap/core/observation.hpp>

#include "support/checks.hpp"
#include "support/error_checks.hpp"
#include "support/geometry_oracles.hpp"
#include "support/matrices.hpp"
#include "support/random.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>

namespace {

using comap::test::matrix2;

}  // namespace

TEST_SUITE("observation") {
TEST_CASE_TEMPLATE("Observation defaults to id 0 at the origin with identity covariance and is usable", Scalar, float, double) {
  const comap::Observation<Scalar> observation;
  CHECK(observation.id == 0);
  CHECK(observation.p_robot == comap::Vector2<Scalar>::Zero());
  CHECK(observation.covariance == comap::Matrix2<Scalar>::Identity());
  CHECK(comap::checkObservation(observation).has_value());
}

TEST_CASE_TEMPLATE("Observation::fromPoint stores the id and the point with sigma^2 I or the full covariance", Scalar,
                   float, double) {
  const comap::Vector2<Scalar> p(Scalar(1.5), Scalar(-0.25));
  const auto isotropic = comap::Observation<Scalar>::fromPoint(68, p, Scalar(0.5));
  CHECK(isotropic.id == 68);
  CHECK(isotropic.p_robot == p);
  CHECK(isotropic.covariance == matrix2<Scalar>(0.25, 0, 0, 0.25));  // 0.5^2 = 0.25, exact

  const comap::Matrix2<Scalar> full = matrix2<Scalar>(0.04, 0.01, 0.01, 0.09);
  const auto general = comap::Observation<Scalar>::fromPoint(107, p, full);
  CHECK(general.id == 107);
  CHECK(general.p_robot == p);
  CHECK(general.covariance == full);
}

TEST_CASE_TEMPLATE("Observation::fromRangeBearing hand-worked values", Scalar, float, double) {
  const Scalar tol = comap::test::pick<Scalar>(1e-7, 1e-16);
  SUBCASE("bearing 0: radial noise along x, r sb along y") {
    // r = 2, sr = 0.1, sb = 0.02: diag(0.1^2, (2 * 0.02)^2) = diag(0.01, 0.0016)
    const auto o = comap::Observation<Scalar>::fromRangeBearing(5, Scalar(2), Scalar(0), Scalar(0.1), Scalar(0.02));
    CHECK(o.id == 5);
    CHECK(comap::test::near(o.p_robot, comap::Vector2<Scalar>(Scalar(2), Scalar(0)), tol));
    CHECK(comap::test::near(o.covariance, matrix2<Scalar>(0.01, 0, 0, 0.0016), tol));
  }
  SUBCASE("bearing pi/2: the same ellipse turned a quarter") {
    const auto o = comap::Observation<Scalar>::fromRangeBearing(5, Scalar(2), comap::pi<Scalar> / Scalar(2),
                                                                Scalar(0.1), Scalar(0.02));
    CHECK(comap::test::near(o.p_robot, comap::Vector2<Scalar>(Scalar(0), Scalar(2)), Scalar(10) * tol));
    CHECK(comap::test::near(o.covariance, matrix2<Scalar>(0.0016, 0, 0, 0.01), tol));
  }
  SUBCASE("bearing pi/4, r = 1, sr = 0.2, sb = 0.1") {
    // J = [c -s; s c] with c = s = 1/sqrt(2): J diag(0.04, 0.01) J^T = [0.025 0.015; 0.015 0.025]
    const auto o = comap::Observation<Scalar>::fromRangeBearing(1, Scalar(1), comap::pi<Scalar> / Scalar(4),
                                                                Scalar(0.2), Scalar(0.1));
    CHECK(comap::test::near(o.p_robot, comap::Vector2<Scalar>(Scalar(0.7071067811865476), Scalar(0.7071067811865476)),
                            comap::test::pick<Scalar>(1e-7, 1e-15)));
    CHECK(comap::test::near(o.covariance, matrix2<Scalar>(0.025, 0.015, 0.015, 0.025), Scalar(10) * tol));
  }
}

TEST_CASE_TEMPLATE("Observation::fromRangeBearing covariance is J diag(sr^2 sb^2) J^T", Scalar, float, double) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 500; ++trial) {
    CAPTURE(trial);
    const Scalar r = comap::test::uniform<Scalar>(rng, 0.1, 10.0);
    const Scalar b = comap::test::uniform<Scalar>(rng, -3.14, 3.14);
    const Scalar sr = comap::test::uniform<Scalar>(rng, 0.001, 0.5);
    const Scalar sb = comap::test::uniform<Scalar>(rng, 0.001, 0.2);
    const auto o = comap::Observation<Scalar>::fromRangeBearing(3, r, b, sr, sb);
    const Scalar scale = sr * sr + r * r * sb * sb;
    const Scalar tol = comap::test::pick<Scalar>(1e-6, 1e-14) * scale;

    comap::Matrix2<Scalar> jacobian;  // d (r cos b, r sin b) / d (r, b)
    jacobian << std::cos(b), -r * std::sin(b), std::sin(b), r * std::cos(b);
    const comap::Matrix2<Scalar> expected =
        jacobian * comap::Vector2<Scalar>(sr * sr, sb * sb).asDiagonal() * jacobian.transpose();
    CHECK(comap::test::near(o.covariance, expected, tol));
    CHECK(comap::test::near(o.p_robot, comap::Vector2<Scalar>(r * std::cos(b), r * std::sin(b)),
                            comap::test::pick<Scalar>(1e-5, 1e-13)));

    // The same, read on the radial and tangential axes: variances sr^2 and (r sb)^2, uncorrelated.
    const comap::Vector2<Scalar> radial(std::cos(b), std::sin(b));
    const comap::Vector2<Scalar> tangential(-std::sin(b), std::cos(b));
    CHECK(std::abs(radial.dot(o.covariance * radial) - sr * sr) <= tol);
    CHECK(std::abs(tangential.dot(o.covariance * tangential) - r * r * sb * sb) <= tol);
    CHECK(std::abs(radial.dot(o.covariance * tangential)) <= tol);
    CHECK(comap::checkObservation(o).has_value());
  }
}

TEST_CASE_TEMPLATE("Observation::cast converts the point and covariance and keeps the id", Scalar, float, double) {
  const auto o = comap::Observation<Scalar>::fromPoint(9, comap::Vector2<Scalar>(Scalar(0.5), Scalar(-2)),
                                                       matrix2<Scalar>(0.25, 0.125, 0.125, 1));
  const auto as_double = o.template cast<double>();
  const auto as_float = o.template cast<float>();
  CHECK(as_double.id == 9);
  CHECK(as_float.id == 9);
  CHECK(as_double.p_robot == Eigen::Vector2d(0.5, -2));
  CHECK(as_float.p_robot == Eigen::Vector2f(0.5f, -2.0f));
  CHECK(as_double.covariance == matrix2<double>(0.25, 0.125, 0.125, 1));
  CHECK(as_float.covariance == matrix2<float>(0.25, 0.125, 0.125, 1));
}

TEST_CASE_TEMPLATE("checkCovariance accepts symmetric positive definite matrices", Scalar, float, double) {
  CHECK(comap::checkCovariance(matrix2<Scalar>(1, 0, 0, 1)).has_value());
  CHECK(comap::checkCovariance(matrix2<Scalar>(0.04, 0.01, 0.01, 0.09)).has_value());
  CHECK(comap::checkCovariance(matrix2<Scalar>(1e-8, 0, 0, 1e-8)).has_value());
  CHECK(comap::checkCovariance(matrix2<Scalar>(2, -1.9, -1.9, 2)).has_value());  // det 0.39
  // Asymmetry below the relative tolerance (1e-6 double, 1e-4 float, times a + d = 2) is rounding.
  const double tiny = sizeof(Scalar) >= 8 ? 1e-7 : 1e-5;
  CHECK(comap::checkCovariance(matrix2<Scalar>(1, 0.5 + tiny, 0.5, 1)).has_value());
  std::mt19937 rng(42);
  for (int trial = 0; trial < 200; ++trial) {
    CAPTURE(trial);
    // A A^T + eps I with a random A is symmetric positive definite.
    comap::Matrix2<Scalar> a;
    a << comap::test::uniform<Scalar>(rng, -1, 1), comap::test::uniform<Scalar>(rng, -1, 1),
        comap::test::uniform<Scalar>(rng, -1, 1), comap::test::uniform<Scalar>(rng, -1, 1);
    const comap::Matrix2<Scalar> covariance = a * a.transpose() + Scalar(0.01) * comap::Matrix2<Scalar>::Identity();
    CHECK(comap::checkCovariance(covariance).has_value());
  }
}

TEST_CASE_TEMPLATE("checkCovariance errors", Scalar, float, double) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  SUBCASE("kNonFiniteInput") {
    CHECK(comap::test::errorOf(comap::checkCovariance(matrix2<Scalar>(nan, 0, 0, 1))) ==
          comap::Error::kNonFiniteInput);
    CHECK(comap::test::errorOf(comap::checkCovariance(matrix2<Scalar>(1, nan, nan, 1))) ==
          comap::Error::kNonFiniteInput);
    CHECK(comap::test::errorOf(comap::checkCovariance(matrix2<Scalar>(1, 0, 0, inf))) ==
          comap::Error::kNonFiniteInput);
  }
  SUBCASE("kInvalidCovariance: asymmetric") {
    CHECK(comap::test::errorOf(comap::checkCovariance(matrix2<Scalar>(1, 0.1, 0, 1))) ==
          comap::Error::kInvalidCovariance);
    CHECK(comap::test::errorOf(comap::checkCovariance(matrix2<Scalar>(1, 0.3, -0.3, 1))) ==
          comap::Error::kInvalidCovariance);
    // Just above the tolerance: 3e-6 (double) or 3e-4 (float) against (1e-6 or 1e-4) * (a + d) = 2e-6 or 2e-4.
    const double small = sizeof(Scalar) >= 8 ? 3e-6 : 3e-4;
    CHECK(comap::test::errorOf(comap::checkCovariance(matrix2<Scalar>(1, small, 0, 1))) ==
          comap::Error::kInvalidCovariance);
  }
  SUBCASE("kInvalidCovariance: not positive definite") {
    for (const auto& covariance : {matrix2<Scalar>(0, 0, 0, 0),        // zero
                                   matrix2<Scalar>(0, 0, 0, 1),        // singular, zero variance
                                   matrix2<Scalar>(-1, 0, 0, 1),       // negative variance
                                   matrix2<Scalar>(1, 0, 0, -1e-9),    // negative variance
                                   matrix2<Scalar>(1, 2, 2, 1),        // det -3: indefinite
                                   matrix2<Scalar>(1, 1, 1, 1),        // det 0: singular
                                   matrix2<Scalar>(-1, 0.5, 0.5, -1)}) {  // negative definite, det > 0
      CAPTURE(covariance);
      CHECK(comap::test::errorOf(comap::checkCovariance(covariance)) == comap::Error::kInvalidCovariance);
    }
  }
}

TEST_CASE_TEMPLATE("checkObservation errors", Scalar, float, double) {
  auto observation = comap::Observation<Scalar>::fromPoint(4, comap::Vector2<Scalar>(Scalar(1), Scalar(2)),
                                                           Scalar(0.1));
  REQUIRE(comap::checkObservation(observation).has_value());
  SUBCASE("kNonFiniteInput: point") {
    observation.p_robot.y() = std::numeric_limits<Scalar>::quiet_NaN();
    CHECK(comap::test::errorOf(comap::checkObservation(observation)) == comap::Error::kNonFiniteInput);
    observation.p_robot.y() = Scalar(2);
    observation.p_robot.x() = std::numeric_limits<Scalar>::infinity();
    CHECK(comap::test::errorOf(comap::checkObservation(observation)) == comap::Error::kNonFiniteInput);
  }
  SUBCASE("kNonFiniteInput: covariance") {
    observation.covariance(1, 1) = std::numeric_limits<Scalar>::quiet_NaN();
    CHECK(comap::test::errorOf(comap::checkObservation(observation)) == comap::Error::kNonFiniteInput);
  }
  SUBCASE("kInvalidCovariance") {
    observation.covariance = matrix2<Scalar>(1, 2, 2, 1);
    CHECK(comap::test::errorOf(comap::checkObservation(observation)) == comap::Error::kInvalidCovariance);
    observation.covariance = matrix2<Scalar>(1, 0.5, 0, 1);
    CHECK(comap::test::errorOf(comap::checkObservation(observation)) == comap::Error::kInvalidCovariance);
  }
}
}
