#include <comap/core/range_bearing_noise.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <vector>

#include "support/error_checks.hpp"

#include <limits>

using namespace comap;

namespace {

/// Sightings drawn from @p truth in frames of three: true ranges uniform in [1, 7] m, and with
/// probability @p gross a range error of +-2 m and a bearing error of +-0.3 rad instead.
template <typename Scalar>
std::vector<RangeBearingResidual<Scalar>> simulate(const RangeBearingNoise<double>& truth, int count, double gross,
                                                   unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> range(1.0, 7.0), unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<RangeBearingResidual<Scalar>> residuals;
  double common = 0.0;
  for (int k = 0; k < count; ++k) {
    if (k % 3 == 0) common = truth.bearing_common_sigma * normal(rng);
    const double r = range(rng);
    double range_error = truth.range_bias + truth.rangeSigma(r) * normal(rng);
    double bearing_error = truth.bearing_bias + common + truth.bearing_sigma * normal(rng);
    if (unit(rng) < gross) {
      range_error = unit(rng) < 0.5 ? -2.0 : 2.0;
      bearing_error = unit(rng) < 0.5 ? -0.3 : 0.3;
    }
    residuals.push_back({Scalar(r), Scalar(range_error), Scalar(bearing_error), k / 3});
  }
  return residuals;
}

RangeBearingNoise<double> groundTruthModel() {
  RangeBearingNoise<double> noise;
  noise.range_sigma_at_zero = 0.01;
  noise.range_sigma_per_metre = 0.04;
  noise.range_bias = 0.02;
  noise.bearing_sigma = 0.004;
  noise.bearing_common_sigma = 0.007;
  noise.bearing_bias = -0.002;
  return noise;
}

}  // namespace

TEST_SUITE("range_bearing_noise") {

TEST_CASE_TEMPLATE("observe removes the biases and uses the range-dependent sigma", Scalar, float, double) {
  RangeBearingNoise<Scalar> noise;
  noise.range_sigma_at_zero = Scalar(0.01);
  noise.range_sigma_per_metre = Scalar(0.05);
  noise.range_bias = Scalar(0.1);
  noise.bearing_sigma = Scalar(0.02);
  noise.bearing_bias = Scalar(0.5);
  CHECK(noise.rangeSigma(Scalar(2)) == doctest::Approx(0.11));
  CHECK(noise.rangeSigma(Scalar(-10)) == doctest::Approx(0.005));  // the floor
  const Observation<Scalar> observation = noise.observe(7, Scalar(2.1), Scalar(0.5));
  CHECK(observation.id == 7);
  // Range 2.1 - 0.1 = 2 m straight ahead: sigma_r(2) = 0.11 along x, 2 * 0.02 = 0.04 across.
  CHECK(observation.p_robot.x() == doctest::Approx(2.0));
  CHECK(observation.p_robot.y() == doctest::Approx(0.0).epsilon(1e-6));
  CHECK(observation.covariance(0, 0) == doctest::Approx(0.11 * 0.11));
  CHECK(observation.covariance(1, 1) == doctest::Approx(0.04 * 0.04));
  CHECK(noise.check());
  noise.bearing_common_sigma = Scalar(-1);
  CHECK(test::errorOf(noise.check()) == Error::kInvalidCovariance);
  noise.bearing_common_sigma = std::numeric_limits<Scalar>::quiet_NaN();
  CHECK(test::errorOf(noise.check()) == Error::kNonFiniteInput);
}

TEST_CASE_TEMPLATE("fitRangeBearingNoise recovers a known model from 20000 sightings, 3 percent gross errors included",
                   Scalar, float, double) {
  const RangeBearingNoise<double> truth = groundTruthModel();
  const auto residuals = simulate<Scalar>(truth, 20000, 0.03, 7);
  const auto fitted = fitRangeBearingNoise(residuals);
  REQUIRE(fitted);
  // The 95 % quantile scale: gross errors at 3 % widen it a little, by design at most ~15 %.
  for (const double r : {1.5, 4.0, 6.5}) {
    CHECK(static_cast<double>(fitted->rangeSigma(Scalar(r))) == doctest::Approx(truth.rangeSigma(r)).epsilon(0.15));
  }
  CHECK(static_cast<double>(fitted->range_bias) == doctest::Approx(0.02).epsilon(0.3));
  CHECK(static_cast<double>(fitted->bearing_bias) == doctest::Approx(-0.002).epsilon(0.3));
  CHECK(static_cast<double>(fitted->bearing_sigma) == doctest::Approx(0.004).epsilon(0.15));
  CHECK(static_cast<double>(fitted->bearing_common_sigma) == doctest::Approx(0.007).epsilon(0.15));
}

TEST_CASE("fitRangeBearingNoise with the median scale is 1.4826 MAD, and without frames finds no common part") {
  RangeBearingNoise<double> truth = groundTruthModel();
  auto residuals = simulate<double>(truth, 20000, 0.0, 11);
  for (std::size_t k = 0; k < residuals.size(); ++k) residuals[k].frame = static_cast<long>(k);  // one per frame
  NoiseFitOptions options;
  options.scale_quantile = 0.5;
  const auto fitted = fitRangeBearingNoise(residuals, options);
  REQUIRE(fitted);
  CHECK(fitted->bearing_common_sigma == 0.0);
  CHECK(fitted->bearing_sigma == doctest::Approx(std::hypot(0.004, 0.007)).epsilon(0.05));
  CHECK(fitted->rangeSigma(4.0) == doctest::Approx(truth.rangeSigma(4.0)).epsilon(0.05));
}

TEST_CASE("rangeNoiseBins groups by true range and leaves out thin bins") {
  std::vector<RangeBearingResidual<double>> residuals;
  residuals.reserve(45);
  for (int k = 0; k < 40; ++k) residuals.push_back({1.2, k % 2 == 0 ? 0.1 : -0.1, 0.0, k});
  for (int k = 0; k < 5; ++k) residuals.push_back({3.1, 0.0, 0.0, k});
  const auto bins = rangeNoiseBins(residuals);
  REQUIRE(bins);
  REQUIRE(bins->size() == 1);
  CHECK((*bins)[0].range == doctest::Approx(1.25));
  CHECK((*bins)[0].count == 40);
  CHECK((*bins)[0].bias == doctest::Approx(0.0));
  CHECK((*bins)[0].sigma == doctest::Approx(0.1 / 1.959964).epsilon(1e-4));
}

TEST_CASE("fitRangeBearingNoise says what is wrong with its input") {
  std::vector<RangeBearingResidual<double>> residuals;
  CHECK(test::errorOf(fitRangeBearingNoise(residuals)) == Error::kEmptyInput);
  for (int k = 0; k < 10; ++k) residuals.push_back({2.0, 0.01 * k, 0.001 * k, k});
  CHECK(test::errorOf(fitRangeBearingNoise(residuals)) == Error::kEmptyInput);  // 10 < min_bin_count
  NoiseFitOptions options;
  options.min_bin_count = 5;
  CHECK(fitRangeBearingNoise(residuals, options));
  options.scale_quantile = 1.0;
  CHECK(test::errorOf(fitRangeBearingNoise(residuals, options)) == Error::kInvalidSize);
  options.scale_quantile = 0.95;
  options.range_bin_width = 0.0;
  CHECK(test::errorOf(fitRangeBearingNoise(residuals, options)) == Error::kInvalidSize);
  options.range_bin_width = 0.5;
  auto bad = residuals;
  bad[3].range_error = std::nan("");
  CHECK(test::errorOf(fitRangeBearingNoise(bad, options)) == Error::kNonFiniteInput);
  bad = residuals;
  bad[3].true_range = -1.0;
  CHECK(test::errorOf(fitRangeBearingNoise(bad, options)) == Error::kInvalidDistance);
  bad = residuals;
  for (auto& residual : bad) residual.bearing_error = 0.0;
  CHECK(test::errorOf(fitRangeBearingNoise(bad, options)) == Error::kInvalidCovariance);
}

}  // TEST_SUITE
