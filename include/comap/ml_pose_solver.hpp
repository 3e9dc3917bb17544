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
  int max_iterations = 50;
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
  Matrix2<Scalar> rotation_t;  // element-wise: GCC 12 at -O1 and above flags a copied transpose as maybe-uninitialized
  rotation_t << rotation(0, 0), rotation(1, 0), rotation(0, 1), rotation(1, 1);
  const Vector2<Scalar> predicted = rotation_t * (c.p_map - translation);
  terms.residual = predicted - c.p_robot;
  terms.jacobian.template leftCols<2>() = -rotation_t;
  terms.jacobian.col(2) = Vector2<Scalar>(predicted.y(), -predicted.x());  // -S * predicted
  const bool surveyed = c.cov_map(0, 0) == Scalar(0) && c.cov_map(1, 1) == Scalar(0) && c.cov_map(0, 1) == Scalar(0);
  terms.weight = surveyed ? c.cov_robot.inverse() : (c.cov_robot + rotation_t * c.cov_map * rotation).inverse().eval();
  return terms;
}

/// refinePose() on correspondences already checked by checkCorrespondence().
template <typename Scalar>
Result<PoseEstimate<Scalar>> refineValidated(const std::vector<Correspondence<Scalar>>& correspondences,
                                             const Pose2<Scalar>& initial, const RefineOptions<Scalar>& options) {
  if (!initial.isFinite()) return Error::kNonFiniteInput;
  // Cost sum e^T W e, Gauss-Newton information sum J^T W J and gradient sum J^T W e at a pose.
  struct Evaluation {
    Scalar cost = Scalar(0);
    Matrix3<Scalar> information = Matrix3<Scalar>::Zero();
    Vector3<Scalar> gradient = Vector3<Scalar>::Zero();
  };
  // With J_i = [-R^T | q_i] = [-I | q_i] diag(R^T, 1), q_i = -S p_i, p_i = R^T (g_i - t), the sums
  // are taken in the robot frame and rotated once: I = D^T (sum [W, -W q; -q^T W, q^T W q]) D.
  const auto evaluateAt = [&](const Pose2<Scalar>& pose) {
    Evaluation result;
    const Matrix2<Scalar> rotation = pose.rotation();
    Matrix2<Scalar> rotation_t;  // element-wise: GCC 12 at -O1 and above flags a copied transpose as maybe-uninitialized
  rotation_t << rotation(0, 0), rotation(1, 0), rotation(0, 1), rotation(1, 1);
    const Vector2<Scalar> translation = pose.translation();
    Matrix2<Scalar> sum_w = Matrix2<Scalar>::Zero();
    Vector2<Scalar> sum_wq = Vector2<Scalar>::Zero();
    Vector2<Scalar> sum_we = Vector2<Scalar>::Zero();
    Scalar sum_qwq = Scalar(0);
    Scalar sum_qwe = Scalar(0);
    for (const auto& c : correspondences) {
      const Vector2<Scalar> predicted = rotation_t * (c.p_map - translation);
      const Vector2<Scalar> e = predicted - c.p_robot;
      const Vector2<Scalar> q(predicted.y(), -predicted.x());
      const bool surveyed = c.cov_map(0, 0) == Scalar(0) && c.cov_map(1, 1) == Scalar(0) && c.cov_map(0, 1) == Scalar(0);
      const Matrix2<Scalar> w = surveyed ? c.cov_robot.inverse().eval()
                                         : (c.cov_robot + rotation_t * c.cov_map * rotation).inverse().eval();
      const Vector2<Scalar> we = w * e;
      const Vector2<Scalar> wq = w * q;
      result.cost += e.dot(we);
      sum_w += w;
      sum_wq += wq;
      sum_we += we;
      sum_qwq += q.dot(wq);
      sum_qwe += q.dot(we);
    }
    // Rotate back: the translation rows and columns carry R (from D = diag(R^T, 1)).
    result.information.template topLeftCorner<2, 2>() = rotation * sum_w * rotation_t;
    result.information.template topRightCorner<2, 1>() = -(rotation * sum_wq);
    result.information.template bottomLeftCorner<1, 2>() = result.information.template topRightCorner<2, 1>().transpose();
    result.information(2, 2) = sum_qwq;
    result.gradient.template head<2>() = -(rotation * sum_we);
    result.gradient(2) = sum_qwe;
    return result;
  };
  const Scalar slack = Scalar(1) + Scalar(16) * std::numeric_limits<Scalar>::epsilon();
  Pose2<Scalar> pose = initial;
  Evaluation current = evaluateAt(pose);
  if (!std::isfinite(current.cost)) return Error::kNonFiniteInput;
  int iteration = 0;
  bool converged = false;
  while (iteration < options.max_iterations && !converged) {
    ++iteration;
    const Eigen::LDLT<Matrix3<Scalar>> solver(current.information);
    if (solver.info() != Eigen::Success || !(solver.vectorD().minCoeff() > Scalar(0))) {
      return Error::kCoincidentLandmarks;
    }
    Vector3<Scalar> step = -solver.solve(current.gradient);
    Pose2<Scalar> candidate;
    Evaluation next;
    bool descent = false;
    for (int halving = 0; halving < 16 && !descent; ++halving) {
      candidate = {pose.x + step.x(), pose.y + step.y(), wrapAngle(pose.heading + step.z())};
      next = evaluateAt(candidate);
      descent = next.cost <= current.cost * slack;
      if (!descent) step *= Scalar(0.5);
    }
    if (!descent) {
      converged = true;  // no descent left at rounding level: the current pose is the minimum
      break;
    }
    converged = step.template head<2>().norm() <= options.step_tolerance && std::abs(step.z()) <= options.step_tolerance;
    pose = candidate;
    current = next;
  }
  const Scalar cost = current.cost;
  const Matrix3<Scalar>& information = current.information;
  if (!converged) return Error::kNoConvergence;
  PoseEstimate<Scalar> estimate;
  estimate.T_map_robot = pose;
  estimate.cost = cost;
  estimate.iterations = iteration;
  estimate.num_used = static_cast<int>(correspondences.size());
  Scalar squared = Scalar(0);
  for (const auto& c : correspondences) squared += residual(c, pose).squaredNorm();
  estimate.rms_residual = std::sqrt(squared / Scalar(correspondences.size()));
  estimate.cov_pose = covarianceFromInformation(information);
  if (const Status determined = checkGeometry(estimate.cov_pose, options.geometry); !determined) {
    return determined.error();
  }
  return estimate;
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
  for (const auto& c : correspondences) {
    if (const Status valid = checkCorrespondence(c); !valid) return valid.error();
  }
  return detail::refineValidated(correspondences, initial, options);
}

/// @brief solvePose2() for the start, then refinePose(): the ML pose with its covariance.
template <typename Scalar>
Result<PoseEstimate<Scalar>> solvePoseMaximumLikelihood(const std::vector<Correspondence<Scalar>>& correspondences,
                                                        const RefineOptions<Scalar>& options = {}) {
  if (correspondences.size() < 2) return Error::kTooFewLandmarks;
  for (const auto& c : correspondences) {
    if (const Status valid = checkCorrespondence(c); !valid) return valid.error();
  }
  const auto start = detail::solveClosedForm<Scalar>(correspondences, options.geometry);
  if (!start) return start.error();
  return detail::refineValidated(correspondences, start->T_map_robot, options);
}

}  // namespace comap
