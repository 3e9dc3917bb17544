#include <comap/core/naomark.hpp>

#include "support/checks.hpp"
#include "support/error_checks.hpp"
#include "support/geometry_oracles.hpp"
#include "support/map_fixtures.hpp"
#include "support/random.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>

namespace {

constexpr double kNaomarkDiameter = 0.155;  // the study's Naomarks [m]

/// A detection as the top camera of a standing NAO might report it: camera ~0.45 m up, tilted and
/// turned at random; the mark 0.5 m to 7.75 m away.
template <typename Scalar> comap::MarkDetection<Scalar> randomDetection(std::mt19937& rng) {
  using comap::test::uniform;
  comap::MarkDetection<Scalar> detection;
  detection.id = 64 + static_cast<comap::LandmarkId>(rng() % 100);
  detection.alpha = uniform<Scalar>(rng, -0.5, 0.5);
  detection.beta = uniform<Scalar>(rng, -0.4, 0.4);
  detection.size_x = uniform<Scalar>(rng, 0.02, 0.3);
  detection.size_y = detection.size_x;
  detection.T_robot_camera = comap::transformFromPosition6D(
      uniform<Scalar>(rng, 0.0, 0.1), uniform<Scalar>(rng, -0.05, 0.05), uniform<Scalar>(rng, 0.4, 0.5),
      uniform<Scalar>(rng, -0.2, 0.2), uniform<Scalar>(rng, -0.5, 0.5), uniform<Scalar>(rng, -2.0, 2.0));
  return detection;
}

/// The robot-frame position as a function of (alpha, beta, size_x), in double, through the public
/// building blocks (distanceFromAngularSize, landmarkInRobot).
Eigen::Vector2d positionOf(const Eigen::Isometry3d& T_robot_camera, const Eigen::Vector3d& angles) {
  const double d = *comap::distanceFromAngularSize(kNaomarkDiameter, angles(2));
  return comap::landmarkInRobot(T_robot_camera, d, angles(0), angles(1)).head<2>();
}

}  // namespace

TEST_SUITE("naomark") {
TEST_CASE_TEMPLATE("kQvgaPixelAngle is one QVGA pixel and the default noise half of one", Scalar, float, double) {
  // 60.97 deg / 320 px = 0.0033253976404404454 rad; half a pixel: 0.0016626988202202227 rad
  const Scalar tol = comap::test::pick<Scalar>(1e-6, 1e-14);
  CHECK(comap::kQvgaPixelAngle<Scalar> == doctest::Approx(0.0033253976404404454).epsilon(tol));
  const comap::NaomarkNoise<Scalar> noise;
  CHECK(noise.sigma_alpha == doctest::Approx(0.0016626988202202227).epsilon(tol));
  CHECK(noise.sigma_beta == doctest::Approx(0.0016626988202202227).epsilon(tol));
  CHECK(noise.sigma_size == doctest::Approx(0.0016626988202202227).epsilon(tol));
}

TEST_CASE_TEMPLATE("observeNaomark hand-worked: a mark straight ahead of an identity camera", Scalar, float,
                   double) {
  comap::MarkDetection<Scalar> detection;
  detection.id = 80;
  detection.size_x = Scalar(0.1);
  detection.size_y = Scalar(0.1);
  const Scalar pixel = comap::kQvgaPixelAngle<Scalar>;
  const comap::NaomarkNoise<Scalar> one_pixel{pixel, pixel, pixel};
  const auto observation = comap::observeNaomark(detection, Scalar(kNaomarkDiameter), one_pixel);
  REQUIRE(observation);
  CHECK(observation->id == 80);
  const Scalar tol = comap::test::pick<Scalar>(1e-5, 1e-12);
  // d = 0.155 / (2 tan 0.05) = 1.548708118004286 m, straight along x.
  CHECK(observation->p_robot.x() == doctest::Approx(1.548708118004286).epsilon(tol));
  CHECK(observation->p_robot.y() == Scalar(0));
  // J = [0 0 d'(a); d 0 0] with d' = -0.155 / (4 sin^2 0.05) = -15.512923127563727, sigma = 0.0033253976404404454:
  // cov = diag((d' sigma)^2, (d sigma)^2) = diag(0.00266118121650458, 2.6523224314771974e-05).
  CHECK(observation->covariance(0, 0) == doctest::Approx(0.00266118121650458).epsilon(tol));
  CHECK(observation->covariance(1, 1) == doctest::Approx(2.6523224314771974e-05).epsilon(tol));
  CHECK(observation->covariance(0, 1) == Scalar(0));
  CHECK(observation->covariance(1, 0) == Scalar(0));
}

TEST_CASE_TEMPLATE("observeNaomark position equals landmarkInRobot at the range of the distance formula", Scalar, float,
                   double) {
  std::mt19937 rng(42);
  const Scalar tol = comap::test::pick<Scalar>(2e-5, 1e-12);
  for (int trial = 0; trial < 300; ++trial) {
    CAPTURE(trial);
    const auto detection = randomDetection<Scalar>(rng);
    const auto observation = comap::observeNaomark(detection, Scalar(kNaomarkDiameter));
    REQUIRE(observation);
    CHECK(observation->id == detection.id);
    const auto d = comap::distanceFromAngularSize(Scalar(kNaomarkDiameter), detection.size_x);
    REQUIRE(d);
    const comap::Vector2<Scalar> expected =
        comap::landmarkInRobot(detection.T_robot_camera, *d, detection.alpha, detection.beta).template head<2>();
    CHECK(comap::test::near(observation->p_robot, expected, tol * (Scalar(1) + *d)));
    CHECK(comap::checkObservation(*observation).has_value());
  }
}

TEST_CASE_TEMPLATE("observeNaomark covariance is J diag(sigma^2) J^T with J from finite differences", Scalar, float,
                   double) {
  std::mt19937 rng(42);
  // Distinct sigmas, so that a swapped column of J would show.
  comap::NaomarkNoise<Scalar> noise;
  noise.sigma_alpha = Scalar(0.003);
  noise.sigma_beta = Scalar(0.004);
  noise.sigma_size = Scalar(0.002);
  const Eigen::Vector3d variances(0.003 * 0.003, 0.004 * 0.004, 0.002 * 0.002);
  // Relative to the largest entry; the oracle's truncation and rounding errors are ~1e-9.
  const double tol = sizeof(Scalar) >= 8 ? 1e-7 : 1e-4;
  for (int trial = 0; trial < 300; ++trial) {
    CAPTURE(trial);
    const auto detection = randomDetection<Scalar>(rng);
    const auto observation = comap::observeNaomark(detection, Scalar(kNaomarkDiameter), noise);
    REQUIRE(observation);
    const Eigen::Isometry3d T_robot_camera = detection.T_robot_camera.template cast<double>();
    const Eigen::Vector3d angles(static_cast<double>(detection.alpha), static_cast<double>(detection.beta),
                                 static_cast<double>(detection.size_x));
    const Eigen::Matrix<double, 2, 3> jacobian = comap::test::numericalJacobian<2, 3>(
        [&](const Eigen::Vector3d& x) { return positionOf(T_robot_camera, x); }, angles, 1e-6);
    const Eigen::Matrix2d expected = jacobian * variances.asDiagonal() * jacobian.transpose();
    const Eigen::Matrix2d actual = observation->covariance.template cast<double>();
    CAPTURE(expected);
    CAPTURE(actual);
    CHECK(comap::test::near(actual, expected, tol * expected.cwiseAbs().maxCoeff()));
    CHECK(actual(0, 1) == actual(1, 0));  // symmetrized
  }
}

TEST_CASE_TEMPLATE("observeNaomark range deviation along the line of sight is ~d^2 sigma_size / s", Scalar, float,
                   double) {
  // A far mark: size_x = 0.01 rad, d = 0.155 / (2 tan 0.005) = 15.4999 m; camera level and 0.45 m up, so
  // the line of sight is horizontal, at bearing alpha from the robot's x axis.
  const comap::NaomarkNoise<Scalar> noise;  // the defaults
  for (const double alpha : {0.0, 0.4, -0.3}) {
    CAPTURE(alpha);
    comap::MarkDetection<Scalar> detection;
    detection.id = 85;
    detection.alpha = static_cast<Scalar>(alpha);
    detection.size_x = Scalar(0.01);
    detection.T_robot_camera = comap::transformFromPosition6D(Scalar(0), Scalar(0), Scalar(0.45), Scalar(0), Scalar(0),
                                                              Scalar(0));
    const auto observation = comap::observeNaomark(detection, Scalar(kNaomarkDiameter), noise);
    REQUIRE(observation);
    const double d = static_cast<double>(*comap::distanceFromAngularSize(Scalar(kNaomarkDiameter), detection.size_x));
    const Eigen::Vector2d line_of_sight(std::cos(alpha), std::sin(alpha));
    const Eigen::Vector2d across(-std::sin(alpha), std::cos(alpha));
    const Eigen::Matrix2d covariance = observation->covariance.template cast<double>();
    const double sigma_range = std::sqrt(line_of_sight.dot(covariance * line_of_sight));
    const double sigma_across = std::sqrt(across.dot(covariance * across));
    const double sigma = static_cast<double>(noise.sigma_size);
    // d^2 sigma / s (= 2.58 m for half a pixel); the exact ratio is cos^2(size_x / 2) = 1 - 2.5e-5.
    CHECK(sigma_range == doctest::Approx(d * d * sigma / kNaomarkDiameter).epsilon(1e-3));
    // Across the line of sight the deviation is d sigma_alpha (= 0.026 m): 100 times smaller.
    CHECK(sigma_across == doctest::Approx(d * static_cast<double>(noise.sigma_alpha)).epsilon(1e-3));
    CHECK(sigma_range > 50.0 * sigma_across);
  }
}

TEST_CASE_TEMPLATE("observeNaomark ignores size_y and heading", Scalar, float, double) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 50; ++trial) {
    CAPTURE(trial);
    auto detection = randomDetection<Scalar>(rng);
    const auto reference = comap::observeNaomark(detection, Scalar(kNaomarkDiameter));
    detection.size_y = Scalar(2) * detection.size_x;
    detection.heading = Scalar(1.3);
    const auto changed = comap::observeNaomark(detection, Scalar(kNaomarkDiameter));
    REQUIRE(reference);
    REQUIRE(changed);
    CHECK(changed->p_robot == reference->p_robot);
    CHECK(changed->covariance == reference->covariance);
  }
}

TEST_CASE_TEMPLATE("observeNaomark errors", Scalar, float, double) {
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  const Scalar diameter = Scalar(kNaomarkDiameter);
  comap::MarkDetection<Scalar> detection;
  detection.id = 64;
  detection.alpha = Scalar(0.1);
  detection.beta = Scalar(0.05);
  detection.size_x = Scalar(0.1);
  detection.size_y = Scalar(0.1);
  REQUIRE(comap::observeNaomark(detection, diameter).has_value());
  SUBCASE("kNonFiniteInput") {
    auto bad = detection;
    bad.alpha = nan;
    CHECK(comap::test::errorOf(comap::observeNaomark(bad, diameter)) == comap::Error::kNonFiniteInput);
    bad = detection;
    bad.beta = inf;
    CHECK(comap::test::errorOf(comap::observeNaomark(bad, diameter)) == comap::Error::kNonFiniteInput);
    bad = detection;
    bad.size_x = nan;
    CHECK(comap::test::errorOf(comap::observeNaomark(bad, diameter)) == comap::Error::kNonFiniteInput);
    bad = detection;
    bad.T_robot_camera.translation().z() = nan;
    CHECK(comap::test::errorOf(comap::observeNaomark(bad, diameter)) == comap::Error::kNonFiniteInput);
    CHECK(comap::test::errorOf(comap::observeNaomark(detection, nan)) == comap::Error::kNonFiniteInput);
  }
  SUBCASE("kInvalidSize") {
    CHECK(comap::test::errorOf(comap::observeNaomark(detection, Scalar(0))) == comap::Error::kInvalidSize);
    CHECK(comap::test::errorOf(comap::observeNaomark(detection, -diameter)) == comap::Error::kInvalidSize);
  }
  SUBCASE("kAngleOutOfRange") {
    for (const Scalar size_x : {Scalar(0), Scalar(-0.1), comap::pi<Scalar>, Scalar(3.5)}) {
      CAPTURE(size_x);
      auto bad = detection;
      bad.size_x = size_x;
      CHECK(comap::test::errorOf(comap::observeNaomark(bad, diameter)) == comap::Error::kAngleOutOfRange);
    }
  }
  SUBCASE("kInvalidCovariance") {
    comap::NaomarkNoise<Scalar> noise;
    noise.sigma_beta = Scalar(-0.001);
    CHECK(comap::test::errorOf(comap::observeNaomark(detection, diameter, noise)) == comap::Error::kInvalidCovariance);
    noise = {};
    noise.sigma_alpha = nan;
    CHECK(comap::test::errorOf(comap::observeNaomark(detection, diameter, noise)) == comap::Error::kInvalidCovariance);
    noise = {};
    noise.sigma_size = inf;
    CHECK(comap::test::errorOf(comap::observeNaomark(detection, diameter, noise)) == comap::Error::kInvalidCovariance);
    noise = {Scalar(0), Scalar(0), Scalar(0)};  // a zero covariance is not positive definite
    CHECK(comap::test::errorOf(comap::observeNaomark(detection, diameter, noise)) == comap::Error::kInvalidCovariance);
  }
}
}
