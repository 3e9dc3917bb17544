/// @file
/// PoseEstimate: a robot pose with its quality; its Fisher information and covariance.
#pragma once

#include <comap/core/correspondence.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/measurement.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/result.hpp>
#include <comap/core/small_matrix.hpp>
#include <comap/core/types.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace comap {

/// A robot pose in the map with what it is worth. cov_pose is over (x, y, heading), map frame,
/// additive perturbation: (x, y, heading)_true = (x, y, heading)_est + delta.
template <typename Scalar> struct PoseEstimate {
  Pose2<Scalar> T_map_robot;
  Matrix3<Scalar> cov_pose = Matrix3<Scalar>::Zero();  ///< inverse Fisher information at the estimate
  Scalar rms_residual = Scalar(0);    ///< sqrt(mean |p_map - T p_robot|^2) over used landmarks [m]
  Scalar cost = Scalar(0);            ///< sum of squared Mahalanobis residuals r^T W r
  int num_used = 0;                   ///< correspondences that entered the estimate
  int num_oriented = 0;               ///< of them, the oriented ones (each adds a heading residual)
  std::vector<LandmarkId> rejected;   ///< ids of those left out (degenerate pairs, outliers); empty: all used
  int iterations = 0;                 ///< iterations of an iterative solver; 0 for closed forms
};

namespace detail {

/// @brief The inverse root of an equilibrated Cholesky factorization: information = D C D with
/// D = diag(information)^(1/2), C = L L^T (unit diagonal, so no unit or scale overflows), and
/// root = L^-1 D^-1, so that information^-1 = root^T root (a Gram matrix: symmetric and positive
/// semi-definite to rounding, where a plain inverse of an ill-conditioned information can come out
/// with a negative eigenvalue, found by fuzzing the ML solver).
/// @return kNonFiniteInput; kCoincidentLandmarks when a diagonal entry is <= 0 (a variable nothing
/// informs, e.g. the heading when every landmark is at the robot); kDegenerateGeometry when C is
/// not positive definite beyond @p min_pivot (C's pivots are at most 1)
template <typename Scalar, int N>
Status informationInverseRoot(const Eigen::Matrix<Scalar, N, N>& information, Scalar min_pivot,
                              Eigen::Matrix<Scalar, N, N>& root) {
  using Matrix = Eigen::Matrix<Scalar, N, N>;
  if (!information.allFinite()) return Error::kNonFiniteInput;
  Eigen::Matrix<Scalar, N, 1> inverse_scale;
  for (int i = 0; i < N; ++i) {
    if (!(information(i, i) > Scalar(0))) return Error::kCoincidentLandmarks;
    inverse_scale(i) = Scalar(1) / std::sqrt(information(i, i));
  }
  Matrix equilibrated;
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) equilibrated(i, j) = information(i, j) * inverse_scale(i) * inverse_scale(j);
  }
  Matrix lower;
  if (!choleskyLower(equilibrated, std::max(min_pivot, Scalar(0)), lower)) return Error::kDegenerateGeometry;
  root = lowerInverse(lower);
  for (int j = 0; j < N; ++j) root.col(j) *= inverse_scale(j);
  if (!root.allFinite()) return Error::kDegenerateGeometry;
  return {};
}

}  // namespace detail

/// @brief The covariance of an information matrix: for 3x3, information^-1 = root^T root from
/// detail::informationInverseRoot (equilibrated Cholesky), for 2x2, V diag(1 / lambda) V^T from
/// eigen2(): symmetric and positive semi-definite to rounding even when the information is
/// ill-conditioned. An information that is not positive definite beyond rounding (or not finite)
/// gives +inf everywhere.
template <typename Scalar, int N>
Eigen::Matrix<Scalar, N, N> covarianceFromInformation(const Eigen::Matrix<Scalar, N, N>& information) {
  using Matrix = Eigen::Matrix<Scalar, N, N>;
  Matrix covariance = Matrix::Constant(std::numeric_limits<Scalar>::infinity());  // unusable, until computed
  if constexpr (N == 2) {
    const Scalar scale = information.cwiseAbs().maxCoeff();
    if (!information.allFinite() || !(scale > Scalar(0))) return covariance;
    const Eigen2<Scalar> eigen = eigen2<Scalar>(information / scale);
    if (!(eigen.variances(0) > eigen.rounding(0))) return covariance;
    Matrix2<Scalar> inverse_variances = Matrix2<Scalar>::Zero();
    inverse_variances(0, 0) = Scalar(1) / (eigen.variances(0) * scale);
    inverse_variances(1, 1) = Scalar(1) / (eigen.variances(1) * scale);
    covariance = congruence(eigen.axes, inverse_variances);
  } else {
    Matrix root;
    if (!detail::informationInverseRoot(information, Scalar(0), root)) return covariance;
    covariance = gram(root);
  }
  return covariance;
}

/// @brief Fisher information of (x, y, heading): I = sum J_i^T J_i over the whitened residuals of
/// the correspondences (whitenedPointResidual: J_i = A_i [-R^T | -S R^T (g_i - t)],
/// A_i^T A_i = (cov_robot_i + R^T cov_map_i R)^-1; notes/estimation.md, section 3.3), plus
/// 1 / yaw_variance on the heading for each oriented one (addHeadingResidual).
template <typename Scalar>
Matrix3<Scalar> poseInformation(const std::vector<Correspondence<Scalar>>& correspondences, const Pose2<Scalar>& T) {
  Matrix3<Scalar> information = Matrix3<Scalar>::Zero();
  for (const auto& c : correspondences) {
    information += gram(whitenedPointResidual(T, c.p_map, c.p_robot, c.cov_robot, c.cov_map).d_pose);
    if (c.oriented) information(2, 2) += Scalar(1) / c.yaw_variance;
  }
  return information;
}

/// @brief Fill cov_pose, rms_residual (sqrt of the mean |e|^2 [m]) and cost (sum |z|^2, the
/// squared Mahalanobis residuals, the oriented ones' heading residuals included) of @p estimate
/// from the correspondences it used.
template <typename Scalar>
void fillPoseQuality(const std::vector<Correspondence<Scalar>>& used, PoseEstimate<Scalar>& estimate) {
  const Pose2<Scalar>& T = estimate.T_map_robot;
  Scalar squared = Scalar(0);
  Scalar cost = Scalar(0);
  Matrix3<Scalar> information = Matrix3<Scalar>::Zero();
  for (const auto& c : used) {
    const PointResidual<Scalar> residual = pointResidual(T, c.p_map, c.p_robot);
    const WhitenedResidual<Scalar> whitened =
        whiten(residual, informationSqrt(pointResidualCovariance(T, c.cov_robot, c.cov_map)));
    squared += residual.error.squaredNorm();
    cost += whitened.z.squaredNorm();
    information += gram(whitened.d_pose);
    PoseNormalEquations<Scalar> heading;
    addHeadingResidual(heading, T.heading, c);
    cost += heading.cost;
    information(2, 2) += heading.i22;
  }
  estimate.num_used = static_cast<int>(used.size());
  estimate.num_oriented = static_cast<int>(std::count_if(used.begin(), used.end(), [](const auto& c) { return c.oriented; }));
  estimate.rms_residual = used.empty() ? Scalar(0) : std::sqrt(squared / Scalar(used.size()));
  estimate.cost = cost;
  estimate.cov_pose = covarianceFromInformation(information);
}

}  // namespace comap

#ifdef COMAP_CORE_INSTANCE
namespace comap {
COMAP_CORE_INSTANCE Matrix2<float> covarianceFromInformation(const Matrix2<float>&);
COMAP_CORE_INSTANCE Matrix2<double> covarianceFromInformation(const Matrix2<double>&);
COMAP_CORE_INSTANCE Matrix3<float> covarianceFromInformation(const Matrix3<float>&);
COMAP_CORE_INSTANCE Matrix3<double> covarianceFromInformation(const Matrix3<double>&);
COMAP_CORE_INSTANCE Matrix3<float> poseInformation(const std::vector<Correspondence<float>>&, const Pose2<float>&);
COMAP_CORE_INSTANCE Matrix3<double> poseInformation(const std::vector<Correspondence<double>>&, const Pose2<double>&);
COMAP_CORE_INSTANCE void fillPoseQuality(const std::vector<Correspondence<float>>&, PoseEstimate<float>&);
COMAP_CORE_INSTANCE void fillPoseQuality(const std::vector<Correspondence<double>>&, PoseEstimate<double>&);
}  // namespace comap
#endif
