#include <comap/core/odometry_noise_fit.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "support/error_checks.hpp"

using namespace comap;

namespace {

OdometryNoise<double> truthModel() {
  OdometryNoise<double> noise;
  noise.alpha1 = 0.02;
  noise.alpha2 = 0.001;
  noise.alpha3 = 0.05;
  noise.alpha4 = 0.01;
  noise.lateral_per_forward = 0.01;
  noise.forward_floor = 2e-4;
  noise.lateral_floor = 1e-4;
  noise.turn_floor = 5e-4;
  return noise;
}

/// Samples drawn from the model over 1 s windows: v uniform in [0, 0.3] m/s, w in [-1, 1] rad/s,
/// errors N(0, dt q) per axis; with probability @p gross an axis' error is 20 times larger.
template <typename Scalar>
std::vector<OdometrySample<Scalar>> simulate(const OdometryNoise<double>& truth, int count, double gross, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> speed(0.0, 0.3), turn(-1.0, 1.0), unit(0.0, 1.0);
  std::normal_distribution<double> gaussian(0.0, 1.0);
  std::vector<OdometrySample<Scalar>> samples;
  for (int k = 0; k < count; ++k) {
    const double dt = 1.0, v = speed(rng), w = turn(rng);
    const auto odometry = integrateVelocityCommands<double>({{0.0, v, w}}, 0.0, dt, OdometryNoise<double>::zero());
    REQUIRE(odometry);
    double e[3] = {std::sqrt(dt * truth.forwardDensity(v, w)) * gaussian(rng),
                   std::sqrt(dt * truth.lateralDensity(v)) * gaussian(rng),
                   std::sqrt(dt * truth.turnDensity(v, w)) * gaussian(rng)};
    for (double& error : e) {
      if (unit(rng) < gross) error *= 20.0;
    }
    const Pose2d truth_delta{odometry->delta.x + e[0], odometry->delta.y + e[1], wrapAngle(odometry->delta.heading + e[2])};
    samples.push_back({dt, Scalar(v), Scalar(std::abs(w)), odometry->delta.cast<Scalar>(), truth_delta.cast<Scalar>()});
  }
  return samples;
}

/// The model's variances per second at (v, w) on the three axes.
Eigen::Vector3d densities(const OdometryNoise<double>& noise, double v, double w) {
  return {noise.forwardDensity(v, w), noise.lateralDensity(v), noise.turnDensity(v, w)};
}

}  // namespace

TEST_SUITE("core/odometry_noise_fit") {

TEST_CASE_TEMPLATE("fitOdometryNoise recovers a simulated model, 3 percent gross errors included", Scalar, float, double) {
  const OdometryNoise<double> truth = truthModel();
  const auto samples = simulate<Scalar>(truth, 4000, 0.03, 17);
  const auto fitted = fitOdometryNoise(samples);
  REQUIRE(fitted);
  const OdometryNoise<double> fit = fitted->template cast<double>();
  // A variance from n samples has a relative sigma sqrt(2 / n): 2.2 % at 4000; per coefficient a few times that.
  for (const double v : {0.0, 0.15, 0.3}) {
    for (const double w : {0.0, 0.5, 1.0}) {
      CAPTURE(v);
      CAPTURE(w);
      const Eigen::Vector3d expected = densities(truth, v, w), actual = densities(fit, v, w);
      for (int axis = 0; axis < 3; ++axis) CHECK(actual(axis) == doctest::Approx(expected(axis)).epsilon(0.1));
    }
  }
  CHECK(fit.alpha1 == doctest::Approx(truth.alpha1).epsilon(0.25));
  CHECK(fit.alpha3 == doctest::Approx(truth.alpha3).epsilon(0.25));
  CHECK(fit.alpha4 == doctest::Approx(truth.alpha4).epsilon(0.25));
  CHECK(fit.lateral_per_forward == doctest::Approx(truth.lateral_per_forward).epsilon(0.25));
  CHECK(fit.forward_floor == doctest::Approx(truth.forward_floor).epsilon(0.25));
  CHECK(fit.turn_floor == doctest::Approx(truth.turn_floor).epsilon(0.25));
  // Consistent on fresh clean samples: NEES 3, 1 per axis (sigma of the mean sqrt(6 / 4000) = 0.04).
  const auto nees = odometryNoiseNees(simulate<Scalar>(truth, 4000, 0.0, 18), *fitted);
  REQUIRE(nees);
  CAPTURE(nees->forward);
  CAPTURE(nees->lateral);
  CAPTURE(nees->turn);
  CHECK(nees->count == 4000);
  CHECK(nees->mean == doctest::Approx(3.0).epsilon(0.06));
  CHECK(nees->forward == doctest::Approx(1.0).epsilon(0.08));
  CHECK(nees->lateral == doctest::Approx(1.0).epsilon(0.08));
  CHECK(nees->turn == doctest::Approx(1.0).epsilon(0.08));
}

TEST_CASE("fitOdometryNoise without gross errors is as good, and a model 4 times too small has NEES 12") {
  const OdometryNoise<double> truth = truthModel();
  const auto samples = simulate<double>(truth, 4000, 0.0, 23);
  const auto fitted = fitOdometryNoise(samples);
  REQUIRE(fitted);
  const auto nees = odometryNoiseNees(samples, *fitted);
  REQUIRE(nees);
  CHECK(nees->mean == doctest::Approx(3.0).epsilon(0.05));
  OdometryNoise<double> small = truth;
  for (double* field : {&small.alpha1, &small.alpha2, &small.alpha3, &small.alpha4, &small.lateral_per_forward,
                        &small.forward_floor, &small.lateral_floor, &small.turn_floor}) {
    *field /= 4.0;
  }
  const auto overconfident = odometryNoiseNees(samples, small);
  REQUIRE(overconfident);
  CHECK(overconfident->mean == doctest::Approx(12.0).epsilon(0.06));
}

TEST_CASE("odometrySample integrates the window and takes the RMS command") {
  const std::vector<VelocityCommand> commands = {{0.0, 0.1, 0.0}, {1.0, 0.3, 0.2}};
  const auto sample = odometrySample(commands, 0.5, 1.5, Pose2d{0.2, 0.0, 0.1});
  REQUIRE(sample);
  CHECK(sample->dt == 1.0);
  CHECK(sample->v == doctest::Approx(std::sqrt(0.5 * 0.01 + 0.5 * 0.09)).epsilon(1e-12));
  CHECK(sample->w == doctest::Approx(std::sqrt(0.5 * 0.04)).epsilon(1e-12));
  CHECK(sample->odometry.heading == doctest::Approx(0.1).epsilon(1e-12));
  const Eigen::Vector3d e = odometrySampleError(*sample);
  CHECK(e(0) == doctest::Approx(0.2 - sample->odometry.x).epsilon(1e-12));
  CHECK(std::abs(e(2)) < 1e-12);
  CHECK(test::errorOf(odometrySample(commands, 1.0, 1.0, Pose2d{})) == Error::kTimeOrder);
  CHECK(test::errorOf(odometrySample(commands, 0.0, 1.0, Pose2d{std::nan(""), 0.0, 0.0})) == Error::kNonFiniteInput);
}

TEST_CASE("fitOdometryNoise and odometryNoiseNees say what is wrong with their input") {
  auto samples = simulate<double>(truthModel(), 20, 0.0, 3);
  CHECK(fitOdometryNoise(samples));
  CHECK(test::errorOf(fitOdometryNoise(std::vector<OdometrySample<double>>(samples.begin(), samples.begin() + 9))) ==
        Error::kEmptyInput);
  CHECK(test::errorOf(odometryNoiseNees(std::vector<OdometrySample<double>>{}, truthModel())) == Error::kEmptyInput);
  OdometryNoiseFitOptions options;
  options.inlier_probability = 1.0;
  CHECK(test::errorOf(fitOdometryNoise(samples, options)) == Error::kInvalidSize);
  auto bad = samples;
  bad[4].truth.x = std::numeric_limits<double>::infinity();
  CHECK(test::errorOf(fitOdometryNoise(bad)) == Error::kNonFiniteInput);
  CHECK(test::errorOf(odometryNoiseNees(bad, truthModel())) == Error::kNonFiniteInput);
  bad = samples;
  bad[2].dt = 0.0;
  CHECK(test::errorOf(fitOdometryNoise(bad)) == Error::kTimeOrder);
  CHECK(test::errorOf(odometryNoiseNees(samples, OdometryNoise<double>::zero())) == Error::kInvalidCovariance);
}

}  // TEST_SUITE
