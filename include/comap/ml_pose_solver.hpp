/// @file
/// Maximum-likelihood robot pose: Gauss-Newton on (x, y, heading) with each observation's full
/// 2x2 covariance, started from the closed form.
#pragma once

#include <comap/correspondence.hpp>
#include <comap/pose2.hpp>
#include <comap/pose_diagnostics.hpp>
#include <comap/pose_estimate.hpp>
#include <comap/pose_solver.hpp>
#include <comap/result.hpp>

#include <cmath>
#include <vector>

namespace comap {

/// Options of refinePose() and solvePoseMaximumLikelihood().
template <typename Scalar> struct RefineOptions {
  int max_iterations = 20;
  /// Converged when the step's position part is below this [m] and its heading part below this [rad].
  Scalar step_tolerance = sizeof(Scalar) >= 8 ? Scalar(1e-10) : Scalar(1e-5);
  GeometryGate geometry;  ///< the result must pass checkGeometry()
};

namespace detail {

/// Robot-frame residual e = R^T (g - t) - l of the model l = R^T (g - t) + n, n ~ N(0, cov_robot),
/// its Jacobian by (t_x, t_y, heading) [-R^T | -S R^T (g - t)], and its weight
/// W = (cov_robot + R^T cov_map R)^-1.
template <typename Scalar> struct ResidualTerms {
  Vector2<Scalar> residual;
  Eigen::Matrix<Scalar, 2, 3> jacobian;
  Matrix2<Scalar> weight;
};

template <typename Scalar>
ResidualTerms<Scalar> residualTerms(const Correspondence<Scalar>& c, const Matrix2<Scalar>& rotation,
                                    const Vector2<Scalar>& translation) {
  ResidualTerms<Scalar> terms;
  const Matrix2<Scalar> rotation_t = rotation.transpose();
  const Vector2<Scalar> predicted = rotation_t * (c.p_map - translation);
  terms.residual = predicted - c.p_robot;
  terms.jacobian.template leftCols<2>() = -rotation_t;
  terms.jacobian.col(2) = Vector2<Scalar>(predicted.y(), -predicted.x());  // -S * predicted
  terms.weight = (c.cov_robot + rotation_t * c.cov_map * rotation).inverse();
  return terms;
}

}  // namespace detail

/// @brief Maximum-likelihood pose by Gauss-Newton from @p initial: minimizes
///   sum_i e_i^T W_i e_i,  e_i = R^T (g_i - t) - l_i,  W_i = (cov_robot_i + R^T cov_map_i R)^-1,
/// the negative log-likelihood of l_i = R^T (g_i - t) + n_i (notes/estimation.md, section 3.3),
/// with step halving when a step raises the cost. cov_pose is the inverse Gauss-Newton information
/// sum J^T W J at the solution; cost the final Mahalanobis sum; iterations the steps taken.
/// @return kTooFewLandmarks (n < 2), kNonFiniteInput, kInvalidCovariance, kCoincidentLandmarks
/// (singular information), kDegenerateGeometry (checkGeometry), kNoConvergence (max_iterations
/// without meeting step_tolerance)
template <typename Scalar>
Result<PoseEstimate<Scalar>> refinePose(const std::vector<Correspondence<Scalar>>& correspondences,
                                        const Pose2<Scalar>& initial, const RefineOptions<Scalar>& options = {}) {
  static_assert(detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  if (correspondences.size() < 2) return Error::kTooFewLandmarks;
  if (!initial.isFinite()) return Error::kNonFiniteInput;
  for (const auto& c : correspondences) {
    if (const Status valid = checkCorrespondence(c); !valid) return valid.error();
  }
  const auto evaluate = [&](const Pose2<Scalar>& pose, Matrix3<Scalar>* information, Vector3<Scalar>* gradient) {
    const Matrix2<Scalar> rotation = pose.rotation();
    const Vector2<Scalar> translation = pose.translation();
    Scalar cost = Scalar(0);
    if (information != nullptr) information->setZero();
    if (gradient != nullptr) gradient->setZero();
    for (const auto& c : correspondences) {
      const auto terms = detail::residualTerms(c, rotation, translation);
      const Vector2<Scalar> weighted = terms.weight * terms.residual;
      cost += terms.residual.dot(weighted);
      if (information != nullptr) *information += terms.jacobian.transpose() * terms.weight * terms.jacobian;
      if (gradient != nullptr) *gradient += terms.jacobian.transpose() * weighted;
    }
    return cost;
  };
  Pose2<Scalar> pose = initial;
  Matrix3<Scalar> information;
  Vector3<Scalar> gradient;
  Scalar cost = evaluate(pose, &information, &gradient);
  if (!std::isfinite(cost)) return Error::kNonFiniteInput;
  int iteration = 0;
  bool converged = false;
  while (iteration < options.max_iterations && !converged) {
    ++iteration;
    const Eigen::LDLT<Matrix3<Scalar>> solver(information);
    if (solver.info() != Eigen::Success || !(solver.vectorD().minCoeff() > Scalar(0))) {
      return Error::kCoincidentLandmarks;
    }
    Vector3<Scalar> step = -solver.solve(gradient);
    Pose2<Scalar> candidate;
    Scalar candidate_cost = Scalar(0);
    for (int halving = 0; halving < 16; ++halving) {
      candidate = {pose.x + step.x(), pose.y + step.y(), wrapAngle(pose.heading + step.z())};
      candidate_cost = evaluate(candidate, nullptr, nullptr);
      if (candidate_cost <= cost * (Scalar(1) + Scalar(16) * std::numeric_limits<Scalar>::epsilon())) break;
      step *= Scalar(0.5);
    }
    converged = step.template head<2>().norm() <= options.step_tolerance && std::abs(step.z()) <= options.step_tolerance;
    if (!(candidate_cost <= cost * (Scalar(1) + Scalar(16) * std::numeric_limits<Scalar>::epsilon()))) {
      converged = true;  // no descent left at rounding level: the current pose is the minimum
      break;
    }
    pose = candidate;
    cost = evaluate(pose, &information, &gradient);
  }
  if (!converged) return Error::kNoConvergence;
  PoseEstimate<Scalar> estimate;
  estimate.T_map_robot = pose;
  estimate.cost = cost;
  estimate.iterations = iteration;
  estimate.num_used = static_cast<int>(correspondences.size());
  Scalar squared = Scalar(0);
  for (const auto& c : correspondences) squared += residual(c, pose).squaredNorm();
  estimate.rms_residual = std::sqrt(squared / Scalar(correspondences.size()));
  estimate.cov_pose = information.inverse();
  estimate.cov_pose = Scalar(0.5) * (estimate.cov_pose + estimate.cov_pose.transpose()).eval();
  if (const Status determined = checkGeometry(estimate.cov_pose, options.geometry); !determined) {
    return determined.error();
  }
  return estimate;
}

/// @brief solvePose2() for the start, then refinePose(): the ML pose with its covariance.
template <typename Scalar>
Result<PoseEstimate<Scalar>> solvePoseMaximumLikelihood(const std::vector<Correspondence<Scalar>>& correspondences,
                                                        const RefineOptions<Scalar>& options = {}) {
  const auto start = solvePose2(correspondences, options.geometry);
  if (!start) return start.error();
  return refinePose(correspondences, start->T_map_robot, options);
}

}  // namespace comap
