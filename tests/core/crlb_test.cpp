#include <comap/core/crlb.hpp>

#include <comap/core/angles.hpp>
#include <comap/core/ml_pose_solver.hpp>
#include <comap/core/observation.hpp>
#include <comap/core/pose_estimate.hpp>

#include "support/checks.hpp"
#include "support/error_checks.hpp"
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

/// A sensor with isotropic noise sigma^2 I, for the closed form of notes/estimation.md 3.3.
template <typename Scalar> struct IsotropicModel {
  Scalar sigma = Scalar(0.05);
  comap::Matrix2<Scalar> covarianceAt(const comap::Vector2<Scalar>& /*p_robot*/) const {
    return sigma * sigma * comap::Matrix2<Scalar>::Identity();
  }
};

/// EKF-localization information of range-bearing measurements, in double (notes 3.3):
/// H = [[-dx/sqrt q, -dy/sqrt q, 0], [dy/q, -dx/q, -1]], I = sum H^T diag(sr^2, sb^2)^-1 H.
Eigen::Matrix3d ekfInformation(const comap::Pose2<double>& T, const std::vector<Eigen::Vector2d>& landmarks,
                               double sigma_range, double sigma_bearing) {
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
  const Eigen::Vector2d weights(1.0 / (sigma_range * sigma_range), 1.0 / (sigma_bearing * sigma_bearing));
  for (const auto& g : landmarks) {
    const double dx = g.x() - T.x, dy = g.y() - T.y;
    const double q = dx * dx + dy * dy;
    Eigen::Matrix<double, 2, 3> h;
    h << -dx / std::sqrt(q), -dy / std::sqrt(q), 0.0, dy / q, -dx / q, -1.0;
    information += h.transpose() * weights.asDiagonal() * h;
  }
  return information;
}

}  // namespace

TEST_SUITE("crlb") {
TEST_CASE_TEMPLATE("predictPoseCovariance with RangeBearingModel inverts poseInformation of fromRangeBearing", Scalar,
                   float, double) {
  std::mt19937 rng(1234);
  for (int trial = 0; trial < 60; ++trial) {
    CAPTURE(trial);
    const int count = 2 + trial % 6;
    const auto truth = test::randomPose2<Scalar>(rng);
    const auto landmarks = test::separatedPoints<Scalar>(rng, count, 1.0);
    comap::RangeBearingModel<Scalar> model;
    model.sigma_range = Scalar(test::uniform<double>(rng, 0.01, 0.1));
    model.sigma_bearing = Scalar(test::uniform<double>(rng, 0.005, 0.05));
    const auto predicted = comap::predictPoseCovariance(truth, landmarks, model);
    REQUIRE(predicted);
    // Oracle 1: correspondences built by hand from Observation::fromRangeBearing, in double.
    const comap::Pose2<double> T = truth.template cast<double>();
    std::vector<comap::Correspondence<double>> correspondences;
    std::vector<Eigen::Vector2d> landmarks_d;
    for (const auto& p : landmarks) {
      landmarks_d.push_back(p.template cast<double>());
      const Eigen::Vector2d& p_map = landmarks_d.back();
      const Eigen::Vector2d p_robot = T.inverse() * p_map;
      const auto observation = comap::Observation<double>::fromRangeBearing(
          1, p_robot.norm(), std::atan2(p_robot.y(), p_robot.x()), double(model.sigma_range), double(model.sigma_bearing));
      correspondences.push_back({1, observation.p_robot, observation.covariance, p_map, Eigen::Matrix2d::Zero()});
    }
    const Eigen::Matrix3d expected = comap::poseInformation(correspondences, T).inverse();
    CHECK(test::relativeError(*predicted, expected) <= test::relativeTolerance<Scalar>());
    // Oracle 2: the EKF range-bearing Jacobian, an independent parametrization.
    const Eigen::Matrix3d ekf = ekfInformation(T, landmarks_d, double(model.sigma_range), double(model.sigma_bearing)).inverse();
    CHECK(test::relativeError(*predicted, ekf) <= (sizeof(Scalar) >= 8 ? 1e-7 : 2e-3));
  }
}

TEST_CASE_TEMPLATE("predictPoseCovariance with isotropic noise equals the closed form", Scalar, float, double) {
  // Var(heading) = sigma^2 / sum |l_i - l_bar|^2, Cov(t) = sigma^2 (I/N + v v^T / sum |l_i - l_bar|^2),
  // Cov(t, heading) = -sigma^2 v / sum |l_i - l_bar|^2, v = R S l_bar.
  std::mt19937 rng(99);
  for (int trial = 0; trial < 50; ++trial) {
    CAPTURE(trial);
    const int count = 2 + trial % 7;
    const auto truth = test::randomPose2<Scalar>(rng);
    const auto landmarks = test::separatedPoints<Scalar>(rng, count, 1.0);
    const double sigma = 0.05;
    const auto predicted = comap::predictPoseCovariance(truth, landmarks, IsotropicModel<Scalar>{Scalar(sigma)});
    REQUIRE(predicted);
    const comap::Pose2<double> T = truth.template cast<double>();
    Eigen::Vector2d l_bar = Eigen::Vector2d::Zero();
    std::vector<Eigen::Vector2d> l;
    l.reserve(landmarks.size());
    for (const auto& p : landmarks) l.push_back(T.inverse() * p.template cast<double>());
    for (const auto& p : l) l_bar += p / double(count);
    double spread = 0;
    for (const auto& p : l) spread += (p - l_bar).squaredNorm();
    const Eigen::Vector2d v = T.rotation() * Eigen::Vector2d(-l_bar.y(), l_bar.x());
    Eigen::Matrix3d expected;
    expected.topLeftCorner<2, 2>() = Eigen::Matrix2d::Identity() / double(count) + v * v.transpose() / spread;
    expected.topRightCorner<2, 1>() = -v / spread;
    expected.bottomLeftCorner<1, 2>() = -v.transpose() / spread;
    expected(2, 2) = 1.0 / spread;
    expected *= sigma * sigma;
    CHECK(test::relativeError(*predicted, expected) <= test::relativeTolerance<Scalar>());
  }
}

TEST_CASE_TEMPLATE("predictPoseCovariance never grows a variance when a landmark is added", Scalar, float, double) {
  std::mt19937 rng(4321);
  const double slack = sizeof(Scalar) >= 8 ? 1e-9 : 1e-3;
  for (int trial = 0; trial < 20; ++trial) {
    CAPTURE(trial);
    const auto truth = test::randomPose2<Scalar>(rng);
    const auto all = test::separatedPoints<Scalar>(rng, 8, 1.0);
    const comap::RangeBearingModel<Scalar> model;
    std::vector<comap::Vector2<Scalar>> landmarks(all.begin(), all.begin() + 2);
    auto previous = comap::predictPoseCovariance(truth, landmarks, model);
    REQUIRE(previous);
    for (std::size_t k = 2; k < all.size(); ++k) {
      CAPTURE(k);
      landmarks.push_back(all[k]);
      const auto next = comap::predictPoseCovariance(truth, landmarks, model);
      REQUIRE(next);
      for (int i = 0; i < 3; ++i) {
        CAPTURE(i);
        CHECK(double((*next)(i, i)) <= double((*previous)(i, i)) * (1.0 + slack));
      }
      // Information only adds: previous - next is positive semidefinite.
      const Eigen::Matrix3d difference = previous->template cast<double>() - next->template cast<double>();
      CHECK(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(difference).eigenvalues().minCoeff() >=
            -slack * previous->template cast<double>().cwiseAbs().maxCoeff());
      previous = next;
    }
  }
}

TEST_CASE_TEMPLATE("predictPoseCovariance heading variance falls as two landmarks spread apart", Scalar, float, double) {
  // Two marks 3 m away at bearings +-phi: only their separation changes.
  const comap::Pose2<Scalar> T{Scalar(1), Scalar(-2), Scalar(0.7)};
  const comap::RangeBearingModel<Scalar> model;
  double previous = std::numeric_limits<double>::infinity();
  for (const double phi : {0.1, 0.2, 0.4, 0.7, 1.0, 1.5}) {
    CAPTURE(phi);
    std::vector<comap::Vector2<Scalar>> landmarks;
    for (const double sign : {1.0, -1.0}) {
      const Eigen::Vector2d p_robot(3.0 * std::cos(sign * phi), 3.0 * std::sin(sign * phi));
      landmarks.push_back((T.template cast<double>() * p_robot).template cast<Scalar>());
    }
    const auto predicted = comap::predictPoseCovariance(T, landmarks, model);
    REQUIRE(predicted);
    const double heading_variance = double((*predicted)(2, 2));
    CHECK(heading_variance < 0.9 * previous);
    previous = heading_variance;
  }
}

TEST_CASE_TEMPLATE("NaomarkModel range variance is about (d^2 sigma_size / s)^2 and grows with distance", Scalar, float,
                   double) {
  const comap::NaomarkModel<Scalar> model;
  const double s = double(model.mark_diameter);
  const double sigma_size = double(model.noise.sigma_size);
  const double sigma_alpha = double(model.noise.sigma_alpha);
  const double bearing = 0.7;
  const auto along = [&](double ground) {
    const Eigen::Vector2d u(std::cos(bearing), std::sin(bearing));
    const comap::Matrix2<Scalar> cov = model.covarianceAt((ground * u).cast<Scalar>());
    return std::pair<double, double>(u.dot(cov.template cast<double>() * u),
                                     Eigen::Vector2d(-u.y(), u.x()).dot(cov.template cast<double>() * Eigen::Vector2d(-u.y(), u.x())));
  };
  const auto [range_variance, cross_variance] = along(2.0);
  const double expected = std::pow(2.0 * 2.0 * sigma_size / s, 2);  // sigma_D = 0.043 m at 2 m
  CHECK(range_variance == doctest::Approx(expected).epsilon(0.03));
  // Across the line of sight only the bearing noise acts: (d sigma_alpha)^2, hundreds of times less.
  CHECK(cross_variance == doctest::Approx(std::pow(2.0 * sigma_alpha, 2)).epsilon(0.01));
  CHECK(range_variance > 100.0 * cross_variance);
  double previous = 0;
  for (const double ground : {0.5, 1.0, 2.0, 3.0, 4.0}) {
    CAPTURE(ground);
    const double variance = along(ground).first;
    CHECK(variance > previous);
    previous = variance;
  }
  // d^4 growth of the variance: from 2 m to 4 m about 16 times.
  CHECK(along(4.0).first / along(2.0).first == doctest::Approx(16.0).epsilon(0.05));
}

TEST_CASE_TEMPLATE("predictPoseCovariance with NaomarkModel inverts poseInformation of its covariances", Scalar, float,
                   double) {
  std::mt19937 rng(777);
  const comap::NaomarkModel<Scalar> model;
  for (int trial = 0; trial < 20; ++trial) {
    CAPTURE(trial);
    const auto truth = test::randomPose2<Scalar>(rng);
    const auto landmarks = test::separatedPoints<Scalar>(rng, 3 + trial % 4, 1.0);
    const auto predicted = comap::predictPoseCovariance(truth, landmarks, model);
    REQUIRE(predicted);
    std::vector<comap::Correspondence<Scalar>> correspondences;
    for (const auto& p : landmarks) {
      comap::Correspondence<Scalar> c;
      c.p_map = p;
      c.p_robot = truth.inverse() * p;
      c.cov_robot = model.covarianceAt(c.p_robot);
      correspondences.push_back(c);
    }
    std::vector<comap::Correspondence<double>> as_double;
    as_double.reserve(correspondences.size());
    for (const auto& c : correspondences) {
      as_double.push_back({0, c.p_robot.template cast<double>(), c.cov_robot.template cast<double>(),
                           c.p_map.template cast<double>(), Eigen::Matrix2d::Zero()});
    }
    const Eigen::Matrix3d expected = comap::poseInformation(as_double, truth.template cast<double>()).inverse();
    CHECK(test::relativeError(*predicted, expected) <= (sizeof(Scalar) >= 8 ? 1e-9 : 1e-2));
  }
}

TEST_CASE("predictPoseCovariance matches the Monte Carlo covariance of the ML solver") {
  std::mt19937 rng(2024);
  std::normal_distribution<double> unit(0.0, 1.0);
  const comap::Pose2<double> truth{1.0, 2.0, 0.5};
  const std::vector<Eigen::Vector2d> landmarks = {{4.0, 2.5}, {1.5, 5.0}, {-1.5, 1.0}, {3.0, -0.5}};
  comap::RangeBearingModel<double> model;
  model.sigma_range = 0.05;
  model.sigma_bearing = 0.02;
  const auto predicted = comap::predictPoseCovariance(truth, landmarks, model);
  REQUIRE(predicted);
  constexpr int kTrials = 2000;
  std::vector<Eigen::Vector3d> errors;
  for (int trial = 0; trial < kTrials; ++trial) {
    std::vector<comap::Correspondence<double>> correspondences;
    comap::LandmarkId id = 1;
    for (const auto& g : landmarks) {
      const Eigen::Vector2d p_robot = truth.inverse() * g;
      const double range = p_robot.norm() + model.sigma_range * unit(rng);
      const double bearing = std::atan2(p_robot.y(), p_robot.x()) + model.sigma_bearing * unit(rng);
      const auto observation =
          comap::Observation<double>::fromRangeBearing(id, range, bearing, model.sigma_range, model.sigma_bearing);
      correspondences.push_back({id++, observation.p_robot, observation.covariance, g, Eigen::Matrix2d::Zero()});
    }
    const auto estimate = comap::solvePoseMaximumLikelihood(correspondences);
    REQUIRE(estimate);
    errors.emplace_back(estimate->T_map_robot.x - truth.x, estimate->T_map_robot.y - truth.y,
                        comap::wrapAngle(estimate->T_map_robot.heading - truth.heading));
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& e : errors) mean += e / double(kTrials);
  Eigen::Matrix3d sample = Eigen::Matrix3d::Zero();
  for (const auto& e : errors) sample += (e - mean) * (e - mean).transpose() / double(kTrials - 1);
  for (int i = 0; i < 3; ++i) {
    CAPTURE(i);
    CHECK(sample(i, i) == doctest::Approx((*predicted)(i, i)).epsilon(0.15));
  }
}

TEST_CASE_TEMPLATE("predictPoseCovariance reports each Error", Scalar, float, double) {
  const comap::Pose2<Scalar> T{Scalar(1), Scalar(2), Scalar(0.5)};
  const std::vector<comap::Vector2<Scalar>> landmarks = {
      {Scalar(4), Scalar(2.5)}, {Scalar(1.5), Scalar(5)}, {Scalar(-1.5), Scalar(1)}};
  const comap::RangeBearingModel<Scalar> model;
  REQUIRE(comap::predictPoseCovariance(T, landmarks, model));
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();

  SUBCASE("kTooFewLandmarks for 0 and 1 landmarks") {
    CHECK(test::errorOf(comap::predictPoseCovariance(T, std::vector<comap::Vector2<Scalar>>{}, model)) ==
          comap::Error::kTooFewLandmarks);
    CHECK(test::errorOf(comap::predictPoseCovariance(T, std::vector<comap::Vector2<Scalar>>{landmarks[0]}, model)) ==
          comap::Error::kTooFewLandmarks);
  }
  SUBCASE("kNonFiniteInput for a NaN pose or landmark") {
    CHECK(test::errorOf(comap::predictPoseCovariance(comap::Pose2<Scalar>{nan, Scalar(2), Scalar(0.5)}, landmarks,
                                                     model)) == comap::Error::kNonFiniteInput);
    CHECK(test::errorOf(comap::predictPoseCovariance(comap::Pose2<Scalar>{Scalar(1), Scalar(2), nan}, landmarks,
                                                     model)) == comap::Error::kNonFiniteInput);
    auto bad = landmarks;
    bad[1].y() = nan;
    CHECK(test::errorOf(comap::predictPoseCovariance(T, bad, model)) == comap::Error::kNonFiniteInput);
  }
  SUBCASE("kInvalidCovariance for sigma_range or sigma_bearing 0 in RangeBearingModel") {
    // sigma_range = 0 gives a rank-1 covariance: not positive definite (here; see the may_fail
    // case below for configurations where rounding lets it through).
    comap::RangeBearingModel<Scalar> no_range;
    no_range.sigma_range = Scalar(0);
    comap::RangeBearingModel<Scalar> no_bearing;
    no_bearing.sigma_bearing = Scalar(0);
    CHECK(test::errorOf(comap::predictPoseCovariance(T, landmarks, no_range)) == comap::Error::kInvalidCovariance);
    CHECK(test::errorOf(comap::predictPoseCovariance(T, landmarks, no_bearing)) == comap::Error::kInvalidCovariance);
  }
  SUBCASE("kDegenerateGeometry for two coincident landmarks") {
    const std::vector<comap::Vector2<Scalar>> coincident = {landmarks[0], landmarks[0]};
    CHECK(test::errorOf(comap::predictPoseCovariance(T, coincident, model)) == comap::Error::kDegenerateGeometry);
    CHECK(test::errorOf(comap::predictPoseCovariance(T, coincident, comap::NaomarkModel<Scalar>{})) ==
          comap::Error::kDegenerateGeometry);
  }
}

// Regression: checkCovariance once tested a d - b^2 > 0 with no rounding margin, so the rank-1
// covariance of sigma_range = 0 passed as positive definite at some bearings.
TEST_CASE_TEMPLATE("predictPoseCovariance reports kInvalidCovariance for sigma_range 0 at any geometry", Scalar, float,
                   double) {
  std::mt19937 rng(5);
  comap::RangeBearingModel<Scalar> no_range;
  no_range.sigma_range = Scalar(0);
  for (int trial = 0; trial < 100; ++trial) {
    CAPTURE(trial);
    const auto pose = test::randomPose2<Scalar>(rng);
    const auto points = test::separatedPoints<Scalar>(rng, 3, 1.0);
    CHECK(test::errorOf(comap::predictPoseCovariance(pose, points, no_range)) == comap::Error::kInvalidCovariance);
  }
}

// Regression: a NaomarkModel with invalid noise once came out as kNonFiniteInput.
TEST_CASE_TEMPLATE("predictPoseCovariance reports kInvalidCovariance for a NaomarkModel with invalid noise", Scalar,
                   float, double) {
  const comap::Pose2<Scalar> T{Scalar(1), Scalar(2), Scalar(0.5)};
  const std::vector<comap::Vector2<Scalar>> landmarks = {
      {Scalar(4), Scalar(2.5)}, {Scalar(1.5), Scalar(5)}, {Scalar(-1.5), Scalar(1)}};
  comap::NaomarkModel<Scalar> negative;
  negative.noise.sigma_size = Scalar(-1e-3);
  CHECK(test::errorOf(comap::predictPoseCovariance(T, landmarks, negative)) == comap::Error::kInvalidCovariance);
  comap::NaomarkModel<Scalar> silent;
  silent.noise = {Scalar(0), Scalar(0), Scalar(0)};
  CHECK(test::errorOf(comap::predictPoseCovariance(T, landmarks, silent)) == comap::Error::kInvalidCovariance);
}
}  // TEST_SUITE
