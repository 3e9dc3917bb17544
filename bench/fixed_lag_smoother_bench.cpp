// The online fixed-lag smoother replaying the whole of MR.CLAM Dataset 7, split A, in the order
// the measurements became available (trajectoryEvents(): 5 robots' odometry at 67 Hz, their
// camera frames and sightings, 894 s), one update per measurement, as comap-mrclam --track
// --online does. Issue 19's targets, on one core: the median update under 0.5 ms, the 99th
// percentile under 5 ms, and the smoother's heap at 100 s and at the end of the run within 20 %
// of each other (memory bounded by the lag, not by the run). Each update is timed on its own
// (steady_clock); the heap is what the smoother holds (heap_counter.hpp) above what the replay
// had before it started. Skipped when the shared data are not there (COMAP_SHARED_DATA_DIR).
#include <comap/io/mrclam_tracking.hpp>
#include <comap/map/fixed_lag_smoother.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "heap_counter.hpp"

namespace {

struct Replay {
  comap::io::MrclamTrajectoryProblem problem;
  comap::TrajectoryOptions<double> options;
};

/// Dataset 7 split A as the tool builds it, or nothing when the data are missing.
const std::optional<Replay>& dataset7Replay() {
  static std::optional<Replay> replay;
  static bool built = false;
  if (!built) {
    built = true;
    const auto folder = std::filesystem::path(COMAP_SHARED_DATA_DIR) / "mrclam" / "Dataset7";
    if (const auto dataset = comap::io::readMrclamDataset(folder.string())) {
      if (const auto calibrated = comap::io::calibratedMrclamTrackOptions(*dataset, comap::io::MrclamSplit::kA)) {
        if (auto made = comap::io::mrclamTrajectoryProblem(*dataset, comap::io::MrclamSplit::kA, calibrated->noise,
                                                           calibrated->odometry_noise, calibrated->command_responses)) {
          replay = Replay{std::move(*made), calibrated->solver};
        }
      }
    }
  }
  return replay;
}

void BM_FixedLagDataset7SplitA(benchmark::State& state) {
  const auto& replay = dataset7Replay();
  if (!replay) {
    state.SkipWithError("MR.CLAM Dataset 7 not found under COMAP_SHARED_DATA_DIR");
    return;
  }
  const auto& problem = replay->problem.problem;
  const auto events = comap::trajectoryEvents(problem);
  std::vector<std::string> names;
  for (std::size_t r = 0; r < problem.robots.size(); ++r) names.push_back(std::to_string(r));
  comap::FixedLagOptions<double> options;
  options.trajectory = replay->options;
  options.lag = static_cast<double>(state.range(0));
  options.bias_memory = state.range(1) > 0 ? static_cast<double>(state.range(1)) : std::numeric_limits<double>::infinity();
  std::vector<double> microseconds;
  microseconds.reserve(events.size());
  double median = 0.0, p99 = 0.0, worst = 0.0, heap_100 = 0.0, heap_300 = 0.0, heap_end = 0.0;
  for (auto _ : state) {
    microseconds.clear();
    const std::size_t before = comap::bench::heapInUse();
    auto smoother = comap::FixedLagSmoother<double>::make(problem.known, names, options);
    if (!smoother) {
      state.SkipWithError(comap::toString(smoother.error()));
      return;
    }
    const double start = events.front().time;
    bool measured_100 = false, measured_300 = false;
    for (const auto& event : events) {
      if (!measured_100 && event.time >= start + 100.0) {
        heap_100 = static_cast<double>(comap::bench::heapInUse() - before);
        measured_100 = true;
      }
      if (!measured_300 && event.time >= start + 300.0) {
        heap_300 = static_cast<double>(comap::bench::heapInUse() - before);
        measured_300 = true;
      }
      const auto begin = std::chrono::steady_clock::now();
      const comap::Status fed = comap::feedEvent(*smoother, problem, event, names);
      microseconds.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - begin).count());
      if (!fed) {
        state.SkipWithError(comap::toString(fed.error()));
        return;
      }
    }
    heap_end = static_cast<double>(comap::bench::heapInUse() - before);
    std::vector<double> sorted = microseconds;
    std::sort(sorted.begin(), sorted.end());
    median = sorted[sorted.size() / 2];
    p99 = sorted[static_cast<std::size_t>(0.99 * static_cast<double>(sorted.size() - 1))];
    worst = sorted.back();
    benchmark::DoNotOptimize(smoother->statistics().window_keyframes);
  }
  state.counters["updates"] = static_cast<double>(events.size());
  state.counters["median_us"] = median;
  state.counters["p99_us"] = p99;
  state.counters["max_us"] = worst;
  state.counters["run_s"] = events.back().time - events.front().time;
  if (comap::bench::heapCounted()) {
    state.counters["heap_100s_KiB"] = heap_100 / 1024.0;
    state.counters["heap_end_KiB"] = heap_end / 1024.0;
    state.counters["heap_300s_KiB"] = heap_300 / 1024.0;
    state.counters["end_over_100s"] = heap_end / heap_100;
    state.counters["end_over_300s"] = heap_end / heap_300;
  }
}

}  // namespace

// Args: the lag [s] and bias_memory [s] (0: infinity, every bias pair kept); 2 and 60 are the defaults.
BENCHMARK(BM_FixedLagDataset7SplitA)->Args({2, 60})->Args({2, 0})->Unit(benchmark::kMillisecond)->Iterations(1);
