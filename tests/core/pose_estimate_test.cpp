#include <comap/core/pose_estimate.hpp>

#include "support/checks.hpp"
#include "support/map_fixtures.hpp"
#include "support/random.hpp"
#include "support/tolerance.hpp"

#include <doctest/doctest.h>

#include <Eigen/LU>

#include <cmath>
#include <random>
#include <vector>

namespace test = comap::test;

TEST_SUITE("pose_estimate") {
TEST_CASE_TEMPLATE("poseInformation with isotropic sigma equals the closed form", Scalar, float, double) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 100; ++trial) {
    CAPTURE(trial);
    const int count = 2 + trial % 5;
    const double sigma = 0.02 + 0.01 * (trial % 7);
    const auto truth = test::randomPose2<Scalar>(rng);
    const auto points = test::separatedPoints<Scalar>(rng, count);
    const auto correspondences = test::observeExactly(truth, points, static_cast<Scalar>(sigma));
    const Eigen::Matrix3d expected_information = [&] {
      // I = (1/sigma^2) [N I_2, sum u_i; sum u_i^T, sum |l_i|^2], u_i = R S l_i (robot-frame l_i).
      const Eigen::Matrix2d rotation = truth.template cast<double>().rotation();
      Eigen::Matrix2d skew;
      skew << 0, -1, 1, 0;
      Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
      for (const auto& c : correspondences) {
        const Eigen::Vector2d l = c.p_robot.template cast<double>();
        const Eigen::Vector2d u = rotation * skew * l;
        information.topLeftCorner<2, 2>() += Eigen::Matrix2d::Identity();
        information.topRightCorner<2, 1>() += u;
        information.bottomLeftCorner<1, 2>() += u.transpose();
        information(2, 2) += l.squaredNorm();
      }
      return Eigen::Matrix3d(information / (sigma * sigma));
    }();
    const Eigen::Matrix3d expected_covariance = [&] {
      // Var(theta) = sigma^2 / s, Cov(t) = sigma^2 (I/N + v v^T / s), Cov(t, theta) = -sigma^2 v / s,
      // s = sum |l_i - l_bar|^2, v = R S l_bar (notes/estimation.md 3.3; l in the robot frame).
      Eigen::Vector2d l_bar = Eigen::Vector2d::Zero();
      for (const auto& c : correspondences) l_bar += c.p_robot.template cast<double>();
      l_bar /= count;
      double spread = 0.0;
      for (const auto& c : correspondences) spread += (c.p_robot.template cast<double>() - l_bar).squaredNorm();
      Eigen::Matrix2d skew;
      skew << 0, -1, 1, 0;
      const Eigen::Vector2d v = truth.template cast<double>().rotation() * skew * l_bar;
      const double s2 = sigma * sigma;
      Eigen::Matrix3d covariance;
      covariance.topLeftCorner<2, 2>() = s2 * (Eigen::Matrix2d::Identity() / count + v * v.transpose() / spread);
      covariance.topRightCorner<2, 1>() = -s2 * v / spread;
      covariance.bottomLeftCorner<1, 2>() = (-s2 * v / spread).transpose();
      covariance(2, 2) = s2 / spread;
      return covariance;
    }();
    const comap::Matrix3<Scalar> information = comap::poseInformation(correspondences, truth);
    CHECK(test::relativeError(information, expected_information) <= test::relativeTolerance<Scalar>());
    const Eigen::Matrix3d covariance = information.template cast<double>().inverse();
    CHECK(test::relativeError(covariance, expected_covariance) <= test::relativeTolerance<Scalar>());
  }
}

TEST_CASE_TEMPLATE("poseInformation equals J^T W J with a numerical Jacobian of the residuals", Scalar, float,
                   double) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 50; ++trial) {
    CAPTURE(trial);
    const auto truth = test::randomPose2<Scalar>(rng);
    const auto points = test::separatedPoints<Scalar>(rng, 2 + trial % 4);
    auto correspondences = test::observeExactly(truth, points);
    for (auto& c : correspondences) {
      // Anisotropic, correlated robot-frame noise and an uncertain map point.
      const Scalar a = test::uniform<Scalar>(rng, 0.01, 0.05);
      const Scalar d = test::uniform<Scalar>(rng, 0.01, 0.05);
      const Scalar b = test::uniform<Scalar>(rng, -0.5, 0.5) * std::sqrt(a * d);
      c.cov_robot << a, b, b, d;
      const Scalar map_xx = test::uniform<Scalar>(rng, 0.001, 0.01);
      const Scalar map_yy = test::uniform<Scalar>(rng, 0.001, 0.01);
      c.cov_map << map_xx, Scalar(0), Scalar(0), map_yy;
    }
    const Eigen::Vector3d xi(truth.x, truth.y, truth.heading);
    Eigen::Matrix3d expected = Eigen::Matrix3d::Zero();
    for (const auto& c : correspondences) {
      const Eigen::Vector2d l = c.p_robot.template cast<double>();
      const Eigen::Vector2d g = c.p_map.template cast<double>();
      const auto residual = [&](const Eigen::Vector3d& pose) -> Eigen::Vector2d {
        const comap::Pose2d T{pose(0), pose(1), pose(2)};
        return g - T * l;
      };
      const Eigen::Matrix<double, 2, 3> jacobian = test::numericalJacobian<2, 3>(residual, xi);
      const Eigen::Matrix2d rotation = comap::Pose2d{xi(0), xi(1), xi(2)}.rotation();
      const Eigen::Matrix2d weight =
          (rotation * c.cov_robot.template cast<double>() * rotation.transpose() + c.cov_map.template cast<double>())
              .inverse();
      expected += jacobian.transpose() * weight * jacobian;
    }
    const comap::Matrix3<Scalar> information = comap::poseInformation(correspondences, truth);
    CHECK(test::relativeError(information, expected) <= (sizeof(Scalar) >= 8 ? 1e-7 : 2e-3));
  }
}

TEST_CASE_TEMPLATE("fillPoseQuality computes rms, cost, used ids and cov_pose on a hand case", Scalar, float,
                   double) {
  // Pose (1, -1, pi/2). c1: R (1, 0) + t = (1, 0), p_map (1.3, 0.4): r = (0.3, 0.4), |r|^2 = 0.25,
  // cov 0.01 I -> r^T W r = 25. c2: R (2, 0) + t = (1, 1), p_map (1, 0.4): r = (0, -0.6), |r|^2 = 0.36,
  // R diag(0.09, 0.04) R^T + diag(0.01, 0.03) = diag(0.05, 0.12) -> 0.36 / 0.12 = 3.
  comap::PoseEstimate<Scalar> estimate;
  estimate.T_map_robot = {Scalar(1), Scalar(-1), comap::pi<Scalar> / Scalar(2)};
  estimate.rejected = {5};
  std::vector<comap::Correspondence<Scalar>> used(2);
  used[0].id = 11;
  used[0].p_robot = comap::Vector2<Scalar>(Scalar(1), Scalar(0));
  used[0].cov_robot = Scalar(0.01) * comap::Matrix2<Scalar>::Identity();
  used[0].p_map = comap::Vector2<Scalar>(Scalar(1.3), Scalar(0.4));
  used[1].id = 12;
  used[1].p_robot = comap::Vector2<Scalar>(Scalar(2), Scalar(0));
  used[1].cov_robot << Scalar(0.09), Scalar(0), Scalar(0), Scalar(0.04);
  used[1].p_map = comap::Vector2<Scalar>(Scalar(1), Scalar(0.4));
  used[1].cov_map << Scalar(0.01), Scalar(0), Scalar(0), Scalar(0.03);

  comap::fillPoseQuality(used, estimate);

  CHECK(estimate.num_used == 2);
  CHECK(estimate.rejected == std::vector<comap::LandmarkId>{5});
  CHECK(estimate.rms_residual == doctest::Approx(std::sqrt(0.305)).epsilon(1e-5));
  CHECK(estimate.cost == doctest::Approx(28.0).epsilon(1e-4));
  const comap::Matrix3<Scalar> information = comap::poseInformation(used, estimate.T_map_robot);
  CHECK(test::near(estimate.cov_pose, estimate.cov_pose.transpose().eval(), Scalar(0)));
  CHECK(test::near((estimate.cov_pose * information).eval(), comap::Matrix3<Scalar>::Identity(),
                   sizeof(Scalar) >= 8 ? Scalar(1e-10) : Scalar(1e-3)));
}

TEST_CASE_TEMPLATE("fillPoseQuality gives zero rms and cost for exact correspondences", Scalar, float, double) {
  std::mt19937 rng(42);
  const auto truth = test::randomPose2<Scalar>(rng);
  const auto correspondences = test::observeExactly(truth, test::separatedPoints<Scalar>(rng, 4));
  comap::PoseEstimate<Scalar> estimate;
  estimate.T_map_robot = truth;
  comap::fillPoseQuality(correspondences, estimate);
  CHECK(estimate.num_used == 4);
  CHECK(estimate.rms_residual <= Scalar(10) * test::Tolerance<Scalar>::kPose);
  CHECK(estimate.cost <= Scalar(1e-3));
  CHECK(estimate.cov_pose(2, 2) > Scalar(0));
}
}
