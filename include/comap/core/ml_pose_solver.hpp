/// @file
/// Maximum-likelihood robot pose: Gauss-Newton on (x, y, heading) with each observation's full
/// 2x2 covariance, started from the closed form.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/correspondence.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/map_centre.hpp>
#include <comap/core/measurement.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/pose_diagnostics.hpp>
#include <comap/core/pose_estimate.hpp>
#include <comap/core/pose_solver.hpp>
#include <comap/core/result.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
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

/// The correspondences of a pose solve relative to their centroid (MapCentre), with the square
/// roots of their information: fixed for a surveyed landmark (cov_map zero), where the residual's
/// covariance does not depend on the pose. Poses passed in and out are relative to centre().
template <typename Scalar> class WhitenedCorrespondences {
 public:
  /// @param roots informationSqrt() of each cov_robot when the caller has them (surveyed ones used)
  explicit WhitenedCorrespondences(const std::vector<Correspondence<Scalar>>& correspondences,
                                   const std::vector<Matrix2<Scalar>>* roots = nullptr)
      : correspondences_(correspondences),
        centre_(MapCentre<Scalar>::of(correspondences)),
        p_local_(correspondences.size()),
        roots_(correspondences.size()),
        surveyed_(correspondences.size()) {
    for (std::size_t k = 0; k < correspondences.size(); ++k) {
      p_local_[k] = centre_.toLocal(correspondences[k].p_map);
      surveyed_[k] = correspondences[k].cov_map.isZero(Scalar(0));
      if (surveyed_[k]) roots_[k] = roots != nullptr ? (*roots)[k] : informationSqrt(correspondences[k].cov_robot);
    }
  }

  const MapCentre<Scalar>& centre() const { return centre_; }

  /// The normal equations of the whitened residuals at @p local_pose (addWhitenedResidual).
  PoseNormalEquations<Scalar> evaluate(const Pose2<Scalar>& local_pose) const {
    const Scalar c = std::cos(local_pose.heading), s = std::sin(local_pose.heading);
    PoseNormalEquations<Scalar> equations;
    for (std::size_t k = 0; k < correspondences_.size(); ++k) {
      const Correspondence<Scalar>& correspondence = correspondences_[k];
      const Matrix2<Scalar> root = surveyed_[k] ? roots_[k]
                                                : informationSqrt(pointResidualCovariance(
                                                      local_pose, correspondence.cov_robot, correspondence.cov_map));
      addWhitenedResidual(equations, local_pose, c, s, p_local_[k], correspondence.p_robot, root);
      addHeadingResidual(equations, local_pose.heading, correspondence);  // the centre does not turn
    }
    return equations;
  }

 private:
  const std::vector<Correspondence<Scalar>>& correspondences_;
  MapCentre<Scalar> centre_;
  std::vector<Vector2<Scalar>> p_local_;
  std::vector<Matrix2<Scalar>> roots_;
  std::vector<char> surveyed_;
};

/// The Gauss-Newton step -I^-1 g and g^T I^-1 g (the step's size in standard deviations, squared)
/// by an LDL^T factorization of the information (no square roots).
/// @return kNonFiniteInput (I not finite), kCoincidentLandmarks (a diagonal entry not positive:
/// every landmark at the robot), kDegenerateGeometry (a pivot not positive: I singular to rounding)
template <typename Scalar>
Status newtonStep(const Matrix3<Scalar>& information, const Vector3<Scalar>& gradient, Vector3<Scalar>& step,
                  Scalar& step_squared) {
  if (!information.allFinite()) return Error::kNonFiniteInput;
  for (int i = 0; i < 3; ++i) {
    if (!(information(i, i) > Scalar(0))) return Error::kCoincidentLandmarks;
  }
  const Scalar d0 = information(0, 0);
  const Scalar l10 = information(1, 0) / d0, l20 = information(2, 0) / d0;
  const Scalar d1 = information(1, 1) - l10 * information(1, 0);
  if (!(d1 > Scalar(0))) return Error::kDegenerateGeometry;
  const Scalar l21 = (information(2, 1) - l20 * information(1, 0)) / d1;
  const Scalar d2 = information(2, 2) - l20 * information(2, 0) - l21 * l21 * d1;
  if (!(d2 > Scalar(0))) return Error::kDegenerateGeometry;
  const Scalar y0 = gradient(0), y1 = gradient(1) - l10 * y0, y2 = gradient(2) - l20 * y0 - l21 * y1;  // L y = g
  step_squared = y0 * y0 / d0 + y1 * y1 / d1 + y2 * y2 / d2;
  const Scalar x2 = y2 / d2, x1 = y1 / d1 - l21 * x2, x0 = y0 / d0 - l10 * x1 - l20 * x2;  // D L^T x = y
  step << -x0, -x1, -x2;
  if (!step.allFinite() || !std::isfinite(step_squared)) return Error::kDegenerateGeometry;
  return {};
}

/// refinePose() on correspondences already checked by checkCorrespondence() (@p roots: as
/// WhitenedCorrespondences takes them).
template <typename Scalar>
Result<PoseEstimate<Scalar>> refineValidated(const std::vector<Correspondence<Scalar>>& correspondences,
                                             const Pose2<Scalar>& initial, const RefineOptions<Scalar>& options,
                                             const std::vector<Matrix2<Scalar>>* roots = nullptr) {
  if (!initial.isFinite()) return Error::kNonFiniteInput;
  const WhitenedCorrespondences<Scalar> whitened(correspondences, roots);
  const Scalar slack = Scalar(1) + Scalar(16) * std::numeric_limits<Scalar>::epsilon();
  Pose2<Scalar> pose = whitened.centre().toLocal(initial);  // iterated relative to the landmarks
  PoseNormalEquations<Scalar> current = whitened.evaluate(pose);
  if (!std::isfinite(current.cost)) return Error::kNonFiniteInput;
  int iteration = 0;
  bool converged = false;
  while (iteration < options.max_iterations && !converged) {
    ++iteration;
    Vector3<Scalar> step;
    Scalar step_squared = Scalar(0);
    if (const Status solved = newtonStep(current.information(), current.gradient, step, step_squared); !solved) {
      return solved.error();
    }
    // A step this small (delta^T I delta = g^T I^-1 g) is taken without evaluating its end point,
    // whose cost and information differ from the current ones by O(step_sigmas^2).
    if (step_squared <= options.step_sigmas * options.step_sigmas) {
      pose = {pose.x + step.x(), pose.y + step.y(), wrapAngle(pose.heading + step.z())};
      converged = true;
      break;
    }
    Pose2<Scalar> candidate;
    PoseNormalEquations<Scalar> next;
    bool descent = false;
    int halving = 0;
    for (; halving < 16 && !descent; ++halving) {
      candidate = {pose.x + step.x(), pose.y + step.y(), wrapAngle(pose.heading + step.z())};
      next = whitened.evaluate(candidate);
      descent = next.cost <= current.cost * slack;
      if (!descent) step *= Scalar(0.5);
    }
    // A full step that gains less than half of what the Gauss-Newton model predicts (a large
    // residual: Gauss-Newton zigzags across a valley, as with two close landmarks that disagree)
    // is shortened to the minimum of the quadratic through phi(0), phi'(0) = -2 s and phi(1),
    // alpha = s / (phi(1) - phi(0) + 2 s) (Nocedal and Wright 2006, 3.5), when that is lower.
    if (descent && halving == 1 && current.cost - next.cost < Scalar(0.5) * step_squared) {
      const Scalar alpha = step_squared / (next.cost - current.cost + Scalar(2) * step_squared);
      if (alpha > Scalar(0.05) && alpha < Scalar(0.95)) {
        const Pose2<Scalar> shorter{pose.x + alpha * step.x(), pose.y + alpha * step.y(),
                                    wrapAngle(pose.heading + alpha * step.z())};
        PoseNormalEquations<Scalar> at_shorter = whitened.evaluate(shorter);
        if (at_shorter.cost < next.cost) {
          candidate = shorter;
          next = at_shorter;
          step *= alpha;
        }
      }
    }
    const bool unchanged = candidate.x == pose.x && candidate.y == pose.y && candidate.heading == pose.heading;
    if (!descent || unchanged) {
      converged = true;  // no descent left at rounding level, or no representable step: the minimum
      break;
    }
    converged = step.dot(product(current.information(), step)) <= options.step_sigmas * options.step_sigmas;
    pose = candidate;
    current = next;
  }
  if (!converged) return Error::kNoConvergence;
  PoseEstimate<Scalar> estimate;
  estimate.T_map_robot = whitened.centre().toMap(pose);
  estimate.cost = current.cost;
  estimate.iterations = iteration;
  estimate.num_used = static_cast<int>(correspondences.size());
  estimate.num_oriented =
      static_cast<int>(std::count_if(correspondences.begin(), correspondences.end(), [](const auto& c) { return c.oriented; }));
  estimate.rms_residual = std::sqrt(current.squared_error / Scalar(correspondences.size()));
  estimate.cov_pose = covarianceFromInformation(current.information());
  if (const Status determined = checkGeometry(estimate.cov_pose, options.geometry); !determined) {
    return determined.error();
  }
  return estimate;
}

/// solvePoseMaximumLikelihood() on checked correspondences. The closed form's gate is on its
/// isotropic heading sigma (w = 2 / tr C), which a range variance growing with d^4 inflates far
/// beyond the full covariances' own: the start is not gated, the ML covariance is (checkGeometry
/// in refineValidated).
template <typename Scalar>
Result<PoseEstimate<Scalar>> maximumLikelihoodValidated(const std::vector<Correspondence<Scalar>>& correspondences,
                                                        const RefineOptions<Scalar>& options,
                                                        const std::vector<Matrix2<Scalar>>* roots = nullptr) {
  const GeometryGate ungated{std::numeric_limits<double>::infinity()};
  const auto start = solveClosedForm<Scalar>(correspondences, ungated);
  if (!start) return start.error();
  return refineValidated(correspondences, start->T_map_robot, options, roots);
}

}  // namespace detail

/// @brief Maximum-likelihood pose by Gauss-Newton from @p initial: minimizes
///   sum_i e_i^T W_i e_i,  e_i = R^T (g_i - t) - l_i,  W_i = (cov_robot_i + R^T cov_map_i R)^-1
/// (the whitened residuals of measurement.hpp),
/// the negative log-likelihood of l_i = R^T (g_i - t) + n_i (notes/estimation.md, section 3.3),
/// plus wrap(heading + yaw_robot_i - yaw_map_i)^2 / yaw_variance_i for each oriented one,
/// with step halving when a step raises the cost. cov_pose is the inverse Gauss-Newton information
/// sum J^T W J at the solution; cost the final Mahalanobis sum; iterations the steps taken.
/// @return kTooFewLandmarks (n < 2, none oriented: checkPoseCount), kNonFiniteInput,
/// kInvalidCovariance, kBearingOutOfRange (an oriented one's yaw beyond pi), kCoincidentLandmarks
/// (an information with a zero diagonal entry: every landmark at the robot), kDegenerateGeometry
/// (an information singular to rounding, or checkGeometry), kNoConvergence (max_iterations
/// without a step below step_sigmas)
template <typename Scalar>
Result<PoseEstimate<Scalar>> refinePose(const std::vector<Correspondence<Scalar>>& correspondences,
                                        const Pose2<Scalar>& initial, const RefineOptions<Scalar>& options = {}) {
  static_assert(detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  if (const Status enough = checkPoseCount(correspondences); !enough) return enough.error();
  for (const auto& c : correspondences) {
    if (const Status valid = checkCorrespondence(c); !valid) return valid.error();
  }
  return detail::refineValidated(correspondences, initial, options);
}

/// @brief solvePose2() for the start (not gated: its isotropic covariance is not the pose's), then
/// refinePose(): the ML pose with its covariance, gated by options.geometry.
template <typename Scalar>
Result<PoseEstimate<Scalar>> solvePoseMaximumLikelihood(const std::vector<Correspondence<Scalar>>& correspondences,
                                                        const RefineOptions<Scalar>& options = {}) {
  if (const Status enough = checkPoseCount(correspondences); !enough) return enough.error();
  for (const auto& c : correspondences) {
    if (const Status valid = checkCorrespondence(c); !valid) return valid.error();
  }
  return detail::maximumLikelihoodValidated(correspondences, options);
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
