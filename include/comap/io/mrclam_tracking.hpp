/// @file
/// MR.CLAM over the whole run: every robot's trajectory and the split's unknown landmarks by batch
/// smoothing (solveTrajectories) from the measurements and odometry, beside the per-robot EKF
/// baseline, both scored on a 10 Hz grid against the Vicon groundtruth.
#pragma once

#include <comap/core/odometry_chain.hpp>
#include <comap/io/mrclam.hpp>
#include <comap/io/mrclam_evaluation.hpp>
#include <comap/io/mrclam_odometry.hpp>
#include <comap/map/ekf_localizer.hpp>
#include <comap/map/fixed_lag_smoother.hpp>
#include <comap/map/trajectory_solver.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace comap::io {

/// A dataset as a trajectory problem: the split's known landmarks (survey covariance), each
/// robot's camera frames (the measurements of one timestamp; landmark barcodes as observations
/// through `noise`, robot barcodes as sightings) and its odometry chain from the velocity commands.
struct MrclamTrajectoryProblem {
  TrajectoryProblem<double> problem;
  std::vector<std::vector<VelocityCommand>> commands;  ///< per robot, as carried out (the responses given; as logged without)
  int unknown_barcodes = 0;     ///< measurements of barcodes that belong to no subject
  int repeated_sightings = 0;   ///< a subject twice in one frame: the first kept
};

/// @brief The trajectory problem of @p dataset for @p split (see MrclamTrajectoryProblem).
/// Odometry from each robot's commands as @p responses says it carries them out.
/// @return mrclamVelocityCommands()'s errors, and odometryChainFromCommands()'s naming the odometry file
inline Result<MrclamTrajectoryProblem, ParseError> mrclamTrajectoryProblem(const MrclamDataset& dataset, MrclamSplit split,
                                                               const RangeBearingNoise<double>& noise,
                                                               const OdometryNoise<double>& odometry_noise,
                                                               const MrclamCommandResponses& responses = {}) {
  MrclamTrajectoryProblem out;
  RangeBearingNoise<double> widened = noise;
  widened.bearing_sigma = std::hypot(noise.bearing_sigma, noise.bearing_common_sigma);
  for (const auto& landmark : dataset.landmarks) {
    if (!isKnownInSplit(landmark.subject, split)) continue;
    Matrix2<double> covariance = Matrix2<double>::Zero();
    covariance.diagonal() << landmark.sigma_x * landmark.sigma_x, landmark.sigma_y * landmark.sigma_y;
    if (!(covariance(0, 0) > 0.0 && covariance(1, 1) > 0.0)) covariance.setZero();
    (void)out.problem.known.add(landmark.subject, {landmark.x, landmark.y}, covariance);
  }
  std::map<int, std::size_t> index_of_subject;
  for (std::size_t r = 0; r < dataset.robots.size(); ++r) index_of_subject[dataset.robots[r].subject] = r;
  for (std::size_t r = 0; r < dataset.robots.size(); ++r) {
    const MrclamRobot& robot = dataset.robots[r];
    RobotRun<double> run;
    for (std::size_t m = 0; m < robot.measurements.size();) {
      const double time = robot.measurements[m].time;
      ObservationFrame<double> frame{time, {}};
      std::vector<int> seen;
      for (; m < robot.measurements.size() && robot.measurements[m].time == time; ++m) {
        const MrclamMeasurement& measurement = robot.measurements[m];
        const auto subject = dataset.subject_of_barcode.find(measurement.barcode);
        if (subject == dataset.subject_of_barcode.end()) {
          ++out.unknown_barcodes;
          continue;
        }
        if (std::find(seen.begin(), seen.end(), subject->second) != seen.end()) {
          ++out.repeated_sightings;
          continue;
        }
        seen.push_back(subject->second);
        // The frame-common bearing error is folded into each sighting's. Its correlation within a
        // frame is not modelled: exact for a frame of one sighting, and with two (MR.CLAM rarely
        // has more) the frame's heading is credited with a little more information than it has.
        const Observation<double> observation = widened.observe(subject->second, measurement.range, measurement.bearing);
        if (const auto target = index_of_subject.find(subject->second); target != index_of_subject.end()) {
          out.problem.sightings.push_back({time, r, target->second, observation.p_robot, observation.covariance});
        } else {
          frame.observations.push_back(observation);
        }
      }
      if (!frame.observations.empty()) run.frames.push_back(std::move(frame));
    }
    auto commands = mrclamVelocityCommands(robot, responseOf(responses, r));
    if (!commands) return commands.error();
    const double end = robot.measurements.empty() ? 0.0 : std::max(robot.measurements.back().time, commands->empty() ? 0.0 : commands->back().time);
    auto chain = odometryChainFromCommands(*commands, end, odometry_noise);
    if (!chain) {
      return ParseError{chain.error(), "Robot" + std::to_string(robot.subject) + "_Odometry.dat", 0, 0,
                        std::string("odometry: ") + toString(chain.error())};
    }
    run.odometry = std::move(*chain);
    out.commands.push_back(std::move(*commands));
    out.problem.robots.push_back(std::move(run));
  }
  return out;
}

/// The spread of the sighting biases: for each robot and landmark that @p use_landmark accepts,
/// seen in 5 snapshots or more, the median range and bearing errors against the groundtruth (a
/// bias that repeats from frame to frame); out, their robust sigmas (1.4826 median absolute
/// deviation from 0) [m], [rad]. Both 0 when fewer than 3 pairs qualify.
template <typename UseLandmark>
std::pair<double, double> calibrateMrclamSightingBiases(const MrclamDataset& dataset, UseLandmark use_landmark) {
  const auto landmark_by_subject = detail::landmarksBySubject(dataset);
  std::map<std::pair<int, int>, std::pair<std::vector<double>, std::vector<double>>> errors;
  for (const auto& snapshot : mrclamAllSnapshots(dataset)) {
    for (const auto& sighting : snapshot.landmarks) {
      const auto found = landmark_by_subject.find(sighting.subject);
      if (found == landmark_by_subject.end() || !use_landmark(sighting.subject)) continue;
      const double dx = found->second->x - snapshot.truth.x, dy = found->second->y - snapshot.truth.y;
      auto& pair = errors[{snapshot.robot, sighting.subject}];
      pair.first.push_back(sighting.range - std::hypot(dx, dy));
      pair.second.push_back(wrapAngle(sighting.bearing - (std::atan2(dy, dx) - snapshot.truth.heading)));
    }
  }
  std::vector<double> range_biases, bearing_biases;
  for (auto& entry : errors) {
    if (entry.second.first.size() < 5) continue;
    range_biases.push_back(std::abs(comap::detail::medianInPlace(entry.second.first)));
    bearing_biases.push_back(std::abs(comap::detail::medianInPlace(entry.second.second)));
  }
  if (range_biases.size() < 3) return {0.0, 0.0};
  return {1.4826 * comap::detail::medianInPlace(range_biases), 1.4826 * comap::detail::medianInPlace(bearing_biases)};
}

/// How the sighting errors of a dataset repeat over time (TrajectoryOptions::error_correlation_time
/// and common_bearing_correlation).
struct MrclamErrorCorrelation {
  double time = 0.0;            ///< tau [s]: the range errors' integrated autocorrelation over rho(0+)
  double common_bearing = 0.0;  ///< the bearing correlation between landmarks over that within one
  int pairs = 0;                ///< robot and landmark pairs with 10 sightings or more
};

/// @brief The correlation of the sighting errors against the groundtruth (interpolated at each
/// measurement), for the landmarks @p use_landmark accepts: each robot and landmark's range and
/// bearing errors less their median (the bias the solver models apart; errors over 0.5 m or 0.3 rad
/// left out), correlated in lag bins [0, 0.3, 1, 3, 10, 30) s. tau = sum over bins of rho_k
/// width_k / rho_0 (negative rho as 0), the integrated autocorrelation of an exp(-|dt| / tau)
/// correlation; common_bearing = the same sum for bearing pairs of different landmarks of one robot
/// over that of one landmark, bins below 10 s, clamped to [0, 1]. Both 0 (white) with fewer than
/// 3 pairs, or when no two sightings of a pair are within 0.3 s (a camera that slow cannot tell).
template <typename UseLandmark>
MrclamErrorCorrelation calibrateMrclamErrorCorrelation(const MrclamDataset& dataset, UseLandmark use_landmark) {
  const auto landmark_by_subject = detail::landmarksBySubject(dataset);
  constexpr int kBins = 5;
  constexpr double kEdges[kBins + 1] = {0.0, 0.3, 1.0, 3.0, 10.0, 30.0};
  struct Sums {
    double product = 0.0, square = 0.0;
    void add(double a, double b) { product += a * b, square += 0.5 * (a * a + b * b); }
    double correlation() const { return square > 0.0 ? std::max(product / square, 0.0) : 0.0; }
  };
  Sums range[kBins], bearing[kBins], common[kBins];
  struct SightingError {
    double time, range, bearing;
    int subject;
  };
  MrclamErrorCorrelation out;
  for (const MrclamRobot& robot : dataset.robots) {
    std::map<int, std::vector<SightingError>> by_landmark;
    for (const auto& measurement : robot.measurements) {
      const auto subject = dataset.subject_of_barcode.find(measurement.barcode);
      if (subject == dataset.subject_of_barcode.end() || !use_landmark(subject->second)) continue;
      const auto landmark = landmark_by_subject.find(subject->second);
      const auto truth = interpolateGroundtruth(robot.groundtruth, measurement.time);
      if (landmark == landmark_by_subject.end() || !truth) continue;
      const double dx = landmark->second->x - truth->x, dy = landmark->second->y - truth->y;
      by_landmark[subject->second].push_back({measurement.time, measurement.range - std::hypot(dx, dy),
                                              wrapAngle(measurement.bearing - (std::atan2(dy, dx) - truth->heading)), subject->second});
    }
    std::vector<SightingError> all;
    for (auto& entry : by_landmark) {
      std::vector<SightingError>& errors = entry.second;
      if (errors.size() < 10) continue;
      ++out.pairs;
      std::vector<double> ranges, bearings;
      for (const auto& e : errors) ranges.push_back(e.range), bearings.push_back(e.bearing);
      const double range_median = comap::detail::medianInPlace(ranges), bearing_median = comap::detail::medianInPlace(bearings);
      std::vector<SightingError> kept;
      for (auto e : errors) {
        e.range -= range_median;
        e.bearing -= bearing_median;
        if (std::abs(e.range) <= 0.5 && std::abs(e.bearing) <= 0.3) kept.push_back(e);
      }
      // In time order whatever the dataset's (readMrclamDataset() refuses records out of order).
      std::stable_sort(kept.begin(), kept.end(), [](const SightingError& a, const SightingError& b) { return a.time < b.time; });
      for (std::size_t i = 0; i < kept.size(); ++i) {
        for (std::size_t j = i + 1; j < kept.size() && kept[j].time - kept[i].time < kEdges[kBins]; ++j) {
          const int bin = static_cast<int>(std::upper_bound(kEdges, kEdges + kBins + 1, kept[j].time - kept[i].time) - kEdges) - 1;
          range[bin].add(kept[i].range, kept[j].range);
          bearing[bin].add(kept[i].bearing, kept[j].bearing);
        }
      }
      all.insert(all.end(), kept.begin(), kept.end());
    }
    std::stable_sort(all.begin(), all.end(), [](const SightingError& a, const SightingError& b) { return a.time < b.time; });
    for (std::size_t i = 0; i < all.size(); ++i) {
      for (std::size_t j = i + 1; j < all.size() && all[j].time - all[i].time < kEdges[kBins - 1]; ++j) {
        if (all[j].subject == all[i].subject) continue;
        const int bin = static_cast<int>(std::upper_bound(kEdges, kEdges + kBins + 1, all[j].time - all[i].time) - kEdges) - 1;
        common[bin].add(all[i].bearing, all[j].bearing);
      }
    }
  }
  if (out.pairs < 3 || !(range[0].correlation() > 0.0)) return {0.0, 0.0, out.pairs};
  double range_integral = 0.0, bearing_integral = 0.0, common_integral = 0.0;
  for (int k = 0; k < kBins; ++k) {
    const double width = kEdges[k + 1] - kEdges[k];
    range_integral += range[k].correlation() * width;
    if (k + 1 < kBins) {
      bearing_integral += bearing[k].correlation() * width;
      common_integral += common[k].correlation() * width;
    }
  }
  out.time = range_integral / range[0].correlation();
  out.common_bearing = bearing_integral > 0.0 ? std::clamp(common_integral / bearing_integral, 0.0, 1.0) : 0.0;
  return out;
}

/// One method's scores over the 10 Hz grid (the CSV row of `comap-mrclam --track`).
struct MrclamTrackScore {
  std::string method;
  int robots = 0;                ///< robots with a first fix
  int samples = 0;               ///< grid samples scored (after each robot's first fix, groundtruth present)
  double localized_fraction = 0.0;  ///< of the samples after the first fix, those with an estimate
  double before_fix_fraction = 0.0; ///< grid samples with groundtruth before the robot's first fix
  double pos_rmse = 0.0, pos_median = 0.0, pos_p90 = 0.0;  ///< [m]
  double heading_median_deg = 0.0;
  double coverage95 = 0.0;  ///< truths inside the 95 % position ellipse (chi-square 2 dof 5.991)
  int map_mapped = 0, map_unknown = 0;
  double map_mean = 0.0;  ///< mean distance of the mapped unknown landmarks to the survey [m]
  bool scored = true;     ///< false without groundtruth: robots unscored
};

/// Options of trackMrclam().
struct MrclamTrackOptions {
  MrclamSplit split = MrclamSplit::kA;
  RangeBearingNoise<double> noise;         ///< the sightings' noise (calibrateMrclamNoise on the split's known)
  OdometryNoise<double> odometry_noise;    ///< fitMrclamOdometryNoise
  /// How each robot carries out its commands (fitMrclamCommandResponses; empty: as logged), robots
  /// in dataset order: the odometry of every method (batch, online, EKF) is dead-reckoned from them.
  MrclamCommandResponses command_responses;
  TrajectoryOptions<double> solver;
  double grid = 0.1;                       ///< scoring interval [s]
  double max_groundtruth_gap = 0.25;       ///< no sample across a longer groundtruth gap [s]
  bool ekf = true;                         ///< also run the per-robot EKF baseline
  bool online = false;                     ///< also replay the run through FixedLagSmoother (method `online`)
  double online_lag = 2.0;                 ///< its lag [s]
  double online_bias_memory = FixedLagOptions<double>{}.bias_memory;  ///< FixedLagOptions::bias_memory [s]
};

/// @brief MrclamTrackOptions for @p split with every noise model fitted on @p calibration (the
/// dataset itself, or another with --noise-from): the range-bearing noise on the split's known
/// landmarks (calibrateMrclamNoise), the odometry noise (fitMrclamOdometryNoise) and how its errors
/// repeat (mrclamOdometryRepeats), the sighting biases' spread (calibrateMrclamSightingBiases) and
/// how the sighting errors repeat over time (calibrateMrclamErrorCorrelation), all against its
/// groundtruth; with @p with_command_responses first how each robot carries out its commands
/// (fitMrclamCommandResponses), every odometry fit then on the commands as carried out.
/// @return the fits' errors (a dataset without groundtruth cannot calibrate: kEmptyInput)
inline Result<MrclamTrackOptions, ParseError> calibratedMrclamTrackOptions(const MrclamDataset& calibration, MrclamSplit split,
                                                                           bool with_command_responses = true) {
  MrclamTrackOptions options;
  options.split = split;
  const auto known = [split](int subject) { return isKnownInSplit(subject, split); };
  const auto noise = calibrateMrclamNoise(calibration, known);
  if (!noise) {
    return ParseError{noise.error(), calibration.folder, 0, 0,
                      std::string("cannot fit the range-bearing noise on the split's known landmarks: ") + toString(noise.error())};
  }
  options.noise = *noise;
  if (with_command_responses) {
    auto responses = fitMrclamCommandResponses(calibration);
    if (!responses) return responses.error();
    options.command_responses = std::move(*responses);
  }
  const auto odometry = fitMrclamOdometryNoise(calibration, 1.0, {}, options.command_responses);
  if (!odometry) {
    return ParseError{odometry.error(), calibration.folder, 0, 0,
                      std::string("cannot fit the odometry noise: ") + toString(odometry.error())};
  }
  options.odometry_noise = *odometry;
  const auto repeats = mrclamOdometryRepeats(calibration, *odometry, 1.0, 40.0, options.command_responses);
  if (!repeats) return repeats.error();
  options.solver.odometry_repeats = *repeats;
  const auto [range_bias, bearing_bias] = calibrateMrclamSightingBiases(calibration, known);
  options.solver.range_bias_sigma = range_bias;
  options.solver.bearing_bias_sigma = bearing_bias;
  const MrclamErrorCorrelation correlation = calibrateMrclamErrorCorrelation(calibration, known);
  options.solver.error_correlation_time = correlation.time;
  options.solver.common_bearing_correlation = correlation.common_bearing;
  return options;
}

/// The cost of an online replay (trackMrclam() with options.online), measured on this run's
/// machine: the add calls only, not the queries that score each sample.
struct MrclamOnlineCost {
  long updates = 0;                  ///< addOdometry, addFrame and addSighting calls
  long frame_updates = 0;            ///< of which frames and sightings
  double median_us = 0.0, p99_us = 0.0, max_us = 0.0;  ///< per update [us]
  double frame_median_us = 0.0, frame_p99_us = 0.0;    ///< per frame or sighting update [us]
  FixedLagStatistics statistics;     ///< what the smoother held at the end
};

/// What trackMrclam() produced: the solution, and the scores (comap's, then the online
/// smoother's when asked for, then the EKF's).
struct MrclamTracking {
  MrclamTrajectoryProblem problem;
  TrajectorySolution<double> solution;
  std::vector<MrclamTrackScore> scores;
  MrclamOnlineCost online;
};

namespace detail {

/// Accumulates the errors of estimates against groundtruth on the grid.
struct TrackScorer {
  std::vector<double> position, heading;
  int covered = 0, samples_after_fix = 0, samples_before_fix = 0;

  void add(const TimedPose<double>& estimate, const Pose2d& truth) {
    const Vector2<double> e(estimate.T_map_robot.x - truth.x, estimate.T_map_robot.y - truth.y);
    position.push_back(e.norm());
    heading.push_back(std::abs(wrapAngle(estimate.T_map_robot.heading - truth.heading)));
    const Eigen::Matrix2d cov = estimate.covariance.topLeftCorner<2, 2>();
    if (mahalanobisSquared(e, cov) <= 5.991464547107979) ++covered;
  }

  MrclamTrackScore score(std::string method, int robots) const {
    MrclamTrackScore s;
    s.method = std::move(method);
    s.robots = robots;
    s.samples = samples_after_fix;
    const int all = samples_after_fix + samples_before_fix;
    s.localized_fraction = samples_after_fix > 0 ? double(position.size()) / samples_after_fix : 0.0;
    s.before_fix_fraction = all > 0 ? double(samples_before_fix) / all : 0.0;
    double squared = 0.0;
    for (const double d : position) squared += d * d;
    s.pos_rmse = position.empty() ? std::nan("") : std::sqrt(squared / double(position.size()));
    s.pos_median = quantileOf(position, 0.5);
    s.pos_p90 = quantileOf(position, 0.9);
    s.heading_median_deg = quantileOf(heading, 0.5) * 180.0 / 3.14159265358979323846;
    s.coverage95 = position.empty() ? 0.0 : double(covered) / double(position.size());
    return s;
  }
};

/// The grid times of a robot's groundtruth: multiples of @p grid within its record.
inline std::vector<double> gridTimes(const std::vector<MrclamPose>& groundtruth, double grid) {
  std::vector<double> times;
  if (groundtruth.empty()) return times;
  for (double t = std::ceil(groundtruth.front().time / grid) * grid; t <= groundtruth.back().time; t += grid) times.push_back(t);
  return times;
}


}  // namespace detail

namespace detail {

/// The FixedLagSmoother of trackMrclam()'s online replay over @p problem: the solver's factors,
/// options.online_lag and online_bias_memory; @p names gets the robots' names, "0", "1", ...
inline Result<FixedLagSmoother<double>, ParseError> onlineSmootherFor(const MrclamDataset& dataset, const TrajectoryProblem<double>& problem,
                                                                      const MrclamTrackOptions& options, std::vector<std::string>& names) {
  names.clear();
  for (std::size_t r = 0; r < problem.robots.size(); ++r) names.push_back(std::to_string(r));
  FixedLagOptions<double> online;
  online.trajectory = options.solver;
  online.lag = options.online_lag;
  online.bias_memory = options.online_bias_memory;
  auto smoother = FixedLagSmoother<double>::make(problem.known, names, online);
  if (!smoother) return ParseError{smoother.error(), dataset.folder, 0, 0, std::string("online: ") + toString(smoother.error())};
  return std::move(*smoother);
}

/// The online replay of trackMrclam(): every measurement fed in the order it becomes available,
/// each (time, robot) of @p samples scored by poseAt() once everything up to its time was fed.
/// @return the final map, or the first update the smoother refused (an input error)
inline Result<std::vector<JointLandmark<double>>, ParseError> replayOnline(const MrclamDataset& dataset, const TrajectoryProblem<double>& problem,
                                                                    const MrclamTrackOptions& options,
                                                                    std::vector<std::pair<double, std::size_t>> samples, TrackScorer& scorer,
                                                                    MrclamOnlineCost& cost) {
  std::vector<std::string> names;
  auto smoother = onlineSmootherFor(dataset, problem, options, names);
  if (!smoother) return smoother.error();
  const std::vector<TrajectoryEvent> events = trajectoryEvents(problem);
  std::sort(samples.begin(), samples.end());
  std::vector<double> all, frames;
  all.reserve(events.size());
  std::size_t next = 0;
  const auto feed_until = [&](double time) -> Status {
    for (; next < events.size() && events[next].time <= time; ++next) {
      const auto start = std::chrono::steady_clock::now();
      const Status fed = feedEvent(*smoother, problem, events[next], names);
      const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
      if (!fed) return fed;
      all.push_back(us);
      if (events[next].kind != TrajectoryEvent::kOdometry) frames.push_back(us);
    }
    return {};
  };
  for (const auto& [time, robot] : samples) {
    if (const Status fed = feed_until(time); !fed) {
      return ParseError{fed.error(), dataset.folder, 0, 0, std::string("online: ") + toString(fed.error())};
    }
    const auto estimate = smoother->poseAt(names[robot], time);
    if (estimate) scorer.add(*estimate, *interpolateGroundtruth(dataset.robots[robot].groundtruth, time, options.max_groundtruth_gap));
  }
  if (const Status fed = feed_until(std::numeric_limits<double>::infinity()); !fed) {
    return ParseError{fed.error(), dataset.folder, 0, 0, std::string("online: ") + toString(fed.error())};
  }
  cost.updates = static_cast<long>(all.size());
  cost.frame_updates = static_cast<long>(frames.size());
  cost.median_us = quantileOf(all, 0.5);
  cost.p99_us = quantileOf(all, 0.99);
  cost.max_us = all.empty() ? 0.0 : *std::max_element(all.begin(), all.end());
  cost.frame_median_us = quantileOf(frames, 0.5);
  cost.frame_p99_us = quantileOf(frames, 0.99);
  cost.statistics = smoother->statistics();
  return smoother->landmarks();
}

}  // namespace detail

/// @brief Track and map MR.CLAM @p dataset: solveTrajectories() on mrclamTrajectoryProblem(), the
/// unknown landmarks scored against Landmark_Groundtruth.dat; each robot's poseAt() on the grid
/// scored against interpolateGroundtruth() (no sample across a gap over max_groundtruth_gap, none
/// before the robot's first fix: those counted in before_fix_fraction). With options.ekf the EKF
/// baseline (runEkf) runs per robot from comap's first fix of it (the fix, not the smoothed pose),
/// on the same frames, and is scored the same way. A robot without groundtruth is tracked and left
/// unscored.
/// @return mrclamTrajectoryProblem()'s errors, and solveTrajectories()'s naming the dataset folder
inline Result<MrclamTracking, ParseError> trackMrclam(const MrclamDataset& dataset, const MrclamTrackOptions& options = {}) {
  auto problem = mrclamTrajectoryProblem(dataset, options.split, options.noise, options.odometry_noise, options.command_responses);
  if (!problem) return problem.error();
  auto solution = solveTrajectories(problem->problem, options.solver);
  if (!solution) return ParseError{solution.error(), dataset.folder, 0, 0, std::string("tracking: ") + toString(solution.error())};
  MrclamTracking tracking{std::move(*problem), std::move(*solution), {}, {}};
  const auto& robots = tracking.solution.robots;
  detail::TrackScorer comap_scorer, ekf_scorer, online_scorer;
  std::vector<std::pair<double, std::size_t>> samples;  // every scored (time, robot), for the online replay
  int fixed = 0;
  bool any_truth = false;
  for (std::size_t r = 0; r < robots.size(); ++r) {
    const auto& groundtruth = dataset.robots[r].groundtruth;
    any_truth = any_truth || dataset.robots[r].has_groundtruth;
    if (!robots[r].status) continue;
    ++fixed;
    std::vector<double> times;
    for (const double t : detail::gridTimes(groundtruth, options.grid)) {
      if (!interpolateGroundtruth(groundtruth, t, options.max_groundtruth_gap)) continue;
      if (t < robots[r].first_fix_time) {
        ++comap_scorer.samples_before_fix;
        ++ekf_scorer.samples_before_fix;
        continue;
      }
      ++comap_scorer.samples_after_fix;
      ++ekf_scorer.samples_after_fix;
      times.push_back(t);
    }
    for (const double t : times) samples.emplace_back(t, r);
    for (const double t : times) {
      const auto estimate = poseAt(robots[r], tracking.problem.problem.robots[r].odometry, t);
      if (estimate) comap_scorer.add(*estimate, *interpolateGroundtruth(groundtruth, t, options.max_groundtruth_gap));
    }
    if (!options.ekf) continue;
    const auto ekf = runEkf(robots[r].first_fix, tracking.problem.commands[r], tracking.problem.problem.robots[r].frames,
                            tracking.problem.problem.known, options.odometry_noise, times);
    if (!ekf) continue;
    for (const auto& estimate : *ekf) {
      ekf_scorer.add(estimate, *interpolateGroundtruth(groundtruth, estimate.time, options.max_groundtruth_gap));
    }
  }
  std::vector<JointLandmark<double>> online_landmarks;
  if (options.online) {
    auto replayed = detail::replayOnline(dataset, tracking.problem.problem, options, samples, online_scorer, tracking.online);
    if (!replayed) return replayed.error();
    online_landmarks = std::move(*replayed);
    online_scorer.samples_after_fix = comap_scorer.samples_after_fix;
    online_scorer.samples_before_fix = comap_scorer.samples_before_fix;
  }
  // The map of the split's unknown landmarks against the survey.
  const auto map_score_of = [&](const std::vector<JointLandmark<double>>& mapped_landmarks) {
    MrclamTrackScore map_score;
    double error_sum = 0.0;
    for (const auto& landmark : dataset.landmarks) {
      if (isKnownInSplit(landmark.subject, options.split)) continue;
      ++map_score.map_unknown;
      for (const auto& mapped : mapped_landmarks) {
        if (mapped.id != landmark.subject || !mapped.determined) continue;
        ++map_score.map_mapped;
        error_sum += std::hypot(mapped.p_map.x() - landmark.x, mapped.p_map.y() - landmark.y);
      }
    }
    map_score.map_mean = map_score.map_mapped > 0 ? error_sum / map_score.map_mapped : std::nan("");
    return map_score;
  };
  const MrclamTrackScore map_score = map_score_of(tracking.solution.landmarks);
  const auto with_map = [&](MrclamTrackScore s, bool map, const MrclamTrackScore& mapped = MrclamTrackScore{}) {
    const MrclamTrackScore& source = mapped.map_unknown > 0 ? mapped : map_score;
    s.scored = any_truth;
    if (map) {
      s.map_mapped = source.map_mapped;
      s.map_unknown = source.map_unknown;
      s.map_mean = source.map_mean;
    } else {
      s.map_unknown = map_score.map_unknown;
      s.map_mean = std::nan("");
    }
    return s;
  };
  tracking.scores.push_back(with_map(comap_scorer.score("batch", fixed), true));
  if (options.online) tracking.scores.push_back(with_map(online_scorer.score("online", fixed), true, map_score_of(online_landmarks)));
  if (options.ekf) tracking.scores.push_back(with_map(ekf_scorer.score("ekf", fixed), false));
  return tracking;
}

/// What compareMrclamCausal() measured: position error medians over the same (time, robot) samples.
struct MrclamCausalComparison {
  int times = 0;    ///< times drawn
  int samples = 0;  ///< (time, robot) pairs where the truth and all three estimates exist
  double online_median = std::nan("");  ///< FixedLagSmoother, fed everything up to the time [m]
  double causal_median = std::nan("");  ///< solveTrajectories() on the data up to the time, read there [m]
  double batch_median = std::nan("");   ///< solveTrajectories() on the whole run [m]
};

/// @brief How close any causal estimate of the model can get: at @p times random times (uniform
/// over robot 1's groundtruth less its first and last 60 s, std::mt19937 seeded with @p seed), the
/// batch solved on the data up to the time and read there (the full-information estimate from the
/// same data: the best a causal estimator of the model can do), the online smoother (lag and
/// bias_memory from @p options) and the batch of the whole run, each scored against the groundtruth.
/// Costs one batch solve per time (about 1 s each on Dataset 7, Release).
/// @return mrclamTrajectoryProblem()'s and the solves' errors; kEmptyInput for times < 1 or a
/// robot 1 without 120 s of groundtruth
inline Result<MrclamCausalComparison, ParseError> compareMrclamCausal(const MrclamDataset& dataset, const MrclamTrackOptions& options,
                                                                       int times, unsigned seed = 1) {
  if (times < 1 || dataset.robots.empty() || dataset.robots[0].groundtruth.empty() ||
      dataset.robots[0].groundtruth.back().time - dataset.robots[0].groundtruth.front().time <= 120.0) {
    return ParseError{Error::kEmptyInput, dataset.folder, 0, 0, "the causal comparison needs times >= 1 and 120 s of robot 1's groundtruth"};
  }
  auto made = mrclamTrajectoryProblem(dataset, options.split, options.noise, options.odometry_noise, options.command_responses);
  if (!made) return made.error();
  const TrajectoryProblem<double>& full = made->problem;
  std::vector<std::string> names;
  auto smoother = detail::onlineSmootherFor(dataset, full, options, names);
  if (!smoother) return smoother.error();
  TrajectoryOptions<double> solver = options.solver;
  solver.marginals = false;
  const auto batch = solveTrajectories(full, solver);
  if (!batch) return ParseError{batch.error(), dataset.folder, 0, 0, std::string("tracking: ") + toString(batch.error())};
  std::mt19937 rng(seed);
  const double first = dataset.robots[0].groundtruth.front().time + 60.0, last = dataset.robots[0].groundtruth.back().time - 60.0;
  std::vector<double> at;
  at.reserve(static_cast<std::size_t>(times));
  for (int i = 0; i < times; ++i) at.push_back(std::uniform_real_distribution<double>(first, last)(rng));
  std::sort(at.begin(), at.end());
  const std::vector<TrajectoryEvent> events = trajectoryEvents(full);
  std::vector<double> online_errors, causal_errors, batch_errors;
  std::size_t next = 0;
  for (const double t : at) {
    for (; next < events.size() && events[next].time <= t; ++next) {
      if (const Status fed = feedEvent(*smoother, full, events[next], names); !fed) {
        return ParseError{fed.error(), dataset.folder, 0, 0, std::string("online: ") + toString(fed.error())};
      }
    }
    TrajectoryProblem<double> prefix;
    prefix.known = full.known;
    for (const auto& run : full.robots) {
      RobotRun<double> cut;
      for (const auto& frame : run.frames) {
        if (frame.time <= t) cut.frames.push_back(frame);
      }
      // Every increment up to t, the one under way at t cut there (its command was logged by then).
      std::vector<Odometry<double>> increments;
      for (const auto& o : run.odometry.increments()) {
        if (o.t_end <= t) {
          increments.push_back(o);
        } else if (o.t_begin < t) {
          increments.push_back(leadingFraction(o, (t - o.t_begin) / (o.t_end - o.t_begin)));
        }
      }
      auto chain = OdometryChain<double>::make(increments);
      if (!chain) return ParseError{chain.error(), dataset.folder, 0, 0, std::string("odometry: ") + toString(chain.error())};
      cut.odometry = std::move(*chain);
      prefix.robots.push_back(std::move(cut));
    }
    for (const auto& sighting : full.sightings) {
      if (sighting.time <= t) prefix.sightings.push_back(sighting);
    }
    const auto causal = solveTrajectories(prefix, solver);
    if (!causal) return ParseError{causal.error(), dataset.folder, 0, 0, std::string("causal: ") + toString(causal.error())};
    for (std::size_t r = 0; r < names.size(); ++r) {
      const auto truth = interpolateGroundtruth(dataset.robots[r].groundtruth, t, options.max_groundtruth_gap);
      const auto a = smoother->poseAt(names[r], t);
      const auto c = poseAt(causal->robots[r], prefix.robots[r].odometry, std::min(t, prefix.robots[r].odometry.endTime()));
      const auto b = poseAt(batch->robots[r], full.robots[r].odometry, t);
      if (!truth || !a || !c || !b) continue;
      online_errors.push_back(std::hypot(a->T_map_robot.x - truth->x, a->T_map_robot.y - truth->y));
      causal_errors.push_back(std::hypot(c->T_map_robot.x - truth->x, c->T_map_robot.y - truth->y));
      batch_errors.push_back(std::hypot(b->T_map_robot.x - truth->x, b->T_map_robot.y - truth->y));
    }
  }
  MrclamCausalComparison out;
  out.times = times;
  out.samples = static_cast<int>(online_errors.size());
  out.online_median = detail::quantileOf(online_errors, 0.5);
  out.causal_median = detail::quantileOf(causal_errors, 0.5);
  out.batch_median = detail::quantileOf(batch_errors, 0.5);
  return out;
}

}  // namespace comap::io
