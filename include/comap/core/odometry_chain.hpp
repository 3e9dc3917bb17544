/// @file
/// OdometryChain: a robot's odometry as consecutive increments, and its motion between any two
/// times inside them (composed, and split at times that fall inside an increment).
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/odometry.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/result.hpp>
#include <comap/core/types.hpp>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

namespace comap {

/// @brief a * b: the motion over both in turn. Covariances compose as first-order independent
/// errors: delta = (t_a + R_a t_b, th_a + th_b), C = J_a C_a J_a^T + J_b C_b J_b^T with
/// J_a = [I, S R_a t_b; 0, 1], J_b = blockdiag(R_a, 1), S the quarter turn.
template <typename Scalar> Odometry<Scalar> composeOdometry(const Odometry<Scalar>& a, const Odometry<Scalar>& b) {
  const Matrix2<Scalar> r = a.delta.rotation();
  const Vector2<Scalar> turned = r * b.delta.translation();  // R_a t_b
  Matrix3<Scalar> j_a = Matrix3<Scalar>::Identity();
  j_a(0, 2) = -turned.y();
  j_a(1, 2) = turned.x();
  Matrix3<Scalar> j_b = Matrix3<Scalar>::Identity();
  j_b.template topLeftCorner<2, 2>() = r;
  Odometry<Scalar> sum;
  sum.t_begin = a.t_begin;
  sum.t_end = b.t_end;
  sum.delta = a.delta * b.delta;
  sum.covariance = j_a * a.covariance * j_a.transpose() + j_b * b.covariance * j_b.transpose();
  return sum;
}

/// @brief The first fraction f in [0, 1] of @p odometry, for a motion at constant velocity over it
/// (a unicycle arc, the exponential of a constant twist): delta_f = exp(f log(delta)), covariance f C
/// (white noise grows linearly in time); t_end = t_begin + f (t_end - t_begin).
template <typename Scalar> Odometry<Scalar> leadingFraction(const Odometry<Scalar>& odometry, double fraction) {
  const Scalar f = Scalar(fraction);
  const Scalar th = odometry.delta.heading;
  // log of SE(2): translation t = V(th) u, V = [sin th / th, -(1 - cos th) / th; (1 - cos th) / th, sin th / th].
  const auto v_of = [](Scalar angle) {
    Scalar a, b;  // sin(angle) / angle, (1 - cos(angle)) / angle
    if (std::abs(angle) < Scalar(1e-4)) {
      a = Scalar(1) - angle * angle / Scalar(6);
      b = angle / Scalar(2);
    } else {
      a = std::sin(angle) / angle;
      b = (Scalar(1) - std::cos(angle)) / angle;
    }
    Matrix2<Scalar> v;
    v << a, -b, b, a;
    return v;
  };
  const Vector2<Scalar> u = v_of(th).inverse() * odometry.delta.translation();
  const Vector2<Scalar> t = v_of(f * th) * (f * u);
  Odometry<Scalar> part;
  part.t_begin = odometry.t_begin;
  part.t_end = odometry.t_begin + fraction * (odometry.t_end - odometry.t_begin);
  part.delta = {t.x(), t.y(), wrapAngle(f * th)};
  part.covariance = f * odometry.covariance;
  return part;
}

/// A robot's odometry: increments end to end in time (each t_begin the previous t_end), so that
/// the motion between any two times they cover is defined. Gaps are allowed between runs of
/// increments (a robot whose odometry stopped); no time is covered twice.
template <typename Scalar> class OdometryChain {
 public:
  OdometryChain() = default;

  /// @brief A chain of @p increments in time order.
  /// @return kTimeOrder (an increment with t_end <= t_begin, or one that begins before the
  /// previous ends), kNonFiniteInput (a NaN time, pose or covariance), kInvalidCovariance (a
  /// covariance not symmetric positive definite: a solver could not weigh it); nothing is reordered
  static Result<OdometryChain> make(std::vector<Odometry<Scalar>> increments) {
    // Every time first, then every covariance: a chain's errors come in that order.
    for (std::size_t k = 0; k < increments.size(); ++k) {
      if (const Status valid = checkTiming(increments[k], k > 0 ? &increments[k - 1] : nullptr); !valid) return valid.error();
    }
    for (const Odometry<Scalar>& o : increments) {
      if (const Status valid = checkCovariance(o); !valid) return valid.error();
    }
    OdometryChain chain;
    chain.increments_ = std::move(increments);
    return chain;
  }

  /// @brief Appends @p increment after the last one (online use: odometry as it arrives).
  /// @return make()'s errors for it (kTimeOrder: it begins before the last one ends); the chain
  /// is unchanged on error
  Status append(const Odometry<Scalar>& increment) {
    if (const Status valid = checkTiming(increment, increments_.empty() ? nullptr : &increments_.back()); !valid) return valid;
    if (const Status valid = checkCovariance(increment); !valid) return valid;
    increments_.push_back(increment);
    return {};
  }

  /// @brief Forgets the increments that end at or before @p time, so that an online chain keeps
  /// a bounded past; in batches (once they are 64 or more and half the chain), amortized O(1).
  void dropBefore(double time) {
    const auto end = std::lower_bound(increments_.begin(), increments_.end(), time,
                                      [](const Odometry<Scalar>& o, double t) { return o.t_end <= t; });
    const auto count = static_cast<std::size_t>(end - increments_.begin());
    if (count >= 64 && 2 * count >= increments_.size()) increments_.erase(increments_.begin(), end);
  }

  const std::vector<Odometry<Scalar>>& increments() const { return increments_; }
  bool empty() const { return increments_.empty(); }

  /// @brief Whether [t0, t1] lies within one run of increments without a gap.
  bool covers(double t0, double t1) const {
    if (increments_.empty() || t1 < t0) return false;
    std::size_t k = first(t0);
    if (k == increments_.size() || increments_[k].t_begin > t0) return false;
    for (; k < increments_.size(); ++k) {
      if (increments_[k].t_end >= t1) return true;
      if (k + 1 < increments_.size() && increments_[k + 1].t_begin > increments_[k].t_end) return false;
    }
    return false;
  }

  /// @brief The motion from @p t0 to @p t1 (t0 < t1) composed from the increments, the first and
  /// last split at t0 and t1 (leadingFraction()).
  /// @return kTimeOrder (t1 <= t0), kNonFiniteInput, kEmptyInput (a part of [t0, t1] not covered)
  Result<Odometry<Scalar>> between(double t0, double t1) const {
    if (!std::isfinite(t0) || !std::isfinite(t1)) return Error::kNonFiniteInput;
    if (!(t1 > t0)) return Error::kTimeOrder;
    if (!covers(t0, t1)) return Error::kEmptyInput;
    std::size_t k = first(t0);
    Odometry<Scalar> total;
    total.t_begin = t0;
    total.t_end = t0;
    bool started = false;
    for (; k < increments_.size() && increments_[k].t_begin < t1; ++k) {
      const Odometry<Scalar>& o = increments_[k];
      const double begin = std::max(o.t_begin, t0), end = std::min(o.t_end, t1);
      if (!(end > begin)) continue;
      const double span = o.t_end - o.t_begin;
      Odometry<Scalar> piece = o;
      if (begin > o.t_begin || end < o.t_end) {
        // The piece [begin, end] of o: the leading part up to end, less the leading part up to begin.
        const Odometry<Scalar> to_end = leadingFraction(o, (end - o.t_begin) / span);
        if (begin > o.t_begin) {
          const Odometry<Scalar> to_begin = leadingFraction(o, (begin - o.t_begin) / span);
          piece.delta = to_begin.delta.inverse() * to_end.delta;
          piece.covariance = Scalar((end - begin) / span) * o.covariance;
        } else {
          piece = to_end;
        }
        piece.t_begin = begin;
        piece.t_end = end;
      }
      total = started ? composeOdometry(total, piece) : piece;
      started = true;
    }
    total.t_begin = t0;
    total.t_end = t1;
    return total;
  }

  /// The end of the last increment (NaN for an empty chain) [s].
  double endTime() const { return increments_.empty() ? std::numeric_limits<double>::quiet_NaN() : increments_.back().t_end; }

 private:
  /// kNonFiniteInput, kTimeOrder (t_end <= t_begin, or beginning before @p previous ends).
  static Status checkTiming(const Odometry<Scalar>& o, const Odometry<Scalar>* previous) {
    if (!std::isfinite(o.t_begin) || !std::isfinite(o.t_end) || !o.delta.isFinite() || !o.covariance.allFinite()) {
      return Error::kNonFiniteInput;
    }
    if (!(o.t_end > o.t_begin)) return Error::kTimeOrder;
    if (previous != nullptr && o.t_begin < previous->t_end) return Error::kTimeOrder;
    return {};
  }

  /// kInvalidCovariance: not symmetric positive definite (a solver could not weigh it).
  static Status checkCovariance(const Odometry<Scalar>& o) {
    const Eigen::Matrix3d covariance = o.covariance.template cast<double>();
    const double scale = covariance.cwiseAbs().maxCoeff();
    if (!((covariance - covariance.transpose()).cwiseAbs().maxCoeff() <= 1e-6 * scale) ||
        Eigen::LLT<Eigen::Matrix3d>(covariance).info() != Eigen::Success) {
      return Error::kInvalidCovariance;
    }
    return {};
  }

  /// The first increment that ends after @p t (or at it, when it is the chain's last time).
  std::size_t first(double t) const {
    const auto found = std::lower_bound(increments_.begin(), increments_.end(), t,
                                        [](const Odometry<Scalar>& o, double time) { return o.t_end <= time; });
    if (found == increments_.end() && !increments_.empty() && increments_.back().t_end == t) return increments_.size() - 1;
    return static_cast<std::size_t>(found - increments_.begin());
  }

  std::vector<Odometry<Scalar>> increments_;
};

/// @brief The chain of velocity commands: one increment per held command (integrateVelocityCommands()
/// over [time_k, time_k+1]), the last held until @p t_end (none past it when t_end is not later).
/// @return checkVelocityCommands()'s and checkOdometryNoise()'s errors
template <typename Scalar>
Result<OdometryChain<Scalar>> odometryChainFromCommands(const std::vector<VelocityCommand>& commands, double t_end,
                                                        const OdometryNoise<Scalar>& noise) {
  if (const Status valid = checkVelocityCommands(commands); !valid) return valid.error();
  if (const Status valid = checkOdometryNoise(noise); !valid) return valid.error();
  if (!std::isfinite(t_end)) return Error::kNonFiniteInput;
  std::vector<Odometry<Scalar>> increments;
  increments.reserve(commands.size());
  for (std::size_t k = 0; k < commands.size(); ++k) {
    const double end = k + 1 < commands.size() ? commands[k + 1].time : t_end;
    if (!(end > commands[k].time)) continue;
    auto increment = integrateVelocityCommands(commands, commands[k].time, end, noise);
    if (!increment) return increment.error();
    increments.push_back(*increment);
  }
  return OdometryChain<Scalar>::make(std::move(increments));
}

}  // namespace comap

#ifdef COMAP_CORE_INSTANCE
namespace comap {
COMAP_CORE_INSTANCE Result<OdometryChain<float>> odometryChainFromCommands(const std::vector<VelocityCommand>&, double,
                                                                           const OdometryNoise<float>&);
COMAP_CORE_INSTANCE Result<OdometryChain<double>> odometryChainFromCommands(const std::vector<VelocityCommand>&, double,
                                                                            const OdometryNoise<double>&);
}  // namespace comap
#endif
