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
template <typename Scalar> struct Correspondence {
  LandmarkId id = 0;
  Vector2<Scalar> p_robot = Vector2<Scalar>::Zero();
  Matrix2<Scalar> cov_robot = Matrix2<Scalar>::Identity();
  Vector2<Scalar> p_map = Vector2<Scalar>::Zero();
  Matrix2<Scalar> cov_map = Matrix2<Scalar>::Zero();
};

/// @brief Usable by a solver: finite points, cov_robot positive definite, cov_map zero or
/// positive definite. @return kNonFiniteInput or kInvalidCovariance
template <typename Scalar> Status checkCorrespondence(const Correspondence<Scalar>& c) {
  if (!c.p_robot.allFinite() || !c.p_map.allFinite() || !c.cov_map.allFinite()) return Error::kNonFiniteInput;
  if (const Status valid = checkCovariance(c.cov_robot); !valid) return valid.error();
  if (!c.cov_map.isZero(Scalar(0))) return checkCovariance(c.cov_map);
  return {};
}

/// Observations split by whether their id is a known landmark.
template <typename Scalar> struct Association {
  std::vector<Correspondence<Scalar>> known;   ///< in observation order
  std::vector<Observation<Scalar>> unknown;    ///< ids not in the known set, in observation order
};

/// @brief Match observations to known landmarks by id.
template <typename Scalar>
Association<Scalar> associate(const KnownLandmarks<Scalar>& known, const std::vector<Observation<Scalar>>& observations) {
  Association<Scalar> association;
  for (const auto& observation : observations) {
    if (const auto* landmark = known.find(observation.id)) {
      association.known.push_back(
          {observation.id, observation.p_robot, observation.covariance, landmark->p_map, landmark->covariance});
    } else {
      association.unknown.push_back(observation);
    }
  }
  return association;
}

}  // namespace comap
