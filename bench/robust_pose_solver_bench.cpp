// The misread-proof solver: one observation in ten given another known landmark's position, so
// the hypothesize-and-verify path runs (clean data would take the ML fast path).
#include <comap/core/robust_pose_solver.hpp>

#include "support/problem.hpp"
#include "support/report.hpp"

namespace {

template <typename Scalar> void BM_Robust(benchmark::State& state) {
  const auto problem = comap::bench::makeMisreadProblem<Scalar>(static_cast<int>(state.range(0)), 7);
  const auto checked = comap::solvePoseRobust(problem);
  if (!comap::bench::solved(state, checked)) return;
  for (auto _ : state) benchmark::DoNotOptimize(comap::solvePoseRobust(problem));
  comap::bench::reportPerLandmark(state);
  state.counters["rejected"] = static_cast<double>(checked->rejected.size());
}

BENCHMARK_TEMPLATE(BM_Robust, float)->Arg(2)->Arg(3)->Arg(5)->Arg(10)->Arg(100)->Arg(1000)->Arg(10000);
BENCHMARK_TEMPLATE(BM_Robust, double)->Arg(2)->Arg(3)->Arg(5)->Arg(10)->Arg(100)->Arg(1000)->Arg(10000);

}  // namespace
