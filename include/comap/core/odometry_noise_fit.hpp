/// @file
/// Fit an OdometryNoise robustly from odometry increments whose truth is known (groundtruth), and
/// check a model against such increments by their NEES.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/odometry.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/range_bearing_noise.hpp>
#include <comap/core/result.hpp>
#include <comap/core/types.hpp>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace comap {

/// @brief One odometry increment with its truth, over a window of dt [s]: the root mean square of
/// the held commands over the window, v = sqrt(mean v^2) [m/s] and w = sqrt(mean w^2) [rad/s]
/// (what the model's variance integrates; the mean speed for a constant command), the odometry's
/// delta and the true delta, both T_begin_end.
template <typename Scalar> struct OdometrySample {
  double dt = 0.0;
  Scalar v = Scalar(0);
  Scalar w = Scalar(0);
  Pose2<Scalar> odometry;
  Pose2<Scalar> truth;
};

/// @brief The sample of the commands held over [t_begin, t_end] (integrateVelocityCommands() without
/// noise, at rest before the first command) against the true increment @p truth = T_begin_end.
/// @pre checkVelocityCommands(commands)
/// @return integrateVelocityCommands()'s errors, kNonFiniteInput (truth)
template <typename Scalar>
Result<OdometrySample<Scalar>> odometrySample(const std::vector<VelocityCommand>& commands, double t_begin, double t_end,
                                              const Pose2<Scalar>& truth) {
  if (!truth.isFinite()) return Error::kNonFiniteInput;
  const auto odometry = integrateVelocityCommands(commands, t_begin, t_end, OdometryNoise<Scalar>::zero());
  if (!odometry) return odometry.error();
  // Time-weighted mean of v^2 and w^2 over the held commands.
  auto next = std::upper_bound(commands.begin(), commands.end(), t_begin,
                               [](double t, const VelocityCommand& c) { return t < c.time; });
  double t = t_begin, v = 0.0, w = 0.0, sum_v2 = 0.0, sum_w2 = 0.0;
  if (next != commands.begin()) {
    v = std::prev(next)->v;
    w = std::prev(next)->w;
  }
  while (t < t_end) {
    const double until = next != commands.end() ? std::min(next->time, t_end) : t_end;
    sum_v2 += v * v * (until - t);
    sum_w2 += w * w * (until - t);
    t = until;
    if (next != commands.end() && next->time <= t) {
      v = next->v;
      w = next->w;
      ++next;
    }
  }
  const double dt = t_end - t_begin;
  return OdometrySample<Scalar>{dt, Scalar(std::sqrt(sum_v2 / dt)), Scalar(std::sqrt(sum_w2 / dt)), odometry->delta, truth};
}

/// @brief The error of a sample: the odometry residual of the true poses in the begin frame,
/// e = odometryResidual(identity, truth, odometry).error = [t_truth - t_odometry; wrap(th_truth - th_odometry)],
/// its x read as forward and its y as lateral (the begin pose's axes).
template <typename Scalar> Vector3<Scalar> odometrySampleError(const OdometrySample<Scalar>& sample) {
  Odometry<Scalar> odometry;
  odometry.delta = sample.odometry;
  return odometryResidual(Pose2<Scalar>{}, sample.truth, odometry).error;
}

/// Options of fitOdometryNoise().
struct OdometryNoiseFitOptions {
  /// Samples whose squared error on one axis exceeds the chi-square(1) quantile of this probability
  /// under the current model (10.83 for 0.999) are left out of that axis' next fit.
  double inlier_probability = 0.999;
  int max_iterations = 30;  ///< refits at most
  int min_samples = 10;     ///< fewer samples are kEmptyInput
};

namespace detail {

/// Nonnegative weighted least squares of y ~ X theta (at most 3 features), exactly: the best of the
/// unconstrained fits on every subset of the features whose coefficients are all >= 0.
template <int kFeatures>
Eigen::Matrix<double, kFeatures, 1> nonnegativeLeastSquares(const std::vector<Eigen::Matrix<double, kFeatures, 1>>& X,
                                                            const std::vector<double>& y, const std::vector<double>& weight) {
  using Vector = Eigen::Matrix<double, kFeatures, 1>;
  using Matrix = Eigen::Matrix<double, kFeatures, kFeatures>;
  Matrix normal = Matrix::Zero();
  Vector right = Vector::Zero();
  double yy = 0.0;
  for (std::size_t k = 0; k < y.size(); ++k) {
    normal += weight[k] * X[k] * X[k].transpose();
    right += weight[k] * y[k] * X[k];
    yy += weight[k] * y[k] * y[k];
  }
  Vector best = Vector::Zero();
  double best_cost = yy;
  for (int subset = 1; subset < (1 << kFeatures); ++subset) {
    std::vector<int> used;
    for (int j = 0; j < kFeatures; ++j) {
      if (subset & (1 << j)) used.push_back(j);
    }
    const int n = static_cast<int>(used.size());
    Eigen::MatrixXd A(n, n);
    Eigen::VectorXd b(n);
    for (int i = 0; i < n; ++i) {
      b(i) = right(used[i]);
      for (int j = 0; j < n; ++j) A(i, j) = normal(used[i], used[j]);
    }
    const Eigen::VectorXd solution = A.ldlt().solve(b);
    if (!solution.allFinite() || (solution.array() < 0.0).any()) continue;
    Vector theta = Vector::Zero();
    for (int i = 0; i < n; ++i) theta(used[i]) = solution(i);
    const double cost = yy - 2.0 * theta.dot(right) + theta.dot(normal * theta);  // weighted |y - X theta|^2
    if (cost < best_cost) {
      best_cost = cost;
      best = theta;
    }
  }
  return best;
}

/// Robust fit of Var(e) / dt = features . theta, theta >= 0, for one axis: nonnegative least
/// squares of e^2 / dt weighted by 1 / model^2 (the inverse variance of e^2 / dt), iterated with the
/// samples beyond the chi-square(1) quantile c left out, the fit then divided by the truncated
/// Gaussian's E[z^2 | z^2 < c] so that it is consistent.
template <int kFeatures>
Eigen::Matrix<double, kFeatures, 1> fitVarianceDensity(const std::vector<Eigen::Matrix<double, kFeatures, 1>>& features,
                                                       const std::vector<double>& squared_rate,
                                                       const OdometryNoiseFitOptions& options) {
  using Vector = Eigen::Matrix<double, kFeatures, 1>;
  const double z = normalQuantile(0.5 * (1.0 + options.inlier_probability));
  const double cut = z * z;
  const double kept = std::erf(z / std::sqrt(2.0));
  const double consistency = 1.0 - 2.0 * z * std::exp(-0.5 * cut) / std::sqrt(2.0 * 3.141592653589793) / kept;
  std::vector<Eigen::Matrix<double, kFeatures, 1>> X;
  std::vector<double> y, weight;
  // Start: the median of e^2 / dt over chi-square(1)'s median 0.455, a flat model unmoved by gross errors.
  std::vector<double> rates = squared_rate;
  Vector theta = Vector::Zero();
  theta(0) = medianInPlace(rates) / 0.4549364231195724;
  std::vector<char> inlier(squared_rate.size(), 0), previous;
  for (int iteration = 0; iteration < std::max(1, options.max_iterations); ++iteration) {
    X.clear();
    y.clear();
    weight.clear();
    double mean_model = 0.0;
    for (std::size_t k = 0; k < squared_rate.size(); ++k) mean_model += features[k].dot(theta);
    mean_model /= static_cast<double>(std::max<std::size_t>(1, squared_rate.size()));
    const double model_floor = 1e-6 * mean_model + std::numeric_limits<double>::min();
    for (std::size_t k = 0; k < squared_rate.size(); ++k) {
      const double model = std::max(features[k].dot(theta), model_floor);
      inlier[k] = squared_rate[k] <= cut * model;
      if (!inlier[k]) continue;
      X.push_back(features[k]);
      y.push_back(squared_rate[k]);
      weight.push_back(1.0 / (model * model));
    }
    if (y.empty() || inlier == previous) break;
    previous = inlier;
    theta = nonnegativeLeastSquares<kFeatures>(X, y, weight) / consistency;
  }
  return theta;
}

}  // namespace detail

/// @brief Fit an OdometryNoise robustly from samples (a few % of gross errors barely move it): with
/// e = odometrySampleError() and the model Var(e_forward) = dt (forward_floor + alpha1 v^2 + alpha2 w^2),
/// Var(e_lateral) = dt (lateral_floor + lateral_per_forward v^2), Var(e_turn) = dt (turn_floor +
/// alpha3 v^2 + alpha4 w^2), each axis is the nonnegative weighted least squares of e^2 / dt on its
/// features, iterated with the samples beyond the chi-square(1) inlier_probability quantile of the
/// current model left out (and corrected for that truncation).
/// @return kEmptyInput (fewer than min_samples), kNonFiniteInput, kTimeOrder (a dt <= 0), kInvalidSize
/// (inlier_probability outside (0, 1))
template <typename Scalar>
Result<OdometryNoise<Scalar>> fitOdometryNoise(const std::vector<OdometrySample<Scalar>>& samples,
                                               const OdometryNoiseFitOptions& options = {}) {
  if (!(options.inlier_probability > 0.0 && options.inlier_probability < 1.0)) return Error::kInvalidSize;
  if (static_cast<int>(samples.size()) < std::max(1, options.min_samples)) return Error::kEmptyInput;
  std::vector<Eigen::Vector3d> features3;
  std::vector<Eigen::Vector2d> features2;
  std::vector<double> forward, lateral, turn;
  for (const auto& sample : samples) {
    if (!std::isfinite(sample.dt) || !std::isfinite(sample.v) || !std::isfinite(sample.w) || !sample.odometry.isFinite() ||
        !sample.truth.isFinite()) {
      return Error::kNonFiniteInput;
    }
    if (!(sample.dt > 0.0)) return Error::kTimeOrder;
    const Vector3<double> e = odometrySampleError(sample).template cast<double>();
    const double v2 = double(sample.v) * double(sample.v), w2 = double(sample.w) * double(sample.w);
    features3.emplace_back(1.0, v2, w2);
    features2.emplace_back(1.0, v2);
    forward.push_back(e(0) * e(0) / sample.dt);
    lateral.push_back(e(1) * e(1) / sample.dt);
    turn.push_back(e(2) * e(2) / sample.dt);
  }
  const Eigen::Vector3d f = detail::fitVarianceDensity<3>(features3, forward, options);
  const Eigen::Vector2d l = detail::fitVarianceDensity<2>(features2, lateral, options);
  const Eigen::Vector3d t = detail::fitVarianceDensity<3>(features3, turn, options);
  OdometryNoise<Scalar> noise;
  noise.forward_floor = Scalar(f(0));
  noise.alpha1 = Scalar(f(1));
  noise.alpha2 = Scalar(f(2));
  noise.lateral_floor = Scalar(l(0));
  noise.lateral_per_forward = Scalar(l(1));
  noise.turn_floor = Scalar(t(0));
  noise.alpha3 = Scalar(t(1));
  noise.alpha4 = Scalar(t(2));
  if (const Status valid = checkOdometryNoise(noise); !valid) return valid.error();
  return noise;
}

/// The NEES of samples under a noise model: its mean (3 for a consistent model) and per axis (1 each).
struct OdometryNees {
  double mean = 0.0;
  double forward = 0.0, lateral = 0.0, turn = 0.0;
  std::size_t count = 0;
};

/// @brief Mean NEES e^T Sigma^-1 e of samples under @p noise, Sigma = dt diag(q_forward, q_lateral,
/// q_turn) at the sample's (v, w): an approximation of integrateVelocityCommands()' covariance
/// (which a sample does not carry) that leaves out the lateral error heading noise makes along the
/// way and reads the begin frame's axes as forward and lateral, as fitOdometryNoise() does.
/// @return kEmptyInput, kNonFiniteInput, kTimeOrder (dt <= 0), kInvalidCovariance (a zero variance,
/// or checkOdometryNoise()'s error)
template <typename Scalar>
Result<OdometryNees> odometryNoiseNees(const std::vector<OdometrySample<Scalar>>& samples, const OdometryNoise<Scalar>& noise) {
  if (samples.empty()) return Error::kEmptyInput;
  if (const Status valid = checkOdometryNoise(noise); !valid) return valid.error();
  const OdometryNoise<double> q = noise.template cast<double>();
  OdometryNees nees;
  for (const auto& sample : samples) {
    if (!std::isfinite(sample.dt) || !std::isfinite(sample.v) || !std::isfinite(sample.w) || !sample.odometry.isFinite() ||
        !sample.truth.isFinite()) {
      return Error::kNonFiniteInput;
    }
    if (!(sample.dt > 0.0)) return Error::kTimeOrder;
    const double v = double(sample.v), w = double(sample.w);
    const double variances[3] = {q.forwardDensity(v, w) * sample.dt, q.lateralDensity(v) * sample.dt,
                                 q.turnDensity(v, w) * sample.dt};
    if (!(variances[0] > 0.0 && variances[1] > 0.0 && variances[2] > 0.0)) return Error::kInvalidCovariance;
    const Vector3<double> e = odometrySampleError(sample).template cast<double>();
    nees.forward += e(0) * e(0) / variances[0];
    nees.lateral += e(1) * e(1) / variances[1];
    nees.turn += e(2) * e(2) / variances[2];
  }
  nees.count = samples.size();
  const double n = static_cast<double>(samples.size());
  nees.forward /= n;
  nees.lateral /= n;
  nees.turn /= n;
  nees.mean = nees.forward + nees.lateral + nees.turn;
  return nees;
}

}  // namespace comap

#ifdef COMAP_CORE_INSTANCE
namespace comap {
COMAP_CORE_INSTANCE Result<OdometryNoise<float>> fitOdometryNoise(const std::vector<OdometrySample<float>>&,
                                                                  const OdometryNoiseFitOptions&);
COMAP_CORE_INSTANCE Result<OdometryNoise<double>> fitOdometryNoise(const std::vector<OdometrySample<double>>&,
                                                                   const OdometryNoiseFitOptions&);
COMAP_CORE_INSTANCE Result<OdometrySample<float>> odometrySample(const std::vector<VelocityCommand>&, double, double,
                                                                 const Pose2<float>&);
COMAP_CORE_INSTANCE Result<OdometrySample<double>> odometrySample(const std::vector<VelocityCommand>&, double, double,
                                                                  const Pose2<double>&);
}  // namespace comap
#endif
