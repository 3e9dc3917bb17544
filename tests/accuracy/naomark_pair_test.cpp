// Two Naomarks nearly on one line of sight: their bearings fix the heading, their ranges (with a
// variance growing as d^4) hardly do. The closed form's isotropic weights see only the ranges and
// would refuse the geometry; ML with the full covariances localizes the robot, and its
// covariance is honest (NEES over seeded noisy detections).
#include <comap/core/ml_pose_solver.hpp>
#include <comap/core/naomark.hpp>
#include <comap/core/pose_solver.hpp>
#include <comap/core/robust_pose_solver.hpp>
#include <comap/core/transform_chain.hpp>
#include <comap/map/scenario.hpp>

#include "support/error_checks.hpp"

#include <doctest/doctest.h>

#include <Eigen/LU>

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace {

constexpr double kDiameter = 0.155;
constexpr double kCameraHeight = 0.5;

/// The detection of a mark (centre at kStudyMarkHeight) at horizontal distance @p range and
/// bearing @p bearing from a camera kCameraHeight up looking forward, with angle noise @p noise
/// (standard deviations) drawn from @p rng when it is given.
comap::MarkDetection<double> detect(comap::LandmarkId id, double range, double bearing,
                                    const comap::NaomarkNoise<double>& noise, std::mt19937* rng) {
  const double drop = kCameraHeight - comap::kStudyMarkHeight<double>;
  const double slant = std::hypot(range, drop);
  comap::MarkDetection<double> detection;
  detection.id = id;
  detection.alpha = bearing;
  detection.beta = std::atan2(drop, range);
  detection.size_x = 2.0 * std::atan(kDiameter / (2.0 * slant));
  detection.size_y = detection.size_x;
  detection.T_robot_camera = comap::transformFromPosition6D(0.0, 0.0, kCameraHeight, 0.0, 0.0, 0.0);
  if (rng != nullptr) {
    std::normal_distribution<double> gaussian(0.0, 1.0);
    detection.alpha += noise.sigma_alpha * gaussian(*rng);
    detection.beta += noise.sigma_beta * gaussian(*rng);
    detection.size_x += noise.sigma_size * gaussian(*rng);
  }
  return detection;
}

const comap::Pose2<double> kTruth{1.0, 0.5, 0.3};

/// The two marks' correspondences: 3.0 m at bearing 0 and 3.3 m at bearing 0.03 rad.
std::vector<comap::Correspondence<double>> twoMarks(std::mt19937* rng) {
  const comap::NaomarkNoise<double> noise;
  std::vector<comap::Correspondence<double>> correspondences;
  const double ranges[] = {3.0, 3.3}, bearings[] = {0.0, 0.03};
  for (int k = 0; k < 2; ++k) {
    const auto observation = comap::observeNaomark(detect(k + 1, ranges[k], bearings[k], noise, rng), kDiameter, noise);
    REQUIRE(observation);
    comap::Correspondence<double> c;
    c.id = k + 1;
    c.p_robot = observation->p_robot;
    c.cov_robot = observation->covariance;
    c.p_map = kTruth * comap::Vector2<double>(ranges[k] * std::cos(bearings[k]), ranges[k] * std::sin(bearings[k]));
    correspondences.push_back(c);
  }
  return correspondences;
}

}  // namespace

TEST_SUITE("naomark_pair") {
  TEST_CASE("two Naomarks on nearly one line of sight are localized by ML with its own covariance") {
    const auto correspondences = twoMarks(nullptr);
    // The isotropic closed form, gated, refuses them: its heading sigma comes from the ranges.
    CHECK(comap::test::errorOf(comap::solvePose2(correspondences)) == comap::Error::kDegenerateGeometry);
    const auto ml = comap::solvePoseMaximumLikelihood(correspondences);
    REQUIRE_MESSAGE(ml, std::string(comap::toString(ml.error())));
    const double heading_sigma = std::sqrt(ml->cov_pose(2, 2));
    CHECK(heading_sigma < 0.05);  // the bearings fix it to a few hundredths of a radian
    CHECK(heading_sigma > 0.001);
    CHECK(std::abs(ml->T_map_robot.x - kTruth.x) < 1e-9);
    CHECK(std::abs(ml->T_map_robot.y - kTruth.y) < 1e-9);
    CHECK(std::abs(ml->T_map_robot.heading - kTruth.heading) < 1e-9);
    CHECK(comap::solvePoseRobust(correspondences));
  }

  TEST_CASE("over 2000 noisy detections: the marks' order swaps as often as the range noise says, and NEES is near 3") {
    // The ranges 3.0 and 3.3 m differ by 0.3 m against a range noise of about 0.1 m each: when
    // the noise swaps them, the data support the pose turned about, where ML (started from the
    // closed form, which swaps too) converges; no Gaussian covariance covers that. That happens with probability
    // Phi(-0.3 / sqrt(s1^2 + s2^2)), s_k the noise-free radial sigmas.
    const auto clean = twoMarks(nullptr);
    double radial = 0.0;
    for (const auto& c : clean) radial += c.p_robot.dot(c.cov_robot * c.p_robot) / c.p_robot.squaredNorm();
    const double swap_probability = 0.5 * std::erfc(0.3 / std::sqrt(radial) / std::sqrt(2.0));
    std::mt19937 rng(2017);
    const int trials = 2000;
    int swapped = 0, kept = 0;
    double nees_sum = 0.0;
    for (int trial = 0; trial < trials; ++trial) {
      const auto ml = comap::solvePoseMaximumLikelihood(twoMarks(&rng));
      REQUIRE(ml);
      const Eigen::Vector3d error(ml->T_map_robot.x - kTruth.x, ml->T_map_robot.y - kTruth.y,
                                  comap::wrapAngle(ml->T_map_robot.heading - kTruth.heading));
      if (std::abs(error.z()) > 1.0) {
        ++swapped;
        continue;
      }
      ++kept;
      nees_sum += error.dot(ml->cov_pose.inverse() * error);
    }
    const double swap_rate = static_cast<double>(swapped) / trials;
    CAPTURE(swap_probability);
    CAPTURE(swap_rate);
    CHECK(std::abs(swap_rate - swap_probability) <= 3.0 * std::sqrt(swap_probability * (1.0 - swap_probability) / trials));
    // NEES ~ chi-square(3), mean 3 (the mean of 2000 has a sigma of 0.055). Measured: 3.37; the
    // first-order Naomark covariance, taken at the measured (noisy) size, is 12 % optimistic
    // about its d^4 range variance, no more.
    const double mean = nees_sum / kept;
    CAPTURE(mean);
    CHECK(mean > 3.0 - 4 * 0.055);
    CHECK(mean < 3.0 * 1.25);
  }
}
