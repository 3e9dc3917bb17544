/// @file
/// Batch smoothing of moving robots: every robot's keyframe poses over the whole run and the
/// unknown landmarks in one sparse robust least-squares problem (a pose graph with landmark and
/// sighting factors; Dellaert and Kaess, "Square Root SAM", IJRR 25(12), 2006), with marginal
/// covariances from one factorization (SparseInverse). solveTrajectories() runs named stages:
/// check, keyframes, initialize (first fix, forward pass), iterate, marginals.
#pragma once

#include <comap/core/correspondence.hpp>
#include <comap/core/fit_test.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/map_centre.hpp>
#include <comap/core/measurement.hpp>
#include <comap/core/odometry.hpp>
#include <comap/core/robust_pose_solver.hpp>
#include <comap/map/sparse_inverse.hpp>
#include <comap/map/trajectory_problem.hpp>

#include <Eigen/Cholesky>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>
#include <memory>
#include <utility>
#include <vector>

namespace comap {

namespace detail {

/// @return kNonFiniteInput, kTimeOrder (frames not in strictly increasing time), the frames'
/// checkObservationList() errors, kUnknownRobot (a sighting of or by a robot not in the problem),
/// kInvalidId (a robot sighting itself), kInvalidCovariance
template <typename Scalar> Status checkTrajectoryProblem(const TrajectoryProblem<Scalar>& problem) {
  for (const auto& run : problem.robots) {
    for (std::size_t k = 0; k < run.frames.size(); ++k) {
      if (!std::isfinite(run.frames[k].time)) return Error::kNonFiniteInput;
      if (k > 0 && !(run.frames[k].time > run.frames[k - 1].time)) return Error::kTimeOrder;
      if (const Status valid = checkObservationList(run.frames[k].observations); !valid) return valid.error();
    }
  }
  for (const auto& sighting : problem.sightings) {
    if (!std::isfinite(sighting.time) || !sighting.p_robot.allFinite()) return Error::kNonFiniteInput;
    if (sighting.observer >= problem.robots.size() || sighting.target >= problem.robots.size()) return Error::kUnknownRobot;
    if (sighting.observer == sighting.target) return Error::kInvalidId;
    if (const Status valid = checkCovariance(sighting.covariance); !valid) return valid.error();
  }
  return {};
}

/// One robot's keyframes while solving (double, map coordinates relative to the centre).
struct TrackKeyframe {
  double time = 0.0;
  int frame = -1;      ///< index of the observation frame at this time, -1 for none
  bool linked = false;  ///< odometry ties it to the previous keyframe
  Odometry<double> odometry;  ///< from the previous keyframe, when linked
  Pose2d pose;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
};

/// @brief A fix at frame @p k: the pose its known landmarks give, with those of the earlier frames
/// within @p window seconds that odometry ties to it carried into its frame (p_k = R_D^T (p_j - t_D),
/// D the odometry from t_j to t_k, covariance R_D^T C_j R_D + J C_D J^T), by solvePoseRobust(); so a
/// robot that never sees two known landmarks at once is fixed by two seen one after the other.
/// @return kTooFewLandmarks (fewer than 2 distinct known landmarks), solvePoseRobust()'s errors
inline Result<PoseEstimate<double>> frameFix(const KnownLandmarks<double>& known, const std::vector<ObservationFrame<double>>& frames,
                                             std::size_t k, const OdometryChain<double>& odometry, double window,
                                             const RobustOptions<double>& options) {
  std::vector<Correspondence<double>> correspondences = associate(known, frames[k].observations).known;
  for (std::size_t j = k; j-- > 0 && frames[k].time - frames[j].time <= window;) {
    const auto motion = odometry.between(frames[j].time, frames[k].time);
    if (!motion) break;
    const Pose2d& d = motion->delta;
    const Eigen::Matrix2d r = d.rotation();
    for (auto c : associate(known, frames[j].observations).known) {
      const Vector2<double> offset = c.p_robot - d.translation();
      Eigen::Matrix<double, 2, 3> jacobian;
      jacobian.leftCols<2>() = -r.transpose();
      jacobian.col(2) = Vector2<double>(-std::sin(d.heading) * offset.x() + std::cos(d.heading) * offset.y(),
                                        -std::cos(d.heading) * offset.x() - std::sin(d.heading) * offset.y());
      c.p_robot = r.transpose() * offset;
      c.cov_robot = r.transpose() * c.cov_robot * r + jacobian * motion->covariance * jacobian.transpose();
      c.oriented = false;  // carried as a point: a yaw would need the motion's heading and its variance
      correspondences.push_back(c);
    }
  }
  std::vector<LandmarkId> ids;
  ids.reserve(correspondences.size());
  for (const auto& c : correspondences) ids.push_back(c.id);
  std::sort(ids.begin(), ids.end());
  if (std::unique(ids.begin(), ids.end()) - ids.begin() < 2) return Error::kTooFewLandmarks;
  return solvePoseRobust(correspondences, options);
}

/// The Kalman update of a pose prior (@p pose, @p covariance) by one observation of the known
/// point @p p_map (Thrun et al., Table 7.2 in Cartesian form): skipped beyond @p gate.
/// @return whether the observation passed the gate
inline bool updateWithPoint(Pose2d& pose, Eigen::Matrix3d& covariance, const Vector2<double>& p_map, const Eigen::Matrix2d& cov_map,
                            const Observation<double>& observation, double gate) {
  const PointResidual<double> residual = pointResidual(pose, p_map, observation.p_robot);
  const Eigen::Matrix2d noise = pointResidualCovariance(pose, observation.covariance, cov_map);
  const Eigen::Matrix<double, 2, 3>& h = residual.d_pose;
  const Eigen::Matrix2d innovation = h * covariance * h.transpose() + noise;
  if (mahalanobisSquared(residual.error, innovation) > gate) return false;
  const Eigen::Matrix<double, 3, 2> gain = covariance * h.transpose() * innovation.inverse();
  const Eigen::Vector3d step = -gain * residual.error;
  pose = {pose.x + step(0), pose.y + step(1), wrapAngle(pose.heading + step(2))};
  const Eigen::Matrix3d a = Eigen::Matrix3d::Identity() - gain * h;
  covariance = a * covariance * a.transpose() + gain * noise * gain.transpose();  // Joseph form
  return true;
}

/// Pose a * delta and its covariance J_a P J_a^T + J_d C J_d^T (composeOdometry()'s Jacobians).
inline void predictWith(Pose2d& pose, Eigen::Matrix3d& covariance, const Odometry<double>& odometry) {
  Odometry<double> state{0.0, 0.0, pose, covariance};
  state = composeOdometry(state, odometry);
  pose = state.delta;
  covariance = state.covariance;
}

/// Whitening of a 3x3 covariance: A with A^T A = C^-1 (the inverse of its Cholesky factor); zero
/// rows where C is not positive definite.
inline Eigen::Matrix3d informationSqrt3(const Eigen::Matrix3d& covariance) {
  const Eigen::LLT<Eigen::Matrix3d> llt(covariance);
  if (llt.info() != Eigen::Success) return Eigen::Matrix3d::Zero();
  return llt.matrixL().solve(Eigen::Matrix3d::Identity());
}

/// n_i = sum_j exp(-|t_i - t_j| / tau) for @p times in increasing order, in O(n): the forward sums
/// f_i = 1 + exp(-(t_i - t_i-1) / tau) f_i-1 and the backward ones alike, n_i = f_i + b_i - 1.
inline std::vector<double> effectiveRepeats(const std::vector<double>& times, double tau) {
  const std::size_t n = times.size();
  std::vector<double> forward(n, 1.0), backward(n, 1.0), repeats(n, 1.0);
  if (n == 0) return repeats;
  for (std::size_t i = 1; i < n; ++i) forward[i] = 1.0 + std::exp(-(times[i] - times[i - 1]) / tau) * forward[i - 1];
  for (std::size_t i = n - 1; i-- > 0;) backward[i] = 1.0 + std::exp(-(times[i + 1] - times[i]) / tau) * backward[i + 1];
  for (std::size_t i = 0; i < n; ++i) repeats[i] = forward[i] + backward[i] - 1.0;
  return repeats;
}

/// @p covariance of a sighting at @p p_robot with its range variance times repeats(0) and its
/// bearing variance times repeats(1): Q S Q^T C Q S Q^T, Q = [u, u_perp] along the sighting,
/// S = diag(sqrt(repeats)) (positive definite when C is).
inline Eigen::Matrix2d repeatedCovariance(const Eigen::Matrix2d& covariance, const Vector2<double>& p_robot,
                                          const Eigen::Vector2d& repeats) {
  const double range = p_robot.norm();
  const Vector2<double> u = range > 0.0 ? Vector2<double>(p_robot / range) : Vector2<double>(1.0, 0.0);
  Eigen::Matrix2d q;
  q << u.x(), -u.y(), u.y(), u.x();
  const Eigen::Matrix2d m = q * repeats.cwiseSqrt().asDiagonal() * q.transpose();
  return m * covariance * m;
}

/// Huber IRLS weight of a whitened residual norm s for scale k: 1 within k, k / s beyond; and the
/// loss s^2 or 2 k s - k^2.
inline std::pair<double, double> huber(double squared, double scale) {
  if (!(squared > scale * scale)) return {1.0, squared};
  const double s = std::sqrt(squared);
  return {scale / s, 2.0 * scale * s - scale * scale};
}

}  // namespace detail

/// @brief Every robot's trajectory and the unknown landmarks, by robust batch smoothing:
/// minimizes sum rho(|z|) over the observation factors (whitenedPointResidual() of a keyframe
/// against a known landmark, an unknown landmark variable, or another robot's keyframe at the
/// sighting's time) and the odometry factors between consecutive keyframes (odometryResidual()
/// whitened by the composed odometry covariance), Huber losses, by Levenberg-Marquardt on a sparse
/// LDL^T with AMD ordering. A robot's trajectory begins at its first fix (a frame whose known
/// landmarks give a pose alone) and continues while odometry ties its keyframes; after an odometry
/// gap it waits for the next fix. What it was before is reported (frames_before_fix), never guessed.
/// The initial point is a forward pass: odometry prediction and gated Kalman updates by the known
/// landmarks; unknown landmarks start at the median of their projections.
/// @return checkTrajectoryProblem()'s errors; for the options kTimeOrder (keyframe_interval <= 0,
/// error_correlation_time < 0), kNonFiniteInput, kInvalidWeight (odometry_repeats <= 0,
/// common_bearing_correlation outside [0, 1]); kNoConvergence when the sparse factorization fails,
/// kInvalidCovariance for a composed odometry covariance that is not positive definite; singular
/// marginals are reported in TrajectorySolution::marginals
template <typename Scalar>
Result<TrajectorySolution<Scalar>> solveTrajectories(const TrajectoryProblem<Scalar>& problem,
                                                     const TrajectoryOptions<Scalar>& options = {}) {
  using detail::TrackKeyframe;
  if (const Status valid = detail::checkTrajectoryProblem(problem); !valid) return valid.error();
  if (!(options.keyframe_interval > 0.0) || !std::isfinite(options.keyframe_interval)) return Error::kTimeOrder;
  if (!std::isfinite(options.error_correlation_time)) return Error::kNonFiniteInput;
  if (options.error_correlation_time < 0.0) return Error::kTimeOrder;
  if (!options.odometry_repeats.allFinite()) return Error::kNonFiniteInput;
  if (!(options.odometry_repeats.minCoeff() > Scalar(0))) return Error::kInvalidWeight;
  if (!(options.common_bearing_correlation >= Scalar(0) && options.common_bearing_correlation <= Scalar(1))) {
    return std::isfinite(double(options.common_bearing_correlation)) ? Error::kInvalidWeight : Error::kNonFiniteInput;
  }

  // Everything in double, relative to the known landmarks' centroid.
  std::vector<Vector2<double>> known_points;
  known_points.reserve(problem.known.size());
  for (const auto& landmark : problem.known.all()) known_points.push_back(landmark.p_map.template cast<double>());
  const MapCentre<double> centre = MapCentre<double>::centroidOf(known_points);
  KnownLandmarks<double> known;
  for (const auto& landmark : problem.known.all()) {
    (void)known.add(landmark.id, centre.toLocal(landmark.p_map.template cast<double>()), landmark.covariance.template cast<double>());
  }
  const std::size_t robots = problem.robots.size();
  std::vector<std::vector<ObservationFrame<double>>> frames(robots);
  std::vector<OdometryChain<double>> chains(robots);
  for (std::size_t r = 0; r < robots; ++r) {
    for (const auto& frame : problem.robots[r].frames) {
      ObservationFrame<double> copy{frame.time, {}};
      copy.observations.reserve(frame.observations.size());
      for (const auto& observation : frame.observations) copy.observations.push_back(observation.template cast<double>());
      frames[r].push_back(std::move(copy));
    }
    std::vector<Odometry<double>> increments;
    increments.reserve(problem.robots[r].odometry.increments().size());
    for (const auto& o : problem.robots[r].odometry.increments()) {
      increments.push_back({o.t_begin, o.t_end, o.delta.template cast<double>(), o.covariance.template cast<double>()});
    }
    chains[r] = *OdometryChain<double>::make(std::move(increments));  // checked in Scalar already
  }
  std::vector<std::vector<double>> sighting_times(robots);
  for (const auto& sighting : problem.sightings) {
    sighting_times[sighting.observer].push_back(sighting.time);
    sighting_times[sighting.target].push_back(sighting.time);
  }
  RobustOptions<double> fix_options;
  fix_options.gate_probability = double(options.fix.gate_probability);
  fix_options.max_exhaustive_pairs = options.fix.max_exhaustive_pairs;
  fix_options.sampled_pairs = options.fix.sampled_pairs;
  fix_options.confidence = options.fix.confidence;
  fix_options.seed = options.fix.seed;
  fix_options.min_consensus = options.fix.min_consensus;
  const double gate = -2.0 * std::log(1.0 - options.initialization_gate_probability);
  const double reset_gate = chiSquareQuantile(3, options.initialization_gate_probability);

  // Stage: keyframes and the forward pass, robot by robot.
  TrajectorySolution<Scalar> solution;
  solution.robots.resize(robots);
  std::vector<std::vector<TrackKeyframe>> tracks(robots);
  for (std::size_t r = 0; r < robots; ++r) {
    RobotTrajectory<Scalar>& out = solution.robots[r];
    // Event times: the frames (with their index) and the sightings, in time order.
    std::vector<std::pair<double, int>> events;
    events.reserve(frames[r].size() + sighting_times[r].size());
    for (std::size_t k = 0; k < frames[r].size(); ++k) events.emplace_back(frames[r][k].time, static_cast<int>(k));
    for (double t : sighting_times[r]) events.emplace_back(t, -1);
    std::sort(events.begin(), events.end());
    std::vector<TrackKeyframe>& track = tracks[r];
    bool fixed_once = false;
    for (std::size_t e = 0; e < events.size(); ++e) {
      const double time = events[e].first;
      int frame = events[e].second;
      // A frame and sightings at one time are one keyframe (the frame sorts after the -1s).
      while (e + 1 < events.size() && events[e + 1].first == time) frame = std::max(frame, events[++e].second);
      const bool reachable = !track.empty() && chains[r].covers(track.back().time, time);
      if (!reachable) {
        // Not tied to the past: a new start needs a fix from this frame alone.
        Result<PoseEstimate<double>> fix = frame >= 0 ? detail::frameFix(known, frames[r], static_cast<std::size_t>(frame), chains[r],
                                                                         options.fix_window, fix_options)
                                                       : Result<PoseEstimate<double>>(Error::kTooFewLandmarks);
        if (!fix) {
          if (frame >= 0) ++(fixed_once ? out.frames_unlinked : out.frames_before_fix);
          continue;
        }
        if (!fixed_once) {
          out.first_fix_time = time;
          out.first_fix.time = time;
          out.first_fix.T_map_robot = centre.toMap(fix->T_map_robot).template cast<Scalar>();
          out.first_fix.covariance = fix->cov_pose.template cast<Scalar>();
        }
        fixed_once = true;
        TrackKeyframe keyframe;
        keyframe.time = time;
        keyframe.frame = frame;
        keyframe.pose = fix->T_map_robot;
        keyframe.covariance = fix->cov_pose;
        track.push_back(keyframe);
        continue;
      }
      // Fill keyframes so that no two linked ones are more than keyframe_interval apart.
      const double last = track.back().time;
      const int fill = static_cast<int>(std::ceil((time - last) / options.keyframe_interval - 1e-9)) - 1;
      for (int f = 1; f <= fill + 1; ++f) {
        TrackKeyframe keyframe;
        keyframe.time = f <= fill ? last + (time - last) * f / (fill + 1) : time;
        keyframe.frame = f <= fill ? -1 : frame;
        keyframe.linked = true;
        keyframe.odometry = *chains[r].between(track.back().time, keyframe.time);
        keyframe.pose = track.back().pose;
        keyframe.covariance = track.back().covariance;
        detail::predictWith(keyframe.pose, keyframe.covariance, keyframe.odometry);
        if (keyframe.frame >= 0) {
          int rejected = 0;
          for (const auto& observation : frames[r][static_cast<std::size_t>(keyframe.frame)].observations) {
            if (const auto* landmark = known.find(observation.id)) {
              rejected += detail::updateWithPoint(keyframe.pose, keyframe.covariance, landmark->p_map, landmark->covariance,
                                                  observation, gate) ? 0 : 1;
            }
          }
          // Lost: the known landmarks disagree with the prediction. A fix from the frames alone
          // that disagrees too re-anchors the forward pass (the smoother then weighs it all).
          if (rejected > 0) {
            const auto fix = detail::frameFix(known, frames[r], static_cast<std::size_t>(keyframe.frame), chains[r],
                                              options.fix_window, fix_options);
            if (fix) {
              const Eigen::Vector3d difference(fix->T_map_robot.x - keyframe.pose.x, fix->T_map_robot.y - keyframe.pose.y,
                                               wrapAngle(fix->T_map_robot.heading - keyframe.pose.heading));
              const Eigen::Matrix3d sum = fix->cov_pose + keyframe.covariance;
              if (difference.dot(sum.ldlt().solve(difference)) > reset_gate) {
                keyframe.pose = fix->T_map_robot;
                keyframe.covariance = fix->cov_pose;
              }
            }
          }
        }
        track.push_back(keyframe);
      }
    }
    // Fill on past the last event while odometry goes on, so the end of the run is estimated too.
    if (!track.empty()) {
      const auto& increments = chains[r].increments();
      double end = track.back().time;
      for (const auto& o : increments) {
        if (o.t_end > end && chains[r].covers(track.back().time, o.t_end)) end = o.t_end;
      }
      while (end - track.back().time > 1e-9) {
        TrackKeyframe keyframe;
        keyframe.time = std::min(end, track.back().time + options.keyframe_interval);
        keyframe.linked = true;
        keyframe.odometry = *chains[r].between(track.back().time, keyframe.time);
        keyframe.pose = track.back().pose;
        keyframe.covariance = track.back().covariance;
        detail::predictWith(keyframe.pose, keyframe.covariance, keyframe.odometry);
        track.push_back(keyframe);
      }
    }
    for (const auto& keyframe : track) out.frames_used += keyframe.frame >= 0 ? 1 : 0;
    if (!track.empty()) out.status = Status{};
  }

  // Stage: variables. Poses 3 each, robot by robot; then the unknown landmarks seen from keyframes.
  std::vector<std::vector<int>> offsets(robots);
  int variables = 0;
  for (std::size_t r = 0; r < robots; ++r) {
    for (std::size_t k = 0; k < tracks[r].size(); ++k) {
      offsets[r].push_back(variables);
      variables += 3;
    }
  }
  std::map<LandmarkId, std::vector<Vector2<double>>> projections;
  for (std::size_t r = 0; r < robots; ++r) {
    for (const auto& keyframe : tracks[r]) {
      if (keyframe.frame < 0) continue;
      for (const auto& observation : frames[r][static_cast<std::size_t>(keyframe.frame)].observations) {
        if (!known.contains(observation.id)) projections[observation.id].push_back(keyframe.pose * observation.p_robot);
      }
    }
  }
  std::vector<LandmarkId> landmark_ids;
  std::map<LandmarkId, int> landmark_offset;
  std::vector<Vector2<double>> landmark_points;
  for (const auto& entry : projections) {
    const LandmarkId id = entry.first;
    const std::vector<Vector2<double>>& points = entry.second;  // not a structured binding: the lambda reads it
    const auto median = [&](int axis) {
      std::vector<double> values;
      values.reserve(points.size());
      for (const auto& p : points) values.push_back(p(axis));
      std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2), values.end());
      return values[values.size() / 2];
    };
    landmark_ids.push_back(id);
    landmark_offset[id] = variables;
    landmark_points.emplace_back(median(0), median(1));
    variables += 2;
  }
  // Sighting biases: one (range, bearing) pair per robot and landmark it saw, when asked for.
  std::map<std::pair<std::size_t, LandmarkId>, int> bias_offset;
  const bool with_biases = options.range_bias_sigma > Scalar(0) || options.bearing_bias_sigma > Scalar(0);
  const Eigen::Vector2d bias_sigma(std::max(double(options.range_bias_sigma), 1e-6), std::max(double(options.bearing_bias_sigma), 1e-6));
  if (with_biases) {
    for (std::size_t r = 0; r < robots; ++r) {
      for (const auto& keyframe : tracks[r]) {
        if (keyframe.frame < 0) continue;
        for (const auto& observation : frames[r][static_cast<std::size_t>(keyframe.frame)].observations) {
          if (bias_offset.emplace(std::make_pair(r, observation.id), variables).second) variables += 2;
        }
      }
    }
  }
  const auto bias_of = [&](std::size_t robot, LandmarkId id) {
    const auto found = bias_offset.find({robot, id});
    return found == bias_offset.end() ? -1 : found->second;
  };
  // Keyframe lookup by time, for sightings.
  const auto keyframe_at = [&](std::size_t robot, double time) -> int {
    const auto& track = tracks[robot];
    const auto found = std::lower_bound(track.begin(), track.end(), time,
                                        [](const TrackKeyframe& k, double t) { return k.time < t; });
    return found != track.end() && found->time == time ? static_cast<int>(found - track.begin()) : -1;
  };
  struct SightingFactor {
    std::size_t observer, target;
    int observer_keyframe, target_keyframe;
    Vector2<double> p_robot;
    Eigen::Matrix2d covariance;
  };
  std::vector<SightingFactor> sightings;
  for (const auto& s : problem.sightings) {
    const int a = keyframe_at(s.observer, s.time), b = keyframe_at(s.target, s.time);
    if (a < 0 || b < 0) continue;
    sightings.push_back({s.observer, s.target, a, b, s.p_robot.template cast<double>(), s.covariance.template cast<double>()});
  }
  // The marginals' repeats of each observation's error (error_correlation_time): (n_range,
  // n_bearing) per robot, frame and observation; n per sighting factor.
  std::vector<std::vector<std::vector<Eigen::Vector2d>>> observation_repeats(robots);
  std::vector<double> sighting_repeats(sightings.size(), 1.0);
  for (std::size_t r = 0; r < robots; ++r) {
    observation_repeats[r].resize(frames[r].size());
    for (std::size_t f = 0; f < frames[r].size(); ++f) {
      observation_repeats[r][f].assign(frames[r][f].observations.size(), Eigen::Vector2d::Ones());
    }
  }
  if (options.error_correlation_time > 0.0) {
    const double tau = options.error_correlation_time, common = double(options.common_bearing_correlation);
    for (std::size_t r = 0; r < robots; ++r) {
      // Frames are in time order, so each landmark's observations and all of them are too.
      std::map<LandmarkId, std::pair<std::vector<double>, std::vector<Eigen::Vector2d*>>> pairs;
      std::vector<double> all_times;
      std::vector<Eigen::Vector2d*> all;
      for (const auto& keyframe : tracks[r]) {
        if (keyframe.frame < 0) continue;
        const auto f = static_cast<std::size_t>(keyframe.frame);
        for (std::size_t o = 0; o < frames[r][f].observations.size(); ++o) {
          auto& pair = pairs[frames[r][f].observations[o].id];
          pair.first.push_back(keyframe.time);
          pair.second.push_back(&observation_repeats[r][f][o]);
          all_times.push_back(keyframe.time);
          all.push_back(&observation_repeats[r][f][o]);
        }
      }
      for (auto& entry : pairs) {
        const std::vector<double> repeats = detail::effectiveRepeats(entry.second.first, tau);
        for (std::size_t i = 0; i < repeats.size(); ++i) entry.second.second[i]->setConstant(repeats[i]);
      }
      if (common > 0.0) {  // the other landmarks' bearings at the robot's nearby times
        const std::vector<double> repeats = detail::effectiveRepeats(all_times, tau);
        for (std::size_t i = 0; i < repeats.size(); ++i) (*all[i])(1) += common * (repeats[i] - (*all[i])(1));
      }
    }
    std::map<std::pair<std::size_t, std::size_t>, std::vector<std::pair<double, std::size_t>>> pairs;
    for (std::size_t i = 0; i < sightings.size(); ++i) {
      const auto& s = sightings[i];
      pairs[{s.observer, s.target}].emplace_back(tracks[s.observer][static_cast<std::size_t>(s.observer_keyframe)].time, i);
    }
    for (auto& entry : pairs) {
      std::sort(entry.second.begin(), entry.second.end());
      std::vector<double> times;
      for (const auto& timed : entry.second) times.push_back(timed.first);
      const std::vector<double> repeats = detail::effectiveRepeats(times, tau);
      for (std::size_t i = 0; i < repeats.size(); ++i) sighting_repeats[entry.second[i].second] = repeats[i];
    }
  }
  // The odometry factors' whitening, fixed for the solve.
  // OdometryChain::make() admits only positive definite increments, so a composed one that is not
  // (rounding on a vanishing interval) is reported, never dropped.
  // The marginals' whitening takes the odometry's repeats (S C S, S = diag(sqrt(odometry_repeats))).
  std::vector<std::vector<Eigen::Matrix3d>> odometry_roots(robots), repeated_odometry_roots(robots);
  const Eigen::Vector3d odometry_repeats_sqrt = options.odometry_repeats.template cast<double>().cwiseSqrt();
  const bool odometry_repeated = options.odometry_repeats != Vector3<Scalar>::Ones();
  for (std::size_t r = 0; r < robots; ++r) {
    for (const auto& keyframe : tracks[r]) {
      odometry_roots[r].push_back(keyframe.linked ? detail::informationSqrt3(keyframe.odometry.covariance) : Eigen::Matrix3d::Zero());
      if (keyframe.linked && odometry_roots[r].back().isZero(0.0)) return Error::kInvalidCovariance;
      if (!odometry_repeated) continue;
      repeated_odometry_roots[r].push_back(
          keyframe.linked ? detail::informationSqrt3(odometry_repeats_sqrt.asDiagonal() * keyframe.odometry.covariance *
                                                     odometry_repeats_sqrt.asDiagonal())
                          : Eigen::Matrix3d::Zero());
    }
  }

  // The state as one vector.
  Eigen::VectorXd x(variables);
  for (std::size_t r = 0; r < robots; ++r) {
    for (std::size_t k = 0; k < tracks[r].size(); ++k) {
      const Pose2d& p = tracks[r][k].pose;
      x.segment<3>(offsets[r][k]) << p.x, p.y, p.heading;
    }
  }
  for (std::size_t l = 0; l < landmark_ids.size(); ++l) x.segment<2>(landmark_offset[landmark_ids[l]]) = landmark_points[l];
  for (const auto& entry : bias_offset) x.segment<2>(entry.second).setZero();
  const auto pose_of = [](const Eigen::VectorXd& state, int offset) {
    return Pose2d{state(offset), state(offset + 1), state(offset + 2)};
  };

  // Cost and, when asked, the IRLS normal equations.
  std::vector<Eigen::Triplet<double>> triplets;
  Eigen::VectorXd gradient(variables);
  const double k_obs = double(options.huber_scale), k_odo = double(options.odometry_huber_scale);
  int observation_factors = 0;
  const auto add_block = [&](int row, int col, const Eigen::MatrixXd& block) {
    for (int i = 0; i < block.rows(); ++i) {
      for (int j = 0; j < block.cols(); ++j) triplets.emplace_back(row + i, col + j, block(i, j));
    }
  };
  // build: the normal equations too; for_marginals: with each observation's share of its information.
  const auto evaluate = [&](const Eigen::VectorXd& state, bool build, bool for_marginals = false) {
    double cost = 0.0;
    observation_factors = 0;
    if (build) {
      triplets.clear();
      gradient.setZero();
    }
    // A 2-D point factor between pose `a` and the point variable at `point` (-1: the fixed p),
    // with the sighting biases at `bias` (-1: none): e = R^T (p - t) - l + [u, |l| u_perp] (b_r, b_b).
    const auto point_factor = [&](int a, int point, const Vector2<double>& p, const Eigen::Matrix2d& cov_map,
                                  const Vector2<double>& p_robot, const Eigen::Matrix2d& cov_robot, int bias,
                                  const Eigen::Vector2d& repeats) {
      const Pose2d pose = pose_of(state, a);
      const PointResidual<double> residual = pointResidual(pose, point >= 0 ? Vector2<double>(state.segment<2>(point)) : p, p_robot);
      Eigen::Matrix2d root = informationSqrt(pointResidualCovariance(pose, cov_robot, cov_map));
      WhitenedResidual<double> z = whiten(residual, root);
      Eigen::Matrix2d jb = Eigen::Matrix2d::Zero(), bias_jacobian = Eigen::Matrix2d::Zero();
      if (bias >= 0) {
        const double range = p_robot.norm();
        const Vector2<double> u = range > 0.0 ? Vector2<double>(p_robot / range) : Vector2<double>(1.0, 0.0);
        bias_jacobian << u.x(), -range * u.y(), u.y(), range * u.x();
        jb = root * bias_jacobian;
        z.z += jb * state.segment<2>(bias);
      }
      const auto [weight, loss] = detail::huber(z.z.squaredNorm(), k_obs);
      cost += loss;
      ++observation_factors;
      if (!build) return;
      if (for_marginals && repeats != Eigen::Vector2d::Ones()) {
        // The same factor with its range and bearing variances times their repeats.
        root = informationSqrt(pointResidualCovariance(pose, detail::repeatedCovariance(cov_robot, p_robot, repeats), cov_map));
        z = whiten(residual, root);
        if (bias >= 0) {
          jb = root * bias_jacobian;
          z.z += jb * state.segment<2>(bias);
        }
      }
      const Eigen::Matrix<double, 2, 3> jp = z.d_pose;
      add_block(a, a, weight * jp.transpose() * jp);
      gradient.segment<3>(a) += weight * jp.transpose() * z.z;
      if (point >= 0) {
        const Eigen::Matrix2d jl = z.d_point;
        add_block(point, point, weight * jl.transpose() * jl);
        const Eigen::Matrix<double, 3, 2> cross = weight * jp.transpose() * jl;
        add_block(a, point, cross);
        add_block(point, a, cross.transpose());
        gradient.segment<2>(point) += weight * jl.transpose() * z.z;
        if (bias >= 0) {
          const Eigen::Matrix2d lb = weight * jl.transpose() * jb;
          add_block(point, bias, lb);
          add_block(bias, point, lb.transpose());
        }
      }
      if (bias >= 0) {
        add_block(bias, bias, weight * jb.transpose() * jb);
        const Eigen::Matrix<double, 3, 2> pb = weight * jp.transpose() * jb;
        add_block(a, bias, pb);
        add_block(bias, a, pb.transpose());
        gradient.segment<2>(bias) += weight * jb.transpose() * z.z;
      }
    };
    // The biases' priors, N(0, diag(sigma_r^2, sigma_b^2)).
    for (const auto& entry : bias_offset) {
      const int b = entry.second;
      const Eigen::Vector2d z(state(b) / bias_sigma(0), state(b + 1) / bias_sigma(1));
      cost += z.squaredNorm();
      if (!build) continue;
      add_block(b, b, Eigen::Vector2d(1.0 / (bias_sigma(0) * bias_sigma(0)), 1.0 / (bias_sigma(1) * bias_sigma(1))).asDiagonal().toDenseMatrix());
      gradient(b) += z(0) / bias_sigma(0);
      gradient(b + 1) += z(1) / bias_sigma(1);
    }
    for (std::size_t r = 0; r < robots; ++r) {
      for (std::size_t k = 0; k < tracks[r].size(); ++k) {
        const TrackKeyframe& keyframe = tracks[r][k];
        const int a = offsets[r][k];
        if (keyframe.frame >= 0) {
          const auto f = static_cast<std::size_t>(keyframe.frame);
          for (std::size_t o = 0; o < frames[r][f].observations.size(); ++o) {
            const auto& observation = frames[r][f].observations[o];
            if (const auto* landmark = known.find(observation.id)) {
              point_factor(a, -1, landmark->p_map, landmark->covariance, observation.p_robot, observation.covariance,
                           bias_of(r, observation.id), observation_repeats[r][f][o]);
            } else {
              point_factor(a, landmark_offset.at(observation.id), Vector2<double>::Zero(), Eigen::Matrix2d::Zero(),
                           observation.p_robot, observation.covariance, bias_of(r, observation.id), observation_repeats[r][f][o]);
            }
          }
        }
        if (!keyframe.linked) continue;
        const int b = offsets[r][k - 1];
        const OdometryResidual<double> e = odometryResidual(pose_of(state, b), pose_of(state, a), keyframe.odometry);
        const Eigen::Vector3d white = odometry_roots[r][k] * e.error;
        const auto [weight, loss] = detail::huber(white.squaredNorm(), k_odo);
        cost += loss;
        if (!build) continue;
        const Eigen::Matrix3d& root = for_marginals && odometry_repeated ? repeated_odometry_roots[r][k] : odometry_roots[r][k];
        const Eigen::Vector3d z = root * e.error;
        const Eigen::Matrix3d ja = root * e.J_a, jb = root * e.J_b;
        add_block(b, b, weight * ja.transpose() * ja);
        add_block(a, a, weight * jb.transpose() * jb);
        const Eigen::Matrix3d cross = weight * ja.transpose() * jb;
        add_block(b, a, cross);
        add_block(a, b, cross.transpose());
        gradient.segment<3>(b) += weight * ja.transpose() * z;
        gradient.segment<3>(a) += weight * jb.transpose() * z;
      }
    }
    for (std::size_t i = 0; i < sightings.size(); ++i) {
      // The target robot's position is the point: its x, y variables.
      const SightingFactor& s = sightings[i];
      const int a = offsets[s.observer][static_cast<std::size_t>(s.observer_keyframe)];
      const int t = offsets[s.target][static_cast<std::size_t>(s.target_keyframe)];
      point_factor(a, t, Vector2<double>::Zero(), Eigen::Matrix2d::Zero(), s.p_robot, s.covariance, -1, Eigen::Vector2d::Constant(sighting_repeats[i]));
    }
    return cost;
  };

  // Stage: Levenberg-Marquardt.
  solution.variables = variables;
  double cost = evaluate(x, false);
  double lambda = 1e-4;
  bool converged = variables == 0;
  int iterations = 0;
  Eigen::SparseMatrix<double> hessian(variables, variables);
  SparseInverse::Factorization ldlt;
  bool analyzed = false;
  while (!converged && iterations < options.max_iterations) {
    ++iterations;
    evaluate(x, true);
    hessian.setFromTriplets(triplets.begin(), triplets.end());
    const Eigen::VectorXd diagonal = hessian.diagonal();
    bool improved = false;
    while (!improved && lambda < 1e12) {
      Eigen::SparseMatrix<double> damped = hessian;
      for (int i = 0; i < variables; ++i) damped.coeffRef(i, i) += lambda * std::max(diagonal(i), 1e-9);
      if (!analyzed) {
        ldlt.analyzePattern(damped);
        analyzed = true;
      }
      ldlt.factorize(damped);
      if (ldlt.info() != Eigen::Success) return Error::kNoConvergence;
      const Eigen::VectorXd step = ldlt.solve(-gradient);
      Eigen::VectorXd trial = x + step;
      for (std::size_t r = 0; r < robots; ++r) {
        for (const int offset : offsets[r]) trial(offset + 2) = wrapAngle(trial(offset + 2));
      }
      const double trial_cost = evaluate(trial, false);
      if (trial_cost < cost) {
        const double drop = (cost - trial_cost) / std::max(cost, 1e-300);
        x = trial;
        cost = trial_cost;
        lambda = std::max(lambda / 10.0, 1e-12);
        improved = true;
        if (drop < options.relative_cost_tolerance) converged = true;
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) converged = true;  // no damped step lowers the cost: a minimum to working precision
  }
  solution.cost = Scalar(cost);
  solution.iterations = iterations;
  solution.converged = converged;

  // Stage: marginals from the undamped information at the solution.
  std::vector<char> have_marginals(robots, 0);
  std::unique_ptr<SparseInverse> inverse;
  if (options.marginals && variables > 0) {
    evaluate(x, true, true);
    hessian.setFromTriplets(triplets.begin(), triplets.end());
    if (auto computed = sparseInverseOf(hessian)) {
      inverse = std::make_unique<SparseInverse>(std::move(*computed));
    } else {
      solution.marginals = Error::kDegenerateGeometry;
    }
  }
  for (std::size_t r = 0; r < robots; ++r) {
    RobotTrajectory<Scalar>& out = solution.robots[r];
    if (inverse) out.odometry_repeats = options.odometry_repeats;
    for (std::size_t k = 0; k < tracks[r].size(); ++k) {
      const int a = offsets[r][k];
      TimedPose<Scalar> pose;
      pose.time = tracks[r][k].time;
      pose.T_map_robot = centre.toMap(pose_of(x, a)).template cast<Scalar>();
      if (inverse) pose.covariance = inverse->block<3>(a, a).template cast<Scalar>();
      out.keyframes.push_back(pose);
      out.linked.push_back(tracks[r][k].linked ? 1 : 0);
      if (k + 1 < tracks[r].size()) {
        out.cross_covariance.push_back(inverse && tracks[r][k + 1].linked
                                           ? Matrix3<Scalar>(inverse->block<3>(a, a + 3).template cast<Scalar>())
                                           : Matrix3<Scalar>::Zero());
      }
    }
  }
  for (const LandmarkId id : landmark_ids) {
    JointLandmark<Scalar> landmark;
    landmark.id = id;
    const int l = landmark_offset[id];
    landmark.p_map = centre.toMap(Vector2<double>(x.segment<2>(l))).template cast<Scalar>();
    landmark.determined = true;
    landmark.component = 0;
    if (inverse) landmark.covariance = inverse->block<2>(l, l).template cast<Scalar>();
    solution.landmarks.push_back(landmark);
  }
  evaluate(x, false);
  solution.observation_factors = observation_factors - static_cast<int>(sightings.size());
  solution.sighting_factors = static_cast<int>(sightings.size());
  for (const auto& track : tracks) {
    for (const auto& keyframe : track) solution.odometry_factors += keyframe.linked ? 1 : 0;
  }
  return solution;
}

/// @brief The pose of a robot at @p time from its smoothed trajectory: a keyframe's own, or between
/// two keyframes a and b tied by odometry the pose x that best fits the odometry a -> time -> b
/// with a and b held, in covariance form (a Kalman update: x ~ a * d1 with P = J1^-1 C1 J1^-T,
/// then b = x * d2 as a measurement, S = J2 P J2^T + C2), so that a stiff piece (a robot standing
/// still, millimetres of variance) is never inverted; its covariance (I - K J2) P (I - K J2)^T +
/// K C2 K^T + G Sigma_ab G^T (Joseph form) with G the sensitivity of x to a and b and Sigma_ab
/// their joint marginal. After the last keyframe, dead reckoning from it. The odometry's
/// covariances count trajectory.odometry_repeats, as the marginals did.
/// @return kRobotNotLocalized (before the first keyframe, across an odometry gap, or past the
/// odometry), kNonFiniteInput
template <typename Scalar>
Result<TimedPose<Scalar>> poseAt(const RobotTrajectory<Scalar>& trajectory, const OdometryChain<Scalar>& odometry, double time) {
  if (!std::isfinite(time)) return Error::kNonFiniteInput;
  const auto& keyframes = trajectory.keyframes;
  if (keyframes.empty() || time < keyframes.front().time) return Error::kRobotNotLocalized;
  const auto after = std::upper_bound(keyframes.begin(), keyframes.end(), time,
                                      [](double t, const TimedPose<Scalar>& k) { return t < k.time; });
  const std::size_t a = static_cast<std::size_t>(after - keyframes.begin()) - 1;
  if (keyframes[a].time == time) return keyframes[a];
  const auto wide = [](const TimedPose<Scalar>& k) { return k.T_map_robot.template cast<double>(); };
  // The odometry's covariance with the repeats the marginals counted (S C S, S = diag(sqrt(n))).
  const Eigen::Vector3d repeats_sqrt = trajectory.odometry_repeats.template cast<double>().cwiseSqrt();
  const auto to_double = [&](const Odometry<Scalar>& o) {
    const Eigen::Matrix3d covariance = repeats_sqrt.asDiagonal() * o.covariance.template cast<double>() * repeats_sqrt.asDiagonal();
    return Odometry<double>{o.t_begin, o.t_end, o.delta.template cast<double>(), covariance};
  };
  const auto first = odometry.between(keyframes[a].time, time);
  if (!first) return Error::kRobotNotLocalized;
  const Odometry<double> d1 = to_double(*first);
  const Pose2d pose_a = wide(keyframes[a]);
  const Eigen::Matrix3d cov_a = keyframes[a].covariance.template cast<double>();
  TimedPose<Scalar> result;
  result.time = time;
  if (a + 1 == keyframes.size() || !trajectory.linked[a + 1]) {
    Pose2d pose = pose_a;
    Eigen::Matrix3d covariance = cov_a;
    detail::predictWith(pose, covariance, d1);
    result.T_map_robot = pose.template cast<Scalar>();
    result.covariance = covariance.template cast<Scalar>();
    return result;
  }
  const auto second = odometry.between(time, keyframes[a + 1].time);
  if (!second) return Error::kRobotNotLocalized;
  const Odometry<double> d2 = to_double(*second);
  const Pose2d pose_b = wide(keyframes[a + 1]);
  // x = pose + dx, dx ~ N(m, P) from a and d1; then 0 = e2 + J2a dx + n2 (b and d2) updates it.
  Pose2d pose = pose_a * d1.delta;
  Eigen::Matrix3d gain, p_prior, j2a;
  OdometryResidual<double> e1, e2;
  for (int pass = 0; pass < 3; ++pass) {  // each pass relinearizes at the previous estimate
    e1 = odometryResidual(pose_a, pose, d1);
    e2 = odometryResidual(pose, pose_b, d2);
    const Eigen::Matrix3d j1b_inverse = e1.J_b.transpose();  // J_b = blockdiag(R_a^T, 1), orthogonal
    p_prior = j1b_inverse * d1.covariance * j1b_inverse.transpose();
    j2a = e2.J_a;
    const Eigen::Matrix3d s = j2a * p_prior * j2a.transpose() + d2.covariance;
    gain = s.ldlt().solve(j2a * p_prior).transpose();  // K = P J2a^T S^-1 (S symmetric)
    const Eigen::Vector3d prior_mean = -j1b_inverse * e1.error;
    const Eigen::Vector3d step = prior_mean + gain * (-e2.error - j2a * prior_mean);
    pose = {pose.x + step(0), pose.y + step(1), wrapAngle(pose.heading + step(2))};
  }
  const Eigen::Matrix3d keep = Eigen::Matrix3d::Identity() - gain * j2a;
  Eigen::Matrix<double, 3, 6> g;
  g.leftCols<3>() = -keep * e1.J_b.transpose() * e1.J_a;
  g.rightCols<3>() = -gain * e2.J_b;
  Eigen::Matrix<double, 6, 6> joint;
  joint.topLeftCorner<3, 3>() = cov_a;
  joint.bottomRightCorner<3, 3>() = keyframes[a + 1].covariance.template cast<double>();
  joint.topRightCorner<3, 3>() = trajectory.cross_covariance[a].template cast<double>();
  joint.bottomLeftCorner<3, 3>() = joint.topRightCorner<3, 3>().transpose();
  // Joseph form: positive semi-definite by construction.
  Eigen::Matrix3d covariance = keep * p_prior * keep.transpose() + gain * d2.covariance * gain.transpose() + g * joint * g.transpose();
  covariance = (0.5 * (covariance + covariance.transpose())).eval();
  result.T_map_robot = pose.template cast<Scalar>();
  result.covariance = covariance.template cast<Scalar>();
  return result;
}

}  // namespace comap

#ifdef COMAP_MAP_INSTANCE
namespace comap {
COMAP_MAP_INSTANCE Result<TrajectorySolution<float>> solveTrajectories(const TrajectoryProblem<float>&, const TrajectoryOptions<float>&);
COMAP_MAP_INSTANCE Result<TrajectorySolution<double>> solveTrajectories(const TrajectoryProblem<double>&, const TrajectoryOptions<double>&);
COMAP_MAP_INSTANCE Result<TimedPose<float>> poseAt(const RobotTrajectory<float>&, const OdometryChain<float>&, double);
COMAP_MAP_INSTANCE Result<TimedPose<double>> poseAt(const RobotTrajectory<double>&, const OdometryChain<double>&, double);
}  // namespace comap
#endif
