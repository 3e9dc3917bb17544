// The misread-proof solver: one observation in ten given another known landmark's position, so
// the misread path runs (clean data would take the ML fast path).
#include <comap/core/robust_pose_solver.hpp>

#include "support/problem.hpp"
#include "support/report.hpp"

namespace {

template <typename Scalar> void BM_Robust(benchmark::State& state) {
  const auto truth = comap::bench::placeOf(state.range(1));
  const auto problem = comap::bench::makeMisreadProblem<Scalar>(static_cast<int>(state.range(0)), 7, truth);
  const auto checked = comap::solvePoseRobust(problem);
  if (!comap::bench::solved(state, checked, truth)) return;
  for (auto _ : state) benchmark::DoNotOptimize(comap::solvePoseRobust(problem));
  comap::bench::reportPerLandmark(state);
  state.counters["rejected"] = static_cast<double>(checked->rejected.size());
}

BENCHMARK_TEMPLATE(BM_Robust, float) COMAP_SOLVER_SIZES;
BENCHMARK_TEMPLATE(BM_Robust, double) COMAP_SOLVER_SIZES;

}  // namespace
