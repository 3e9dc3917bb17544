// The closed-form solver against its peer, Eigen::umeyama (2 x N, no scaling), on the same data.
#include <comap/core/pose_solver.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <vector>

#include "support/problem.hpp"
#include "support/report.hpp"

namespace {

template <typename Scalar> void BM_ClosedForm(benchmark::State& state) {
  // The closed form's own input: point pairs with scalar weights (weightedPairsOf).
  const auto truth = comap::bench::placeOf(state.range(1));
  const auto problem = comap::weightedPairsOf(comap::bench::makeProblem<Scalar>(static_cast<int>(state.range(0)), 7, truth));
  if (!comap::bench::solved(state, comap::solvePose2(problem), truth)) return;
  for (auto _ : state) benchmark::DoNotOptimize(comap::solvePose2(problem));
  comap::bench::reportPerLandmark(state);
}

template <typename Scalar> void BM_EigenUmeyama(benchmark::State& state) {
  const auto truth = comap::bench::placeOf(state.range(1));
  const auto problem = comap::bench::makeProblem<Scalar>(static_cast<int>(state.range(0)), 7, truth);
  Eigen::Matrix<Scalar, 2, Eigen::Dynamic> robot(2, problem.size());
  Eigen::Matrix<Scalar, 2, Eigen::Dynamic> map(2, problem.size());
  for (std::size_t i = 0; i < problem.size(); ++i) {
    robot.col(static_cast<Eigen::Index>(i)) = problem[i].p_robot;
    map.col(static_cast<Eigen::Index>(i)) = problem[i].p_map;
  }
  // The peer has no covariance: checked against comap's closed form with equal weights (the same
  // unweighted least squares), to 1 cm and 1 mrad.
  std::vector<comap::WeightedPointPair<Scalar>> unweighted;
  unweighted.reserve(problem.size());
  for (const auto& c : problem) unweighted.push_back({c.p_robot, c.p_map, Scalar(1)});
  const auto reference = comap::solvePose2(unweighted, comap::GeometryGate{std::numeric_limits<double>::infinity()});
  const auto transform = Eigen::umeyama(robot, map, false);
  const double tolerance = 1e-2;
  const double heading = std::atan2(static_cast<double>(transform(1, 0)), static_cast<double>(transform(0, 0)));
  if (!reference || !transform.allFinite() ||
      std::abs(static_cast<double>(transform(0, 2) - reference->T_map_robot.x)) > tolerance ||
      std::abs(static_cast<double>(transform(1, 2) - reference->T_map_robot.y)) > tolerance ||
      std::abs(comap::wrapAngle(heading - static_cast<double>(reference->T_map_robot.heading))) > 0.1 * tolerance) {
    state.SkipWithError("umeyama: not the unweighted least-squares pose");
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(Eigen::umeyama(robot, map, false));
  comap::bench::reportPerLandmark(state);
}

BENCHMARK_TEMPLATE(BM_ClosedForm, float) COMAP_SOLVER_SIZES;
BENCHMARK_TEMPLATE(BM_ClosedForm, double) COMAP_SOLVER_SIZES;
BENCHMARK_TEMPLATE(BM_EigenUmeyama, float) COMAP_SOLVER_SIZES;
BENCHMARK_TEMPLATE(BM_EigenUmeyama, double) COMAP_SOLVER_SIZES;

}  // namespace
