/// @file
/// What every solver benchmark reports: time per landmark, and an error instead of a time when
/// the solve it times does not succeed or is not within 5 sigma of the truth.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/result.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

namespace comap::bench {

/// The places the benchmark problems are solved at (their second argument): the origin, the
/// default (1000, -2000) and 10 km from the origin.
inline Pose2<double> placeOf(long place) {
  switch (place) {
    case 0: return {0.0, 0.0, 0.7};
    case 2: return {6000.0, -8000.0, 0.7};
    default: return {1000.0, -2000.0, 0.7};
  }
}

/// @brief Time per solve and per landmark in the benchmark's counters.
inline void reportPerLandmark(benchmark::State& state) {
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["per_landmark"] = benchmark::Counter(
      static_cast<double>(state.range(0)), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

/// @brief False, with the benchmark skipped and the reason named, when @p result failed or its
/// pose is more than 5 of its own sigmas (x, y, heading) from @p truth: a benchmark times correct
/// solves only.
template <typename Result> bool solved(benchmark::State& state, const Result& result, const Pose2<double>& truth) {
  if (!result) {
    state.SkipWithError(toString(result.error()));
    return false;
  }
  const auto& pose = result->T_map_robot;
  const auto& covariance = result->cov_pose;
  const double off[3] = {static_cast<double>(pose.x) - truth.x, static_cast<double>(pose.y) - truth.y,
                         wrapAngle(static_cast<double>(pose.heading) - truth.heading)};
  for (int axis = 0; axis < 3; ++axis) {
    if (!(std::abs(off[axis]) <= 5.0 * std::sqrt(static_cast<double>(covariance(axis, axis))))) {
      state.SkipWithError("the solve is more than 5 sigma from the truth");
      return false;
    }
  }
  return true;
}

}  // namespace comap::bench

/// The sizes n every solver benchmark runs at (1000, -2000) (place 1), and n = 10 at the origin
/// (place 0) and 10 km away (place 2): Args({n, place}).
#define COMAP_SOLVER_SIZES_TO_1000                                                              \
  ->Args({2, 1})->Args({3, 1})->Args({5, 1})->Args({10, 1})->Args({100, 1})->Args({1000, 1}) \
  ->Args({10, 0})->Args({10, 2})
#define COMAP_SOLVER_SIZES COMAP_SOLVER_SIZES_TO_1000->Args({10000, 1})
