/// @file
/// MR.CLAM evaluation: localize every snapshot from the split's known landmarks, map and fuse the
/// unknown ones, and score both against the Vicon groundtruth; the noise calibration that feeds it.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/range_bearing_noise.hpp>
#include <comap/io/mrclam.hpp>
#include <comap/io/mrclam_snapshots.hpp>
#include <comap/map/map_solver.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace comap::io {

namespace detail {

/// The surveyed landmarks of @p dataset by subject number (pointers into dataset.landmarks).
inline std::map<int, const MrclamLandmark*> landmarksBySubject(const MrclamDataset& dataset) {
  std::map<int, const MrclamLandmark*> by_subject;
  for (const auto& landmark : dataset.landmarks) by_subject[landmark.subject] = &landmark;
  return by_subject;
}

}  // namespace detail

/// @brief The range and bearing errors of every landmark sighting in @p snapshots against the
/// groundtruth (true range and bearing from the snapshot's mean pose and the surveyed landmark),
/// for the landmarks @p use_landmark accepts; sightings of landmarks without groundtruth are skipped.
/// Each snapshot is one frame (RangeBearingResidual::frame is its index).
template <typename UseLandmark>
std::vector<RangeBearingResidual<double>> mrclamResiduals(const MrclamDataset& dataset,
                                                          const std::vector<MrclamSnapshot>& snapshots,
                                                          UseLandmark use_landmark) {
  const auto landmark_by_subject = detail::landmarksBySubject(dataset);
  std::vector<RangeBearingResidual<double>> residuals;
  for (std::size_t frame = 0; frame < snapshots.size(); ++frame) {
    const MrclamSnapshot& snapshot = snapshots[frame];
    for (const auto& sighting : snapshot.landmarks) {
      const auto found = landmark_by_subject.find(sighting.subject);
      if (found == landmark_by_subject.end() || !use_landmark(sighting.subject)) continue;
      const double dx = found->second->x - snapshot.truth.x;
      const double dy = found->second->y - snapshot.truth.y;
      const double true_range = std::hypot(dx, dy);
      const double true_bearing = std::atan2(dy, dx) - snapshot.truth.heading;
      residuals.push_back({true_range, sighting.range - true_range, wrapAngle(sighting.bearing - true_bearing),
                           static_cast<long>(frame)});
    }
  }
  return residuals;
}

/// The snapshots of every robot of @p dataset, robot by robot (mrclamSnapshots()).
inline std::vector<MrclamSnapshot> mrclamAllSnapshots(const MrclamDataset& dataset,
                                                      const MrclamSnapshotOptions& options = {}) {
  std::vector<MrclamSnapshot> all;
  for (std::size_t robot = 0; robot < dataset.robots.size(); ++robot) {
    auto snapshots = mrclamSnapshots(dataset, robot, options);
    all.insert(all.end(), snapshots.begin(), snapshots.end());
  }
  return all;
}

/// @brief fitRangeBearingNoise() over the snapshots of every robot of @p dataset and the landmarks
/// with groundtruth that @p use_landmark accepts (all by default): calibrate once on one dataset,
/// reuse the model on others. @return fitRangeBearingNoise()'s errors
template <typename UseLandmark>
Result<RangeBearingNoise<double>> calibrateMrclamNoise(const MrclamDataset& dataset, UseLandmark use_landmark,
                                                       const MrclamSnapshotOptions& snapshot_options = {},
                                                       const NoiseFitOptions& fit_options = {}) {
  return fitRangeBearingNoise(mrclamResiduals(dataset, mrclamAllSnapshots(dataset, snapshot_options), use_landmark),
                              fit_options);
}

/// @brief calibrateMrclamNoise() over every landmark with groundtruth.
inline Result<RangeBearingNoise<double>> calibrateMrclamNoise(const MrclamDataset& dataset) {
  return calibrateMrclamNoise(dataset, [](int) { return true; });
}

/// Options of evaluateMrclam().
struct MrclamEvaluationOptions {
  MrclamSplit split = MrclamSplit::kA;
  /// Solver, fusion gate and pose quality. Here by default: kRobust, scale_by_fit, and
  /// max_position_sigma 0.5 m; heading_jitter_sigma is replaced by noise.bearing_common_sigma.
  SharedMapOptions<double> map;
  RangeBearingNoise<double> noise;  ///< turns each sighting into an Observation
  MrclamSnapshotOptions snapshots;
  /// With PoseSolver::kJoint, a robot-to-robot sighting in one snapshot joins the seen robot's
  /// snapshot that overlaps it in time within this margin [s].
  double sighting_time_margin = 0.5;
  MrclamEvaluationOptions() {
    map.solver = PoseSolver::kRobust;
    map.scale_by_fit = true;
    map.max_position_sigma = 0.5;
  }
};

/// One snapshot's localization against its groundtruth.
struct MrclamPoseError {
  int robot = 0;
  double time = 0.0;          ///< the snapshot's first measurement [s]
  Pose2<double> truth;
  Pose2<double> estimate;
  double position_error = 0.0;  ///< [m]
  double heading_error = 0.0;   ///< |wrapped heading difference| [rad]
  /// (p - p_true)^T C^-1 (p - p_true) with C the estimate's 2x2 position covariance: the truth is
  /// inside the 95 % ellipse when this is at most 5.991 (chi-square, 2 degrees of freedom).
  double position_mahalanobis_squared = 0.0;
};

/// One fused unknown landmark against its survey.
struct MrclamLandmarkError {
  int subject = 0;
  Vector2<double> p_map = Vector2<double>::Zero();
  Matrix2<double> covariance = Matrix2<double>::Zero();
  Vector2<double> truth = Vector2<double>::Zero();
  double error = 0.0;       ///< |p_map - truth| [m]
  int placements = 0;       ///< snapshots that placed it
  int outliers = 0;         ///< placements the fusion left out
};

/// A fused map of the unknown landmarks.
struct MrclamMapError {
  std::vector<MrclamLandmarkError> landmarks;  ///< mapped unknown landmarks with groundtruth, by subject
  int unknown = 0;             ///< unknown landmarks of the split (with groundtruth)
  double mean_error = 0.0;     ///< over `landmarks` [m]; NaN when none is mapped
};

/// What evaluateMrclam() measured.
struct MrclamEvaluation {
  int snapshots = 0;            ///< all snapshots (at least min_landmarks landmarks in view)
  int with_two_known = 0;       ///< those seeing at least 2 known landmarks
  int localized = 0;            ///< those the solver localized
  std::vector<MrclamPoseError> poses;   ///< one per localized snapshot, in robot then time order
  double position_median = 0.0, position_p90 = 0.0;  ///< [m]; NaN when nothing was localized
  double heading_median = 0.0;  ///< [rad]
  double coverage95 = 0.0;      ///< fraction of `poses` inside their 95 % position ellipse
  MrclamMapError map;           ///< fused over all snapshots of all robots
  MrclamMapError robot1_map;    ///< fused over robot 1's snapshots alone
  int robot_sightings = 0;      ///< robot-to-robot sightings in the snapshots
  int tied_sightings = 0;       ///< of them, tied to the seen robot's snapshot (used by kJoint only)
  int unknown_barcodes = 0;     ///< measurements in the snapshots of barcodes without a subject
  /// The solved map of all snapshots: one robot per snapshot, named robotK@TIME.
  SharedMap<double> shared_map;
};

namespace detail {

/// The @p fraction quantile of @p values by the nearest-rank rule (sorted copy); NaN when empty.
inline double quantileOf(std::vector<double> values, double fraction) {
  if (values.empty()) return std::nan("");
  std::sort(values.begin(), values.end());
  const auto rank = static_cast<std::size_t>(std::ceil(fraction * static_cast<double>(values.size())));
  return values[std::min(values.size() - 1, rank == 0 ? 0 : rank - 1)];
}

/// A shared map of @p dataset's known landmarks (survey covariance) and one robot per snapshot.
inline SharedMap<double> mrclamSharedMap(const MrclamDataset& dataset, const std::vector<const MrclamSnapshot*>& snapshots,
                                         const MrclamEvaluationOptions& options) {
  SharedMap<double> map;
  for (const auto& landmark : dataset.landmarks) {
    if (!isKnownInSplit(landmark.subject, options.split)) continue;
    Matrix2<double> covariance = Matrix2<double>::Zero();
    covariance.diagonal() << landmark.sigma_x * landmark.sigma_x, landmark.sigma_y * landmark.sigma_y;
    if (!(covariance(0, 0) > 0.0 && covariance(1, 1) > 0.0)) covariance.setZero();
    (void)map.addKnownLandmark(landmark.subject, {landmark.x, landmark.y}, covariance);
  }
  std::vector<std::string> names;
  for (std::size_t k = 0; k < snapshots.size(); ++k) {
    std::vector<Observation<double>> observations;
    for (const auto& sighting : snapshots[k]->landmarks) {
      observations.push_back(options.noise.observe(sighting.subject, sighting.range, sighting.bearing));
    }
    char name[48];
    std::snprintf(name, sizeof name, "robot%d@%.3f", snapshots[k]->robot, snapshots[k]->begin);
    names.emplace_back(name);
    (void)map.addRobot(name, observations);
  }
  // A robot seen during a snapshot is tied to the seen robot's snapshot that overlaps it in time
  // (within sighting_time_margin): both stood still then, so the sighting joins their poses.
  for (std::size_t k = 0; k < snapshots.size(); ++k) {
    for (const auto& sighting : snapshots[k]->robots) {
      for (std::size_t m = 0; m < snapshots.size(); ++m) {
        const MrclamSnapshot& target = *snapshots[m];
        if (target.robot != sighting.subject || target.begin > snapshots[k]->end + options.sighting_time_margin ||
            target.end < snapshots[k]->begin - options.sighting_time_margin) {
          continue;
        }
        const Observation<double> seen = options.noise.observe(1, sighting.range, sighting.bearing);
        (void)map.addSighting(names[k], names[m], seen.p_robot, seen.covariance);
        break;
      }
    }
  }
  return map;
}

/// The solved map's unknown landmarks against the survey.
inline MrclamMapError mrclamMapError(const MrclamDataset& dataset, const SharedMap<double>& map, MrclamSplit split) {
  MrclamMapError result;
  const auto landmark_by_subject = landmarksBySubject(dataset);
  for (const auto& landmark : dataset.landmarks) {
    if (!isKnownInSplit(landmark.subject, split)) ++result.unknown;
  }
  double sum = 0.0;
  for (const auto& estimate : map.unknownLandmarks()) {
    const auto found = landmark_by_subject.find(static_cast<int>(estimate.id));
    if (found == landmark_by_subject.end()) continue;
    MrclamLandmarkError landmark;
    landmark.subject = found->first;
    landmark.p_map = estimate.p_map;
    landmark.covariance = estimate.covariance;
    landmark.truth = {found->second->x, found->second->y};
    landmark.error = (landmark.p_map - landmark.truth).norm();
    landmark.placements = static_cast<int>(estimate.placements.size());
    landmark.outliers = static_cast<int>(estimate.outliers.size());
    sum += landmark.error;
    result.landmarks.push_back(landmark);
  }
  result.mean_error = result.landmarks.empty() ? std::nan("") : sum / static_cast<double>(result.landmarks.size());
  return result;
}

}  // namespace detail

/// @brief Evaluate comap on @p dataset: every snapshot of every robot is one SharedMap robot
/// (sightings turned into observations by options.noise), localized from the split's known
/// landmarks with options.map.solver; the unknown landmarks are fused over all snapshots, and
/// again over robot 1's alone. With PoseSolver::kJoint all snapshots, unknown landmarks and
/// robot-to-robot sightings are one estimate. Poses and maps are scored against the groundtruth.
inline MrclamEvaluation evaluateMrclam(const MrclamDataset& dataset, const MrclamEvaluationOptions& options = {}) {
  MrclamEvaluation evaluation;
  const std::vector<MrclamSnapshot> snapshots = mrclamAllSnapshots(dataset, options.snapshots);
  std::vector<const MrclamSnapshot*> all, robot1;
  for (const auto& snapshot : snapshots) {
    all.push_back(&snapshot);
    if (snapshot.robot == 1) robot1.push_back(&snapshot);
    evaluation.robot_sightings += static_cast<int>(snapshot.robots.size());
    evaluation.unknown_barcodes += snapshot.unknown_barcodes;
    const auto known = std::count_if(snapshot.landmarks.begin(), snapshot.landmarks.end(),
                                     [&](const MrclamSighting& s) { return isKnownInSplit(s.subject, options.split); });
    if (known >= 2) ++evaluation.with_two_known;
  }
  evaluation.snapshots = static_cast<int>(snapshots.size());

  SharedMapOptions<double> map_options = options.map;
  map_options.heading_jitter_sigma = options.noise.bearing_common_sigma;
  evaluation.shared_map = detail::mrclamSharedMap(dataset, all, options);
  SharedMap<double>& map = evaluation.shared_map;
  evaluation.tied_sightings = static_cast<int>(map.sightings().size());
  map.solve(map_options);
  std::vector<double> position_errors, heading_errors;
  int inside = 0;
  for (std::size_t k = 0; k < snapshots.size(); ++k) {
    const auto& estimate = map.robots()[k].estimate;
    if (!estimate) continue;
    MrclamPoseError pose;
    pose.robot = snapshots[k].robot;
    pose.time = snapshots[k].begin;
    pose.truth = snapshots[k].truth;
    pose.estimate = estimate->T_map_robot;
    const Vector2<double> difference = pose.estimate.translation() - pose.truth.translation();
    pose.position_error = difference.norm();
    pose.heading_error = std::abs(wrapAngle(pose.estimate.heading - pose.truth.heading));
    const Matrix2<double> position_covariance = estimate->cov_pose.topLeftCorner<2, 2>();
    pose.position_mahalanobis_squared = mahalanobisSquared(difference, position_covariance);
    if (pose.position_mahalanobis_squared <= chiSquare2Quantile(0.95)) ++inside;
    position_errors.push_back(pose.position_error);
    heading_errors.push_back(pose.heading_error);
    evaluation.poses.push_back(pose);
  }
  evaluation.localized = static_cast<int>(evaluation.poses.size());
  evaluation.position_median = detail::quantileOf(position_errors, 0.5);
  evaluation.position_p90 = detail::quantileOf(position_errors, 0.9);
  evaluation.heading_median = detail::quantileOf(heading_errors, 0.5);
  evaluation.coverage95 = evaluation.poses.empty() ? std::nan("") : static_cast<double>(inside) / evaluation.localized;
  evaluation.map = detail::mrclamMapError(dataset, map, options.split);

  SharedMap<double> robot1_map = detail::mrclamSharedMap(dataset, robot1, options);
  robot1_map.solve(map_options);
  evaluation.robot1_map = detail::mrclamMapError(dataset, robot1_map, options.split);
  return evaluation;
}

}  // namespace comap::io
