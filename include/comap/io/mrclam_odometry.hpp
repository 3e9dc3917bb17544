/// @file
/// MR.CLAM as a moving-robot problem: each robot's odometry commands as VelocityCommands, its
/// groundtruth interpolated in time, and an OdometryNoise fitted from them.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/command_response.hpp>
#include <comap/core/odometry.hpp>
#include <comap/core/odometry_chain.hpp>
#include <comap/core/odometry_noise_fit.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/result.hpp>
#include <comap/io/csv.hpp>
#include <comap/io/mrclam.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace comap::io {

/// @brief A robot's RobotK_Odometry.dat records as held velocity commands, in their order.
/// Records at one time (the earlier held for no time) keep the last: in Dataset 7, times never go
/// backwards, but robots 2 to 5 have 4, 7, 7 and 11 pairs of records at one timestamp, 6 of them
/// differing in w (by at most 0.003 rad/s). Times that go backwards are never reordered here
/// (readMrclamDataset() refuses a record earlier than the one before it, kTimeOrder, so a robot it
/// read has none). With a @p response, the commands as the robot carried them out (respondedCommands()).
/// @return the commands (strictly increasing times, checkVelocityCommands() holds), or a ParseError
/// naming RobotK_Odometry.dat and the record: kTimeOrder (a time before the previous one),
/// kNonFiniteInput; checkCommandResponse()'s errors naming the robot
inline Result<std::vector<VelocityCommand>, ParseError> mrclamVelocityCommands(const MrclamRobot& robot,
                                                                               const CommandResponse& response = {}) {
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
  auto responded = respondedCommands(commands, response);
  if (!responded) {
    return ParseError{responded.error(), file, 0, 0, "robot " + std::to_string(robot.subject) + ": command response: " + toString(responded.error())};
  }
  return std::move(*responded);
}

/// Each robot's CommandResponse, in dataset order (fewer entries than robots, or none: the rest as
/// logged).
using MrclamCommandResponses = std::vector<CommandResponse>;

/// @brief Robot @p r's entry of @p responses, the identity past its end.
inline CommandResponse responseOf(const MrclamCommandResponses& responses, std::size_t r) {
  return r < responses.size() ? responses[r] : CommandResponse{};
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

namespace detail {

/// The groundtruth's motion over consecutive windows of @p window [s] from @p first, while they end
/// by its last sample: T_begin^-1 T_end (interpolateGroundtruth(), 0.25 s gaps), nullopt for a
/// window across a gap. @pre first finite, window > 0
inline std::vector<std::optional<MotionSpan>> groundtruthMotions(const std::vector<MrclamPose>& groundtruth, double first, double window) {
  std::vector<std::optional<MotionSpan>> spans;
  if (groundtruth.empty()) return spans;
  for (long k = 0;; ++k) {
    const double t_begin = first + static_cast<double>(k) * window, t_end = t_begin + window;
    if (!(t_end <= groundtruth.back().time)) break;
    const auto begin = interpolateGroundtruth(groundtruth, t_begin), end = interpolateGroundtruth(groundtruth, t_end);
    if (begin && end) {
      spans.emplace_back(MotionSpan{t_begin, t_end, begin->inverse() * *end});
    } else {
      spans.emplace_back();
    }
  }
  return spans;
}

}  // namespace detail

/// @brief Odometry samples of every robot (odometrySample()): consecutive windows of @p window [s]
/// from the later of its first groundtruth sample and first command to its last groundtruth sample,
/// each kept when the groundtruth interpolates at both ends (interpolateGroundtruth(), 0.25 s gaps);
/// truth = T_begin^-1 T_end of the groundtruth, odometry the commands dead-reckoned (as carried out by
/// @p responses).
/// @return the samples, or mrclamVelocityCommands()' error; kTimeOrder for a window <= 0,
/// kNonFiniteInput for a non-finite one
inline Result<std::vector<OdometrySample<double>>, ParseError> mrclamOdometrySamples(const MrclamDataset& dataset,
                                                                                   double window = 1.0,
                                                                                   const MrclamCommandResponses& responses = {}) {
  if (!std::isfinite(window)) return ParseError{Error::kNonFiniteInput, dataset.folder, 0, 0, "window is not finite"};
  if (!(window > 0.0)) return ParseError{Error::kTimeOrder, dataset.folder, 0, 0, "window must be positive"};
  std::vector<OdometrySample<double>> samples;
  for (std::size_t r = 0; r < dataset.robots.size(); ++r) {
    const MrclamRobot& robot = dataset.robots[r];
    const auto commands = mrclamVelocityCommands(robot, responseOf(responses, r));
    if (!commands) return commands.error();
    if (commands->empty() || robot.groundtruth.empty()) continue;
    const double first = std::max(robot.groundtruth.front().time, commands->front().time);
    for (const auto& span : detail::groundtruthMotions(robot.groundtruth, first, window)) {
      if (!span) continue;
      const auto sample = odometrySample(*commands, span->t_begin, span->t_end, span->truth);
      if (sample) samples.push_back(*sample);
    }
  }
  return samples;
}

/// @brief fitOdometryNoise() of mrclamOdometrySamples(dataset, window, responses).
/// @return the fitted noise, or the error of the samples (kTimeOrder, kNonFiniteInput; its message
/// from mrclamOdometrySamples()) or of the fit (kEmptyInput: too few samples)
inline Result<OdometryNoise<double>> fitMrclamOdometryNoise(const MrclamDataset& dataset, double window = 1.0,
                                                            const OdometryNoiseFitOptions& options = {},
                                                            const MrclamCommandResponses& responses = {}) {
  const auto samples = mrclamOdometrySamples(dataset, window, responses);
  if (!samples) return samples.error().error;
  return fitOdometryNoise(*samples, options);
}

/// @brief How @p dataset's odometry errors repeat (TrajectoryOptions::odometry_repeats): each
/// robot's commands dead-reckoned over consecutive windows of @p window [s] against its groundtruth
/// (interpolateGroundtruth(), 0.25 s gaps), each window's forward, lateral and turn errors divided
/// by @p noise's sigmas for it, winsorized at 4 robust sigmas (1.4826 times the median absolute
/// error; the tails are heavy); their autocorrelation rho_k between windows k apart (about zero,
/// not the mean: a constant odometry bias repeats too), k up to
/// @p max_lag / window; out, per component n = 1 + 2 sum_k rho_k (at least 1), the variance of a
/// long run's summed error over the white model's, summed by Geyer's initial positive sequence
/// ("Practical Markov chain Monte Carlo", Statistical Science 7(4), 1992). (1, 1, 1) with fewer than
/// 50 windows. The commands as carried out by @p responses.
/// @return the repeats, or mrclamVelocityCommands()'s error; kTimeOrder for a window or lag <= 0,
/// a window under 1 ms or a lag over 10^4 windows; kNonFiniteInput for a non-finite one
inline Result<Vector3<double>, ParseError> mrclamOdometryRepeats(const MrclamDataset& dataset, const OdometryNoise<double>& noise,
                                                                 double window = 1.0, double max_lag = 40.0,
                                                                 const MrclamCommandResponses& responses = {}) {
  if (!std::isfinite(window) || !std::isfinite(max_lag)) return ParseError{Error::kNonFiniteInput, dataset.folder, 0, 0, "window or lag is not finite"};
  if (!(window > 0.0) || !(max_lag > 0.0)) return ParseError{Error::kTimeOrder, dataset.folder, 0, 0, "window and lag must be positive"};
  if (window < 1e-3 || max_lag / window > 1e4) {
    return ParseError{Error::kTimeOrder, dataset.folder, 0, 0, "a window of at least 1 ms and a lag of at most 10^4 windows"};
  }
  // Per robot, the normalized errors of consecutive windows (nullopt where the groundtruth has a gap).
  std::vector<std::vector<std::optional<Vector3<double>>>> errors;
  for (std::size_t r = 0; r < dataset.robots.size(); ++r) {
    const MrclamRobot& robot = dataset.robots[r];
    const auto commands = mrclamVelocityCommands(robot, responseOf(responses, r));
    if (!commands) return commands.error();
    if (commands->empty() || robot.groundtruth.empty()) continue;
    const auto chain = odometryChainFromCommands(*commands, robot.groundtruth.back().time, noise);
    if (!chain) {
      return ParseError{chain.error(), "Robot" + std::to_string(robot.subject) + "_Odometry.dat", 0, 0,
                        std::string("odometry: ") + toString(chain.error())};
    }
    std::vector<std::optional<Vector3<double>>> run;
    const double first = std::max(robot.groundtruth.front().time, commands->front().time);
    for (const auto& span : detail::groundtruthMotions(robot.groundtruth, first, window)) {
      if (!span) {
        run.emplace_back();  // a gap in the groundtruth
        continue;
      }
      const auto odometry = chain->between(span->t_begin, span->t_end);
      if (!odometry) {
        run.emplace_back();
        continue;
      }
      const Pose2d& truth = span->truth;
      const Vector3<double> e(odometry->delta.x - truth.x, odometry->delta.y - truth.y, wrapAngle(odometry->delta.heading - truth.heading));
      run.emplace_back(e.cwiseQuotient(odometry->covariance.diagonal().cwiseSqrt()));
    }
    errors.push_back(std::move(run));
  }
  // Winsorize each component at 4 robust sigmas.
  Vector3<double> limit;
  std::size_t windows = 0;
  for (int c = 0; c < 3; ++c) {
    std::vector<double> magnitudes;
    for (const auto& run : errors) {
      for (const auto& e : run) {
        if (e) magnitudes.push_back(std::abs((*e)(c)));
      }
    }
    windows = magnitudes.size();
    if (windows < 50) return Vector3<double>(Vector3<double>::Ones());
    limit(c) = 4.0 * 1.4826 * comap::detail::medianInPlace(magnitudes);
  }
  const auto lags = static_cast<std::size_t>(std::floor(max_lag / window));
  std::vector<std::array<double, 3>> products(lags + 1, {0.0, 0.0, 0.0}), squares(lags + 1, {0.0, 0.0, 0.0});
  for (const auto& run : errors) {
    for (std::size_t i = 0; i < run.size(); ++i) {
      for (std::size_t k = 1; k <= lags && i + k < run.size(); ++k) {
        if (!run[i] || !run[i + k]) continue;
        const Vector3<double> a = run[i]->cwiseMax(-limit).cwiseMin(limit), b = run[i + k]->cwiseMax(-limit).cwiseMin(limit);
        for (int c = 0; c < 3; ++c) {
          products[k][static_cast<std::size_t>(c)] += a(c) * b(c);
          squares[k][static_cast<std::size_t>(c)] += 0.5 * (a(c) * a(c) + b(c) * b(c));
        }
      }
    }
  }
  // Geyer's initial positive sequence: n = -1 + 2 sum_m (rho_2m + rho_2m+1) while the pair sums
  // stay positive (rho_0 = 1), so that lags where the correlation is only noise add nothing.
  Vector3<double> repeats;
  for (std::size_t c = 0; c < 3; ++c) {
    const auto rho = [&](std::size_t k) { return k == 0 ? 1.0 : squares[k][c] > 0.0 ? products[k][c] / squares[k][c] : 0.0; };
    double sum = -1.0;
    for (std::size_t m = 0; 2 * m + 1 <= lags; ++m) {
      const double pair = rho(2 * m) + rho(2 * m + 1);
      if (!(pair > 0.0)) break;
      sum += 2.0 * pair;
    }
    repeats(static_cast<int>(c)) = std::max(sum, 1.0);
  }
  return repeats;
}

/// @brief Each robot's CommandResponse against its groundtruth: fitCommandResponse() of its logged
/// commands on consecutive spans of @p window [s] (0.5 s: short enough that the delay shows, long
/// enough that the groundtruth's noise averages) from its first command plus options.max_delay on,
/// each kept where the groundtruth interpolates at both ends (interpolateGroundtruth(), 0.25 s gaps). A robot without groundtruth or commands, or
/// with fewer than options.min_spans spans, is left as logged (the identity).
/// @return the responses in dataset order, or a ParseError naming the robot: mrclamVelocityCommands()'s
/// errors, fitCommandResponse()'s (kInvalidWeight: a scale the commands cannot explain; kTimeOrder:
/// bad options); kTimeOrder for a window under 1 ms, kNonFiniteInput for a non-finite one
inline Result<MrclamCommandResponses, ParseError> fitMrclamCommandResponses(const MrclamDataset& dataset, double window = 0.5,
                                                                            const CommandResponseFitOptions& options = {}) {
  if (!std::isfinite(window)) return ParseError{Error::kNonFiniteInput, dataset.folder, 0, 0, "window is not finite"};
  if (!(window >= 1e-3)) return ParseError{Error::kTimeOrder, dataset.folder, 0, 0, "window must be at least 1 ms"};
  MrclamCommandResponses responses;
  for (const MrclamRobot& robot : dataset.robots) {
    const auto commands = mrclamVelocityCommands(robot);
    if (!commands) return commands.error();
    if (commands->empty() || robot.groundtruth.empty() || !robot.has_groundtruth) {
      responses.emplace_back();
      continue;
    }
    // Every delay tried sees commands over the whole span.
    const double first = std::max(robot.groundtruth.front().time, commands->front().time + std::max(options.max_delay, 0.0));
    std::vector<MotionSpan> spans;
    for (const auto& span : detail::groundtruthMotions(robot.groundtruth, first, window)) {
      if (span) spans.push_back(*span);
    }
    if (spans.size() < static_cast<std::size_t>(std::max(options.min_spans, 1))) {
      responses.emplace_back();
      continue;
    }
    const auto fitted = fitCommandResponse(*commands, spans, options);
    if (!fitted) {
      return ParseError{fitted.error(), "Robot" + std::to_string(robot.subject) + "_Odometry.dat", 0, 0,
                        "robot " + std::to_string(robot.subject) + ": cannot fit its command response: " + toString(fitted.error())};
    }
    responses.push_back(*fitted);
  }
  return responses;
}

}  // namespace comap::io
