/// @file
/// The study's pose solver: one pose per pair of known landmarks (4x4 system), averaged over pairs.
#pragma once

#include <comap/angles.hpp>
#include <comap/correspondence.hpp>
#include <comap/pose_estimate.hpp>
#include <comap/result.hpp>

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
};

/// @brief Two points closer than this [m] count as coincident: sqrt(epsilon) times the coordinates'
/// magnitude, at least sqrt(epsilon) (1.5e-8 m in double, 3.5e-4 m in float).
template <typename Scalar> Scalar coincidenceTolerance(const Vector2<Scalar>& a, const Vector2<Scalar>& b) {
  const Scalar magnitude = std::max({Scalar(1), a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff()});
  return std::sqrt(std::numeric_limits<Scalar>::epsilon()) * magnitude;
}

/// @brief Pose from one pair (Romero Salas 2017, Eq. 10): solve by column-pivoting Householder QR
///   [-y1 x1 1 0; x1 y1 0 1; -y2 x2 1 0; x2 y2 0 1] (sin, cos, x0, y0)^T = (X1, Y1, X2, Y2)^T
/// with (x, y) robot-frame and (X, Y) map positions; heading = studyHeading(sin, cos) in [0, 2 pi].
/// @return x0, y0 and the unwrapped heading; the caller guarantees the pair is not coincident
template <typename Scalar>
Vector3<Scalar> solveStudyPair(const Correspondence<Scalar>& first, const Correspondence<Scalar>& second) {
  Matrix4<Scalar> a;
  a << -first.p_robot.y(), first.p_robot.x(), 1, 0,
       first.p_robot.x(), first.p_robot.y(), 0, 1,
       -second.p_robot.y(), second.p_robot.x(), 1, 0,
       second.p_robot.x(), second.p_robot.y(), 0, 1;
  const Eigen::Matrix<Scalar, 4, 1> b(first.p_map.x(), first.p_map.y(), second.p_map.x(), second.p_map.y());
  const Eigen::Matrix<Scalar, 4, 1> solution = a.colPivHouseholderQr().solve(b);
  return {solution(2), solution(3), studyHeading(solution(0), solution(1))};
}

/// @brief The study's localization (Romero Salas 2017, section 3.2.1): for every pair of
/// correspondences solve solveStudyPair(), then average x0 and y0 and the headings (circular mean
/// by default, the study's arithmetic mean on request). Pairs whose two points coincide in the
/// robot or the map frame are skipped and their ids reported in `rejected` if no other pair uses
/// them. cov_pose is the Gauss-Newton covariance at the result (a lower bound for this
/// unweighted method). O(n^2) pairs.
/// @return kTooFewLandmarks (n < 2), kNonFiniteInput, kInvalidCovariance, kCoincidentLandmarks
/// (every pair coincident), kAmbiguousMean (pair headings cancel out)
template <typename Scalar>
Result<PoseEstimate<Scalar>> solvePoseStudy(const std::vector<Correspondence<Scalar>>& correspondences,
                                            const StudySolverOptions& options = {}) {
  static_assert(detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  const std::size_t n = correspondences.size();
  if (n < 2) return Error::kTooFewLandmarks;
  for (const auto& c : correspondences) {
    if (const Status valid = checkCorrespondence(c); !valid) return valid.error();
  }
  Scalar sum_x = Scalar(0);
  Scalar sum_y = Scalar(0);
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
      const Vector3<Scalar> pair = solveStudyPair(first, second);
      sum_x += pair.x();
      sum_y += pair.y();
      headings.push_back(pair.z());
      in_pair[i] = true;
      in_pair[j] = true;
    }
  }
  if (headings.empty()) return Error::kCoincidentLandmarks;
  const Scalar count = Scalar(headings.size());
  Scalar heading = Scalar(0);
  if (options.heading_mean == HeadingMean::kArithmetic) {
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
  for (std::size_t i = 0; i < n; ++i) {
    if (in_pair[i]) {
      used.push_back(correspondences[i]);
    } else {
      estimate.rejected.push_back(correspondences[i].id);
    }
  }
  fillPoseQuality(used, estimate);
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
