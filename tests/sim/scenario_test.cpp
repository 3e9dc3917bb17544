#include <comap/sim/scenario.hpp>

#include <comap/sim/nao_sensor.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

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

TEST_CASE_TEMPLATE("in all four study scenarios both robots see every known mark and not each other", Scalar, float,
                   double) {
  const comap::Scenario<Scalar> scenarios[] = {
      comap::sim::studyExperiment1<Scalar>(), comap::sim::studyExperiment2<Scalar>(),
      comap::sim::studyExperiment3<Scalar>(), comap::sim::studyExperiment4<Scalar>()};
  const comap::sim::SweepSimulationOptions<Scalar> options;
  for (const auto& scenario : scenarios) {
    CAPTURE(scenario.name);
    REQUIRE(scenario.robots.size() == 2);
    REQUIRE(scenario.walls.size() == 7);
    CHECK(std::abs(comap::signedArea(scenario.area)) == doctest::Approx(2.40 * 2.40).epsilon(1e-5));
    for (const auto& robot : scenario.robots) {
      CAPTURE(robot.name);
      CHECK(comap::pointInPolygon(robot.T_map_robot.translation(), scenario.area));
      for (const auto& mark : scenario.known) {
        CAPTURE(mark.id);
        const auto sighting = comap::sim::sightMark(robot.T_map_robot, mark, scenario.walls, options);
        CHECK(comap::sim::describe(sighting.visibility) == std::string("visible"));
      }
      // The simulated sweeps detect at least the known marks every time.
      std::mt19937 rng(1);
      const auto sweeps = comap::sim::simulateSweeps(robot.T_map_robot, comap::allMarks(scenario),
                                                     scenario.walls, options, rng);
      for (const auto& sweep : sweeps) CHECK(sweep.size() >= scenario.known.size());
    }
    for (const auto& mark : scenario.unknown) {
      CAPTURE(mark.id);
      int seen_by = 0;
      for (const auto& robot : scenario.robots) seen_by += comap::sim::canSee(robot.T_map_robot, mark, scenario.walls, options);
      CHECK(seen_by == 1);
    }
    // Robots as points at head height: the dividing wall is between them.
    CHECK_FALSE(comap::sim::lineOfSightClear(scenario.robots[0].T_map_robot.translation(),
                                             scenario.robots[1].T_map_robot.translation(), scenario.walls));
  }
}

TEST_CASE_TEMPLATE("in experiment 1 the wall splits the unknown marks between the robots", Scalar, float, double) {
  const auto scenario = comap::sim::studyExperiment1<Scalar>();
  const comap::sim::SweepSimulationOptions<Scalar> options;
  const auto idsSeenBy = [&](std::size_t robot) {
    std::vector<comap::LandmarkId> ids;
    for (const auto& mark : comap::sim::visibleMarks(scenario.robots[robot].T_map_robot, scenario.unknown,
                                                     scenario.walls, options)) {
      ids.push_back(mark.id);
    }
    return ids;
  };
  CHECK(idsSeenBy(0) == std::vector<comap::LandmarkId>{84, 107});
  CHECK(idsSeenBy(1) == std::vector<comap::LandmarkId>{108, 112, 114});
  const auto hidden = comap::sim::sightMark(scenario.robots[1].T_map_robot, scenario.unknown[0], scenario.walls, options);
  CHECK(comap::sim::describe(hidden.visibility) == std::string("hidden by a wall"));
}
}
