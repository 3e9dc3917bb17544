/// @file
/// Scenario: a room (walls, area), its marks and its robots' poses; what a simulation runs in, a
/// scenario file holds and a route is planned in.
#pragma once

#include <comap/core/geometry.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/types.hpp>

#include <string>
#include <vector>

namespace comap {

/// A printed mark fixed in the map: its id, its centre at (x, y) [m] and its height above the
/// floor [m]. Its facing is not stored: the simulator derives it from the walls (sim::markFacing).
template <typename Scalar> struct ScenarioMark {
  LandmarkId id = 0;
  Vector2<Scalar> p_map = Vector2<Scalar>::Zero();
  Scalar height = Scalar(0.10);
};

/// A robot's name and true pose in the map.
template <typename Scalar> struct ScenarioRobot {
  std::string name;
  Pose2<Scalar> T_map_robot;
};

/// Everything a mapping run in a known room needs to know about the world.
template <typename Scalar> struct Scenario {
  std::string name;
  std::vector<ScenarioMark<Scalar>> known;    ///< marks whose map position the robots are given
  std::vector<ScenarioMark<Scalar>> unknown;  ///< marks the robots must place
  std::vector<ScenarioRobot<Scalar>> robots;
  std::vector<Segment2<Scalar>> walls;        ///< full-height walls that block the line of sight
  /// The mapped area; the study scenarios and the CSV reader set areaFromWalls(walls) (the largest
  /// loop of walls joined end to end, i.e. the outer walls). Empty: no area known.
  Polygon2<Scalar> area;
};

/// @brief The known marks, then the unknown ones: every mark a robot can detect.
template <typename Scalar> std::vector<ScenarioMark<Scalar>> allMarks(const Scenario<Scalar>& scenario) {
  std::vector<ScenarioMark<Scalar>> marks = scenario.known;
  marks.insert(marks.end(), scenario.unknown.begin(), scenario.unknown.end());
  return marks;
}

/// Height of the study scenarios' mark centres above the floor [m], and of a scenario file's marks
/// unless its reader is told otherwise.
template <typename Scalar> inline constexpr Scalar kStudyMarkHeight = Scalar(0.35);

}  // namespace comap
