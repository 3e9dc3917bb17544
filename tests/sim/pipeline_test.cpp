#include <comap/sim/pipeline.hpp>

#include <comap/sim/scenario.hpp>

#include <doctest/doctest.h>

#include "support/checks.hpp"
#include "support/tolerance.hpp"

#include <algorithm>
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

TEST_CASE("over 300 seeds the study method errs about 0.044 m and maximum likelihood about 0.011 m") {
  // Measured once over 500 seeds with the default half-pixel noise, on the same detections: mean
  // robot position error 0.044 m for the study's pairwise method (heading 0.019 rad) and 0.011 m
  // for maximum likelihood. The bounds leave room for sampling, not for a regression.
  const auto scenario = comap::sim::studyExperiment1<double>();
  comap::SharedMapOptions<double> study;
  study.solver = comap::PoseSolver::kStudyPairwise;
  double study_position = 0.0, study_heading = 0.0, ml_position = 0.0, ml_heading = 0.0;
  int count = 0;
  for (unsigned seed = 1000; seed < 1300; ++seed) {
    std::mt19937 rng(seed);
    const auto study_map = comap::sim::mapScenario(scenario, comap::sim::SweepSimulationOptions<double>{}, rng, study);
    REQUIRE(study_map);
    comap::SharedMap<double> ml_map = *study_map;
    ml_map.solve();
    for (const auto& robot : scenario.robots) {
      const auto by_study = study_map->robotPose(robot.name);
      const auto by_ml = ml_map.robotPose(robot.name);
      REQUIRE(by_study);
      REQUIRE(by_ml);
      study_position += positionError(by_study->T_map_robot, robot.T_map_robot);
      study_heading += std::abs(comap::wrapAngle(by_study->T_map_robot.heading - robot.T_map_robot.heading));
      ml_position += positionError(by_ml->T_map_robot, robot.T_map_robot);
      ml_heading += std::abs(comap::wrapAngle(by_ml->T_map_robot.heading - robot.T_map_robot.heading));
      ++count;
    }
  }
  CHECK(study_position / count < 0.055);
  CHECK(study_position / count > 0.030);
  CHECK(study_heading / count < 0.025);
  CHECK(ml_position / count < 0.016);
  CHECK(ml_heading / count < study_heading / count / 2);
}
}
