/// @file
/// Angles: pi, wrapping to (-pi, pi], the study's heading-from-(sin, cos) rule, circular means.
#pragma once

#include <comap/core/result.hpp>
#include <comap/core/types.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace comap {

template <typename Scalar> inline constexpr Scalar pi = Scalar(3.141592653589793238462643383279502884L);

/// @brief atan2(y, x) through std::atan of the smaller of |y / x| and |x / y| (the two octant
/// identities atan2 = atan(y / x) (+ pi) and +-pi/2 - atan(x / y)), within an ulp or two of
/// std::atan2 and, in glibc, half its latency. Not both zero.
template <typename Scalar> Scalar atan2ByAtan(Scalar y, Scalar x) {
  if (std::abs(y) <= std::abs(x)) {
    const Scalar angle = std::atan(y / x);
    if (x > Scalar(0)) return angle;
    return angle + (std::signbit(y) ? -pi<Scalar> : pi<Scalar>);
  }
  return (y > Scalar(0) ? pi<Scalar> : -pi<Scalar>) / Scalar(2) - std::atan(x / y);
}

/// @brief Wrap an angle to (-pi, pi]: wrapAngle(a) = a - 2 pi k for the one integer k that lands there.
/// @return NaN for a non-finite angle (no exception, no loop).
template <typename Scalar> Scalar wrapAngle(Scalar angle) {
  static_assert(detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  if (!std::isfinite(angle)) return std::numeric_limits<Scalar>::quiet_NaN();
  const Scalar two_pi = Scalar(2) * pi<Scalar>;
  Scalar wrapped = std::fmod(angle, two_pi);  // in (-2 pi, 2 pi), same sign as angle
  if (wrapped > pi<Scalar>) wrapped -= two_pi;
  if (wrapped <= -pi<Scalar>) wrapped += two_pi;
  return wrapped;
}

/// @brief The study's heading rule (Romero Salas 2017, Pseudocode 4): clamp s, c to [-1, 1], then
/// heading = acos(c) if s >= 0 else 2 pi - acos(c); the result lies in [0, 2 pi].
/// NaN in, NaN out. @note Kept for exact reproduction. atan2(s, c) is the better extractor (no scale bias, finite slope).
template <typename Scalar> Scalar studyHeading(Scalar sine, Scalar cosine) {
  if (std::isnan(sine) || std::isnan(cosine)) return std::numeric_limits<Scalar>::quiet_NaN();
  const Scalar s = std::clamp(sine, Scalar(-1), Scalar(1));
  const Scalar c = std::clamp(cosine, Scalar(-1), Scalar(1));
  const Scalar a = std::acos(c);
  return s >= Scalar(0) ? a : Scalar(2) * pi<Scalar> - a;
}

/// @brief Weighted circular mean: atan2(sum w_i sin a_i, sum w_i cos a_i), wrapped to (-pi, pi].
/// @param weights empty for equal weights, else one finite weight >= 0 per angle, not all zero
/// @return Error::kEmptyInput, kNonFiniteInput (NaN/Inf angle), kInvalidWeight (negative or
/// non-finite weight, all zero, count mismatch), or kAmbiguousMean when the unit vectors cancel out
template <typename Scalar>
Result<Scalar> circularMean(const std::vector<Scalar>& angles, const std::vector<Scalar>& weights = {}) {
  static_assert(detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  if (angles.empty()) return Error::kEmptyInput;
  if (!weights.empty() && weights.size() != angles.size()) return Error::kInvalidWeight;
  double sum_sin = 0.0;
  double sum_cos = 0.0;
  double sum_weight = 0.0;
  for (std::size_t i = 0; i < angles.size(); ++i) {
    const double w = weights.empty() ? 1.0 : static_cast<double>(weights[i]);
    if (!std::isfinite(angles[i])) return Error::kNonFiniteInput;
    if (!std::isfinite(w) || w < 0.0) return Error::kInvalidWeight;
    sum_sin += w * std::sin(static_cast<double>(angles[i]));
    sum_cos += w * std::cos(static_cast<double>(angles[i]));
    sum_weight += w;
  }
  if (!(sum_weight > 0.0)) return Error::kInvalidWeight;
  // Resultant shorter than a few rounding errors of the sum: the mean direction is not defined.
  if (std::hypot(sum_sin, sum_cos) <= 64.0 * std::numeric_limits<Scalar>::epsilon() * sum_weight) {
    return Error::kAmbiguousMean;
  }
  return wrapAngle(static_cast<Scalar>(std::atan2(sum_sin, sum_cos)));
}

}  // namespace comap
