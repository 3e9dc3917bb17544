#include <comap/core/measurement.hpp>

#include "support/checks.hpp"
#include "support/geometry_oracles.hpp"
#include "support/matrices.hpp"
#include "support/tolerance.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace test = comap::test;

namespace {

using comap::test::extremeScales;

template <typename Scalar> comap::Matrix2<Scalar> covariance2(double xx, double xy, double yy) {
  comap::Matrix2<Scalar> covariance;
  covariance << Scalar(xx), Scalar(xy), Scalar(xy), Scalar(yy);
  return covariance;
}

}  // namespace

TEST_SUITE("measurement") {

TEST_CASE_TEMPLATE("pointResidual on a hand case", Scalar, float, double) {
  // Pose (1, 2) facing +y sees the map point (0.5, 4) at (2, 1). R^T (p - t) = R(-pi/2) (-0.5, 2)
  // = (2, 0.5), so e = (0, -0.5): in the map frame p - (R l + t) = R e = (0.5, 0).
  const comap::Pose2<Scalar> T{Scalar(1), Scalar(2), comap::pi<Scalar> / Scalar(2)};
  const comap::Vector2<Scalar> p_map(Scalar(0.5), Scalar(4));
  const comap::Vector2<Scalar> p_robot(Scalar(2), Scalar(1));
  const auto residual = comap::pointResidual(T, p_map, p_robot);
  const Scalar tol = test::Tolerance<Scalar>::kTight * Scalar(4);
  CHECK(test::near(residual.predicted, comap::Vector2<Scalar>(Scalar(2), Scalar(0.5)), tol));
  CHECK(test::near(residual.error, comap::Vector2<Scalar>(Scalar(0), Scalar(-0.5)), tol));
  CHECK(test::near((T.rotation() * residual.error).eval(), (p_map - T * p_robot).eval(), tol));
  // d_pose = [-R^T | (q_y, -q_x)] with R^T = [0 1; -1 0] and q = (2, 0.5).
  Eigen::Matrix<Scalar, 2, 3> d_pose;
  d_pose << Scalar(0), Scalar(-1), Scalar(0.5), Scalar(1), Scalar(0), Scalar(-2);
  CHECK(test::near(residual.d_pose, d_pose, tol));
  CHECK(test::near(residual.d_point, T.rotation().transpose().eval(), tol));
}

TEST_CASE("pointResidual's Jacobians equal central differences") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coordinate(-5.0, 5.0), angle(-3.1, 3.1);
  for (int trial = 0; trial < 50; ++trial) {
    CAPTURE(trial);
    const comap::Pose2d T{coordinate(rng), coordinate(rng), angle(rng)};
    const Eigen::Vector2d p_map(coordinate(rng), coordinate(rng)), p_robot(coordinate(rng), coordinate(rng));
    const auto residual = comap::pointResidual(T, p_map, p_robot);
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      comap::Pose2d plus = T, minus = T;
      (k == 0 ? plus.x : k == 1 ? plus.y : plus.heading) += h;
      (k == 0 ? minus.x : k == 1 ? minus.y : minus.heading) -= h;
      const Eigen::Vector2d numeric =
          (comap::pointResidual(plus, p_map, p_robot).error - comap::pointResidual(minus, p_map, p_robot).error) / (2 * h);
      CHECK(test::near(residual.d_pose.col(k).eval(), numeric, 1e-7));
    }
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector2d step = h * Eigen::Vector2d::Unit(k);
      const Eigen::Vector2d numeric =
          (comap::pointResidual(T, Eigen::Vector2d(p_map + step), p_robot).error -
           comap::pointResidual(T, Eigen::Vector2d(p_map - step), p_robot).error) / (2 * h);
      CHECK(test::near(residual.d_point.col(k).eval(), numeric, 1e-7));
    }
  }
}

TEST_CASE_TEMPLATE("informationSqrt is a square root of the inverse covariance at every scale", Scalar, float, double) {
  // Correlated, so that the rotation of the eigenvectors matters.
  const auto covariance = covariance2<Scalar>(0.02, 0.005, 0.01);
  const comap::Matrix2<Scalar> root = comap::informationSqrt(covariance);
  CHECK(test::near((root.transpose() * root * covariance).eval(), comap::Matrix2<Scalar>::Identity().eval(),
                   test::pick<Scalar>(1e-5, 1e-13)));
  const comap::Matrix2<Scalar> square = comap::covarianceSqrt(covariance);
  CHECK(test::near((square * square.transpose()).eval(), covariance, test::pick<Scalar>(1e-8, 1e-16)));
  CHECK(test::near((root * square).eval(), comap::Matrix2<Scalar>::Identity().eval(), test::pick<Scalar>(1e-5, 1e-13)));
  for (const Scalar scale : extremeScales<Scalar>()) {
    CAPTURE(scale);
    const comap::Matrix2<Scalar> scaled = comap::informationSqrt<Scalar>(covariance * scale);
    REQUIRE(scaled.allFinite());
    // (s C)^-1/2 = C^-1/2 / sqrt(s), the same rotation.
    CHECK(test::near((scaled * std::sqrt(scale)).eval(), root, test::pick<Scalar>(1e-3, 1e-10)));
  }
}

TEST_CASE_TEMPLATE("informationSqrt keeps a diagonal at any condition and drops a variance lost to rounding", Scalar,
                   float, double) {
  // diag(1e20, 3.8) (the joint solver's fuzz case, a robot-frame observation): exact, so 1 / 3.8
  // along y stays, and ~1e-20 along x.
  const comap::Matrix2<Scalar> diagonal = comap::informationSqrt(covariance2<Scalar>(1e20, 0.0, 3.8));
  CHECK(double((diagonal.transpose() * diagonal)(1, 1)) == doctest::Approx(1 / 3.8).epsilon(1e-6));
  CHECK(double((diagonal.transpose() * diagonal)(0, 0)) == doctest::Approx(1e-20).epsilon(1e-6));
  // The same rotated by 45 deg: entries (1e20 + 3.8) / 2 and (1e20 - 3.8) / 2, where 3.8 is below
  // their rounding; that direction gets no information instead of a garbage amount.
  const double half = (1e20 + 3.8) / 2, cross = (1e20 - 3.8) / 2;
  const comap::Matrix2<Scalar> rotated = comap::informationSqrt(covariance2<Scalar>(half, cross, half));
  CHECK(rotated.row(0).isZero(Scalar(0)));  // ascending variances: the lost one first
  CHECK(double((rotated.transpose() * rotated).trace()) == doctest::Approx(1e-20).epsilon(1e-5));
  CHECK(comap::informationSqrt(covariance2<Scalar>(1.0, 0.0, -1.0)).row(0).isZero(Scalar(0)));  // a negative variance
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  CHECK(comap::informationSqrt<Scalar>(covariance2<Scalar>(1.0, 0.0, 1.0) * inf).isZero(Scalar(0)));
  CHECK(comap::informationSqrt<Scalar>(comap::Matrix2<Scalar>::Zero()).isZero(Scalar(0)));
  CHECK(comap::covarianceSqrt<Scalar>(covariance2<Scalar>(1.0, 0.0, 1.0) * inf).isZero(Scalar(0)));
}

TEST_CASE_TEMPLATE("eigen2 gives ascending variances on rotation axes", Scalar, float, double) {
  // [2 1; 1 2]: variances 1 along (1, -1) / sqrt 2 and 3 along (1, 1) / sqrt 2.
  const auto eigen = comap::eigen2(covariance2<Scalar>(2.0, 1.0, 2.0));
  CHECK(double(eigen.variances(0)) == doctest::Approx(1.0));
  CHECK(double(eigen.variances(1)) == doctest::Approx(3.0));
  CHECK(double(eigen.axes.determinant()) == doctest::Approx(1.0));
  const comap::Matrix2<Scalar> rebuilt = eigen.axes * eigen.variances.asDiagonal() * eigen.axes.transpose();
  CHECK(test::near(rebuilt, covariance2<Scalar>(2.0, 1.0, 2.0), test::pick<Scalar>(1e-6, 1e-14)));
  const auto swapped = comap::eigen2(covariance2<Scalar>(5.0, 0.0, 1.0));
  CHECK(swapped.variances(0) == Scalar(1));
  CHECK(swapped.variances(1) == Scalar(5));
  CHECK(double(swapped.axes.determinant()) == doctest::Approx(1.0));
}

TEST_CASE_TEMPLATE("whitenedPointResidual squares to the Mahalanobis residual", Scalar, float, double) {
  // e = (0, -0.5) from the hand case; Sigma = cov_robot + R^T cov_map R with cov_map = diag(0.04, 0.01)
  // rotated by R^T (heading pi/2) into diag(0.01, 0.04), plus cov_robot = 0.01 I: diag(0.02, 0.05),
  // so e^T Sigma^-1 e = 0.25 / 0.05 = 5.
  const comap::Pose2<Scalar> T{Scalar(1), Scalar(2), comap::pi<Scalar> / Scalar(2)};
  const auto whitened = comap::whitenedPointResidual<Scalar>(
      T, comap::Vector2<Scalar>(Scalar(0.5), Scalar(4)), comap::Vector2<Scalar>(Scalar(2), Scalar(1)),
      covariance2<Scalar>(0.01, 0, 0.01), covariance2<Scalar>(0.04, 0, 0.01));
  CHECK(double(whitened.z.squaredNorm()) == doctest::Approx(5.0).epsilon(1e-5));
  CHECK(test::near(comap::pointResidualCovariance<Scalar>(T, covariance2<Scalar>(0.01, 0, 0.01), covariance2<Scalar>(0.04, 0, 0.01)),
                   covariance2<Scalar>(0.02, 0, 0.05), test::pick<Scalar>(1e-7, 1e-15)));
  // The whitened Jacobians give the information J^T Sigma^-1 J.
  const auto residual = comap::pointResidual<Scalar>(T, comap::Vector2<Scalar>(Scalar(0.5), Scalar(4)),
                                                     comap::Vector2<Scalar>(Scalar(2), Scalar(1)));
  const comap::Matrix3<Scalar> expected =
      residual.d_pose.transpose() * covariance2<Scalar>(1 / 0.02, 0, 1 / 0.05) * residual.d_pose;
  CHECK(test::near((whitened.d_pose.transpose() * whitened.d_pose).eval(), expected, test::pick<Scalar>(1e-3, 1e-10)));
}

TEST_CASE_TEMPLATE("mahalanobisSquared by hand and at every scale", Scalar, float, double) {
  // e = (0.3, 0.4), C = diag(0.09, 0.16): d^2 = 0.09 / 0.09 + 0.16 / 0.16 = 2; d^2(e, s C) = 2 / s.
  const comap::Vector2<Scalar> e(Scalar(0.3), Scalar(0.4));
  comap::Matrix2<Scalar> covariance;
  covariance << Scalar(0.09), Scalar(0), Scalar(0), Scalar(0.16);
  CHECK(comap::mahalanobisSquared(e, covariance) == doctest::Approx(2.0).epsilon(1e-6));
  for (const Scalar scale : extremeScales<Scalar>()) {
    CAPTURE(scale);
    const comap::Vector2<Scalar> scaled_e = e * std::sqrt(scale);
    CHECK(comap::mahalanobisSquared<Scalar>(scaled_e, covariance * scale) == doctest::Approx(2.0).epsilon(1e-5));
  }
}

TEST_CASE_TEMPLATE("mahalanobisSquared never returns NaN", Scalar, float, double) {
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  const comap::Vector2<Scalar> e(Scalar(0.3), Scalar(0.4));
  const comap::Matrix2<Scalar> identity = comap::Matrix2<Scalar>::Identity();
  CHECK(comap::mahalanobisSquared<Scalar>(e, identity * inf) == Scalar(0));  // no information
  CHECK(comap::mahalanobisSquared<Scalar>(e, comap::Matrix2<Scalar>::Zero()) == inf);
  CHECK(comap::mahalanobisSquared<Scalar>(comap::Vector2<Scalar>::Zero(), comap::Matrix2<Scalar>::Zero()) == Scalar(0));
  CHECK(comap::mahalanobisSquared<Scalar>(comap::Vector2<Scalar>(inf, Scalar(0)), identity) == inf);
  const Scalar largest = std::numeric_limits<Scalar>::max();
  CHECK(comap::mahalanobisSquared<Scalar>(comap::Vector2<Scalar>(largest, -largest), identity) == inf);
}

}  // TEST_SUITE
