// Maximum-likelihood refinement (closed-form start, then Gauss-Newton) with full covariances.
#include <comap/core/ml_pose_solver.hpp>

#include "support/problem.hpp"
#include "support/report.hpp"

namespace {

template <typename Scalar> void BM_MaximumLikelihood(benchmark::State& state) {
  const auto truth = comap::bench::placeOf(state.range(1));
  const auto problem = comap::bench::makeProblem<Scalar>(static_cast<int>(state.range(0)), 7, truth);
  const auto checked = comap::solvePoseMaximumLikelihood(problem);
  if (!comap::bench::solved(state, checked, truth)) return;
  for (auto _ : state) benchmark::DoNotOptimize(comap::solvePoseMaximumLikelihood(problem));
  comap::bench::reportPerLandmark(state);
  state.counters["iterations"] = checked->iterations;
}

BENCHMARK_TEMPLATE(BM_MaximumLikelihood, float) COMAP_SOLVER_SIZES;
BENCHMARK_TEMPLATE(BM_MaximumLikelihood, double) COMAP_SOLVER_SIZES;

}  // namespace
