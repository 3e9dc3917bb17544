#include <comap/core/ml_pose_solver.hpp>
#include <comap/core/robust_pose_solver.hpp>

#include "support/checks.hpp"
#include "support/range_bearing.hpp"
#include "support/error_checks.hpp"
#include "support/geometry_oracles.hpp"
#include "support/map_fixtures.hpp"
#include "support/random.hpp"
#include "support/tolerance.hpp"

#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace test = comap::test;

namespace {

template <typename Scalar>
Scalar totalMahalanobis(const std::vector<comap::Correspondence<Scalar>>& correspondences,
                        const comap::Pose2<Scalar>& pose) {
  Scalar sum = Scalar(0);
  for (const auto& c : correspondences) sum += comap::mahalanobisSquared(c, pose);
  return sum;
}

/// Two landmarks 2 m ahead of the robot at the origin, @p gap [m] apart, isotropic 5 cm noise.
template <typename Scalar> std::vector<comap::Correspondence<Scalar>> closePair(Scalar gap) {
  return test::observeExactly(comap::Pose2<Scalar>{},
                              {comap::Vector2<Scalar>(Scalar(2), Scalar(0)), comap::Vector2<Scalar>(Scalar(2), gap)},
                              Scalar(0.05));
}

}  // namespace

TEST_SUITE("ml_pose_solver") {

TEST_CASE_TEMPLATE("solvePoseMaximumLikelihood recovers random poses from noise-free range-bearing data", Scalar,
                   float, double) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 100; ++trial) {
    CAPTURE(trial);
    const auto truth = test::randomPose2<Scalar>(rng);
    const auto correspondences =
        comap::test::observeRangeBearing(truth, test::separatedPoints<Scalar>(rng, 2 + trial % 7), Scalar(0.05), Scalar(0.01));
    const auto estimate = comap::solvePoseMaximumLikelihood(correspondences);
    REQUIRE(estimate);
    CHECK(test::near(estimate->T_map_robot, truth, test::Tolerance<Scalar>::kPose));
    CHECK(estimate->num_used == static_cast<int>(correspondences.size()));
    CHECK(estimate->rejected.empty());
    CHECK(estimate->iterations >= 1);
    CHECK(estimate->iterations <= comap::RefineOptions<Scalar>{}.max_iterations);
    CHECK(estimate->rms_residual <= test::Tolerance<Scalar>::kPose);
  }
}

TEST_CASE_TEMPLATE("refinePose converges to the truth from half a metre and half a radian off", Scalar, float,
                   double) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    CAPTURE(trial);
    const auto truth = test::randomPose2<Scalar>(rng);
    const auto correspondences = comap::test::observeRangeBearing(truth, test::separatedPoints<Scalar>(rng, 5), Scalar(0.05), Scalar(0.01));
    const Scalar sign = trial % 2 == 0 ? Scalar(1) : Scalar(-1);
    const comap::Pose2<Scalar> start{truth.x + Scalar(0.5) * sign, truth.y - Scalar(0.5) * sign,
                                     comap::wrapAngle(truth.heading + Scalar(0.5) * sign)};
    const auto estimate = comap::refinePose(correspondences, start);
    REQUIRE(estimate);
    CHECK(test::near(estimate->T_map_robot, truth, test::Tolerance<Scalar>::kPose));
    CHECK(estimate->iterations > 1);  // one Gauss-Newton step cannot close a 0.5 rad gap exactly
  }
}

TEST_CASE_TEMPLATE("refinePose from the exact pose stops after its first step", Scalar, float, double) {
  std::mt19937 rng(12);
  const auto truth = test::randomPose2<Scalar>(rng);
  const auto correspondences = comap::test::observeRangeBearing(truth, test::separatedPoints<Scalar>(rng, 4), Scalar(0.05), Scalar(0.01));
  const auto estimate = comap::refinePose(correspondences, truth);
  REQUIRE(estimate);
  CHECK(estimate->iterations == 1);
  CHECK(test::near(estimate->T_map_robot, truth, test::Tolerance<Scalar>::kPose));
}

TEST_CASE_TEMPLATE("solvePoseMaximumLikelihood lowers the Mahalanobis cost of the closed form on anisotropic noise",
                   Scalar, float, double) {
  std::mt19937 rng(21);
  int lowered_clearly = 0;
  const int trials = 100;
  for (int trial = 0; trial < trials; ++trial) {
    CAPTURE(trial);
    const auto truth = test::randomPose2<Scalar>(rng);
    const auto correspondences =
        comap::test::observeRangeBearing(truth, test::separatedPoints<Scalar>(rng, 6), Scalar(0.10), Scalar(0.005), &rng);
    const auto closed = comap::solvePose2(correspondences);
    const auto ml = comap::solvePoseMaximumLikelihood(correspondences);
    REQUIRE(closed);
    REQUIRE(ml);
    const Scalar closed_cost = totalMahalanobis(correspondences, closed->T_map_robot);
    const Scalar ml_cost = totalMahalanobis(correspondences, ml->T_map_robot);
    CHECK(ml->cost == doctest::Approx(ml_cost).epsilon(test::pick<Scalar>(1e-4, 1e-10)));
    CHECK(ml_cost <= closed_cost * (Scalar(1) + test::pick<Scalar>(1e-5, 1e-12)));
    if (ml_cost < Scalar(0.99) * closed_cost) ++lowered_clearly;
  }
  // With range noise 20 times the bearing noise, scalar weights are far from the ML weights.
  CHECK(lowered_clearly >= trials * 9 / 10);
}

TEST_CASE_TEMPLATE("refinePose cov_pose is the inverse poseInformation at the result", Scalar, float, double) {
  std::mt19937 rng(31);
  SUBCASE("noise-free: exactly") {
    for (int trial = 0; trial < 30; ++trial) {
      CAPTURE(trial);
      const auto truth = test::randomPose2<Scalar>(rng);
      const auto correspondences =
          comap::test::observeRangeBearing(truth, test::separatedPoints<Scalar>(rng, 5), Scalar(0.05), Scalar(0.01));
      const auto estimate = comap::solvePoseMaximumLikelihood(correspondences);
      REQUIRE(estimate);
      const comap::Matrix3<Scalar> expected =
          comap::poseInformation(correspondences, estimate->T_map_robot).inverse();
      const Scalar scale = expected.cwiseAbs().maxCoeff();
      CHECK(test::near(estimate->cov_pose, expected, test::pick<Scalar>(1e-3, 1e-8) * scale));
      CHECK(test::near(estimate->cov_pose, comap::Matrix3<Scalar>(estimate->cov_pose.transpose()), Scalar(0)));
    }
  }
  SUBCASE("noisy: to first order in the residuals") {
    // refinePose differentiates the robot-frame residual R^T (g - t) - l, poseInformation the
    // map-frame one g - R l - t: their heading columns differ by S e, a residual-sized term.
    for (int trial = 0; trial < 30; ++trial) {
      CAPTURE(trial);
      const auto truth = test::randomPose2<Scalar>(rng);
      const auto correspondences =
          comap::test::observeRangeBearing(truth, test::separatedPoints<Scalar>(rng, 5), Scalar(0.02), Scalar(0.002), &rng);
      const auto estimate = comap::solvePoseMaximumLikelihood(correspondences);
      REQUIRE(estimate);
      const comap::Matrix3<Scalar> expected =
          comap::poseInformation(correspondences, estimate->T_map_robot).inverse();
      const Scalar scale = expected.cwiseAbs().maxCoeff();
      CHECK(test::near(estimate->cov_pose, expected, Scalar(0.05) * scale));
    }
  }
}

TEST_CASE_TEMPLATE("refinePose and solvePoseMaximumLikelihood report each error", Scalar, float, double) {
  std::mt19937 rng(41);
  const auto truth = test::randomPose2<Scalar>(rng);
  auto correspondences = comap::test::observeRangeBearing(truth, test::separatedPoints<Scalar>(rng, 4), Scalar(0.05), Scalar(0.01));
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();

  SUBCASE("kTooFewLandmarks") {
    const std::vector<comap::Correspondence<Scalar>> one(correspondences.begin(), correspondences.begin() + 1);
    CHECK(test::errorOf(comap::refinePose(one, truth)) == comap::Error::kTooFewLandmarks);
    CHECK(test::errorOf(comap::solvePoseMaximumLikelihood(one)) == comap::Error::kTooFewLandmarks);
    CHECK(test::errorOf(comap::refinePose(std::vector<comap::Correspondence<Scalar>>{}, truth)) ==
          comap::Error::kTooFewLandmarks);
  }
  SUBCASE("kNonFiniteInput") {
    CHECK(test::errorOf(comap::refinePose(correspondences, comap::Pose2<Scalar>{truth.x, nan, truth.heading})) ==
          comap::Error::kNonFiniteInput);
    CHECK(test::errorOf(comap::refinePose(correspondences, comap::Pose2<Scalar>{truth.x, truth.y, nan})) ==
          comap::Error::kNonFiniteInput);
    correspondences[2].p_robot.x() = nan;
    CHECK(test::errorOf(comap::refinePose(correspondences, truth)) == comap::Error::kNonFiniteInput);
    CHECK(test::errorOf(comap::solvePoseMaximumLikelihood(correspondences)) == comap::Error::kNonFiniteInput);
  }
  SUBCASE("kInvalidCovariance") {
    correspondences[1].cov_robot << Scalar(0.01), Scalar(0.02), Scalar(0.02), Scalar(0.01);  // det < 0
    CHECK(test::errorOf(comap::refinePose(correspondences, truth)) == comap::Error::kInvalidCovariance);
    CHECK(test::errorOf(comap::solvePoseMaximumLikelihood(correspondences)) == comap::Error::kInvalidCovariance);
  }
  SUBCASE("kCoincidentLandmarks") {
    // Both landmarks at the robot itself: the heading column of every Jacobian is zero.
    const auto at_robot = test::observeExactly(comap::Pose2<Scalar>{Scalar(1), Scalar(2), Scalar(0.3)},
                                               {comap::Vector2<Scalar>(Scalar(1), Scalar(2)),
                                                comap::Vector2<Scalar>(Scalar(1), Scalar(2))});
    CHECK(test::errorOf(comap::refinePose(at_robot, comap::Pose2<Scalar>{Scalar(1), Scalar(2), Scalar(0.3)})) ==
          comap::Error::kCoincidentLandmarks);
    CHECK(test::errorOf(comap::solvePoseMaximumLikelihood(at_robot)) == comap::Error::kCoincidentLandmarks);
  }
  SUBCASE("kDegenerateGeometry") {
    const auto close = closePair(Scalar(0.001));  // 1 mm apart, sigma 5 cm: heading sigma ~70 rad
    CHECK(test::errorOf(comap::solvePoseMaximumLikelihood(close)) == comap::Error::kDegenerateGeometry);
    CHECK(test::errorOf(comap::refinePose(close, comap::Pose2<Scalar>{})) == comap::Error::kDegenerateGeometry);
    // The same pair 1 m apart is determined (heading sigma 0.035 rad).
    CHECK(comap::refinePose(closePair(Scalar(1)), comap::Pose2<Scalar>{}));
  }
  SUBCASE("kNoConvergence") {
    // One iteration from 0.5 m and 0.5 rad off: the first step is of that size, far above the
    // tolerance, and no second step is allowed.
    comap::RefineOptions<Scalar> options;
    options.max_iterations = 1;
    const comap::Pose2<Scalar> far{truth.x + Scalar(0.5), truth.y + Scalar(0.5),
                                   comap::wrapAngle(truth.heading + Scalar(0.5))};
    CHECK(test::errorOf(comap::refinePose(correspondences, far, options)) == comap::Error::kNoConvergence);
    // Not a blanket failure: the same single iteration from the exact pose converges.
    CHECK(comap::refinePose(correspondences, truth, options));
    // And the default 20 iterations converge from the far start.
    CHECK(comap::refinePose(correspondences, far));
  }
}

TEST_CASE("fuzz finding: an ill-conditioned information gave a covariance with a negative eigenvalue") {
  // fuzz_pose_solvers' first finding: a sigma_x of 1 micrometre next to 1.3 m sigmas. The plain
  // inverse of the 3x3 information had an eigenvalue of -5e-13 (of 3e-3); through the
  // eigendecomposition the covariance stays positive semi-definite.
  comap::Matrix2<double> thin;
  thin << 1e-12, 1e-12, 1e-12, 1.7196656763553619;
  const std::vector<comap::Correspondence<double>> correspondences{
      {5, {0.0, 0.0}, thin, {0.047328486107289791, 2.529296875}, comap::Matrix2<double>::Zero()},
      {4, {5.0196078419685364, 6.4574142126366496}, comap::Vector2<double>(0.051164212636649609, 2.7542880177497864).asDiagonal(),
       {5.0196078419685364, 5.0141777703538537}, comap::Matrix2<double>::Zero()}};
  const auto estimate = comap::solvePoseMaximumLikelihood(correspondences);
  REQUIRE(estimate);
  const comap::Matrix3<double>& covariance = estimate->cov_pose;
  CHECK(covariance == covariance.transpose());
  const Eigen::SelfAdjointEigenSolver<comap::Matrix3<double>> eigen(covariance);
  CHECK(eigen.eigenvalues().minCoeff() >= -64.0 * std::numeric_limits<double>::epsilon() * covariance.cwiseAbs().maxCoeff());
}

TEST_CASE_TEMPLATE("covarianceFromInformation inverts a positive definite information and refuses others", Scalar, float,
                   double) {
  comap::Matrix3<Scalar> information;
  information << Scalar(4), Scalar(1), Scalar(0), Scalar(1), Scalar(3), Scalar(0), Scalar(0), Scalar(0), Scalar(2);
  const comap::Matrix3<Scalar> covariance = comap::covarianceFromInformation(information);
  CHECK((covariance * information - comap::Matrix3<Scalar>::Identity()).cwiseAbs().maxCoeff() <= test::pick<Scalar>(1e-5, 1e-14));
  information(2, 2) = Scalar(0);  // singular: heading undetermined
  CHECK_FALSE(comap::covarianceFromInformation(information).allFinite());
  information(2, 2) = std::numeric_limits<Scalar>::quiet_NaN();
  CHECK_FALSE(comap::covarianceFromInformation(information).allFinite());
}

}  // TEST_SUITE
