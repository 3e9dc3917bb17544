// The batch trajectory solver on the whole of MR.CLAM Dataset 7, split A: 5 robots x 900 s of
// odometry and camera frames, every keyframe pose and unknown landmark in one solve with its
// marginals (issue 18's target: under 5 s on one core). The problem is built once, outside the
// timing; each iteration is one solveTrajectories(). Counters: keyframes, variables, iterations,
// and the heap one solve needs at its peak (heap_counter.hpp). Skipped when the shared data are
// not there (COMAP_SHARED_DATA_DIR).
#include <comap/io/mrclam_tracking.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>

#include "heap_counter.hpp"

namespace {

/// Dataset 7 split A as the tool builds it, or nothing when the data are missing.
const std::optional<comap::io::MrclamTrajectoryProblem>& dataset7Problem(comap::TrajectoryOptions<double>& solver) {
  static std::optional<comap::io::MrclamTrajectoryProblem> problem;
  static comap::TrajectoryOptions<double> options;
  static bool built = false;
  if (!built) {
    built = true;
    const auto folder = std::filesystem::path(COMAP_SHARED_DATA_DIR) / "mrclam" / "Dataset7";
    if (const auto dataset = comap::io::readMrclamDataset(folder.string())) {
      if (const auto calibrated = comap::io::calibratedMrclamTrackOptions(*dataset, comap::io::MrclamSplit::kA)) {
        options = calibrated->solver;
        if (auto made = comap::io::mrclamTrajectoryProblem(*dataset, comap::io::MrclamSplit::kA, calibrated->noise,
                                                           calibrated->odometry_noise, calibrated->command_responses)) {
          problem = std::move(*made);
        }
      }
    }
  }
  solver = options;
  return problem;
}

void BM_TrajectoriesDataset7SplitA(benchmark::State& state) {
  comap::TrajectoryOptions<double> options;
  const auto& problem = dataset7Problem(options);
  if (!problem) {
    state.SkipWithError("MR.CLAM Dataset 7 not found under COMAP_SHARED_DATA_DIR");
    return;
  }
  options.marginals = state.range(0) != 0;
  std::size_t peak = 0, keyframes = 0;
  int variables = 0, iterations = 0;
  for (auto _ : state) {
    comap::bench::resetHeapPeak();
    const std::size_t before = comap::bench::heapInUse();
    const auto solution = comap::solveTrajectories(problem->problem, options);
    peak = std::max(peak, comap::bench::heapPeak() - before);
    if (!solution || !solution->converged) {
      state.SkipWithError(solution ? "did not converge" : comap::toString(solution.error()));
      return;
    }
    keyframes = 0;
    for (const auto& robot : solution->robots) keyframes += robot.keyframes.size();
    variables = solution->variables;
    iterations = solution->iterations;
    benchmark::DoNotOptimize(solution->cost);
  }
  state.counters["keyframes"] = static_cast<double>(keyframes);
  state.counters["variables"] = variables;
  state.counters["iterations"] = iterations;
  if (comap::bench::heapCounted()) state.counters["heap_peak_MiB"] = static_cast<double>(peak) / (1024.0 * 1024.0);
}

}  // namespace

// Arg 1: with every keyframe's and landmark's marginal covariance (what comap-mrclam --track
// computes); 0: the estimate alone.
BENCHMARK(BM_TrajectoriesDataset7SplitA)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->Iterations(3);
