// The misread-proof solver: one observation in ten given another known landmark's position, so
// the hypothesize-and-verify path runs (clean data would take the ML fast path).
#include <comap/core/robust_pose_solver.hpp>

#include "support/problem.hpp"

namespace {

template <typename Scalar> void BM_Robust(benchmark::State& state) {
  auto problem = comap::bench::makeProblem<Scalar>(static_cast<int>(state.range(0)), 7);
  for (std::size_t i = 3; i + 1 < problem.size(); i += 10) problem[i].p_map = problem[i + 1].p_map;
  for (auto _ : state) benchmark::DoNotOptimize(comap::solvePoseRobust(problem));
  comap::bench::reportPerLandmark(state);
}

BENCHMARK_TEMPLATE(BM_Robust, float)->Arg(2)->Arg(3)->Arg(5)->Arg(10)->Arg(100)->Arg(1000)->Arg(10000);
BENCHMARK_TEMPLATE(BM_Robust, double)->Arg(2)->Arg(3)->Arg(5)->Arg(10)->Arg(100)->Arg(1000)->Arg(10000);

}  // namespace
