/// @file
/// How well a pose is determined: condition number, position and heading dilution, and the
/// degeneracy gate every solver applies.
#pragma once

#include <comap/core/pose_estimate.hpp>
#include <comap/core/result.hpp>
#include <comap/core/small_matrix.hpp>
#include <comap/core/types.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace comap {

/// Quality figures of a pose covariance.
template <typename Scalar> struct PoseDiagnostics {
  /// lambda_max / lambda_min of the information (x [m], y [m], heading [rad]); infinite if singular.
  Scalar condition_number = Scalar(0);
  Scalar position_sigma = Scalar(0);  ///< sqrt(Var x + Var y) [m]: the position dilution
  Scalar heading_sigma = Scalar(0);   ///< sqrt(Var heading) [rad]: the heading dilution
};

/// @brief Diagnostics of a 3x3 pose covariance (eigenvalues of the symmetric matrix by Jacobi sweeps).
template <typename Scalar> PoseDiagnostics<Scalar> diagnose(const Matrix3<Scalar>& cov_pose) {
  PoseDiagnostics<Scalar> diagnostics;
  const Vector3<Scalar> eigenvalues = symmetricEigenvalues(cov_pose);
  const Scalar smallest = std::min({eigenvalues(0), eigenvalues(1), eigenvalues(2)});
  const Scalar largest = std::max({eigenvalues(0), eigenvalues(1), eigenvalues(2)});
  // cond(I) = cond(I^-1): the covariance's largest over smallest eigenvalue.
  // An eigenvalue at the rounding level of the largest is zero: the matrix is singular.
  const Scalar singular = Scalar(16) * std::numeric_limits<Scalar>::epsilon() * std::abs(largest);
  diagnostics.condition_number =
      smallest > singular ? largest / smallest : std::numeric_limits<Scalar>::infinity();
  diagnostics.position_sigma = std::sqrt(std::max(Scalar(0), cov_pose(0, 0) + cov_pose(1, 1)));
  diagnostics.heading_sigma = std::sqrt(std::max(Scalar(0), cov_pose(2, 2)));
  return diagnostics;
}

/// The line between a determined pose and a degenerate one.
struct GeometryGate {
  /// A pose whose heading standard deviation exceeds this [rad] is not determined in practice:
  /// the known landmarks are (nearly) coincident as seen from the robot, relative to their noise.
  /// Var(heading) ~= 1 / sum w_i |l_i - l_bar|^2, so 0.25 rad (14 deg) means a spread of about
  /// 4 sigma; at 2 m from the landmarks it would move the robot by 0.5 m.
  double max_heading_sigma = 0.25;
};

/// @return kDegenerateGeometry when the covariance is not finite, not positive definite on its
/// diagonal, or its heading sigma exceeds the gate
template <typename Scalar> Status checkGeometry(const Matrix3<Scalar>& cov_pose, const GeometryGate& gate) {
  if (!cov_pose.allFinite() || !(cov_pose.diagonal().minCoeff() > Scalar(0))) return Error::kDegenerateGeometry;
  if (std::sqrt(static_cast<double>(cov_pose(2, 2))) > gate.max_heading_sigma) return Error::kDegenerateGeometry;
  return {};
}

}  // namespace comap
