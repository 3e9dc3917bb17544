/// @file
/// Fusing independent estimates of one map point: information weighting and the Mahalanobis
/// distance, safe from overflow and underflow at any covariance scale.
#pragma once

#include <comap/pose_estimate.hpp>
#include <comap/projection.hpp>
#include <comap/types.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace comap {
namespace detail {

/// Sigma^-1 = V diag(1 / lambda) V^T of a symmetric 2x2 covariance Sigma, where a variance below
/// what rounding resolves (lambda <= 4 eps lambda_max, negative ones included) is given no
/// information and a non-finite Sigma none at all: it never claims more than Sigma holds, but a
/// gate is then blind along that direction (a condition above 1 / (4 eps): 2e6 in float, 1e15
/// in double). The plain inverse of a placement from an observation covariance of 1.4e188
/// overflowed its determinant to NaN (found by fuzzing the shared map).
template <typename Scalar> Matrix2<Scalar> resolvableInformation(const Matrix2<Scalar>& covariance) {
  if (!covariance.allFinite()) return Matrix2<Scalar>::Zero();
  const Eigen::SelfAdjointEigenSolver<Matrix2<Scalar>> eigen(covariance * Scalar(0.5) + covariance.transpose() * Scalar(0.5));
  if (eigen.info() != Eigen::Success) return Matrix2<Scalar>::Zero();
  const Vector2<Scalar>& variances = eigen.eigenvalues();
  const Scalar resolvable = Scalar(4) * std::numeric_limits<Scalar>::epsilon() * variances.maxCoeff();
  Vector2<Scalar> information = Vector2<Scalar>::Zero();
  for (int k = 0; k < 2; ++k) {
    if (variances(k) > resolvable) information(k) = Scalar(1) / variances(k);
  }
  return eigen.eigenvectors() * information.asDiagonal() * eigen.eigenvectors().transpose();
}

/// The largest |entry| of @p matrix: dividing by it brings a covariance of any scale near 1.
template <typename Scalar> Scalar largestMagnitude(const Matrix2<Scalar>& matrix) { return matrix.cwiseAbs().maxCoeff(); }

}  // namespace detail

/// @brief d^2 = e^T Sigma^-1 e, computed on Sigma / max|Sigma_ij| so that tiny and huge Sigma
/// neither underflow nor overflow, with detail::resolvableInformation (directions Sigma cannot
/// resolve add nothing). Never NaN: a non-finite Sigma (no information) gives 0, whatever e is; a
/// zero Sigma gives 0 for e = 0 and +inf otherwise; an e that overflows gives +inf.
template <typename Scalar> Scalar mahalanobisSquared(const Vector2<Scalar>& difference, const Matrix2<Scalar>& covariance) {
  constexpr Scalar kInfinity = std::numeric_limits<Scalar>::infinity();
  if (!covariance.allFinite()) return Scalar(0);
  const Scalar scale = detail::largestMagnitude(covariance);
  if (!(scale > Scalar(0))) return difference.isZero(Scalar(0)) ? Scalar(0) : kInfinity;
  const Scalar d2 = difference.dot(detail::resolvableInformation<Scalar>(covariance / scale) * difference) / scale;
  return std::isnan(d2) ? kInfinity : d2;
}

/// @brief The information-weighted mean of independent placements (p_k, C_k) of one landmark,
/// C = (sum_k C_k^-1)^-1, p = C sum_k C_k^-1 p_k, with every C_k divided by the smallest
/// max|C_ij| first and each C_k^-1 from detail::resolvableInformation. Non-finite placements are
/// left out; on a zero scale or a sum of information that is not positive definite, the finite
/// placement with the smallest trace stands alone (the first placement when none is finite).
/// @p placements must not be empty.
template <typename Scalar> MappedLandmark<Scalar> fuseMapped(const std::vector<MappedLandmark<Scalar>>& placements) {
  const auto finite = [](const MappedLandmark<Scalar>& placement) {
    return placement.p_map.allFinite() && placement.covariance.allFinite();
  };
  const MappedLandmark<Scalar>* most_certain = nullptr;
  Scalar scale = std::numeric_limits<Scalar>::infinity();
  for (const auto& placement : placements) {
    if (!finite(placement)) continue;
    if (most_certain == nullptr || placement.covariance.trace() < most_certain->covariance.trace()) most_certain = &placement;
    scale = std::min(scale, detail::largestMagnitude(placement.covariance));
  }
  if (most_certain == nullptr) return placements.front();
  if (!(scale > Scalar(0))) return *most_certain;
  Matrix2<Scalar> information = Matrix2<Scalar>::Zero();
  Vector2<Scalar> weighted = Vector2<Scalar>::Zero();
  for (const auto& placement : placements) {
    if (!finite(placement)) continue;
    const Matrix2<Scalar> placement_information = detail::resolvableInformation<Scalar>(placement.covariance / scale);
    information += placement_information;
    weighted += placement_information * placement.p_map;
  }
  const Matrix2<Scalar> scaled_covariance = covarianceFromInformation(information);
  MappedLandmark<Scalar> fused;
  fused.id = placements.front().id;
  fused.p_map = scaled_covariance * weighted;
  fused.covariance = scaled_covariance * scale;
  if (!fused.p_map.allFinite() || !fused.covariance.allFinite()) return *most_certain;
  return fused;
}

}  // namespace comap
