// The closed-form solver against its peer, Eigen::umeyama (2 x N, no scaling), on the same data.
#include <comap/core/pose_solver.hpp>

#include <Eigen/Geometry>

#include "support/problem.hpp"
#include "support/report.hpp"

namespace {

template <typename Scalar> void BM_ClosedForm(benchmark::State& state) {
  // The closed form's own input: point pairs with scalar weights (weightedPairsOf).
  const auto problem = comap::weightedPairsOf(comap::bench::makeProblem<Scalar>(static_cast<int>(state.range(0)), 7));
  if (!comap::bench::solved(state, comap::solvePose2(problem))) return;
  for (auto _ : state) benchmark::DoNotOptimize(comap::solvePose2(problem));
  comap::bench::reportPerLandmark(state);
}

template <typename Scalar> void BM_EigenUmeyama(benchmark::State& state) {
  const auto problem = comap::bench::makeProblem<Scalar>(static_cast<int>(state.range(0)), 7);
  Eigen::Matrix<Scalar, 2, Eigen::Dynamic> robot(2, problem.size());
  Eigen::Matrix<Scalar, 2, Eigen::Dynamic> map(2, problem.size());
  for (std::size_t i = 0; i < problem.size(); ++i) {
    robot.col(static_cast<Eigen::Index>(i)) = problem[i].p_robot;
    map.col(static_cast<Eigen::Index>(i)) = problem[i].p_map;
  }
  if (!Eigen::umeyama(robot, map, false).allFinite()) {
    state.SkipWithError("umeyama: not finite");
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(Eigen::umeyama(robot, map, false));
  comap::bench::reportPerLandmark(state);
}

#define COMAP_SOLVER_SIZES ->Arg(2)->Arg(3)->Arg(5)->Arg(10)->Arg(100)->Arg(1000)->Arg(10000)
BENCHMARK_TEMPLATE(BM_ClosedForm, float) COMAP_SOLVER_SIZES;
BENCHMARK_TEMPLATE(BM_ClosedForm, double) COMAP_SOLVER_SIZES;
BENCHMARK_TEMPLATE(BM_EigenUmeyama, float) COMAP_SOLVER_SIZES;
BENCHMARK_TEMPLATE(BM_EigenUmeyama, double) COMAP_SOLVER_SIZES;

}  // namespace
