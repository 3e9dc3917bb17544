#include <comap/core/pose_diagnostics.hpp>

#include "support/error_checks.hpp"
#include "support/random.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>

namespace test = comap::test;

namespace {

template <typename Scalar> double eps() { return sizeof(Scalar) >= 8 ? 1e-12 : 1e-5; }

template <typename Scalar> comap::Matrix3<Scalar> diagonal(double a, double b, double c) {
  return comap::Vector3<Scalar>(Scalar(a), Scalar(b), Scalar(c)).asDiagonal();
}

}  // namespace

TEST_SUITE("pose_diagnostics") {
TEST_CASE_TEMPLATE("diagnose a hand-worked diagonal covariance", Scalar, float, double) {
  // diag(4, 9, 0.01): eigenvalues 4, 9, 0.01 -> condition 900; position sqrt(13); heading 0.1.
  const auto d = comap::diagnose(diagonal<Scalar>(4.0, 9.0, 0.01));
  // The closed-form (computeDirect) eigenvalues lose digits on the small one: 899.94 in float.
  CHECK(double(d.condition_number) == doctest::Approx(900.0).epsilon(sizeof(Scalar) >= 8 ? 1e-9 : 1e-3));
  CHECK(double(d.position_sigma) == doctest::Approx(std::sqrt(13.0)).epsilon(eps<Scalar>()));
  CHECK(double(d.heading_sigma) == doctest::Approx(0.1).epsilon(eps<Scalar>()));
}

TEST_CASE_TEMPLATE("diagnose is invariant to a rotation of the position block", Scalar, float, double) {
  // R diag(4, 9) R^T keeps the eigenvalues and the trace, so condition 900 and sqrt(13) stay.
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    CAPTURE(trial);
    const double angle = test::uniform<double>(rng, -3.14159, 3.14159);
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    rotation.topLeftCorner<2, 2>() << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
    const Eigen::Matrix3d cov = rotation * Eigen::Vector3d(4.0, 9.0, 0.01).asDiagonal() * rotation.transpose();
    const auto d = comap::diagnose(comap::Matrix3<Scalar>(cov.cast<Scalar>()));
    const double tol = sizeof(Scalar) >= 8 ? 1e-9 : 1e-3;
    CHECK(double(d.condition_number) == doctest::Approx(900.0).epsilon(tol));
    CHECK(double(d.position_sigma) == doctest::Approx(std::sqrt(13.0)).epsilon(tol));
    CHECK(double(d.heading_sigma) == doctest::Approx(0.1).epsilon(tol));
  }
}

TEST_CASE_TEMPLATE("diagnose of a singular matrix keeps its sigmas", Scalar, float, double) {
  const auto d = comap::diagnose(diagonal<Scalar>(2.0, 3.0, 0.0));
  CHECK(double(d.position_sigma) == doctest::Approx(std::sqrt(5.0)).epsilon(eps<Scalar>()));
  CHECK(d.heading_sigma == Scalar(0));
  const auto z = comap::diagnose(comap::Matrix3<Scalar>(comap::Matrix3<Scalar>::Zero()));
  CHECK(std::isinf(z.condition_number));
  CHECK(z.position_sigma == Scalar(0));
}

// Known bug: computeDirect returns eps * lambda_max (2.2e-16 in double, 1.2e-7 in float) instead
// of 0 for the zero eigenvalue of diag(2, 3, 0), so the condition number is 1.4e16 (2.5e7), not
// the documented infinity.
TEST_CASE_TEMPLATE("diagnose gives an infinite condition number for a singular matrix", Scalar,
                   float, double) {
  CHECK(std::isinf(comap::diagnose(diagonal<Scalar>(2.0, 3.0, 0.0)).condition_number));
  CHECK(std::isinf(comap::diagnose(diagonal<Scalar>(0.0, 3.0, 2.0)).condition_number));
  CHECK(std::isinf(comap::diagnose(diagonal<Scalar>(1.0, 1.0, 0.0)).condition_number));
}

TEST_CASE_TEMPLATE("checkGeometry gates the heading sigma", Scalar, float, double) {
  const comap::GeometryGate gate;  // 0.25 rad
  SUBCASE("kDegenerateGeometry for NaN or Inf or a zero or negative diagonal or a heading sigma above the gate") {
    comap::Matrix3<Scalar> nan = diagonal<Scalar>(0.01, 0.01, 0.001);
    nan(0, 1) = nan(1, 0) = std::numeric_limits<Scalar>::quiet_NaN();
    CHECK(test::errorOf(comap::checkGeometry(nan, gate)) == comap::Error::kDegenerateGeometry);
    comap::Matrix3<Scalar> inf = diagonal<Scalar>(0.01, 0.01, 0.001);
    inf(0, 0) = std::numeric_limits<Scalar>::infinity();
    CHECK(test::errorOf(comap::checkGeometry(inf, gate)) == comap::Error::kDegenerateGeometry);
    for (int i = 0; i < 3; ++i) {
      CAPTURE(i);
      comap::Matrix3<Scalar> zero = diagonal<Scalar>(0.01, 0.01, 0.001);
      zero(i, i) = Scalar(0);
      CHECK(test::errorOf(comap::checkGeometry(zero, gate)) == comap::Error::kDegenerateGeometry);
      comap::Matrix3<Scalar> negative = diagonal<Scalar>(0.01, 0.01, 0.001);
      negative(i, i) = Scalar(-0.01);
      CHECK(test::errorOf(comap::checkGeometry(negative, gate)) == comap::Error::kDegenerateGeometry);
    }
    const double above = 0.25 * (1.0 + 1e-3);
    CHECK(test::errorOf(comap::checkGeometry(diagonal<Scalar>(0.01, 0.01, above * above), gate)) ==
          comap::Error::kDegenerateGeometry);
    // A caller's tighter gate.
    CHECK(test::errorOf(comap::checkGeometry(diagonal<Scalar>(0.01, 0.01, 0.011 * 0.011), comap::GeometryGate{0.01})) ==
          comap::Error::kDegenerateGeometry);
  }
  SUBCASE("passes just below the gate") {
    const double below = 0.25 * (1.0 - 1e-3);
    CHECK(comap::checkGeometry(diagonal<Scalar>(0.01, 0.01, below * below), gate).has_value());
    CHECK(comap::checkGeometry(diagonal<Scalar>(0.01, 0.01, 0.009 * 0.009), comap::GeometryGate{0.01}).has_value());
    // A large position variance is not the heading gate's business.
    CHECK(comap::checkGeometry(diagonal<Scalar>(1e6, 1e6, 1e-4), gate).has_value());
  }
}
}  // TEST_SUITE
