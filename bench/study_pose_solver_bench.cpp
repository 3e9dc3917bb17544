// The study's pairwise pose solver: n (n - 1) / 2 pairs, each its 4x4 system (in closed form).
#include <comap/core/study_pose_solver.hpp>

#include "support/problem.hpp"
#include "support/report.hpp"

namespace {

template <typename Scalar> void BM_StudyPairwise(benchmark::State& state) {
  const auto truth = comap::bench::placeOf(state.range(1));
  const auto problem = comap::bench::makeProblem<Scalar>(static_cast<int>(state.range(0)), 7, truth);
  if (!comap::bench::solved(state, comap::solvePoseStudy(problem), truth)) return;
  for (auto _ : state) benchmark::DoNotOptimize(comap::solvePoseStudy(problem));
  comap::bench::reportPerLandmark(state);
}

BENCHMARK_TEMPLATE(BM_StudyPairwise, float) COMAP_SOLVER_SIZES_TO_1000;
BENCHMARK_TEMPLATE(BM_StudyPairwise, double) COMAP_SOLVER_SIZES_TO_1000;

}  // namespace
