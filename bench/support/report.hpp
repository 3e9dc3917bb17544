/// @file
/// What every solver benchmark reports: time per landmark, and an error instead of a time when
/// the solve it times does not succeed.
#pragma once

#include <comap/core/result.hpp>

#include <benchmark/benchmark.h>

namespace comap::bench {

/// @brief Time per solve and per landmark in the benchmark's counters.
inline void reportPerLandmark(benchmark::State& state) {
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["per_landmark"] = benchmark::Counter(
      static_cast<double>(state.range(0)), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

/// @brief False, with the benchmark skipped and the error named, when @p result failed: a
/// benchmark times successful solves only.
template <typename Result> bool solved(benchmark::State& state, const Result& result) {
  if (result) return true;
  state.SkipWithError(toString(result.error()));
  return false;
}

}  // namespace comap::bench
