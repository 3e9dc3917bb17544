/// @file
/// A scenario: known and unknown marks and the robots' true poses; the study's experiment 1.
#pragma once

#include <comap/pose2.hpp>
#include <comap/sim/nao_sensor.hpp>

#include <string>
#include <vector>

namespace comap::sim {

/// A robot's name and true pose in the map.
template <typename Scalar> struct SimulatedRobot {
  std::string name;
  Pose2<Scalar> T_map_robot;
};

/// Everything a simulated mapping run needs to know about the world.
template <typename Scalar> struct Scenario {
  std::string name;
  std::vector<SimulatedMark<Scalar>> known;    ///< marks whose map position the robots are given
  std::vector<SimulatedMark<Scalar>> unknown;  ///< marks the robots must place
  std::vector<SimulatedRobot<Scalar>> robots;
};

/// @brief The study's first experiment (Romero Salas 2017, Table 4): a 2.40 m square, origin
/// bottom-left, three known marks, five unknown, two robots facing +y. The study gives no mark
/// heights; all are centred 0.35 m above the floor, so that the marks on the dividing wall, 0.4 to
/// 0.6 m from the robots, fall inside the vertical field of view of a level head.
template <typename Scalar> Scenario<Scalar> studyExperiment1() {
  const auto mark = [](LandmarkId id, double x, double y) {
    return SimulatedMark<Scalar>{id, Vector2<Scalar>(Scalar(x), Scalar(y)), Scalar(0.35)};
  };
  Scenario<Scalar> scenario;
  scenario.name = "study experiment 1";
  scenario.known = {mark(68, 1.11, 2.40), mark(119, 1.60, 1.89), mark(85, 0.75, 2.15)};
  scenario.unknown = {mark(84, 1.16, 0.84), mark(107, 0.00, 0.50), mark(108, 1.23, 0.40), mark(112, 1.23, 0.65),
                      mark(114, 2.40, 0.30)};
  scenario.robots = {{"bluenao", {Scalar(0.75), Scalar(0.60), Scalar(1.57)}},
                     {"orangenao", {Scalar(1.80), Scalar(0.40), Scalar(1.57)}}};
  return scenario;
}

}  // namespace comap::sim
