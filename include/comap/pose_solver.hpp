/// @file
/// solvePose2(): the optimal closed-form robot pose from all correspondences in one O(n) pass.
#pragma once

#include <comap/correspondence.hpp>
#include <comap/pose2.hpp>
#include <comap/pose_diagnostics.hpp>
#include <comap/pose_estimate.hpp>
#include <comap/result.hpp>

#include <cmath>
#include <limits>
#include <vector>

namespace comap {

/// @brief Weighted least-squares rigid alignment in 2-D (weighted Procrustes; Umeyama 1991 for
/// d = 2 without scale, with no SVD and no reflection): minimizes sum w_i |g_i - R l_i - t|^2 by
///   a_i = l_i - l_bar, b_i = g_i - g_bar (weighted centroids),
///   heading = atan2(sum w a_i x b_i, sum w a_i . b_i),  t = g_bar - R l_bar,
/// with w_i = 2 / tr(cov_robot_i + cov_map_i) (= 1 / sigma_i^2 for isotropic noise). One pass,
/// shifted by the first correspondence and accumulated in double, so map coordinates of 1e6 m
/// lose nothing. cov_pose is the inverse information of the isotropic model, in closed form:
///   Var(heading) = 1 / S,  Cov(t) = I / W + v v^T / S,  Cov(t, heading) = -v / S,
/// S = sum w |a_i|^2, W = sum w, v = R [0 -1; 1 0] l_bar (notes/estimation.md, section 3.3);
/// cost = sum w |r_i|^2 at the optimum, rms_residual its weighted RMS. Exact (ML) for isotropic
/// noise; for range-bearing noise use it to start refinePose().
/// @return kTooFewLandmarks (n < 2), kNonFiniteInput, kInvalidCovariance (a weight <= 0 or not
/// finite), kCoincidentLandmarks (all robot-frame points, or all map points, at one point),
/// kDegenerateGeometry (heading sigma above gate.max_heading_sigma)
template <typename Scalar>
Result<PoseEstimate<Scalar>> solvePose2(const std::vector<Correspondence<Scalar>>& correspondences,
                                        const GeometryGate& gate = {}) {
  static_assert(detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  const std::size_t n = correspondences.size();
  if (n < 2) return Error::kTooFewLandmarks;
  const auto& reference = correspondences.front();
  const double l0x = double(reference.p_robot.x()), l0y = double(reference.p_robot.y());
  const double g0x = double(reference.p_map.x()), g0y = double(reference.p_map.y());
  double sum_w = 0, sum_ax = 0, sum_ay = 0, sum_bx = 0, sum_by = 0;
  double sum_dot = 0, sum_cross = 0, sum_aa = 0, sum_bb = 0;
  bool finite = true;
  for (const auto& c : correspondences) {
    const double trace = double(c.cov_robot.trace()) + double(c.cov_map.trace());
    const double w = 2.0 / trace;
    const double ax = double(c.p_robot.x()) - l0x, ay = double(c.p_robot.y()) - l0y;
    const double bx = double(c.p_map.x()) - g0x, by = double(c.p_map.y()) - g0y;
    finite = finite && (w > 0.0) && (w < std::numeric_limits<double>::infinity());
    sum_w += w;
    sum_ax += w * ax;
    sum_ay += w * ay;
    sum_bx += w * bx;
    sum_by += w * by;
    sum_dot += w * (ax * bx + ay * by);
    sum_cross += w * (ax * by - ay * bx);
    sum_aa += w * (ax * ax + ay * ay);
    sum_bb += w * (bx * bx + by * by);
  }
  const double centre_check = sum_ax + sum_ay + sum_bx + sum_by + sum_dot + sum_cross + sum_aa + sum_bb;
  if (!std::isfinite(centre_check) || !std::isfinite(sum_w)) return Error::kNonFiniteInput;
  if (!finite) return Error::kInvalidCovariance;
  const double mean_ax = sum_ax / sum_w, mean_ay = sum_ay / sum_w;
  const double mean_bx = sum_bx / sum_w, mean_by = sum_by / sum_w;
  const double dot = sum_dot - sum_w * (mean_ax * mean_bx + mean_ay * mean_by);
  const double cross = sum_cross - sum_w * (mean_ax * mean_by - mean_ay * mean_bx);
  const double spread_robot = sum_aa - sum_w * (mean_ax * mean_ax + mean_ay * mean_ay);
  const double spread_map = sum_bb - sum_w * (mean_bx * mean_bx + mean_by * mean_by);
  // Coincident: the weighted spread is at the level of rounding of the shifted coordinates.
  const double eps = std::numeric_limits<Scalar>::epsilon();
  const double tolerance = 16.0 * eps * (sum_aa + sum_bb) + std::numeric_limits<double>::min();
  if (!(spread_robot > tolerance) || !(spread_map > tolerance)) return Error::kCoincidentLandmarks;
  const double heading = std::atan2(cross, dot);
  const double c = std::cos(heading), s = std::sin(heading);
  const double centroid_lx = l0x + mean_ax, centroid_ly = l0y + mean_ay;
  const double tx = g0x + mean_bx - (c * centroid_lx - s * centroid_ly);
  const double ty = g0y + mean_by - (s * centroid_lx + c * centroid_ly);
  PoseEstimate<Scalar> estimate;
  estimate.T_map_robot = {Scalar(tx), Scalar(ty), wrapAngle(Scalar(heading))};
  const double cost = std::max(0.0, spread_robot + spread_map - 2.0 * std::hypot(dot, cross));
  estimate.cost = Scalar(cost);
  estimate.rms_residual = Scalar(std::sqrt(cost / sum_w));
  estimate.num_used = static_cast<int>(n);
  // v = R S l_bar = (-(s lx + c ly), c lx - s ly): the lever arm from the landmark centroid.
  const double vx = -(s * centroid_lx + c * centroid_ly), vy = c * centroid_lx - s * centroid_ly;
  Matrix3<Scalar> covariance;
  covariance << Scalar(1.0 / sum_w + vx * vx / spread_robot), Scalar(vx * vy / spread_robot), Scalar(-vx / spread_robot),
      Scalar(vx * vy / spread_robot), Scalar(1.0 / sum_w + vy * vy / spread_robot), Scalar(-vy / spread_robot),
      Scalar(-vx / spread_robot), Scalar(-vy / spread_robot), Scalar(1.0 / spread_robot);
  estimate.cov_pose = covariance;
  if (const Status determined = checkGeometry(estimate.cov_pose, gate); !determined) return determined.error();
  return estimate;
}

}  // namespace comap
