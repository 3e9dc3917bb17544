/// @file
/// The study's pose solver: one pose per pair of known landmarks (its 4x4 system), averaged over pairs.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/correspondence.hpp>
#include <comap/core/map_centre.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/pose_diagnostics.hpp>
#include <comap/core/pose_estimate.hpp>
#include <comap/core/result.hpp>
#include <comap/core/small_matrix.hpp>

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
/// magnitude, at least sqrt(epsilon) (1.5e-8 m in double, 3.5e-4 m in float). solvePoseStudy()
/// applies it to robot-frame points and to map points relative to the landmarks' centroid, so it
/// scales with the distances in the problem, never with the map's origin.
template <typename Scalar> Scalar coincidenceTolerance(const Vector2<Scalar>& a, const Vector2<Scalar>& b) {
  const Scalar magnitude = std::max({Scalar(1), a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff()});
  return std::sqrt(std::numeric_limits<Scalar>::epsilon()) * magnitude;
}

/// The solution of one pair's 4x4 system and its sensitivities.
template <typename Scalar> struct StudyPairSolution {
  Eigen::Matrix<Scalar, 4, 1> u;     ///< (sin, cos, x0, y0) as solved, before clamping
  Matrix4<Scalar> inverse;           ///< A^-1, for the first-order sensitivities of u
};

/// @brief One pair's system (Romero Salas 2017, Eq. 10)
///   A (sin, cos, x0, y0)^T = (X1, Y1, X2, Y2)^T,  A = [-y1 x1 1 0; x1 y1 0 1; -y2 x2 1 0; x2 y2 0 1]
/// with (x, y) robot-frame and (X, Y) map positions, solved in closed form (its unique solution for
/// a non-coincident pair, which the caller guarantees; the study solved it by Eigen's
/// column-pivoting QR, which gives the same u to rounding): with d = l1 - l2 and
/// M = [-d_y d_x; d_x d_y] (M^2 = |d|^2 I), (sin, cos) = M (g1 - g2) / |d|^2 and
/// (x0, y0) = g1 - N1 (sin, cos), N1 = [-y1 x1; x1 y1]; so
///   A^-1 = [M / |d|^2, -M / |d|^2; I - N1 M / |d|^2, N1 M / |d|^2].
template <typename Scalar>
StudyPairSolution<Scalar> solveStudySystem(const Correspondence<Scalar>& first, const Correspondence<Scalar>& second) {
  const Vector2<Scalar> d = first.p_robot - second.p_robot;
  Matrix2<Scalar> m;
  m << -d.y(), d.x(), d.x(), d.y();
  const Matrix2<Scalar> m_scaled = m / d.squaredNorm();
  Matrix2<Scalar> n1;
  n1 << -first.p_robot.y(), first.p_robot.x(), first.p_robot.x(), first.p_robot.y();
  const Matrix2<Scalar> n1_m = product(n1, m_scaled);
  StudyPairSolution<Scalar> solution;
  for (int r = 0; r < 2; ++r) {  // coefficient by coefficient: cheaper to compile than 4x4 expressions
    for (int c = 0; c < 2; ++c) {
      solution.inverse(r, c) = m_scaled(r, c);
      solution.inverse(r, c + 2) = -m_scaled(r, c);
      solution.inverse(r + 2, c) = (r == c ? Scalar(1) : Scalar(0)) - n1_m(r, c);
      solution.inverse(r + 2, c + 2) = n1_m(r, c);
    }
  }
  const Vector2<Scalar> sin_cos = product(m_scaled, Vector2<Scalar>(first.p_map - second.p_map));
  const Vector2<Scalar> lever = product(n1, sin_cos);
  solution.u(0) = sin_cos.x();
  solution.u(1) = sin_cos.y();
  solution.u(2) = first.p_map.x() - lever.x();
  solution.u(3) = first.p_map.y() - lever.y();
  return solution;
}

/// @brief Pose from one pair: x0, y0 of solveStudySystem() and heading = studyHeading(sin, cos) in
/// [0, 2 pi] (clamp, then acos with the quadrant rule of the study's Pseudocode 4).
template <typename Scalar>
Vector3<Scalar> solveStudyPair(const Correspondence<Scalar>& first, const Correspondence<Scalar>& second) {
  const auto solution = solveStudySystem(first, second);
  return {solution.u(2), solution.u(3), studyHeading(solution.u(0), solution.u(1))};
}

namespace detail {

/// solvePoseStudy() on correspondences relative to their centre.
template <typename Scalar>
Result<PoseEstimate<Scalar>> solveStudyLocal(const std::vector<Correspondence<Scalar>>& correspondences,
                                             const StudySolverOptions& options) {
  const std::size_t n = correspondences.size();
  if (n < 2) return Error::kTooFewLandmarks;
  for (const auto& c : correspondences) {
    if (const Status valid = checkCorrespondence(c); !valid) return valid.error();
  }
  // Per correspondence k, the summed sensitivities over the pairs it is in, by its robot point
  // (index 0) and its map point (index 1): of x0 and y0 (rows), of the pair headings, and of the
  // pair headings weighted by cos and sin of them (for the circular mean's derivative).
  struct Sensitivity {
    Matrix2<Scalar> position[2] = {Matrix2<Scalar>::Zero(), Matrix2<Scalar>::Zero()};
    Vector2<Scalar> heading[2] = {Vector2<Scalar>::Zero(), Vector2<Scalar>::Zero()};
    Vector2<Scalar> heading_cos[2] = {Vector2<Scalar>::Zero(), Vector2<Scalar>::Zero()};
    Vector2<Scalar> heading_sin[2] = {Vector2<Scalar>::Zero(), Vector2<Scalar>::Zero()};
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
      const Scalar cos_heading = std::cos(heading), sin_heading = std::sin(heading);
      sum_x += solution.u(2);
      sum_y += solution.u(3);
      sum_sin += sin_heading;
      sum_cos += cos_heading;
      headings.push_back(heading);
      in_pair[i] = true;
      in_pair[j] = true;
      // d u / d b = A^-1; d u / d l_k = -A^-1 [R_u; 0] with R_u = [c -s; s c] in the rows of k.
      // studyHeading reads the heading from cos alone: d h = -+ d c / sqrt(1 - c^2) (the sign of s
      // picks the branch); the derivative is infinite at c = +-1, hence the floor on the sine.
      const Scalar c_clamped = std::clamp(c, Scalar(-1), Scalar(1));
      const Scalar sine_of_heading = std::max(std::sqrt(Scalar(1) - c_clamped * c_clamped), kStudyMinimumSine<Scalar>);
      const Scalar d_heading_d_cos = (s >= Scalar(0) ? Scalar(-1) : Scalar(1)) / sine_of_heading;
      const std::size_t members[2] = {i, j};
      for (int m = 0; m < 2; ++m) {
        // d u / d l_k (robot point, [0]) and d u / d g_k (map point, [1]), 4 x 2 each, by
        // coefficients: d u / d l_k = -(d u / d g_k) [c -s; s c].
        Scalar by[2][4][2];
        for (int row = 0; row < 4; ++row) {
          const Scalar g0 = solution.inverse(row, 2 * m), g1 = solution.inverse(row, 2 * m + 1);
          by[1][row][0] = g0;
          by[1][row][1] = g1;
          by[0][row][0] = -(g0 * c + g1 * s);
          by[0][row][1] = -(-g0 * s + g1 * c);
        }
        auto& k = sensitivity[members[m]];
        for (int point = 0; point < 2; ++point) {
          for (int column = 0; column < 2; ++column) {
            k.position[point](0, column) += by[point][2][column];
            k.position[point](1, column) += by[point][3][column];
            const Scalar d_heading = d_heading_d_cos * by[point][1][column];  // d h = d h / d cos * d u_1
            k.heading[point](column) += d_heading;
            k.heading_cos[point](column) += cos_heading * d_heading;
            k.heading_sin[point](column) += sin_heading * d_heading;
          }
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
      // d atan2(S, C) = (C dS - S dC) / (S^2 + C^2) with dS = sum cos h_p dh_p, dC = -sum sin h_p dh_p.
      Scalar jacobian[3][2];  // of (x0, y0, heading) by this point
      for (int column = 0; column < 2; ++column) {
        jacobian[0][column] = sensitivity[k].position[point](0, column) / count;
        jacobian[1][column] = sensitivity[k].position[point](1, column) / count;
        jacobian[2][column] = arithmetic ? sensitivity[k].heading[point](column) / count
                                         : (sum_cos * sensitivity[k].heading_cos[point](column) +
                                            sum_sin * sensitivity[k].heading_sin[point](column)) / resultant;
      }
      const Matrix2<Scalar>& p = *point_covariance[point];
      for (int a = 0; a < 3; ++a) {  // covariance += J P J^T
        for (int b = 0; b < 3; ++b) {
          covariance(a, b) += jacobian[a][0] * (p(0, 0) * jacobian[b][0] + p(0, 1) * jacobian[b][1]) +
                              jacobian[a][1] * (p(1, 0) * jacobian[b][0] + p(1, 1) * jacobian[b][1]);
        }
      }
    }
  }
  fillPoseQuality(used, estimate);
  estimate.cov_pose = covariance;
  if (const Status determined = checkGeometry(estimate.cov_pose, options.geometry); !determined) {
    return determined.error();
  }
  return estimate;
}

}  // namespace detail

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
/// Solved relative to the landmarks' centroid (MapCentre; the pair solutions are
/// translation-equivariant, so this changes only rounding), which keeps float exact far from the
/// origin and makes the coincidence test scale with the landmarks' spread, not the map origin.
/// @return kTooFewLandmarks (n < 2), kNonFiniteInput, kInvalidCovariance, kCoincidentLandmarks
/// (every pair coincident), kAmbiguousMean (pair headings cancel out), kDegenerateGeometry
/// (checkGeometry on cov_pose)
template <typename Scalar>
Result<PoseEstimate<Scalar>> solvePoseStudy(const std::vector<Correspondence<Scalar>>& correspondences,
                                            const StudySolverOptions& options = {}) {
  static_assert(detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  const MapCentre<Scalar> centre = MapCentre<Scalar>::of(correspondences);
  auto estimate = detail::solveStudyLocal(centre.toLocal(correspondences), options);
  if (estimate) estimate->T_map_robot = centre.toMap(estimate->T_map_robot);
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

#ifdef COMAP_CORE_INSTANCE
namespace comap {
COMAP_CORE_INSTANCE StudyPairSolution<float> solveStudySystem(const Correspondence<float>&, const Correspondence<float>&);
COMAP_CORE_INSTANCE StudyPairSolution<double> solveStudySystem(const Correspondence<double>&, const Correspondence<double>&);
COMAP_CORE_INSTANCE Result<PoseEstimate<float>> solvePoseStudy(const std::vector<Correspondence<float>>&, const StudySolverOptions&);
COMAP_CORE_INSTANCE Result<PoseEstimate<double>> solvePoseStudy(const std::vector<Correspondence<double>>&, const StudySolverOptions&);
}  // namespace comap
#endif
