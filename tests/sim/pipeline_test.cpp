#include <comap/sim/pipeline.hpp>

#include <comap/sim/scenario.hpp>

#include <doctest/doctest.h>

#include "support/checks.hpp"
#include "support/tolerance.hpp"

#include <random>

namespace {

constexpr unsigned kDemoSeed = 2017;  // the seed comap-demo uses

template <typename Scalar> Scalar positionError(const comap::Pose2<Scalar>& a, const comap::Pose2<Scalar>& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

}  // namespace

TEST_SUITE("sim/pipeline") {
TEST_CASE_TEMPLATE("without noise the study pipeline maps experiment 1 exactly", Scalar, float, double) {
  const auto scenario = comap::sim::studyExperiment1<Scalar>();
  comap::sim::SweepSimulationOptions<Scalar> options;
  // Tiny but non-zero noise keeps the covariances invertible in the scalar type.
  const Scalar sigma = sizeof(Scalar) == 4 ? Scalar(1e-6) : Scalar(1e-10);
  options.noise = {sigma, sigma, sigma};
  std::mt19937 rng(42);
  const auto map = comap::sim::mapScenario(scenario, options, rng);
  REQUIRE(map);
  const Scalar tolerance = sizeof(Scalar) == 4 ? Scalar(1e-3) : Scalar(1e-7);
  for (const auto& robot : scenario.robots) {
    CAPTURE(robot.name);
    const auto estimate = map->robotPose(robot.name);
    REQUIRE(estimate);
    CHECK(estimate->num_used == 3);
    CHECK(comap::test::near(estimate->T_map_robot, robot.T_map_robot, tolerance));
  }
  REQUIRE(map->unknownLandmarks().size() == scenario.unknown.size());
  for (const auto& mark : scenario.unknown) {
    CAPTURE(mark.id);
    const auto& estimates = map->unknownLandmarks();
    const auto found = std::find_if(estimates.begin(), estimates.end(), [&](const auto& e) { return e.id == mark.id; });
    REQUIRE(found != estimates.end());
    CHECK(comap::test::near(found->p_map, mark.p_map, tolerance));
  }
}

TEST_CASE_TEMPLATE("the demo's run of experiment 1 puts robots within 0.10 m and 0.1 rad", Scalar, float, double) {
  const auto scenario = comap::sim::studyExperiment1<Scalar>();
  std::mt19937 rng(kDemoSeed);
  const auto map = comap::sim::mapScenario(scenario, comap::sim::SweepSimulationOptions<Scalar>{}, rng);
  REQUIRE(map);
  for (const auto& robot : scenario.robots) {
    CAPTURE(robot.name);
    const auto estimate = map->robotPose(robot.name);
    REQUIRE(estimate);
    CHECK(positionError(estimate->T_map_robot, robot.T_map_robot) < Scalar(0.10));
    CHECK(std::abs(comap::wrapAngle(estimate->T_map_robot.heading - robot.T_map_robot.heading)) < Scalar(0.1));
  }
  CHECK(map->unknownLandmarks().size() == scenario.unknown.size());
}

TEST_CASE("over 300 seeds the study pipeline's mean robot error stays near its measured 0.044 m") {
  // Measured once over 500 seeds with the default half-pixel noise: mean robot position error
  // 0.044 m, mean heading error 0.019 rad. The bounds leave room for sampling, not for a regression.
  const auto scenario = comap::sim::studyExperiment1<double>();
  double position_sum = 0.0;
  double heading_sum = 0.0;
  int count = 0;
  for (unsigned seed = 1000; seed < 1300; ++seed) {
    std::mt19937 rng(seed);
    const auto map = comap::sim::mapScenario(scenario, comap::sim::SweepSimulationOptions<double>{}, rng);
    REQUIRE(map);
    for (const auto& robot : scenario.robots) {
      const auto estimate = map->robotPose(robot.name);
      REQUIRE(estimate);
      position_sum += positionError(estimate->T_map_robot, robot.T_map_robot);
      heading_sum += std::abs(comap::wrapAngle(estimate->T_map_robot.heading - robot.T_map_robot.heading));
      ++count;
    }
  }
  CHECK(position_sum / count < 0.055);
  CHECK(position_sum / count > 0.030);
  CHECK(heading_sum / count < 0.025);
}
}
