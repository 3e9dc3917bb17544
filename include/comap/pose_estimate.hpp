/// @file
/// PoseEstimate: a robot pose with its quality, and the Gauss-Newton covariance of a pose.
#pragma once

#include <comap/correspondence.hpp>
#include <comap/pose2.hpp>
#include <comap/types.hpp>

#include <Eigen/Eigenvalues>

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

/// @brief The covariance of an information matrix, V diag(1 / lambda) V^T from its symmetric
/// eigendecomposition: symmetric and positive semi-definite to rounding even when the information
/// is ill-conditioned, where a plain inverse can come out with a negative eigenvalue (found by
/// fuzzing the ML solver). An information that is not positive definite gives +inf everywhere.
template <typename Scalar, int N>
Eigen::Matrix<Scalar, N, N> covarianceFromInformation(const Eigen::Matrix<Scalar, N, N>& information) {
  using Matrix = Eigen::Matrix<Scalar, N, N>;
  const Matrix symmetric = Scalar(0.5) * (information + information.transpose());
  if (!symmetric.allFinite()) return Matrix::Constant(std::numeric_limits<Scalar>::infinity());
  const Eigen::SelfAdjointEigenSolver<Matrix> eigen(symmetric);
  if (eigen.info() != Eigen::Success || !(eigen.eigenvalues().minCoeff() > Scalar(0))) {
    return Matrix::Constant(std::numeric_limits<Scalar>::infinity());
  }
  const Matrix covariance =
      eigen.eigenvectors() * eigen.eigenvalues().cwiseInverse().asDiagonal() * eigen.eigenvectors().transpose();
  return Scalar(0.5) * (covariance + covariance.transpose());
}

/// @brief Residual of one correspondence at pose T: r = p_map - (R p_robot + t), and its covariance
/// W^-1 = R cov_robot R^T + cov_map (notes/estimation.md, section 3.3).
template <typename Scalar> Vector2<Scalar> residual(const Correspondence<Scalar>& c, const Pose2<Scalar>& T) {
  return c.p_map - T * c.p_robot;
}

/// @brief d(R l + t) / d(t_x, t_y, heading) = [I_2 | R S l], from the rotated point R l.
template <typename Scalar> Eigen::Matrix<Scalar, 2, 3> mapPointJacobian(const Vector2<Scalar>& rotated) {
  Eigen::Matrix<Scalar, 2, 3> jacobian;
  jacobian.template leftCols<2>().setIdentity();
  jacobian.col(2) = Vector2<Scalar>(-rotated.y(), rotated.x());
  return jacobian;
}

/// @brief Fisher information of (x, y, heading): I = sum J_i^T W_i J_i, J_i = [I_2 | R S l_i],
/// S = [0 -1; 1 0], W_i = (R cov_robot_i R^T + cov_map_i)^-1.
template <typename Scalar>
Matrix3<Scalar> poseInformation(const std::vector<Correspondence<Scalar>>& correspondences, const Pose2<Scalar>& T) {
  const Matrix2<Scalar> rotation = T.rotation();
  Matrix3<Scalar> information = Matrix3<Scalar>::Zero();
  for (const auto& c : correspondences) {
    const Matrix2<Scalar> weight =
        (rotation * c.cov_robot * rotation.transpose() + c.cov_map).inverse();
    const Eigen::Matrix<Scalar, 2, 3> jacobian = mapPointJacobian<Scalar>(rotation * c.p_robot);
    information += jacobian.transpose() * weight * jacobian;
  }
  return information;
}

/// @brief Fill cov_pose, rms_residual and cost of @p estimate from the correspondences it used.
template <typename Scalar>
void fillPoseQuality(const std::vector<Correspondence<Scalar>>& used, PoseEstimate<Scalar>& estimate) {
  const Pose2<Scalar>& T = estimate.T_map_robot;
  const Matrix2<Scalar> rotation = T.rotation();
  Scalar squared = Scalar(0);
  Scalar cost = Scalar(0);
  for (const auto& c : used) {
    const Vector2<Scalar> r = residual(c, T);
    squared += r.squaredNorm();
    cost += r.dot((rotation * c.cov_robot * rotation.transpose() + c.cov_map).inverse() * r);
  }
  estimate.num_used = static_cast<int>(used.size());
  estimate.rms_residual = used.empty() ? Scalar(0) : std::sqrt(squared / Scalar(used.size()));
  estimate.cost = cost;
  estimate.cov_pose = covarianceFromInformation(poseInformation(used, T));
}

}  // namespace comap
