/// @file
/// Maximum-likelihood robot pose: Gauss-Newton on (x, y, heading) with each observation's full
/// 2x2 covariance, started from the closed form.
#pragma once

#include <comap/core/correspondence.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/measurement.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/pose_diagnostics.hpp>
#include <comap/core/pose_estimate.hpp>
#include <comap/core/pose_solver.hpp>
#include <comap/core/result.hpp>

#include <cmath>
#include <vector>

namespace comap {

/// Options of refinePose() and solvePoseMaximumLikelihood().
template <typename Scalar> struct RefineOptions {
  int max_iterations = 50;
  /// Converged when the Gauss-Newton step is this small against the estimate's own uncertainty,
  /// delta^T I delta <= step_sigmas^2 (I the information: the step in standard deviations), so
  /// that the test is the same at any distance from the origin and at any noise scale; a step that
  /// changes no coordinate (below the spacing of Scalar there) ends the iteration too.
  Scalar step_sigmas = sizeof(Scalar) >= 8 ? Scalar(1e-6) : Scalar(1e-3);
  GeometryGate geometry;  ///< the result must pass checkGeometry()
};

namespace detail {

/// The cost sum |z_i|^2, the Gauss-Newton information sum J_i^T J_i and the gradient sum J_i^T z_i
/// of whitened residuals (whitenedPointResidual) at one pose.
template <typename Scalar> struct PoseEvaluation {
  Scalar cost = Scalar(0);
  Matrix3<Scalar> information = Matrix3<Scalar>::Zero();
  Vector3<Scalar> gradient = Vector3<Scalar>::Zero();
};

/// The correspondences of a pose solve with the square roots of their information: fixed for a
/// surveyed landmark (cov_map zero), where the residual's covariance does not depend on the pose.
template <typename Scalar> class WhitenedCorrespondences {
 public:
  explicit WhitenedCorrespondences(const std::vector<Correspondence<Scalar>>& correspondences)
      : correspondences_(correspondences), roots_(correspondences.size()), surveyed_(correspondences.size()) {
    for (std::size_t k = 0; k < correspondences.size(); ++k) {
      surveyed_[k] = correspondences[k].cov_map.isZero(Scalar(0));
      if (surveyed_[k]) roots_[k] = informationSqrt(correspondences[k].cov_robot);
    }
  }

  PoseEvaluation<Scalar> evaluate(const Pose2<Scalar>& pose) const {
    PoseEvaluation<Scalar> result;
    for (std::size_t k = 0; k < correspondences_.size(); ++k) {
      const Correspondence<Scalar>& c = correspondences_[k];
      const Matrix2<Scalar> root =
          surveyed_[k] ? roots_[k] : informationSqrt(pointResidualCovariance(pose, c.cov_robot, c.cov_map));
      const WhitenedResidual<Scalar> whitened = whiten(pointResidual(pose, c.p_map, c.p_robot), root);
      result.cost += whitened.z.squaredNorm();
      result.information += gram(whitened.d_pose);
      result.gradient += transposeProduct(whitened.d_pose, whitened.z);
    }
    return result;
  }

 private:
  const std::vector<Correspondence<Scalar>>& correspondences_;
  std::vector<Matrix2<Scalar>> roots_;
  std::vector<char> surveyed_;
};

/// refinePose() on correspondences already checked by checkCorrespondence().
template <typename Scalar>
Result<PoseEstimate<Scalar>> refineValidated(const std::vector<Correspondence<Scalar>>& correspondences,
                                             const Pose2<Scalar>& initial, const RefineOptions<Scalar>& options) {
  if (!initial.isFinite()) return Error::kNonFiniteInput;
  const WhitenedCorrespondences<Scalar> whitened(correspondences);
  const Scalar slack = Scalar(1) + Scalar(16) * std::numeric_limits<Scalar>::epsilon();
  Pose2<Scalar> pose = initial;
  PoseEvaluation<Scalar> current = whitened.evaluate(pose);
  if (!std::isfinite(current.cost)) return Error::kNonFiniteInput;
  int iteration = 0;
  bool converged = false;
  while (iteration < options.max_iterations && !converged) {
    ++iteration;
    Matrix3<Scalar> root;
    if (const Status invertible = informationInverseRoot(current.information, Scalar(0), root); !invertible) {
      return invertible.error();
    }
    Vector3<Scalar> step = -transposeProduct(root, product(root, current.gradient));  // -I^-1 g
    Pose2<Scalar> candidate;
    PoseEvaluation<Scalar> next;
    bool descent = false;
    for (int halving = 0; halving < 16 && !descent; ++halving) {
      candidate = {pose.x + step.x(), pose.y + step.y(), wrapAngle(pose.heading + step.z())};
      next = whitened.evaluate(candidate);
      descent = next.cost <= current.cost * slack;
      if (!descent) step *= Scalar(0.5);
    }
    const bool unchanged = candidate.x == pose.x && candidate.y == pose.y && candidate.heading == pose.heading;
    if (!descent || unchanged) {
      converged = true;  // no descent left at rounding level, or no representable step: the minimum
      break;
    }
    converged = step.dot(product(current.information, step)) <= options.step_sigmas * options.step_sigmas;
    pose = candidate;
    current = next;
  }
  if (!converged) return Error::kNoConvergence;
  PoseEstimate<Scalar> estimate;
  estimate.T_map_robot = pose;
  estimate.cost = current.cost;
  estimate.iterations = iteration;
  estimate.num_used = static_cast<int>(correspondences.size());
  Scalar squared = Scalar(0);
  for (const auto& c : correspondences) squared += pointResidual(pose, c.p_map, c.p_robot).error.squaredNorm();
  estimate.rms_residual = std::sqrt(squared / Scalar(correspondences.size()));
  estimate.cov_pose = covarianceFromInformation(current.information);
  if (const Status determined = checkGeometry(estimate.cov_pose, options.geometry); !determined) {
    return determined.error();
  }
  return estimate;
}

}  // namespace detail

/// @brief Maximum-likelihood pose by Gauss-Newton from @p initial: minimizes
///   sum_i e_i^T W_i e_i,  e_i = R^T (g_i - t) - l_i,  W_i = (cov_robot_i + R^T cov_map_i R)^-1
/// (the whitened residuals of measurement.hpp),
/// the negative log-likelihood of l_i = R^T (g_i - t) + n_i (notes/estimation.md, section 3.3),
/// with step halving when a step raises the cost. cov_pose is the inverse Gauss-Newton information
/// sum J^T W J at the solution; cost the final Mahalanobis sum; iterations the steps taken.
/// @return kTooFewLandmarks (n < 2), kNonFiniteInput, kInvalidCovariance, kCoincidentLandmarks
/// (an information with a zero diagonal entry: every landmark at the robot), kDegenerateGeometry
/// (an information singular to rounding, or checkGeometry), kNoConvergence (max_iterations
/// without a step below step_sigmas)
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

#ifdef COMAP_CORE_INSTANCE
namespace comap {
COMAP_CORE_INSTANCE Result<PoseEstimate<float>> refinePose(const std::vector<Correspondence<float>>&, const Pose2<float>&, const RefineOptions<float>&);
COMAP_CORE_INSTANCE Result<PoseEstimate<double>> refinePose(const std::vector<Correspondence<double>>&, const Pose2<double>&, const RefineOptions<double>&);
COMAP_CORE_INSTANCE Result<PoseEstimate<float>> solvePoseMaximumLikelihood(const std::vector<Correspondence<float>>&, const RefineOptions<float>&);
COMAP_CORE_INSTANCE Result<PoseEstimate<double>> solvePoseMaximumLikelihood(const std::vector<Correspondence<double>>&, const RefineOptions<double>&);
}  // namespace comap
#endif
