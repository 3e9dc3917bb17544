/// @file
/// KnownLandmarks: the landmarks whose map position is known (surveyed, or mapped and promoted).
#pragma once

#include <comap/core/observation.hpp>
#include <comap/core/result.hpp>
#include <comap/core/types.hpp>

#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

namespace comap {

/// A landmark with a map position [m] and that position's covariance [m^2] (zero when surveyed).
template <typename Scalar> struct KnownLandmark {
  LandmarkId id = 0;
  Vector2<Scalar> p_map = Vector2<Scalar>::Zero();
  Matrix2<Scalar> covariance = Matrix2<Scalar>::Zero();
};

/// @brief Lookup from landmark id to map position, in insertion order; ids are unique.
template <typename Scalar> class KnownLandmarks {
 public:
  /// @brief Add a landmark.
  /// @param covariance zero for a surveyed mark, else symmetric positive definite
  /// @return kInvalidId (id 0: NAOqi's "no mark", never observed), kDuplicateId, kNonFiniteInput
  /// or kInvalidCovariance; nothing is added on error
  Status add(LandmarkId id, const Vector2<Scalar>& p_map, const Matrix2<Scalar>& covariance = Matrix2<Scalar>::Zero()) {
    if (id == 0) return Error::kInvalidId;
    if (!p_map.allFinite() || !covariance.allFinite()) return Error::kNonFiniteInput;
    if (!covariance.isZero(Scalar(0))) {
      if (const Status valid = checkCovariance(covariance); !valid) return valid.error();
    }
    const auto at = std::lower_bound(index_.begin(), index_.end(), std::make_pair(id, std::size_t(0)));
    if (at != index_.end() && at->first == id) return Error::kDuplicateId;
    index_.insert(at, {id, landmarks_.size()});
    landmarks_.push_back({id, p_map, covariance});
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
