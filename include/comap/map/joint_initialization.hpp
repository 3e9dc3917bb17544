/// @file
/// The joint solver's initialization without guesses: the localized set grown from the robots that
/// see known landmarks, through the unknown landmarks they place and the sightings between robots.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/correspondence.hpp>
#include <comap/core/fusion.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/pose_estimate.hpp>
#include <comap/core/projection.hpp>
#include <comap/core/robust_pose_solver.hpp>
#include <comap/map/joint_problem.hpp>

#include <cmath>
#include <cstddef>
#include <vector>

namespace comap {

/// Where the growth left every robot and unknown landmark: the start of the joint solve.
template <typename Scalar> struct JointInitialization {
  std::vector<bool> localized;                    ///< per robot
  std::vector<Pose2<Scalar>> poses;               ///< per robot; meaningful where localized
  std::vector<Matrix3<Scalar>> pose_covariances;  ///< per robot; the initial solve's
  std::vector<bool> placed;                       ///< per unknown landmark (in id order)
  std::vector<MappedLandmark<Scalar>> placements;  ///< per unknown landmark, fused over its robots
};

namespace detail {

/// The correspondences robot @p r has at this stage of the growth: its known landmarks, the
/// unknown ones already placed (with their fused covariance), and the positions of the localized
/// robots it saw.
template <typename Scalar>
std::vector<Correspondence<Scalar>> growthCorrespondences(const JointProblem<Scalar>& problem,
                                                          const LandmarkIndex& landmark_index,
                                                          const JointInitialization<Scalar>& state, std::size_t r) {
  std::vector<Correspondence<Scalar>> correspondences;
  for (const auto& observation : problem.observations[r]) {
    if (const auto* known = problem.known.find(observation.id)) {
      correspondences.push_back(correspond(observation, *known));
    } else if (const std::size_t j = landmark_index.at(observation.id); state.placed[j]) {
      const auto& mapped = state.placements[j];
      correspondences.push_back({observation.id, observation.p_robot, observation.covariance, mapped.p_map, mapped.covariance});
    }
  }
  for (const auto& sighting : problem.sightings) {
    if (sighting.observer != r || !state.localized[sighting.target]) continue;
    correspondences.push_back({0, sighting.p_robot, sighting.covariance, state.poses[sighting.target].translation(),
                               state.pose_covariances[sighting.target].template topLeftCorner<2, 2>()});
  }
  return correspondences;
}

/// A robot seen by a localized one: the sighting gives its position, the first point it sees
/// (@p seen) its heading. @return false when no localized robot saw it (or the point is at it)
template <typename Scalar>
bool placeSightedRobot(const JointProblem<Scalar>& problem, const Correspondence<Scalar>& seen, std::size_t r,
                       JointInitialization<Scalar>& state) {
  for (const auto& sighting : problem.sightings) {
    if (sighting.target != r || !state.localized[sighting.observer]) continue;
    const Pose2<Scalar>& observer = state.poses[sighting.observer];
    const Vector2<Scalar> t = observer * sighting.p_robot;
    const Vector2<Scalar> to_point = seen.p_map - t;
    if (!(to_point.norm() > Scalar(0)) || !(seen.p_robot.norm() > Scalar(0))) continue;
    const Scalar heading = wrapAngle(std::atan2(to_point.y(), to_point.x()) - std::atan2(seen.p_robot.y(), seen.p_robot.x()));
    const Matrix2<Scalar> rotation = observer.rotation();
    Matrix3<Scalar> covariance = Matrix3<Scalar>::Zero();
    const Matrix2<Scalar> seen_in_map = congruence(rotation, sighting.covariance);  // R C R^T
    const Matrix3<Scalar>& observer_covariance = state.pose_covariances[sighting.observer];
    for (int a = 0; a < 2; ++a) {
      for (int b = 0; b < 2; ++b) covariance(a, b) = observer_covariance(a, b) + seen_in_map(a, b);
    }
    covariance(2, 2) = (covariance(0, 0) + covariance(1, 1) + seen.cov_robot.trace() + seen.cov_map.trace()) /
                       seen.p_robot.squaredNorm();
    state.localized[r] = true;
    state.poses[r] = Pose2<Scalar>{t.x(), t.y(), heading};
    state.pose_covariances[r] = covariance;
    return true;
  }
  return false;
}

/// Places every unknown landmark the localized robots see, fused over all of them (fuseMapped).
/// @return true when a landmark was placed for the first time
template <typename Scalar>
bool placeSeenLandmarks(const JointProblem<Scalar>& problem, const LandmarkIndex& landmark_index,
                        JointInitialization<Scalar>& state) {
  std::vector<std::vector<MappedLandmark<Scalar>>> placements(state.placed.size());
  for (std::size_t r = 0; r < problem.observations.size(); ++r) {
    if (!state.localized[r]) continue;
    PoseEstimate<Scalar> estimate;
    estimate.T_map_robot = state.poses[r];
    estimate.cov_pose = state.pose_covariances[r];
    for (const auto& observation : problem.observations[r]) {
      if (problem.known.contains(observation.id)) continue;
      placements[landmark_index.at(observation.id)].push_back(projectToMap(estimate, observation));
    }
  }
  bool newly_placed = false;
  for (std::size_t j = 0; j < placements.size(); ++j) {
    if (placements[j].empty()) continue;
    newly_placed = newly_placed || !state.placed[j];
    state.placed[j] = true;
    state.placements[j] = fuseMapped(placements[j]);
  }
  return newly_placed;
}

}  // namespace detail

/// @brief The growth initialization of solveJoint(): until nothing changes, every robot that sees
/// >= 2 known or already placed points (or localized robots), or one oriented known landmark, is
/// localized by solvePoseRobust(), a
/// robot that a localized one saw is placed there and turned towards a point it sees, and the
/// unknown landmarks the localized robots see are placed (fused). What stays unreached is left
/// unlocalized (never given a made-up value): a fleet in which no robot sees 2 known landmarks
/// stays so even where the whole problem would determine it. @p landmark_index holds the unknown
/// ids (id order).
template <typename Scalar>
JointInitialization<Scalar> initializeJoint(const JointProblem<Scalar>& problem, const LandmarkIndex& landmark_index,
                                            const RobustOptions<Scalar>& options) {
  const std::size_t robot_count = problem.observations.size();
  JointInitialization<Scalar> state;
  state.localized.assign(robot_count, false);
  state.poses.resize(robot_count);
  state.pose_covariances.assign(robot_count, Matrix3<Scalar>::Zero());
  state.placed.assign(landmark_index.size(), false);
  state.placements.resize(landmark_index.size());
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t r = 0; r < robot_count; ++r) {
      if (state.localized[r]) continue;
      const auto correspondences = detail::growthCorrespondences(problem, landmark_index, state, r);
      if (checkPoseCount(correspondences)) {
        const auto estimate = solvePoseRobust(correspondences, options);
        if (!estimate) continue;
        state.localized[r] = true;
        state.poses[r] = estimate->T_map_robot;
        state.pose_covariances[r] = estimate->cov_pose;
        changed = true;
      } else if (!correspondences.empty() && detail::placeSightedRobot(problem, correspondences.front(), r, state)) {
        changed = true;
      }
    }
    if (detail::placeSeenLandmarks(problem, landmark_index, state)) changed = true;
  }
  return state;
}

}  // namespace comap

#ifdef COMAP_MAP_INSTANCE
namespace comap {
COMAP_MAP_INSTANCE JointInitialization<float> initializeJoint(const JointProblem<float>&, const LandmarkIndex&, const RobustOptions<float>&);
COMAP_MAP_INSTANCE JointInitialization<double> initializeJoint(const JointProblem<double>&, const LandmarkIndex&, const RobustOptions<double>&);
}  // namespace comap
#endif
