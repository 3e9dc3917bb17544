/// @file
/// Correspondences: an observation matched to a known landmark, the input every pose solver takes.
#pragma once

#include <comap/core/known_landmarks.hpp>
#include <comap/core/observation.hpp>
#include <comap/core/result.hpp>
#include <comap/core/types.hpp>

#include <vector>

namespace comap {

/// A landmark seen at p_robot (covariance cov_robot) whose map position p_map (cov_map) is known.
/// Oriented when the landmark's yaw is known in the map (yaw_map) and was measured in the robot
/// frame (yaw_robot): then heading = yaw_map - yaw_robot + n, n of variance yaw_variance (the
/// measurement's plus the map yaw's), a direct measurement of the robot's heading.
template <typename Scalar> struct Correspondence {
  LandmarkId id = 0;
  Vector2<Scalar> p_robot = Vector2<Scalar>::Zero();
  Matrix2<Scalar> cov_robot = Matrix2<Scalar>::Identity();
  Vector2<Scalar> p_map = Vector2<Scalar>::Zero();
  Matrix2<Scalar> cov_map = Matrix2<Scalar>::Zero();
  bool oriented = false;
  Scalar yaw_robot = Scalar(0);     ///< [rad]
  Scalar yaw_map = Scalar(0);       ///< [rad]
  Scalar yaw_variance = Scalar(0);  ///< [rad^2], > 0 when oriented
};

/// @brief Usable by a solver: finite points, cov_robot positive definite, cov_map zero or
/// positive definite; when oriented, both yaws in [-pi, pi] and yaw_variance > 0 (checkYaw).
/// @return kNonFiniteInput, kInvalidCovariance or kBearingOutOfRange
template <typename Scalar> Status checkCorrespondence(const Correspondence<Scalar>& c) {
  if (!c.p_robot.allFinite() || !c.p_map.allFinite() || !c.cov_map.allFinite()) return Error::kNonFiniteInput;
  if (const Status valid = checkCovariance(c.cov_robot); !valid) return valid.error();
  if (!c.cov_map.isZero(Scalar(0))) {
    if (const Status valid = checkCovariance(c.cov_map); !valid) return valid.error();
  }
  if (c.oriented) {
    if (const Status valid = checkYaw(c.yaw_map, c.yaw_variance); !valid) return valid.error();
    return checkYaw(c.yaw_robot, c.yaw_variance);
  }
  return {};
}

/// @brief Do @p correspondences determine a pose: two landmarks, or one oriented?
/// @return kTooFewLandmarks when they do not
template <typename Scalar> Status checkPoseCount(const std::vector<Correspondence<Scalar>>& correspondences) {
  if (correspondences.size() >= 2) return {};
  if (correspondences.size() == 1 && correspondences.front().oriented) return {};
  return Error::kTooFewLandmarks;
}

/// Observations split by whether their id is a known landmark.
template <typename Scalar> struct Association {
  std::vector<Correspondence<Scalar>> known;   ///< in observation order
  std::vector<Observation<Scalar>> unknown;    ///< ids not in the known set, in observation order
};

/// @brief @p observation matched to @p landmark; oriented when both are (yaw_variance: the sum
/// of theirs).
template <typename Scalar>
Correspondence<Scalar> correspond(const Observation<Scalar>& observation, const KnownLandmark<Scalar>& landmark) {
  Correspondence<Scalar> c{observation.id, observation.p_robot, observation.covariance, landmark.p_map, landmark.covariance};
  if (observation.oriented && landmark.oriented) {
    c.oriented = true;
    c.yaw_robot = observation.yaw;
    c.yaw_map = landmark.yaw;
    c.yaw_variance = observation.yaw_variance + landmark.yaw_variance;
  }
  return c;
}

/// @brief Match observations to known landmarks by id (correspond()).
template <typename Scalar>
Association<Scalar> associate(const KnownLandmarks<Scalar>& known, const std::vector<Observation<Scalar>>& observations) {
  Association<Scalar> association;
  for (const auto& observation : observations) {
    if (const auto* landmark = known.find(observation.id)) {
      association.known.push_back(correspond(observation, *landmark));
    } else {
      association.unknown.push_back(observation);
    }
  }
  return association;
}

}  // namespace comap
