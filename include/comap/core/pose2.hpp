/// @file
/// Pose2: a rigid motion of the plane (x, y, heading), i.e. T_a_b mapping b-frame points into a.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/types.hpp>

#include <cmath>

namespace comap {

/// A 2-D pose T_a_b: position (x, y) of frame b's origin in frame a [m] and heading of b's x axis
/// [rad, (-pi, pi]]. p_a = R(heading) p_b + (x, y).
template <typename Scalar> struct Pose2 {
  static_assert(detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");

  Scalar x = Scalar(0);
  Scalar y = Scalar(0);
  Scalar heading = Scalar(0);

  Vector2<Scalar> translation() const { return {x, y}; }

  /// R(heading) = [cos -sin; sin cos].
  Matrix2<Scalar> rotation() const {
    const Scalar c = std::cos(heading);
    const Scalar s = std::sin(heading);
    Matrix2<Scalar> r;
    r << c, -s, s, c;
    return r;
  }

  /// Compose: (T_a_b * T_b_c) = T_a_c; heading wrapped to (-pi, pi].
  Pose2 operator*(const Pose2& b_T_c) const {
    const Vector2<Scalar> t = *this * b_T_c.translation();
    return {t.x(), t.y(), wrapAngle(heading + b_T_c.heading)};
  }

  /// Act on a point: p_a = R p_b + t.
  Vector2<Scalar> operator*(const Vector2<Scalar>& p_b) const {
    const Scalar c = std::cos(heading);
    const Scalar s = std::sin(heading);
    return {c * p_b.x() - s * p_b.y() + x, s * p_b.x() + c * p_b.y() + y};
  }

  /// Inverse: T_b_a = (R^T, -R^T t).
  Pose2 inverse() const {
    const Scalar c = std::cos(heading);
    const Scalar s = std::sin(heading);
    return {-(c * x + s * y), s * x - c * y, wrapAngle(-heading)};
  }

  Isometry2<Scalar> toIsometry() const {
    Isometry2<Scalar> iso = Isometry2<Scalar>::Identity();
    iso.linear() = rotation();
    iso.translation() = translation();
    return iso;
  }

  /// From an isometry: heading = atan2(R(1,0), R(0,0)).
  static Pose2 fromIsometry(const Isometry2<Scalar>& iso) {
    return {iso.translation().x(), iso.translation().y(),
            wrapAngle(std::atan2(iso.linear()(1, 0), iso.linear()(0, 0)))};
  }

  template <typename Other> Pose2<Other> cast() const {
    return {static_cast<Other>(x), static_cast<Other>(y), static_cast<Other>(heading)};
  }

  bool isFinite() const { return std::isfinite(x) && std::isfinite(y) && std::isfinite(heading); }
};

using Pose2f = Pose2<float>;
using Pose2d = Pose2<double>;

}  // namespace comap
