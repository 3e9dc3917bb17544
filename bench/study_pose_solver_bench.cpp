// The study's pairwise pose solver: n (n - 1) / 2 pairs, each a 4x4 QR solve.
#include <comap/study_pose_solver.hpp>

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

namespace {

template <typename Scalar> std::vector<comap::Correspondence<Scalar>> makeProblem(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> coordinate(-5.0, 5.0);
  std::normal_distribution<double> noise(0.0, 0.02);
  const comap::Pose2<Scalar> T_map_robot{Scalar(1.0), Scalar(-2.0), Scalar(0.7)};
  const auto T_robot_map = T_map_robot.inverse();
  std::vector<comap::Correspondence<Scalar>> problem;
  for (int i = 0; i < n; ++i) {
    comap::Correspondence<Scalar> c;
    c.id = i + 1;
    c.p_map = comap::Vector2<Scalar>(Scalar(coordinate(rng)), Scalar(coordinate(rng)));
    c.p_robot = T_robot_map * c.p_map + comap::Vector2<Scalar>(Scalar(noise(rng)), Scalar(noise(rng)));
    c.cov_robot = Scalar(0.02 * 0.02) * comap::Matrix2<Scalar>::Identity();
    problem.push_back(c);
  }
  return problem;
}

template <typename Scalar> void BM_StudyPairwise(benchmark::State& state) {
  const auto problem = makeProblem<Scalar>(static_cast<int>(state.range(0)), 7);
  for (auto _ : state) benchmark::DoNotOptimize(comap::solvePoseStudy(problem));
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["ns_per_landmark"] = benchmark::Counter(
      static_cast<double>(state.range(0)), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

BENCHMARK_TEMPLATE(BM_StudyPairwise, float)->Arg(2)->Arg(3)->Arg(5)->Arg(10)->Arg(100)->Arg(1000);
BENCHMARK_TEMPLATE(BM_StudyPairwise, double)->Arg(2)->Arg(3)->Arg(5)->Arg(10)->Arg(100)->Arg(1000);

}  // namespace
