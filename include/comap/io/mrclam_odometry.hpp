/// @file
/// MR.CLAM as a moving-robot problem: each robot's odometry commands as VelocityCommands, its
/// groundtruth interpolated in time, and an OdometryNoise fitted from them.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/odometry.hpp>
#include <comap/core/odometry_noise_fit.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/result.hpp>
#include <comap/io/csv.hpp>
#include <comap/io/mrclam.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace comap::io {

/// @brief A robot's RobotK_Odometry.dat records as held velocity commands, in their order.
/// Records at one time (the earlier held for no time) keep the last: in Dataset 7, times never go
/// backwards, but robots 2 to 5 have 4, 7, 7 and 11 pairs of records at one timestamp, 6 of them
/// differing in w (by at most 0.003 rad/s). Times that go backwards are never reordered here
/// (readMrclamDataset() sorts stably by time, so a robot it read has none).
/// @return the commands (strictly increasing times, checkVelocityCommands() holds), or a ParseError
/// naming RobotK_Odometry.dat and the record: kTimeOrder (a time before the previous one),
/// kNonFiniteInput
inline Result<std::vector<VelocityCommand>, ParseError> mrclamVelocityCommands(const MrclamRobot& robot) {
  const std::string file = "Robot" + std::to_string(robot.subject) + "_Odometry.dat";
  std::vector<VelocityCommand> commands;
  commands.reserve(robot.odometry.size());
  for (std::size_t k = 0; k < robot.odometry.size(); ++k) {
    const MrclamOdometry& record = robot.odometry[k];
    const std::string where = "robot " + std::to_string(robot.subject) + ", odometry record " + std::to_string(k + 1);
    if (!std::isfinite(record.time) || !std::isfinite(record.v) || !std::isfinite(record.w)) {
      return ParseError{Error::kNonFiniteInput, file, 0, 0, where + ": a value is not finite"};
    }
    if (!commands.empty() && record.time < commands.back().time) {
      return ParseError{Error::kTimeOrder, file, 0, 0,
                        where + ": time " + std::to_string(record.time) + " is before the previous record's " +
                            std::to_string(commands.back().time)};
    }
    if (!commands.empty() && record.time == commands.back().time) {
      commands.back() = {record.time, record.v, record.w};
    } else {
      commands.push_back({record.time, record.v, record.w});
    }
  }
  return commands;
}

/// @brief The groundtruth pose at @p time: linear in position and along the shorter arc in heading
/// between the samples either side, wrapped to (-pi, pi]; a sample's own pose at its time.
/// O(log n) (std::lower_bound).
/// @pre @p groundtruth sorted by time (as readMrclamDataset() gives it)
/// @return nullopt outside the record, across a gap longer than @p max_gap [s] (Vicon dropouts; the
/// notes on MR.CLAM advise 0.25 s), or for a non-finite time
inline std::optional<Pose2d> interpolateGroundtruth(const std::vector<MrclamPose>& groundtruth, double time,
                                                    double max_gap = 0.25) {
  if (!std::isfinite(time) || groundtruth.empty()) return std::nullopt;
  const auto after = std::lower_bound(groundtruth.begin(), groundtruth.end(), time,
                                      [](const MrclamPose& pose, double t) { return pose.time < t; });
  if (after == groundtruth.end()) return std::nullopt;
  if (after->time == time) return Pose2d{after->x, after->y, wrapAngle(after->heading)};
  if (after == groundtruth.begin()) return std::nullopt;
  const MrclamPose& before = *std::prev(after);
  const double gap = after->time - before.time;
  if (!(gap <= max_gap)) return std::nullopt;
  const double f = (time - before.time) / gap;
  return Pose2d{before.x + f * (after->x - before.x), before.y + f * (after->y - before.y),
                wrapAngle(before.heading + f * wrapAngle(after->heading - before.heading))};
}

/// @brief Odometry samples of every robot (odometrySample()): consecutive windows of @p window [s]
/// from the later of its first groundtruth sample and first command to its last groundtruth sample,
/// each kept when the groundtruth interpolates at both ends (interpolateGroundtruth(), 0.25 s gaps);
/// truth = T_begin^-1 T_end of the groundtruth, odometry the commands dead-reckoned.
/// @return the samples, or mrclamVelocityCommands()' error; kTimeOrder for a window <= 0,
/// kNonFiniteInput for a non-finite one
inline Result<std::vector<OdometrySample<double>>, ParseError> mrclamOdometrySamples(const MrclamDataset& dataset,
                                                                                   double window = 1.0) {
  if (!std::isfinite(window)) return ParseError{Error::kNonFiniteInput, dataset.folder, 0, 0, "window is not finite"};
  if (!(window > 0.0)) return ParseError{Error::kTimeOrder, dataset.folder, 0, 0, "window must be positive"};
  std::vector<OdometrySample<double>> samples;
  for (const MrclamRobot& robot : dataset.robots) {
    const auto commands = mrclamVelocityCommands(robot);
    if (!commands) return commands.error();
    if (commands->empty() || robot.groundtruth.empty()) continue;
    const double first = std::max(robot.groundtruth.front().time, commands->front().time);
    const double last = robot.groundtruth.back().time;
    for (long k = 0;; ++k) {
      const double t_begin = first + static_cast<double>(k) * window;
      const double t_end = t_begin + window;
      if (t_end > last) break;
      const auto begin = interpolateGroundtruth(robot.groundtruth, t_begin);
      const auto end = interpolateGroundtruth(robot.groundtruth, t_end);
      if (!begin || !end) continue;
      const auto sample = odometrySample(*commands, t_begin, t_end, begin->inverse() * *end);
      if (sample) samples.push_back(*sample);
    }
  }
  return samples;
}

/// @brief fitOdometryNoise() of mrclamOdometrySamples(dataset, window).
/// @return the fitted noise, or the error of the samples (kTimeOrder, kNonFiniteInput; its message
/// from mrclamOdometrySamples()) or of the fit (kEmptyInput: too few samples)
inline Result<OdometryNoise<double>> fitMrclamOdometryNoise(const MrclamDataset& dataset, double window = 1.0,
                                                            const OdometryNoiseFitOptions& options = {}) {
  const auto samples = mrclamOdometrySamples(dataset, window);
  if (!samples) return samples.error().error;
  return fitOdometryNoise(*samples, options);
}

}  // namespace comap::io
