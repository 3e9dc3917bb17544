/// @file
/// Fusing independent estimates of one map point by information weighting, safe from overflow and
/// underflow at any covariance scale (the Mahalanobis gate is measurement.hpp's).
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/measurement.hpp>
#include <comap/core/pose_estimate.hpp>
#include <comap/core/projection.hpp>
#include <comap/core/types.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace comap {

namespace detail {

/// fuseMapped()'s positions.
template <typename Scalar> MappedLandmark<Scalar> fusePositions(const std::vector<MappedLandmark<Scalar>>& placements) {
  const auto finite = [](const MappedLandmark<Scalar>& placement) {
    return placement.p_map.allFinite() && placement.covariance.allFinite();
  };
  const MappedLandmark<Scalar>* most_certain = nullptr;
  Scalar scale = std::numeric_limits<Scalar>::infinity();
  for (const auto& placement : placements) {
    if (!finite(placement)) continue;
    if (most_certain == nullptr || placement.covariance.trace() < most_certain->covariance.trace()) most_certain = &placement;
    scale = std::min(scale, placement.covariance.cwiseAbs().maxCoeff());
  }
  if (most_certain == nullptr) return placements.front();
  if (!(scale > Scalar(0))) return *most_certain;
  Matrix2<Scalar> information = Matrix2<Scalar>::Zero();
  Vector2<Scalar> weighted = Vector2<Scalar>::Zero();
  for (const auto& placement : placements) {
    if (!finite(placement)) continue;
    const Matrix2<Scalar> placement_information = informationOf<Scalar>(placement.covariance / scale);
    information += placement_information;
    weighted += product(placement_information, placement.p_map);
  }
  const Matrix2<Scalar> scaled_covariance = covarianceFromInformation(information);
  MappedLandmark<Scalar> fused;
  fused.id = placements.front().id;
  fused.p_map = product(scaled_covariance, weighted);
  fused.covariance = scaled_covariance * scale;
  if (!fused.p_map.allFinite() || !fused.covariance.allFinite()) return *most_certain;
  return fused;
}

/// @p fused with the yaw of @p placements' oriented ones fused (fuseMapped()), or none.
template <typename Scalar>
MappedLandmark<Scalar> withFusedYaw(MappedLandmark<Scalar> fused, const std::vector<MappedLandmark<Scalar>>& placements) {
  fused.oriented = false;
  fused.yaw = fused.yaw_variance = Scalar(0);
  const MappedLandmark<Scalar>* reference = nullptr;
  const auto usable = [](const MappedLandmark<Scalar>& p) {
    return p.oriented && std::isfinite(p.yaw) && std::isfinite(p.yaw_variance) && p.yaw_variance > Scalar(0);
  };
  for (const auto& placement : placements) {
    if (usable(placement) && (reference == nullptr || placement.yaw_variance < reference->yaw_variance)) reference = &placement;
  }
  if (reference == nullptr) return fused;
  double sum_w = 0.0, sum_wd = 0.0;  // in double: weights 1 / variance can span many decades
  for (const auto& placement : placements) {
    if (!usable(placement)) continue;
    const double w = double(reference->yaw_variance) / double(placement.yaw_variance);  // <= 1
    sum_w += w;
    sum_wd += w * double(wrapAngle(placement.yaw - reference->yaw));
  }
  fused.oriented = true;
  fused.yaw = wrapAngle(Scalar(double(reference->yaw) + sum_wd / sum_w));
  fused.yaw_variance = Scalar(double(reference->yaw_variance) / sum_w);
  return fused;
}

}  // namespace detail

/// @brief The information-weighted mean of independent placements (p_k, C_k) of one landmark,
/// C = (sum_k C_k^-1)^-1, p = C sum_k C_k^-1 p_k, with every C_k divided by the smallest
/// max|C_ij| first and each C_k^-1 from informationOf() (measurement.hpp: a variance rounding
/// cannot resolve gets no information). Non-finite placements are
/// left out; on a zero scale or a sum of information that is not positive definite, the finite
/// placement with the smallest trace stands alone (the first placement when none is finite).
/// @p placements must not be empty. The oriented placements' yaws (independent of the positions)
/// fuse likewise, y = y_0 + sum_k w_k wrap(y_k - y_0) / sum_k w_k with w_k = 1 / yaw_variance_k,
/// variance 1 / sum_k w_k, y_0 the most certain yaw (the linearized circular mean; oriented
/// when any placement is, finite with a variance > 0).
template <typename Scalar> MappedLandmark<Scalar> fuseMapped(const std::vector<MappedLandmark<Scalar>>& placements) {
  return detail::withFusedYaw(detail::fusePositions(placements), placements);
}

}  // namespace comap

#ifdef COMAP_CORE_INSTANCE
namespace comap {
COMAP_CORE_INSTANCE MappedLandmark<float> fuseMapped(const std::vector<MappedLandmark<float>>&);
COMAP_CORE_INSTANCE MappedLandmark<double> fuseMapped(const std::vector<MappedLandmark<double>>&);
}  // namespace comap
#endif
