/// @file
/// PoseEstimate: a robot pose with its quality; its Fisher information and covariance.
#pragma once

#include <comap/core/correspondence.hpp>
#include <comap/core/measurement.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/result.hpp>
#include <comap/core/types.hpp>

#include <Eigen/Cholesky>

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
/// not positive definite or a pivot of C is at or below @p min_pivot (C's pivots are at most 1)
template <typename Scalar, int N>
Status informationInverseRoot(const Eigen::Matrix<Scalar, N, N>& information, Scalar min_pivot,
                              Eigen::Matrix<Scalar, N, N>& root) {
  using Matrix = Eigen::Matrix<Scalar, N, N>;
  using Vector = Eigen::Matrix<Scalar, N, 1>;
  if (!information.allFinite()) return Error::kNonFiniteInput;
  if (!(information.diagonal().minCoeff() > Scalar(0))) return Error::kCoincidentLandmarks;
  const Vector inverse_scale = information.diagonal().cwiseSqrt().cwiseInverse();
  const Matrix symmetric = Scalar(0.5) * (information + information.transpose());
  const Matrix equilibrated = inverse_scale.asDiagonal() * symmetric * inverse_scale.asDiagonal();
  const Eigen::LLT<Matrix> llt(equilibrated);
  if (llt.info() != Eigen::Success) return Error::kDegenerateGeometry;
  const Matrix lower = llt.matrixL();
  if (!(lower.diagonal().minCoeff() > std::sqrt(std::max(min_pivot, Scalar(0))))) return Error::kDegenerateGeometry;
  root = lower.template triangularView<Eigen::Lower>().solve(Matrix::Identity()) * inverse_scale.asDiagonal();
  if (!root.allFinite()) return Error::kDegenerateGeometry;
  return {};
}

}  // namespace detail

/// @brief The covariance of an information matrix, information^-1 = root^T root from
/// detail::informationInverseRoot (equilibrated Cholesky): symmetric and positive semi-definite
/// to rounding even when the information is ill-conditioned. An information that is not positive
/// definite (or not finite) gives +inf everywhere.
template <typename Scalar, int N>
Eigen::Matrix<Scalar, N, N> covarianceFromInformation(const Eigen::Matrix<Scalar, N, N>& information) {
  using Matrix = Eigen::Matrix<Scalar, N, N>;
  Matrix root;
  if (!detail::informationInverseRoot(information, Scalar(0), root)) {
    return Matrix::Constant(std::numeric_limits<Scalar>::infinity());
  }
  const Matrix covariance = root.transpose() * root;
  return Scalar(0.5) * (covariance + covariance.transpose());
}

/// @brief Fisher information of (x, y, heading): I = sum J_i^T J_i over the whitened residuals of
/// the correspondences (whitenedPointResidual: J_i = A_i [-R^T | -S R^T (g_i - t)],
/// A_i^T A_i = (cov_robot_i + R^T cov_map_i R)^-1; notes/estimation.md, section 3.3).
template <typename Scalar>
Matrix3<Scalar> poseInformation(const std::vector<Correspondence<Scalar>>& correspondences, const Pose2<Scalar>& T) {
  Matrix3<Scalar> information = Matrix3<Scalar>::Zero();
  for (const auto& c : correspondences) {
    const WhitenedResidual<Scalar> whitened = whitenedPointResidual(T, c.p_map, c.p_robot, c.cov_robot, c.cov_map);
    information += whitened.d_pose.transpose() * whitened.d_pose;
  }
  return information;
}

/// @brief Fill cov_pose, rms_residual (sqrt of the mean |e|^2 [m]) and cost (sum |z|^2, the
/// squared Mahalanobis residuals) of @p estimate from the correspondences it used.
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
    information += whitened.d_pose.transpose() * whitened.d_pose;
  }
  estimate.num_used = static_cast<int>(used.size());
  estimate.rms_residual = used.empty() ? Scalar(0) : std::sqrt(squared / Scalar(used.size()));
  estimate.cost = cost;
  estimate.cov_pose = covarianceFromInformation(information);
}

}  // namespace comap
