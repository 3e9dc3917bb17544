/// @file
/// MR.CLAM snapshots: windows in which a robot stood still (by its groundtruth) and saw enough
/// landmarks, each turned into one set of range-bearing sightings with the window's true pose.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/pose2.hpp>
#include <comap/io/mrclam.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>
#include <vector>

namespace comap::io {

/// Options of mrclamSnapshots().
struct MrclamSnapshotOptions {
  double max_duration = 1.0;     ///< a window spans at most this long [s]
  double max_translation = 0.01; ///< groundtruth stays within this distance of the window's first pose [m]
  double max_rotation = 0.01;    ///< and within this heading of it [rad]
  int min_landmarks = 3;         ///< distinct landmarks seen for a window to be kept
  /// Groundtruth samples this close before the window's first or after its last measurement
  /// count as the window's (the samples come at about 60 Hz, the camera frames in between) [s].
  double groundtruth_margin = 0.02;
};

/// The fused sightings of one subject (a landmark or another robot) in a snapshot: mean range,
/// circular mean bearing, and how many measurements they fuse.
struct MrclamSighting {
  int subject = 0;
  double range = 0.0;
  double bearing = 0.0;
  int count = 0;
};

/// One snapshot: robot @p robot (1 to 5) still from @p begin to @p end, its mean groundtruth pose,
/// the landmarks and robots it saw (one fused sighting per subject, by subject number).
struct MrclamSnapshot {
  int robot = 0;
  double begin = 0.0, end = 0.0;
  Pose2<double> truth;
  std::vector<MrclamSighting> landmarks;
  std::vector<MrclamSighting> robots;   ///< robot-to-robot sightings (used by the joint solver)
  int unknown_barcodes = 0;             ///< measurements of barcodes that belong to no subject
};

namespace detail {

/// The groundtruth samples of @p robot with begin <= time <= end (sorted by time).
inline std::pair<std::size_t, std::size_t> samplesBetween(const MrclamRobot& robot, double begin, double end) {
  const auto by_time = [](const MrclamPose& pose, double time) { return pose.time < time; };
  const auto first = std::lower_bound(robot.groundtruth.begin(), robot.groundtruth.end(), begin, by_time);
  const auto last = std::upper_bound(robot.groundtruth.begin(), robot.groundtruth.end(), end,
                                     [](double time, const MrclamPose& pose) { return time < pose.time; });
  return {static_cast<std::size_t>(first - robot.groundtruth.begin()), static_cast<std::size_t>(last - robot.groundtruth.begin())};
}

/// Whether groundtruth samples [first, last) stay within the options' limits of sample first.
inline bool stillBetween(const MrclamRobot& robot, std::size_t first, std::size_t last, const MrclamSnapshotOptions& options) {
  if (first >= last) return false;
  const MrclamPose& start = robot.groundtruth[first];
  for (std::size_t i = first + 1; i < last; ++i) {
    const MrclamPose& pose = robot.groundtruth[i];
    if (std::hypot(pose.x - start.x, pose.y - start.y) > options.max_translation) return false;
    if (std::abs(wrapAngle(pose.heading - start.heading)) > options.max_rotation) return false;
  }
  return true;
}

/// Fuses measurements [first, last) of @p robot by subject into @p snapshot.
inline void fuseWindow(const MrclamDataset& dataset, const MrclamRobot& robot, std::size_t first, std::size_t last,
                       MrclamSnapshot& snapshot) {
  struct Sums {
    double range = 0.0, sin = 0.0, cos = 0.0;
    int count = 0;
  };
  std::map<int, Sums> by_subject;
  for (std::size_t i = first; i < last; ++i) {
    const MrclamMeasurement& m = robot.measurements[i];
    const auto subject = dataset.subject_of_barcode.find(m.barcode);
    if (subject == dataset.subject_of_barcode.end()) {
      ++snapshot.unknown_barcodes;
      continue;
    }
    Sums& sums = by_subject[subject->second];
    sums.range += m.range;
    sums.sin += std::sin(m.bearing);
    sums.cos += std::cos(m.bearing);
    ++sums.count;
  }
  for (const auto& [subject, sums] : by_subject) {
    const MrclamSighting sighting{subject, sums.range / sums.count, std::atan2(sums.sin, sums.cos), sums.count};
    (subject >= 1 && subject <= kMrclamRobots ? snapshot.robots : snapshot.landmarks).push_back(sighting);
  }
}

}  // namespace detail

/// @brief The snapshots of robot @p robot_index (0-based) of @p dataset: measurement windows that
/// start at a measurement, span at most max_duration, and over which the robot's groundtruth
/// stays within max_translation and max_rotation of its first sample (a window ends at the first
/// measurement that would break either; windows do not overlap). A window is kept when it saw at
/// least min_landmarks distinct landmarks; repeats of one subject are fused (mean range,
/// circular mean bearing), and its truth is the mean groundtruth pose over the window
/// (circular mean heading), over the samples from groundtruth_margin before its first to
/// groundtruth_margin after its last measurement. Windows without such a sample are dropped.
inline std::vector<MrclamSnapshot> mrclamSnapshots(const MrclamDataset& dataset, std::size_t robot_index,
                                                   const MrclamSnapshotOptions& options = {}) {
  std::vector<MrclamSnapshot> snapshots;
  if (robot_index >= dataset.robots.size()) return snapshots;
  const MrclamRobot& robot = dataset.robots[robot_index];
  std::size_t first = 0;
  while (first < robot.measurements.size()) {
    const double begin = robot.measurements[first].time;
    std::size_t last = first + 1;  // measurements [first, last) are in the window
    while (last < robot.measurements.size()) {
      const double time = robot.measurements[last].time;
      if (time - begin > options.max_duration) break;
      const auto [g0, g1] = detail::samplesBetween(robot, begin - options.groundtruth_margin, time + options.groundtruth_margin);
      if (g0 < g1 && !detail::stillBetween(robot, g0, g1, options)) break;
      ++last;
    }
    const double end = robot.measurements[last - 1].time;
    const auto [g0, g1] = detail::samplesBetween(robot, begin - options.groundtruth_margin, end + options.groundtruth_margin);
    if (g0 < g1 && detail::stillBetween(robot, g0, g1, options)) {
      MrclamSnapshot snapshot;
      snapshot.robot = robot.subject;
      snapshot.begin = begin;
      snapshot.end = end;
      detail::fuseWindow(dataset, robot, first, last, snapshot);
      if (static_cast<int>(snapshot.landmarks.size()) >= options.min_landmarks) {
        double x = 0.0, y = 0.0, s = 0.0, c = 0.0;
        for (std::size_t i = g0; i < g1; ++i) {
          x += robot.groundtruth[i].x;
          y += robot.groundtruth[i].y;
          s += std::sin(robot.groundtruth[i].heading);
          c += std::cos(robot.groundtruth[i].heading);
        }
        const double n = static_cast<double>(g1 - g0);
        snapshot.truth = {x / n, y / n, std::atan2(s, c)};
        snapshots.push_back(std::move(snapshot));
      }
    }
    first = last;
  }
  return snapshots;
}

}  // namespace comap::io
