/// @file
/// The study's pose solver: one pose per pair of known landmarks (4x4 system), averaged over pairs.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/correspondence.hpp>
#include <comap/core/pose_diagnostics.hpp>
#include <comap/core/pose_estimate.hpp>
#include <comap/core/result.hpp>

#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace comap {

/// How solvePoseStudy() averages the pair headings.
enum class HeadingMean {
  kCircular,    ///< atan2(sum sin, sum cos): correct everywhere (default)
  kArithmetic,  ///< the study's plain mean of headings in [0, 2 pi): wrong near 0 = 2 pi
};

/// Options of solvePoseStudy().
struct StudySolverOptions {
  HeadingMean heading_mean = HeadingMean::kCircular;
  /// checkGeometry() on the result's covariance; off by default, so that the study's method gives
  /// a pose wherever the study gave one (its covariance is large near headings 0 and pi).
  GeometryGate geometry{std::numeric_limits<double>::infinity()};
};

/// Floor on |sin h| in the first-order heading sensitivity of acos: below it the linearization
/// fails (the true spread of acos(k cos h) at h = 0 is about sqrt(2 sigma_k), not infinite).
template <typename Scalar> inline constexpr Scalar kStudyMinimumSine = Scalar(0.05);

/// @brief Two points closer than this [m] count as coincident: sqrt(epsilon) times the coordinates'
/// magnitude, at least sqrt(epsilon) (1.5e-8 m in double, 3.5e-4 m in float).
template <typename Scalar> Scalar coincidenceTolerance(const Vector2<Scalar>& a, const Vector2<Scalar>& b) {
  const Scalar magnitude = std::max({Scalar(1), a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff()});
  return std::sqrt(std::numeric_limits<Scalar>::epsilon()) * magnitude;
}

/// The solution of one pair's 4x4 system and its sensitivities.
template <typename Scalar> struct StudyPairSolution {
  Eigen::Matrix<Scalar, 4, 1> u;     ///< (sin, cos, x0, y0) as solved, before clamping
  Matrix4<Scalar> inverse;           ///< A^-1, for the first-order sensitivities of u
};

/// @brief One pair's system (Romero Salas 2017, Eq. 10), solved by column-pivoting Householder QR:
///   [-y1 x1 1 0; x1 y1 0 1; -y2 x2 1 0; x2 y2 0 1] (sin, cos, x0, y0)^T = (X1, Y1, X2, Y2)^T
/// with (x, y) robot-frame and (X, Y) map positions. The caller guarantees a non-coincident pair.
template <typename Scalar>
StudyPairSolution<Scalar> solveStudySystem(const Correspondence<Scalar>& first, const Correspondence<Scalar>& second) {
  Matrix4<Scalar> a;
  a << -first.p_robot.y(), first.p_robot.x(), 1, 0,
       first.p_robot.x(), first.p_robot.y(), 0, 1,
       -second.p_robot.y(), second.p_robot.x(), 1, 0,
       second.p_robot.x(), second.p_robot.y(), 0, 1;
  const Eigen::Matrix<Scalar, 4, 1> b(first.p_map.x(), first.p_map.y(), second.p_map.x(), second.p_map.y());
  const Eigen::ColPivHouseholderQR<Matrix4<Scalar>> qr(a);
  return {qr.solve(b), qr.solve(Matrix4<Scalar>::Identity())};
}

/// @brief Pose from one pair: x0, y0 of solveStudySystem() and heading = studyHeading(sin, cos) in
/// [0, 2 pi] (clamp, then acos with the quadrant rule of the study's Pseudocode 4).
template <typename Scalar>
Vector3<Scalar> solveStudyPair(const Correspondence<Scalar>& first, const Correspondence<Scalar>& second) {
  const auto solution = solveStudySystem(first, second);
  return {solution.u(2), solution.u(3), studyHeading(solution.u(0), solution.u(1))};
}

/// @brief The study's localization (Romero Salas 2017, section 3.2.1): for every pair of
/// correspondences solve solveStudyPair(), then average x0 and y0 and the headings (circular mean
/// by default, the study's arithmetic mean on request). Pairs whose two points coincide in the
/// robot or the map frame are skipped; ids in no usable pair are reported in `rejected`.
/// cov_pose is this estimator's own first-order covariance (not the Cramer-Rao bound it misses):
/// the sensitivities of each pair's solution, d u = A^-1 (d b - [R; 0] d l), with the heading's
/// d h = -+ d c / max(sqrt(1 - c^2), kStudyMinimumSine) (acos, the study's extractor: its scale
/// error enters the heading as cot h times it), averaged as the estimator averages them, propagated from
/// every observation's and map point's covariance. O(n^2) pairs; rms_residual and cost as
/// fillPoseQuality().
/// @return kTooFewLandmarks (n < 2), kNonFiniteInput, kInvalidCovariance, kCoincidentLandmarks
/// (every pair coincident), kAmbiguousMean (pair headings cancel out), kDegenerateGeometry
/// (checkGeometry on cov_pose)
template <typename Scalar>
Result<PoseEstimate<Scalar>> solvePoseStudy(const std::vector<Correspondence<Scalar>>& correspondences,
                                            const StudySolverOptions& options = {}) {
  static_assert(detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  const std::size_t n = correspondences.size();
  if (n < 2) return Error::kTooFewLandmarks;
  for (const auto& c : correspondences) {
    if (const Status valid = checkCorrespondence(c); !valid) return valid.error();
  }
  using Row2 = Eigen::Matrix<Scalar, 1, 2>;
  // Per correspondence k, the summed sensitivities over the pairs it is in, by its robot point
  // (index 0) and its map point (index 1): of x0 and y0, of the pair headings, and of the pair
  // headings weighted by cos and sin of them (for the circular mean's derivative).
  struct Sensitivity {
    Matrix2<Scalar> position[2] = {Matrix2<Scalar>::Zero(), Matrix2<Scalar>::Zero()};
    Row2 heading[2] = {Row2::Zero(), Row2::Zero()};
    Row2 heading_cos[2] = {Row2::Zero(), Row2::Zero()};
    Row2 heading_sin[2] = {Row2::Zero(), Row2::Zero()};
  };
  std::vector<Sensitivity> sensitivity(n);
  Scalar sum_x = Scalar(0);
  Scalar sum_y = Scalar(0);
  Scalar sum_sin = Scalar(0);
  Scalar sum_cos = Scalar(0);
  std::vector<Scalar> headings;
  std::vector<bool> in_pair(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const auto& first = correspondences[i];
      const auto& second = correspondences[j];
      const bool coincident =
          (first.p_robot - second.p_robot).norm() <= coincidenceTolerance(first.p_robot, second.p_robot) ||
          (first.p_map - second.p_map).norm() <= coincidenceTolerance(first.p_map, second.p_map);
      if (coincident) continue;
      const auto solution = solveStudySystem(first, second);
      const Scalar s = solution.u(0);
      const Scalar c = solution.u(1);
      const Scalar heading = studyHeading(s, c);
      sum_x += solution.u(2);
      sum_y += solution.u(3);
      sum_sin += std::sin(heading);
      sum_cos += std::cos(heading);
      headings.push_back(heading);
      in_pair[i] = true;
      in_pair[j] = true;
      // d u / d b = A^-1; d u / d l_k = -A^-1 [R_u; 0] with R_u = [c -s; s c] in the rows of k.
      // studyHeading reads the heading from cos alone: d h = -+ d c / sqrt(1 - c^2) (the sign of s
      // picks the branch); the derivative is infinite at c = +-1, hence the floor on the sine.
      const Scalar c_clamped = std::clamp(c, Scalar(-1), Scalar(1));
      const Scalar sine_of_heading = std::max(std::sqrt(Scalar(1) - c_clamped * c_clamped), kStudyMinimumSine<Scalar>);
      const Scalar d_heading_d_cos = (s >= Scalar(0) ? Scalar(-1) : Scalar(1)) / sine_of_heading;
      const Eigen::Matrix<Scalar, 1, 4> heading_of_u(Scalar(0), d_heading_d_cos, Scalar(0), Scalar(0));
      Matrix2<Scalar> rotation_u;
      rotation_u << c, -s, s, c;
      const std::size_t members[2] = {i, j};
      for (int m = 0; m < 2; ++m) {
        const Eigen::Matrix<Scalar, 4, 2> by_map = solution.inverse.template middleCols<2>(2 * m);
        const Eigen::Matrix<Scalar, 4, 2> by_robot = -by_map * rotation_u;
        const Eigen::Matrix<Scalar, 4, 2>* by[2] = {&by_robot, &by_map};
        auto& k = sensitivity[members[m]];
        for (int point = 0; point < 2; ++point) {
          k.position[point] += by[point]->template bottomRows<2>();
          const Row2 d_heading = heading_of_u * *by[point];
          k.heading[point] += d_heading;
          k.heading_cos[point] += std::cos(heading) * d_heading;
          k.heading_sin[point] += std::sin(heading) * d_heading;
        }
      }
    }
  }
  if (headings.empty()) return Error::kCoincidentLandmarks;
  const Scalar count = Scalar(headings.size());
  Scalar heading = Scalar(0);
  const bool arithmetic = options.heading_mean == HeadingMean::kArithmetic;
  if (arithmetic) {
    Scalar sum = Scalar(0);
    for (const Scalar h : headings) sum += h;
    heading = wrapAngle(sum / count);
  } else {
    const auto mean = circularMean(headings);
    if (!mean) return mean.error();
    heading = *mean;
  }
  PoseEstimate<Scalar> estimate;
  estimate.T_map_robot = {sum_x / count, sum_y / count, heading};
  std::vector<Correspondence<Scalar>> used;
  Matrix3<Scalar> covariance = Matrix3<Scalar>::Zero();
  const Scalar resultant = sum_sin * sum_sin + sum_cos * sum_cos;
  for (std::size_t k = 0; k < n; ++k) {
    if (!in_pair[k]) {
      estimate.rejected.push_back(correspondences[k].id);
      continue;
    }
    used.push_back(correspondences[k]);
    const Matrix2<Scalar>* point_covariance[2] = {&correspondences[k].cov_robot, &correspondences[k].cov_map};
    for (int point = 0; point < 2; ++point) {
      Eigen::Matrix<Scalar, 3, 2> jacobian;
      jacobian.template topRows<2>() = sensitivity[k].position[point] / count;
      // d atan2(S, C) = (C dS - S dC) / (S^2 + C^2) with dS = sum cos h_p dh_p, dC = -sum sin h_p dh_p.
      jacobian.row(2) = arithmetic ? Row2(sensitivity[k].heading[point] / count)
                                   : Row2((sum_cos * sensitivity[k].heading_cos[point] +
                                           sum_sin * sensitivity[k].heading_sin[point]) / resultant);
      covariance += jacobian * *point_covariance[point] * jacobian.transpose();
    }
  }
  fillPoseQuality(used, estimate);
  estimate.cov_pose = Scalar(0.5) * (covariance + covariance.transpose());
  if (const Status determined = checkGeometry(estimate.cov_pose, options.geometry); !determined) {
    return determined.error();
  }
  return estimate;
}

/// @brief solvePoseStudy() on the observations whose ids are known landmarks.
template <typename Scalar>
Result<PoseEstimate<Scalar>> solvePoseStudy(const KnownLandmarks<Scalar>& known,
                                            const std::vector<Observation<Scalar>>& observations,
                                            const StudySolverOptions& options = {}) {
  return solvePoseStudy(associate(known, observations).known, options);
}

}  // namespace comap
