// The joint solver on a synthetic fleet: ROBOTS robots among LANDMARKS landmarks (one in five
// known) in a square of about 1 landmark per m^2; each robot sees its 2 nearest known and 3
// nearest unknown landmarks (5 observations), 2 cm noise. BM_JointFleet times one solve without
// marginals, BM_JointFleetRobotMarginals one with every robot's marginal covariance,
// BM_JointFleetAllMarginals one with every robot's and landmark's (what SharedMap asks for). Counters:
// robots localized, variables, and the heap one solve needs at its peak (bytes in use above what
// was in use before it, heap_counter.hpp), in MiB and in bytes per observation.
#include <comap/map/joint_solver.hpp>

#include "heap_counter.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <random>
#include <utility>
#include <vector>

namespace {

comap::JointProblem<double> makeFleet(int robots, int landmarks, unsigned seed) {
  std::mt19937 rng(seed);
  const double side = std::sqrt(static_cast<double>(landmarks));
  std::uniform_real_distribution<double> coordinate(0.0, side), heading(-3.14159, 3.14159);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::vector<comap::Vector2<double>> points(static_cast<std::size_t>(landmarks));
  comap::JointProblem<double> problem;
  for (int j = 0; j < landmarks; ++j) {
    points[static_cast<std::size_t>(j)] = {coordinate(rng), coordinate(rng)};
    if (j % 5 == 0) (void)problem.known.add(j + 1, points[static_cast<std::size_t>(j)]);
  }
  for (int r = 0; r < robots; ++r) {
    const comap::Pose2<double> pose{coordinate(rng), coordinate(rng), heading(rng)};
    std::vector<std::pair<double, int>> known, unknown;
    for (int j = 0; j < landmarks; ++j) {
      const double d = (points[static_cast<std::size_t>(j)] - pose.translation()).squaredNorm();
      if (j % 5 == 0) {
        known.emplace_back(d, j);
      } else {
        unknown.emplace_back(d, j);
      }
    }
    const auto nearest = [](std::vector<std::pair<double, int>> candidates, std::size_t count) {
      count = std::min(count, candidates.size());
      const auto end = candidates.begin() + static_cast<std::ptrdiff_t>(count);
      std::partial_sort(candidates.begin(), end, candidates.end());
      candidates.erase(end, candidates.end());
      return candidates;
    };
    std::vector<comap::Observation<double>> observations;
    for (const auto& list : {nearest(known, 2), nearest(unknown, 3)}) {
      for (const auto& [distance, j] : list) {
        const comap::Vector2<double> seen =
            pose.inverse() * points[static_cast<std::size_t>(j)] + comap::Vector2<double>(noise(rng), noise(rng));
        observations.push_back(comap::Observation<double>::fromPoint(j + 1, seen, 0.02));
      }
    }
    problem.observations.push_back(observations);
  }
  return problem;
}

void runFleet(benchmark::State& state, comap::JointMarginals marginals) {
  const auto problem = makeFleet(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), 3);
  comap::JointOptions<double> options;
  options.marginals = marginals;
  int localized = 0, variables = 0;
  std::size_t peak = 0;
  for (auto _ : state) {
    comap::bench::resetHeapPeak();
    const std::size_t before = comap::bench::heapInUse();
    const auto solution = comap::solveJoint(problem, options);
    peak = std::max(peak, comap::bench::heapPeak() - before);
    if (!solution) {
      state.SkipWithError(comap::toString(solution.error()));
      return;
    }
    localized = static_cast<int>(std::count_if(solution->robots.begin(), solution->robots.end(),
                                               [](const auto& robot) { return robot.pose.has_value(); }));
    variables = 3 * localized + 2 * static_cast<int>(std::count_if(solution->landmarks.begin(), solution->landmarks.end(),
                                                                   [](const auto& landmark) { return landmark.determined; }));
    benchmark::DoNotOptimize(solution->cost);
  }
  state.counters["localized"] = localized;
  state.counters["variables"] = variables;
  if (comap::bench::heapCounted()) {
    state.counters["heap_peak_MiB"] = static_cast<double>(peak) / (1024.0 * 1024.0);
    state.counters["heap_B_per_obs"] = static_cast<double>(peak) / (5.0 * static_cast<double>(state.range(0)));
  }
}

void BM_JointFleet(benchmark::State& state) { runFleet(state, comap::JointMarginals::kNone); }
void BM_JointFleetRobotMarginals(benchmark::State& state) { runFleet(state, comap::JointMarginals::kRobots); }
void BM_JointFleetAllMarginals(benchmark::State& state) { runFleet(state, comap::JointMarginals::kAll); }

BENCHMARK(BM_JointFleet)
    ->Args({100, 1000})->Args({100, 10000})->Args({300, 3000})->Args({1000, 1000})->Args({1000, 10000})
    ->Args({3000, 30000})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_JointFleetRobotMarginals)->Args({100, 1000})->Args({1000, 10000})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_JointFleetAllMarginals)->Args({100, 1000})->Args({1000, 10000})->Unit(benchmark::kMillisecond);

}  // namespace
