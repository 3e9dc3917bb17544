#include <comap/core/projection.hpp>

#include "support/checks.hpp"
#include "support/map_fixtures.hpp"
#include "support/random.hpp"
#include "support/tolerance.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <random>

namespace test = comap::test;

TEST_SUITE("projection") {
TEST_CASE_TEMPLATE("projectToMap follows the study's equations on hand cases", Scalar, float, double) {
  // x = cos h xn - sin h yn + x0, y = sin h xn + cos h yn + y0 with (x0, y0) = (1, 2), (xn, yn) = (3, 4).
  const Scalar tol = Scalar(4) * test::Tolerance<Scalar>::kTight;
  const comap::Vector2<Scalar> p_robot(Scalar(3), Scalar(4));
  SUBCASE("h = pi/2: (-4 + 1, 3 + 2)") {
    const comap::Pose2<Scalar> T{Scalar(1), Scalar(2), comap::pi<Scalar> / Scalar(2)};
    CHECK(test::near(comap::projectToMap(T, p_robot), comap::Vector2<Scalar>(Scalar(-3), Scalar(5)), tol));
  }
  SUBCASE("h = pi/6: (3 sqrt(3)/2 - 2 + 1, 3/2 + 2 sqrt(3) + 2)") {
    const comap::Pose2<Scalar> T{Scalar(1), Scalar(2), comap::pi<Scalar> / Scalar(6)};
    const comap::Vector2<Scalar> expected(static_cast<Scalar>(1.5980762113533159),
                                          static_cast<Scalar>(6.964101615137754));
    CHECK(test::near(comap::projectToMap(T, p_robot), expected, tol));
  }
  SUBCASE("h = pi: (-3 + 1, -4 + 2)") {
    const comap::Pose2<Scalar> T{Scalar(1), Scalar(2), comap::pi<Scalar>};
    CHECK(test::near(comap::projectToMap(T, p_robot), comap::Vector2<Scalar>(Scalar(-2), Scalar(-2)), tol));
  }
}

TEST_CASE_TEMPLATE("projectToMap undoes observing: T * (T^-1 * p_map) = p_map", Scalar, float, double) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 100; ++trial) {
    CAPTURE(trial);
    const auto T = test::randomPose2<Scalar>(rng);
    const comap::Vector2<Scalar> p_map = test::randomPoint<Scalar>(rng);
    const comap::Vector2<Scalar> p_robot = T.inverse() * p_map;
    CHECK(test::near(comap::projectToMap(T, p_robot), p_map, test::Tolerance<Scalar>::kPose));

    comap::PoseEstimate<Scalar> estimate;
    estimate.T_map_robot = T;
    const auto mapped = comap::projectToMap(estimate, comap::Observation<Scalar>::fromPoint(17, p_robot, Scalar(0.1)));
    CHECK(mapped.id == 17);
    CHECK(test::near(mapped.p_map, p_map, test::Tolerance<Scalar>::kPose));
  }
}

TEST_CASE_TEMPLATE("projectToMap covariance is R C R^T when cov_pose is zero", Scalar, float, double) {
  // Heading pi/2: R diag(0.01, 0.04) R^T = diag(0.04, 0.01), by hand.
  comap::PoseEstimate<Scalar> estimate;
  estimate.T_map_robot = {Scalar(1), Scalar(-2), comap::pi<Scalar> / Scalar(2)};
  comap::Matrix2<Scalar> covariance;
  covariance << Scalar(0.01), Scalar(0), Scalar(0), Scalar(0.04);
  const auto mapped = comap::projectToMap(
      estimate, comap::Observation<Scalar>::fromPoint(3, comap::Vector2<Scalar>(Scalar(2), Scalar(1)), covariance));
  comap::Matrix2<Scalar> expected;
  expected << Scalar(0.04), Scalar(0), Scalar(0), Scalar(0.01);
  CHECK(test::near(mapped.covariance, expected, test::Tolerance<Scalar>::kTight));
  CHECK(test::near(mapped.p_map, comap::Vector2<Scalar>(Scalar(0), Scalar(0)),
                   Scalar(4) * test::Tolerance<Scalar>::kTight));

  std::mt19937 rng(42);
  for (int trial = 0; trial < 50; ++trial) {
    CAPTURE(trial);
    estimate.T_map_robot = test::randomPose2<Scalar>(rng);
    const Scalar a = test::uniform<Scalar>(rng, 0.01, 0.1);
    const Scalar d = test::uniform<Scalar>(rng, 0.01, 0.1);
    const Scalar b = test::uniform<Scalar>(rng, -0.5, 0.5) * std::sqrt(a * d);
    covariance << a, b, b, d;
    const auto random_mapped = comap::projectToMap(
        estimate, comap::Observation<Scalar>::fromPoint(1, test::randomPoint<Scalar>(rng), covariance));
    const comap::Matrix2<Scalar> rotation = estimate.T_map_robot.rotation();
    const comap::Matrix2<Scalar> rotated = rotation * covariance * rotation.transpose();
    CHECK(test::near(random_mapped.covariance, rotated, test::Tolerance<Scalar>::kTight));
  }
}

TEST_CASE_TEMPLATE("projectToMap covariance equals first-order propagation with a numerical Jacobian", Scalar,
                   float, double) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 50; ++trial) {
    CAPTURE(trial);
    comap::PoseEstimate<Scalar> estimate;
    estimate.T_map_robot = test::randomPose2<Scalar>(rng);
    // A random symmetric positive definite pose covariance: A A^T + 0.001 I.
    Eigen::Matrix3d factor;
    for (int k = 0; k < 9; ++k) factor(k / 3, k % 3) = test::uniform<double>(rng, -0.1, 0.1);
    const Eigen::Matrix3d cov_pose = factor * factor.transpose() + 0.001 * Eigen::Matrix3d::Identity();
    estimate.cov_pose = cov_pose.cast<Scalar>();
    const Scalar a = test::uniform<Scalar>(rng, 0.01, 0.1);
    const Scalar d = test::uniform<Scalar>(rng, 0.01, 0.1);
    const Scalar b = test::uniform<Scalar>(rng, -0.5, 0.5) * std::sqrt(a * d);
    comap::Matrix2<Scalar> cov_robot;
    cov_robot << a, b, b, d;
    const auto observation = comap::Observation<Scalar>::fromPoint(4, test::randomPoint<Scalar>(rng), cov_robot);
    const auto mapped = comap::projectToMap(estimate, observation);

    // m(x, y, h, lx, ly) = R(h) l + t, differentiated numerically in double.
    const auto project = [](const Eigen::Matrix<double, 5, 1>& v) -> Eigen::Vector2d {
      return comap::Pose2d{v(0), v(1), v(2)} * Eigen::Vector2d(v(3), v(4));
    };
    const comap::Pose2d T = estimate.T_map_robot.template cast<double>();
    Eigen::Matrix<double, 5, 1> point;
    point << T.x, T.y, T.heading, static_cast<double>(observation.p_robot.x()),
        static_cast<double>(observation.p_robot.y());
    const Eigen::Matrix<double, 2, 5> jacobian = test::numericalJacobian<2, 5>(project, point);
    Eigen::Matrix<double, 5, 5> joint = Eigen::Matrix<double, 5, 5>::Zero();
    joint.topLeftCorner<3, 3>() = estimate.cov_pose.template cast<double>();
    joint.bottomRightCorner<2, 2>() = cov_robot.template cast<double>();
    const Eigen::Matrix2d expected = jacobian * joint * jacobian.transpose();

    const double scale = expected.cwiseAbs().maxCoeff();
    CHECK((mapped.covariance.template cast<double>() - expected).cwiseAbs().maxCoeff() <=
          scale * (sizeof(Scalar) >= 8 ? 1e-8 : 1e-4));
    CHECK(test::near(mapped.covariance, mapped.covariance.transpose().eval(), Scalar(0)));
  }
}
}
