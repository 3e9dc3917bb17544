/// @file
/// Benchmark inputs: n landmarks 0.5 to 5 m around a robot, seen with range-bearing noise.
#pragma once

#include <comap/core/correspondence.hpp>
#include <comap/core/observation.hpp>
#include <comap/core/pose2.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

namespace comap::bench {

/// Correspondences of @p n landmarks around T_map_robot = (1000, -2000, 0.7) (map far from the
/// origin on purpose), range sigma 0.02 + 0.02 r^2 m, bearing sigma 5 mrad, noise drawn from them.
template <typename Scalar> std::vector<Correspondence<Scalar>> makeProblem(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> range(0.5, 5.0);
  std::uniform_real_distribution<double> bearing(-3.14159, 3.14159);
  std::normal_distribution<double> gaussian(0.0, 1.0);
  const Pose2<double> T_map_robot{1000.0, -2000.0, 0.7};
  std::vector<Correspondence<Scalar>> problem;
  problem.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double r = range(rng);
    const double b = bearing(rng);
    const double sigma_range = 0.02 + 0.02 * r * r;
    const double sigma_bearing = 0.005;
    const auto truth = Observation<double>::fromRangeBearing(i + 1, r, b, sigma_range, sigma_bearing);
    const auto noisy = Observation<double>::fromRangeBearing(i + 1, r + sigma_range * gaussian(rng),
                                                             b + sigma_bearing * gaussian(rng), sigma_range,
                                                             sigma_bearing);
    Correspondence<Scalar> c;
    c.id = i + 1;
    c.p_map = (T_map_robot * truth.p_robot).template cast<Scalar>();
    c.p_robot = noisy.p_robot.template cast<Scalar>();
    c.cov_robot = noisy.covariance.template cast<Scalar>();
    problem.push_back(c);
  }
  return problem;
}

/// Time per solve and per landmark in the benchmark's counters.
inline void reportPerLandmark(benchmark::State& state) {
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["per_landmark"] = benchmark::Counter(
      static_cast<double>(state.range(0)), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

}  // namespace comap::bench
