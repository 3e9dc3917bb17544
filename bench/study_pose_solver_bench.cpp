// The study's pairwise pose solver: n (n - 1) / 2 pairs, each its 4x4 system (in closed form).
#include <comap/core/study_pose_solver.hpp>

#include "support/problem.hpp"
#include "support/report.hpp"

namespace {

template <typename Scalar> void BM_StudyPairwise(benchmark::State& state) {
  const auto problem = comap::bench::makeProblem<Scalar>(static_cast<int>(state.range(0)), 7);
  if (!comap::bench::solved(state, comap::solvePoseStudy(problem))) return;
  for (auto _ : state) benchmark::DoNotOptimize(comap::solvePoseStudy(problem));
  comap::bench::reportPerLandmark(state);
}

BENCHMARK_TEMPLATE(BM_StudyPairwise, float)->Arg(2)->Arg(3)->Arg(5)->Arg(10)->Arg(100)->Arg(1000);
BENCHMARK_TEMPLATE(BM_StudyPairwise, double)->Arg(2)->Arg(3)->Arg(5)->Arg(10)->Arg(100)->Arg(1000);

}  // namespace
