/// @file
/// The benchmark problem, shared with the tests that check the solvers on it: n landmarks 0.5 to
/// 5 m around a robot, seen with range-bearing noise.
#pragma once

#include <comap/core/correspondence.hpp>
#include <comap/core/observation.hpp>
#include <comap/core/pose2.hpp>

#include <cstddef>
#include <random>
#include <vector>

namespace comap::bench {

/// The benchmarks' robot: far from the origin on purpose, where float has 1.2e-4 m of spacing.
inline constexpr Pose2<double> kBenchmarkRobot{1000.0, -2000.0, 0.7};

/// @brief Correspondences of @p n landmarks around @p T_map_robot, range sigma 0.02 + 0.02 r^2 m,
/// bearing sigma 5 mrad, noise drawn from them (seeded).
template <typename Scalar>
std::vector<Correspondence<Scalar>> makeProblem(int n, unsigned seed, const Pose2<double>& T_map_robot = kBenchmarkRobot) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> range(0.5, 5.0);
  std::uniform_real_distribution<double> bearing(-3.14159, 3.14159);
  std::normal_distribution<double> gaussian(0.0, 1.0);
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

/// @brief The robust benchmark's input: makeProblem() with one observation in ten given another
/// known landmark's position (a misread), so the hypothesize-and-verify path runs.
template <typename Scalar>
std::vector<Correspondence<Scalar>> makeMisreadProblem(int n, unsigned seed, const Pose2<double>& T_map_robot = kBenchmarkRobot) {
  auto problem = makeProblem<Scalar>(n, seed, T_map_robot);
  for (std::size_t i = 3; i + 1 < problem.size(); i += 10) problem[i].p_map = problem[i + 1].p_map;
  return problem;
}

}  // namespace comap::bench
