/// @file
/// The per-robot EKF with known correspondences (Thrun, Burgard, Fox, Probabilistic Robotics, 2005,
/// Table 7.2): predict with held velocity commands, update with landmark observations.
#pragma once

#include <comap/core/instantiation.hpp>
#include <comap/core/known_landmarks.hpp>
#include <comap/core/observation.hpp>
#include <comap/core/observation_frame.hpp>
#include <comap/core/odometry.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/result.hpp>
#include <comap/core/types.hpp>

#include <cmath>
#include <cstddef>
#include <vector>

namespace comap {

/// Options of EkfLocalizer.
template <typename Scalar> struct EkfOptions {
  /// An observation whose squared Mahalanobis innovation exceeds the chi-square(2) quantile of this
  /// probability, -2 ln(1 - p), is rejected (1 accepts all).
  double gate_probability = 0.99;
  /// Longest step integrateVelocityCommands() propagates its covariance over [s].
  double max_step = 0.05;
};

/// @brief A robot's pose (x, y, heading) and its 3x3 covariance tracked by an extended Kalman
/// filter (Thrun et al. 2005, Table 7.2, with known correspondences):
/// predict x' = x * delta, P' = F P F^T + G Q G^T, F = [I, S R(th) delta_xy; 0 1],
/// G = blockdiag(R(th), 1), (delta, Q) from integrateVelocityCommands() (Q grows with the elapsed
/// time); update with each observation of a known landmark: h = R(th)^T (p_landmark - t),
/// H = [-R^T, (h_y, -h_x)], S = H P H^T + C, C = observation covariance + R^T cov_landmark R, gated
/// at chi-square(2), K = P H^T S^-1 and the Joseph form P = (I - K H) P (I - K H)^T + K C K^T.
/// Computes in double for float and double.
template <typename Scalar> class EkfLocalizer {
  static_assert(detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  using Wide = detail::Wide<Scalar>;

 public:
  /// @pre start finite with a symmetric positive semi-definite covariance, noise valid
  /// (checkOdometryNoise); runEkf() checks them.
  EkfLocalizer(const TimedPose<Scalar>& start, const OdometryNoise<Scalar>& noise, const KnownLandmarks<Scalar>& known,
               EkfOptions<Scalar> options = {})
      : noise_(noise),
        known_(known),
        options_(options),
        current_(start),
        time_(start.time),
        pose_(start.T_map_robot.template cast<Wide>()),
        covariance_(start.covariance.template cast<Wide>()) {}

  /// @brief Predict from the current time to @p time through the held @p commands (which must pass
  /// checkVelocityCommands(); checked by the caller); no change when time equals the current time.
  /// @return kTimeOrder (time before the current time), kNonFiniteInput, or
  /// integrateVelocityCommands()'s errors; the state is unchanged on error
  Status predictTo(const std::vector<VelocityCommand>& commands, double time) {
    if (!std::isfinite(time)) return Error::kNonFiniteInput;
    if (time < time_) return Error::kTimeOrder;
    if (time == time_) return {};
    const auto odometry = integrateVelocityCommands(commands, time_, time, noise_, options_.max_step);
    if (!odometry) return odometry.error();
    const Pose2<Wide> delta = odometry->delta.template cast<Wide>();
    const Matrix2<Wide> rotation = pose_.rotation();
    const Vector2<Wide> d = rotation * delta.translation();
    Matrix3<Wide> F = Matrix3<Wide>::Identity();
    F(0, 2) = -d.y();
    F(1, 2) = d.x();
    Matrix3<Wide> G = Matrix3<Wide>::Identity();
    G.template topLeftCorner<2, 2>() = rotation;
    const Matrix3<Wide> Q = odometry->covariance.template cast<Wide>();
    covariance_ = F * covariance_ * F.transpose() + G * Q * G.transpose();
    covariance_ = Wide(0.5) * (covariance_ + covariance_.transpose());
    pose_ = pose_ * delta;
    time_ = time;
    sync();
    return {};
  }

  /// @brief Update with every observation of @p frame whose id is known (others ignored), one after
  /// another, at the current state (the caller predicts to frame.time first). Observations that fail
  /// checkObservation() or the chi-square gate are not used.
  /// @return how many observations were accepted
  int update(const ObservationFrame<Scalar>& frame) {
    int accepted = 0;
    const Wide gate = Wide(-2) * std::log1p(-Wide(options_.gate_probability));
    for (const Observation<Scalar>& observation : frame.observations) {
      const KnownLandmark<Scalar>* landmark = known_.find(observation.id);
      if (landmark == nullptr || !checkObservation(observation)) continue;
      const Matrix2<Wide> rotation = pose_.rotation();
      const Vector2<Wide> p_map = landmark->p_map.template cast<Wide>();
      const Vector2<Wide> h = rotation.transpose() * (p_map - pose_.translation());
      Eigen::Matrix<Wide, 2, 3> H;
      H.template leftCols<2>() = -rotation.transpose();
      H(0, 2) = h.y();
      H(1, 2) = -h.x();
      const Matrix2<Wide> C = observation.covariance.template cast<Wide>() +
                              rotation.transpose() * landmark->covariance.template cast<Wide>() * rotation;
      const Eigen::Matrix<Wide, 3, 2> PHt = covariance_ * H.transpose();
      Matrix2<Wide> S = H * PHt + C;
      S = Wide(0.5) * (S + S.transpose());
      const Wide determinant = S(0, 0) * S(1, 1) - S(0, 1) * S(1, 0);
      if (!(determinant > Wide(0)) || !std::isfinite(determinant)) continue;
      Matrix2<Wide> S_inverse;
      S_inverse << S(1, 1), -S(0, 1), -S(1, 0), S(0, 0);
      S_inverse /= determinant;
      const Vector2<Wide> innovation = observation.p_robot.template cast<Wide>() - h;
      const Wide distance_squared = innovation.dot(S_inverse * innovation);
      if (!(distance_squared <= gate)) continue;
      const Eigen::Matrix<Wide, 3, 2> K = PHt * S_inverse;
      const Vector3<Wide> correction = K * innovation;
      pose_ = {pose_.x + correction(0), pose_.y + correction(1), wrapAngle(pose_.heading + correction(2))};
      const Matrix3<Wide> I_KH = Matrix3<Wide>::Identity() - K * H;
      covariance_ = I_KH * covariance_ * I_KH.transpose() + K * C * K.transpose();
      covariance_ = Wide(0.5) * (covariance_ + covariance_.transpose());
      ++accepted;
    }
    sync();
    return accepted;
  }

  /// The estimate at the current time: T_map_robot and its covariance.
  const TimedPose<Scalar>& current() const { return current_; }

 private:
  void sync() {
    current_.time = time_;
    current_.T_map_robot = pose_.template cast<Scalar>();
    current_.covariance = covariance_.template cast<Scalar>();
  }

  OdometryNoise<Scalar> noise_;
  KnownLandmarks<Scalar> known_;
  EkfOptions<Scalar> options_;
  TimedPose<Scalar> current_;
  double time_ = 0.0;
  Pose2<Wide> pose_;
  Matrix3<Wide> covariance_ = Matrix3<Wide>::Zero();
};

/// @brief Run the EKF from @p start through @p frames and report its estimate at each of
/// @p report_times, each using only the data up to that time (causal: frames at or before it).
/// Frames before start.time are skipped, and so are report times before start.time (not reported:
/// the result holds one TimedPose per report time >= start.time, its `time` saying which).
/// @return kTimeOrder (frame times or report times decreasing), kNonFiniteInput (a time, the start,
/// a command), kInvalidCovariance (start covariance not symmetric positive semi-definite, bad noise),
/// checkVelocityCommands()' errors
template <typename Scalar>
Result<std::vector<TimedPose<Scalar>>> runEkf(const TimedPose<Scalar>& start, const std::vector<VelocityCommand>& commands,
                                              const std::vector<ObservationFrame<Scalar>>& frames,
                                              const KnownLandmarks<Scalar>& known, const OdometryNoise<Scalar>& noise,
                                              const std::vector<double>& report_times, EkfOptions<Scalar> options = {}) {
  if (!std::isfinite(start.time) || !start.T_map_robot.isFinite() || !start.covariance.allFinite()) {
    return Error::kNonFiniteInput;
  }
  {  // Symmetric, positive semi-definite: every principal minor >= 0, to rounding.
    const Matrix3<double> P = start.covariance.template cast<double>();
    const double scale = P.cwiseAbs().maxCoeff();
    const double tolerance = 1e-6 * scale;
    const double minors[] = {P(0, 0), P(1, 1), P(2, 2), P(0, 0) * P(1, 1) - P(0, 1) * P(0, 1),
                             P(0, 0) * P(2, 2) - P(0, 2) * P(0, 2), P(1, 1) * P(2, 2) - P(1, 2) * P(1, 2)};
    if ((P - P.transpose()).cwiseAbs().maxCoeff() > tolerance || P.determinant() < -tolerance * scale * scale) {
      return Error::kInvalidCovariance;
    }
    for (std::size_t k = 0; k < 6; ++k) {
      if (minors[k] < -(k < 3 ? tolerance : tolerance * scale)) return Error::kInvalidCovariance;
    }
  }
  if (const Status valid = checkOdometryNoise(noise); !valid) return valid.error();
  if (const Status valid = checkVelocityCommands(commands); !valid) return valid.error();
  for (std::size_t k = 0; k < frames.size(); ++k) {
    if (!std::isfinite(frames[k].time)) return Error::kNonFiniteInput;
    if (k > 0 && frames[k].time < frames[k - 1].time) return Error::kTimeOrder;
  }
  for (std::size_t k = 0; k < report_times.size(); ++k) {
    if (!std::isfinite(report_times[k])) return Error::kNonFiniteInput;
    if (k > 0 && report_times[k] < report_times[k - 1]) return Error::kTimeOrder;
  }
  EkfLocalizer<Scalar> ekf(start, noise, known, options);
  std::vector<TimedPose<Scalar>> reported;
  reported.reserve(report_times.size());
  std::size_t next = 0;
  while (next < frames.size() && frames[next].time < start.time) ++next;
  for (const double time : report_times) {
    if (time < start.time) continue;
    for (; next < frames.size() && frames[next].time <= time; ++next) {
      if (const Status predicted = ekf.predictTo(commands, frames[next].time); !predicted) return predicted.error();
      (void)ekf.update(frames[next]);
    }
    if (const Status predicted = ekf.predictTo(commands, time); !predicted) return predicted.error();
    reported.push_back(ekf.current());
  }
  return reported;
}

}  // namespace comap

#ifdef COMAP_MAP_INSTANCE
namespace comap {
COMAP_MAP_INSTANCE Result<std::vector<TimedPose<float>>> runEkf(const TimedPose<float>&, const std::vector<VelocityCommand>&,
                                                                const std::vector<ObservationFrame<float>>&,
                                                                const KnownLandmarks<float>&, const OdometryNoise<float>&,
                                                                const std::vector<double>&, EkfOptions<float>);
COMAP_MAP_INSTANCE Result<std::vector<TimedPose<double>>> runEkf(const TimedPose<double>&, const std::vector<VelocityCommand>&,
                                                                 const std::vector<ObservationFrame<double>>&,
                                                                 const KnownLandmarks<double>&, const OdometryNoise<double>&,
                                                                 const std::vector<double>&, EkfOptions<double>);
}  // namespace comap
#endif
