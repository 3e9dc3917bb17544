/// @file
/// The study's room and its four experiments as scenarios.
#pragma once

#include <comap/core/geometry.hpp>
#include <comap/core/pose2.hpp>
#include <comap/map/scenario.hpp>

#include <string>
#include <vector>

namespace comap::sim {

/// @brief The study's room: the 2.40 m square's outer walls (origin bottom-left, counter-clockwise)
/// and the dividing wall between the robots, x 1.16 to 1.23, y 0 to 1.0, as its three exposed
/// faces (left x = 1.16, top y = 1.0, right x = 1.23; the fourth lies along the outer wall).
template <typename Scalar> std::vector<Segment2<Scalar>> studyWalls() {
  const auto wall = [](double x1, double y1, double x2, double y2) {
    return Segment2<Scalar>{Vector2<Scalar>(Scalar(x1), Scalar(y1)), Vector2<Scalar>(Scalar(x2), Scalar(y2))};
  };
  return {wall(0.00, 0.00, 2.40, 0.00), wall(2.40, 0.00, 2.40, 2.40), wall(2.40, 2.40, 0.00, 2.40),
          wall(0.00, 2.40, 0.00, 0.00), wall(1.16, 0.00, 1.16, 1.00), wall(1.16, 1.00, 1.23, 1.00),
          wall(1.23, 1.00, 1.23, 0.00)};
}

namespace detail {
template <typename Scalar> ScenarioMark<Scalar> studyMark(LandmarkId id, double x, double y) {
  return ScenarioMark<Scalar>{id, Vector2<Scalar>(Scalar(x), Scalar(y)), kStudyMarkHeight<Scalar>};
}
template <typename Scalar> ScenarioRobot<Scalar> studyRobot(const char* name, double x, double y, double heading) {
  return ScenarioRobot<Scalar>{name, Pose2<Scalar>{Scalar(x), Scalar(y), Scalar(heading)}};
}
template <typename Scalar> Scenario<Scalar> studyRoom(const char* name) {
  Scenario<Scalar> scenario;
  scenario.name = name;
  scenario.walls = studyWalls<Scalar>();
  scenario.area = areaFromWalls(scenario.walls);
  return scenario;
}
}  // namespace detail

/// @brief The study's first experiment (Romero Salas 2017, Table 4): a 2.40 m square, origin
/// bottom-left, three known marks, five unknown, two robots facing +y, in studyWalls(). The study
/// gives no mark heights; all are centred 0.35 m above the floor, so that the marks on the dividing
/// wall, 0.4 to 0.6 m from the robots, fall inside the vertical field of view of a level head.
/// Same as examples/scenarios/study_exp1.csv.
template <typename Scalar> Scenario<Scalar> studyExperiment1() {
  using detail::studyMark;
  Scenario<Scalar> scenario = detail::studyRoom<Scalar>("study experiment 1");
  scenario.known = {studyMark<Scalar>(68, 1.11, 2.40), studyMark<Scalar>(119, 1.60, 1.89),
                    studyMark<Scalar>(85, 0.75, 2.15)};
  scenario.unknown = {studyMark<Scalar>(84, 1.16, 0.84), studyMark<Scalar>(107, 0.00, 0.50),
                      studyMark<Scalar>(108, 1.23, 0.40), studyMark<Scalar>(112, 1.23, 0.65),
                      studyMark<Scalar>(114, 2.40, 0.30)};
  scenario.robots = {detail::studyRobot<Scalar>("bluenao", 0.75, 0.60, 1.57),
                     detail::studyRobot<Scalar>("orangenao", 1.80, 0.40, 1.57)};
  return scenario;
}

/// @brief The study's second experiment: two known marks (64 on the top wall, 119), four unknown,
/// bluenao further up. Same as examples/scenarios/study_exp2.csv.
template <typename Scalar> Scenario<Scalar> studyExperiment2() {
  using detail::studyMark;
  Scenario<Scalar> scenario = detail::studyRoom<Scalar>("study experiment 2");
  scenario.known = {studyMark<Scalar>(64, 0.80, 2.40), studyMark<Scalar>(119, 1.60, 1.89)};
  scenario.unknown = {studyMark<Scalar>(107, 0.00, 0.80), studyMark<Scalar>(108, 1.23, 0.40),
                      studyMark<Scalar>(112, 1.23, 0.65), studyMark<Scalar>(114, 2.40, 0.30)};
  scenario.robots = {detail::studyRobot<Scalar>("bluenao", 0.75, 0.80, 1.57),
                     detail::studyRobot<Scalar>("orangenao", 1.80, 0.40, 1.57)};
  return scenario;
}

/// @brief The study's third experiment: two known marks closer to the robots (68, 119, both free
/// standing), five unknown, robots as in experiment 2. Same as examples/scenarios/study_exp3.csv.
template <typename Scalar> Scenario<Scalar> studyExperiment3() {
  using detail::studyMark;
  Scenario<Scalar> scenario = detail::studyRoom<Scalar>("study experiment 3");
  scenario.known = {studyMark<Scalar>(68, 0.80, 2.23), studyMark<Scalar>(119, 1.60, 2.06)};
  scenario.unknown = {studyMark<Scalar>(107, 0.00, 0.50), studyMark<Scalar>(84, 1.16, 0.84),
                      studyMark<Scalar>(114, 2.40, 0.30), studyMark<Scalar>(112, 1.23, 0.65),
                      studyMark<Scalar>(108, 1.23, 0.40)};
  scenario.robots = {detail::studyRobot<Scalar>("bluenao", 0.75, 0.80, 1.57),
                     detail::studyRobot<Scalar>("orangenao", 1.80, 0.40, 1.57)};
  return scenario;
}

/// @brief The study's fourth experiment, reconstructed: its table repeats experiment 3's, so this
/// follows its text: experiment 2's marks with both robots moved close to the x axis (y = 0.30),
/// far from the known marks. Same as examples/scenarios/study_exp4.csv.
template <typename Scalar> Scenario<Scalar> studyExperiment4() {
  Scenario<Scalar> scenario = studyExperiment2<Scalar>();
  scenario.name = "study experiment 4 (reconstructed)";
  scenario.robots = {detail::studyRobot<Scalar>("bluenao", 0.75, 0.30, 1.57),
                     detail::studyRobot<Scalar>("orangenao", 1.80, 0.30, 1.57)};
  return scenario;
}

}  // namespace comap::sim
