// Maximum-likelihood refinement (closed-form start, then Gauss-Newton) with full covariances.
#include <comap/core/ml_pose_solver.hpp>

#include "support/problem.hpp"
#include "support/report.hpp"

namespace {

template <typename Scalar> void BM_MaximumLikelihood(benchmark::State& state) {
  const auto problem = comap::bench::makeProblem<Scalar>(static_cast<int>(state.range(0)), 7);
  const auto checked = comap::solvePoseMaximumLikelihood(problem);
  if (!comap::bench::solved(state, checked)) return;
  for (auto _ : state) benchmark::DoNotOptimize(comap::solvePoseMaximumLikelihood(problem));
  comap::bench::reportPerLandmark(state);
  state.counters["iterations"] = checked->iterations;
}

BENCHMARK_TEMPLATE(BM_MaximumLikelihood, float)->Arg(2)->Arg(3)->Arg(5)->Arg(10)->Arg(100)->Arg(1000)->Arg(10000);
BENCHMARK_TEMPLATE(BM_MaximumLikelihood, double)->Arg(2)->Arg(3)->Arg(5)->Arg(10)->Arg(100)->Arg(1000)->Arg(10000);

}  // namespace
