#include <comap/sim/scenario.hpp>

#include <comap/sim/nao_sensor.hpp>

#include <doctest/doctest.h>

#include <random>

TEST_SUITE("sim/scenario") {
TEST_CASE_TEMPLATE("experiment 1 holds the study's Table 4 layout", Scalar, float, double) {
  const auto scenario = comap::sim::studyExperiment1<Scalar>();
  REQUIRE(scenario.known.size() == 3);
  REQUIRE(scenario.unknown.size() == 5);
  REQUIRE(scenario.robots.size() == 2);
  CHECK(scenario.known[0].id == 68);
  CHECK(scenario.known[0].p_map.x() == Scalar(1.11));
  CHECK(scenario.known[0].p_map.y() == Scalar(2.40));
  CHECK(scenario.unknown[1].id == 107);
  CHECK(scenario.unknown[1].p_map.x() == Scalar(0.00));
  CHECK(scenario.robots[0].name == "bluenao");
  CHECK(scenario.robots[1].T_map_robot.x == Scalar(1.80));
  CHECK(scenario.robots[1].T_map_robot.heading == Scalar(1.57));
}

TEST_CASE_TEMPLATE("in experiment 1 both robots see every known mark in every sweep", Scalar, float, double) {
  const auto scenario = comap::sim::studyExperiment1<Scalar>();
  std::mt19937 rng(42);
  for (const auto& robot : scenario.robots) {
    CAPTURE(robot.name);
    const auto sweeps = comap::sim::simulateSweeps(robot.T_map_robot, scenario.known,
                                                   comap::sim::SweepSimulationOptions<Scalar>{}, rng);
    REQUIRE(sweeps.size() == 3);
    for (const auto& sweep : sweeps) CHECK(sweep.size() == scenario.known.size());
  }
}
}
