/// @file
/// KnownLandmarks: the landmarks whose map position is known (surveyed, or mapped and promoted).
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/observation.hpp>
#include <comap/core/result.hpp>
#include <comap/core/types.hpp>

#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

namespace comap {

/// A landmark with a map position [m] and that position's covariance [m^2] (zero when surveyed);
/// an oriented one also with its yaw in the map [rad] (a tag on a wall: its normal's direction in
/// the floor plane) and that yaw's variance [rad^2] (zero when surveyed).
template <typename Scalar> struct KnownLandmark {
  LandmarkId id = 0;
  Vector2<Scalar> p_map = Vector2<Scalar>::Zero();
  Matrix2<Scalar> covariance = Matrix2<Scalar>::Zero();
  bool oriented = false;
  Scalar yaw = Scalar(0);
  Scalar yaw_variance = Scalar(0);
};

/// @brief Lookup from landmark id to map position, in insertion order; ids are unique.
template <typename Scalar> class KnownLandmarks {
 public:
  /// @brief Add a landmark.
  /// @param covariance zero for a surveyed mark, else symmetric positive definite
  /// @return kInvalidId (id 0: NAOqi's "no mark", never observed), kDuplicateId, kNonFiniteInput
  /// or kInvalidCovariance; nothing is added on error
  Status add(LandmarkId id, const Vector2<Scalar>& p_map, const Matrix2<Scalar>& covariance = Matrix2<Scalar>::Zero()) {
    return add(KnownLandmark<Scalar>{id, p_map, covariance});
  }

  /// @brief Add an oriented landmark: add() with its yaw in the map [rad] and that yaw's variance
  /// [rad^2] (zero for a surveyed one).
  /// @return add()'s errors, and checkYaw()'s (kBearingOutOfRange: |yaw| > pi)
  Status addOriented(LandmarkId id, const Vector2<Scalar>& p_map, Scalar yaw,
                     const Matrix2<Scalar>& covariance = Matrix2<Scalar>::Zero(), Scalar yaw_variance = Scalar(0)) {
    return add(KnownLandmark<Scalar>{id, p_map, covariance, true, yaw, yaw_variance});
  }

  /// @brief Add @p landmark, oriented or not. @return the errors of add() and addOriented()
  Status add(const KnownLandmark<Scalar>& landmark) {
    if (landmark.id == 0) return Error::kInvalidId;
    if (!landmark.p_map.allFinite() || !landmark.covariance.allFinite()) return Error::kNonFiniteInput;
    if (!landmark.covariance.isZero(Scalar(0))) {
      if (const Status valid = checkCovariance(landmark.covariance); !valid) return valid.error();
    }
    if (landmark.oriented) {
      if (const Status valid = checkYaw(landmark.yaw, landmark.yaw_variance, true); !valid) return valid.error();
    }
    const auto at = std::lower_bound(index_.begin(), index_.end(), std::make_pair(landmark.id, std::size_t(0)));
    if (at != index_.end() && at->first == landmark.id) return Error::kDuplicateId;
    index_.insert(at, {landmark.id, landmarks_.size()});
    landmarks_.push_back(landmark);
    if (landmark.oriented) landmarks_.back().yaw = wrapAngle(landmark.yaw);  // -pi -> pi
    return {};
  }

  /// @return the landmark with this id, or nullptr
  const KnownLandmark<Scalar>* find(LandmarkId id) const {
    const auto at = std::lower_bound(index_.begin(), index_.end(), std::make_pair(id, std::size_t(0)));
    return at != index_.end() && at->first == id ? &landmarks_[at->second] : nullptr;
  }

  bool contains(LandmarkId id) const { return find(id) != nullptr; }
  const std::vector<KnownLandmark<Scalar>>& all() const { return landmarks_; }
  std::size_t size() const { return landmarks_.size(); }
  bool empty() const { return landmarks_.empty(); }

 private:
  std::vector<KnownLandmark<Scalar>> landmarks_;
  std::vector<std::pair<LandmarkId, std::size_t>> index_;  ///< (id, position in landmarks_), by id
};

}  // namespace comap
