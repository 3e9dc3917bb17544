/// @file
/// Observation: the one currency between sensors and estimators (id, robot-frame point, covariance,
/// and for an oriented landmark such as an AprilTag its yaw in the robot frame).
#pragma once

#include <comap/core/result.hpp>
#include <comap/core/types.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace comap {

/// A landmark seen by a robot: its id, its position in the robot frame (x forward, y left) [m] and
/// the 2x2 covariance of that position [m^2]. Naomarks, range-bearing sensors and CSV rows all
/// produce Observations; every solver takes them. An oriented landmark (a tag on a wall: the
/// direction of its normal in the floor plane) may also be seen with its yaw in the robot frame
/// [rad, in (-pi, pi]] and that yaw's variance [rad^2], independent of the point's error.
template <typename Scalar> struct Observation {
  static_assert(detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");

  LandmarkId id = 0;
  Vector2<Scalar> p_robot = Vector2<Scalar>::Zero();
  Matrix2<Scalar> covariance = Matrix2<Scalar>::Identity();
  bool oriented = false;              ///< yaw and yaw_variance hold a measurement
  Scalar yaw = Scalar(0);             ///< the landmark's yaw in the robot frame [rad]
  Scalar yaw_variance = Scalar(0);    ///< [rad^2], > 0 when oriented

  /// This observation with a measured yaw [rad] of variance @p variance [rad^2].
  Observation withYaw(Scalar measured_yaw, Scalar variance) const {
    Observation oriented_observation = *this;
    oriented_observation.oriented = true;
    oriented_observation.yaw = measured_yaw;
    oriented_observation.yaw_variance = variance;
    return oriented_observation;
  }

  /// A point with isotropic standard deviation sigma [m]: covariance = sigma^2 I.
  static Observation fromPoint(LandmarkId id, const Vector2<Scalar>& p_robot, Scalar sigma) {
    return {id, p_robot, sigma * sigma * Matrix2<Scalar>::Identity()};
  }

  /// A point with a full covariance [m^2].
  static Observation fromPoint(LandmarkId id, const Vector2<Scalar>& p_robot, const Matrix2<Scalar>& covariance) {
    return {id, p_robot, covariance};
  }

  /// @brief Range r [m] and bearing b [rad, counter-clockwise from x] with independent noise:
  /// p = r (cos b, sin b), covariance = J diag(sr^2, sb^2) J^T, J = [cos b, -r sin b; sin b, r cos b].
  static Observation fromRangeBearing(LandmarkId id, Scalar range, Scalar bearing, Scalar sigma_range,
                                      Scalar sigma_bearing) {
    const Scalar c = std::cos(bearing);
    const Scalar s = std::sin(bearing);
    Matrix2<Scalar> jacobian;
    jacobian << c, -range * s, s, range * c;
    const Vector2<Scalar> variances(sigma_range * sigma_range, sigma_bearing * sigma_bearing);
    return {id, Vector2<Scalar>(range * c, range * s),
            jacobian * variances.asDiagonal() * jacobian.transpose()};
  }

  template <typename Other> Observation<Other> cast() const {
    return {id, p_robot.template cast<Other>(), covariance.template cast<Other>(), oriented, Other(yaw), Other(yaw_variance)};
  }
};

/// @brief Is @p covariance a finite, symmetric, positive definite 2x2 matrix?
/// Symmetric to a relative 1e-6 (float: 1e-4); positive definite: a > 0, d > 0 and
/// a d - b^2 > 64 epsilon a d (so a rank-1 matrix with rounding errors is not accepted).
template <typename Scalar> Status checkCovariance(const Matrix2<Scalar>& covariance) {
  if (!covariance.allFinite()) return Error::kNonFiniteInput;
  const Scalar a = covariance(0, 0);
  const Scalar d = covariance(1, 1);
  const Scalar b = Scalar(0.5) * (covariance(0, 1) + covariance(1, 0));
  const Scalar asymmetry_tolerance = (sizeof(Scalar) >= 8 ? Scalar(1e-6) : Scalar(1e-4)) * (std::abs(a) + std::abs(d));
  if (std::abs(covariance(0, 1) - covariance(1, 0)) > asymmetry_tolerance) return Error::kInvalidCovariance;
  // Positive definite beyond rounding: a rank-1 matrix computed in floating point (a zero sigma)
  // can come out with a d - b^2 a few ulps above 0.
  const Scalar determinant_floor = Scalar(64) * std::numeric_limits<Scalar>::epsilon() * a * d;
  if (!(a > Scalar(0) && d > Scalar(0) && a * d - b * b > determinant_floor)) return Error::kInvalidCovariance;
  return {};
}

/// @brief Is a measured yaw usable: finite, in [-pi, pi] (beyond: almost surely degrees), its
/// variance finite and > 0 (@p allow_zero: >= 0, a surveyed landmark's)?
/// @return kNonFiniteInput, kBearingOutOfRange or kInvalidCovariance
template <typename Scalar> Status checkYaw(Scalar yaw, Scalar variance, bool allow_zero = false) {
  if (!std::isfinite(yaw) || !std::isfinite(variance)) return Error::kNonFiniteInput;
  const Scalar pi_bound = Scalar(3.14159265358979323846) * (Scalar(1) + std::numeric_limits<Scalar>::epsilon());
  if (!(std::abs(yaw) <= pi_bound)) return Error::kBearingOutOfRange;
  if (!(variance > Scalar(0) || (allow_zero && variance == Scalar(0)))) return Error::kInvalidCovariance;
  return {};
}

/// @brief Is @p observation usable by an estimator: finite point, valid covariance, and when
/// oriented a valid yaw (checkYaw)?
/// @return kNonFiniteInput, kInvalidCovariance or kBearingOutOfRange
template <typename Scalar> Status checkObservation(const Observation<Scalar>& observation) {
  if (!observation.p_robot.allFinite()) return Error::kNonFiniteInput;
  if (const Status valid = checkCovariance(observation.covariance); !valid) return valid.error();
  if (observation.oriented) return checkYaw(observation.yaw, observation.yaw_variance);
  return {};
}

/// @brief Is a range-bearing measurement plausible: finite, range > 0, bearing in [-pi, pi]
/// (a bearing beyond is almost surely in degrees: 30 deg read as 30 rad).
/// @return kNonFiniteInput, kInvalidDistance or kBearingOutOfRange
template <typename Scalar> Status checkRangeBearing(Scalar range, Scalar bearing) {
  if (!std::isfinite(range) || !std::isfinite(bearing)) return Error::kNonFiniteInput;
  if (!(range > Scalar(0))) return Error::kInvalidDistance;
  // pi rounded to Scalar may lie just below the true pi: allow one rounding step.
  const Scalar pi_bound = Scalar(3.14159265358979323846) * (Scalar(1) + std::numeric_limits<Scalar>::epsilon());
  if (!(std::abs(bearing) <= pi_bound)) return Error::kBearingOutOfRange;
  return {};
}

/// @brief Is one robot's list of observations usable: every id non-zero (NAOqi's "no mark"),
/// every observation valid (checkObservation), no id twice (a repeat is an error, not an average).
/// @return kInvalidId, kNonFiniteInput, kInvalidCovariance or kDuplicateId
template <typename Scalar> Status checkObservationList(const std::vector<Observation<Scalar>>& observations) {
  std::vector<LandmarkId> ids;
  ids.reserve(observations.size());
  for (const auto& observation : observations) {
    if (observation.id == 0) return Error::kInvalidId;
    if (const Status valid = checkObservation(observation); !valid) return valid.error();
    ids.push_back(observation.id);
  }
  std::sort(ids.begin(), ids.end());
  if (std::adjacent_find(ids.begin(), ids.end()) != ids.end()) return Error::kDuplicateId;
  return {};
}

using Observationf = Observation<float>;
using Observationd = Observation<double>;

}  // namespace comap
