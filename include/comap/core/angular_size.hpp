/// @file
/// Range from a mark's apparent angular size (pinhole model) and back.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/result.hpp>

#include <cmath>

namespace comap {

/// @brief Distance to a landmark of known size from its apparent angular size.
/// d = s / (2 tan(a / 2))   (pinhole model; the study's Eq. 5 with s = LS, a = sizeX)
/// @param size   physical diameter s [m], finite and > 0 (a Naomark's black disc, e.g. 0.155)
/// @param angle  apparent angular diameter a [rad], in (0, pi)
/// @return d [m] from the camera centre, or kNonFiniteInput, kInvalidSize, kAngleOutOfRange
template <typename Scalar> Result<Scalar> distanceFromAngularSize(Scalar size, Scalar angle) {
  static_assert(detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  if (!std::isfinite(size) || !std::isfinite(angle)) return Error::kNonFiniteInput;
  if (!(size > Scalar(0))) return Error::kInvalidSize;
  if (!(angle > Scalar(0) && angle < pi<Scalar>)) return Error::kAngleOutOfRange;
  return size / (Scalar(2) * std::tan(angle / Scalar(2)));
}

/// @brief Apparent angular size of a mark of diameter s at distance d: a = 2 atan(s / (2 d)).
/// @return a [rad] in (0, pi), or kNonFiniteInput, kInvalidSize, kInvalidDistance
template <typename Scalar> Result<Scalar> angularSizeFromDistance(Scalar size, Scalar distance) {
  static_assert(detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  if (!std::isfinite(size) || !std::isfinite(distance)) return Error::kNonFiniteInput;
  if (!(size > Scalar(0))) return Error::kInvalidSize;
  if (!(distance > Scalar(0))) return Error::kInvalidDistance;
  return Scalar(2) * std::atan(size / (Scalar(2) * distance));
}

/// @brief d(distance)/d(angle) = -s / (4 sin^2(a / 2)), for propagating angular-size noise to range.
template <typename Scalar> Scalar distanceDerivativeByAngularSize(Scalar size, Scalar angle) {
  const Scalar half_sine = std::sin(angle / Scalar(2));
  return -size / (Scalar(4) * half_sine * half_sine);
}

}  // namespace comap
