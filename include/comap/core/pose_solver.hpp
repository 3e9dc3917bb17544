/// @file
/// solvePose2(): the optimal closed-form robot pose from all correspondences in one O(n) pass.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/correspondence.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/pose_diagnostics.hpp>
#include <comap/core/pose_estimate.hpp>
#include <comap/core/result.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace comap {

/// A point seen in the robot frame matched to its map position, with a scalar weight
/// w = 1 / sigma^2: the lean input of the closed form (24 bytes in float, 40 in double).
template <typename Scalar> struct WeightedPointPair {
  Vector2<Scalar> p_robot = Vector2<Scalar>::Zero();
  Vector2<Scalar> p_map = Vector2<Scalar>::Zero();
  Scalar weight = Scalar(1);
};

/// @brief The closed form's scalar weights of correspondences: w_i = 2 / tr(cov_robot_i + cov_map_i)
/// (= 1 / sigma_i^2 for isotropic noise).
template <typename Scalar>
std::vector<WeightedPointPair<Scalar>> weightedPairsOf(const std::vector<Correspondence<Scalar>>& correspondences) {
  std::vector<WeightedPointPair<Scalar>> pairs;
  pairs.reserve(correspondences.size());
  for (const auto& c : correspondences) {
    pairs.push_back({c.p_robot, c.p_map, Scalar(2) / (c.cov_robot.trace() + c.cov_map.trace())});
  }
  return pairs;
}

namespace detail {

template <typename Scalar> double closedFormWeight(const WeightedPointPair<Scalar>& pair) {
  return static_cast<double>(pair.weight);
}
template <typename Scalar> double closedFormWeight(const Correspondence<Scalar>& c) {
  return 2.0 / (static_cast<double>(c.cov_robot.trace()) + static_cast<double>(c.cov_map.trace()));
}

/// A heading measured directly (an oriented correspondence): its information kappa = 1 / variance
/// and the heading phi = yaw_map - yaw_robot; kappa 0 for a point alone.
struct DirectHeading {
  double kappa = 0.0, phi = 0.0;
};
template <typename Scalar> DirectHeading directHeading(const WeightedPointPair<Scalar>&) { return {}; }
template <typename Scalar> DirectHeading directHeading(const Correspondence<Scalar>& c) {
  if (!c.oriented) return {};
  return {1.0 / static_cast<double>(c.yaw_variance), static_cast<double>(c.yaw_map) - static_cast<double>(c.yaw_robot)};
}

/// The closed form over anything with p_robot, p_map, a closedFormWeight() and a directHeading().
template <typename Scalar, typename Pair>
Result<PoseEstimate<Scalar>> solveClosedForm(const std::vector<Pair>& pairs, const GeometryGate& gate) {
  const std::size_t n = pairs.size();
  if (n == 0) return Error::kTooFewLandmarks;
  using V = Vector2<detail::Wide<Scalar>>;
  const V l0 = pairs.front().p_robot.template cast<double>();
  const V g0 = pairs.front().p_map.template cast<double>();
  double sum_w = 0.0;
  double min_w = std::numeric_limits<double>::infinity();
  V sum_a = V::Zero(), sum_b = V::Zero();
  V sum_ab = V::Zero();        // (sum w a_x b_x, sum w a_y b_y)
  V sum_ab_swapped = V::Zero();  // (sum w a_x b_y, sum w a_y b_x)
  V sum_aa = V::Zero(), sum_bb = V::Zero();
  double sum_kappa = 0.0;
  int measured_headings = 0;
  V sum_heading = V::Zero();  // sum kappa (cos phi, sin phi) of the headings measured directly
  for (const auto& pair : pairs) {
    const DirectHeading direct = directHeading(pair);
    if (direct.kappa > 0.0) {
      ++measured_headings;
      sum_kappa += direct.kappa;
      sum_heading += direct.kappa * V(std::cos(direct.phi), std::sin(direct.phi));
    }
    const double w = closedFormWeight(pair);
    const V a = pair.p_robot.template cast<double>() - l0;
    const V b = pair.p_map.template cast<double>() - g0;
    const V wa = w * a;
    const V wb = w * b;
    sum_w += w;
    min_w = std::min(min_w, w);
    sum_a += wa;
    sum_b += wb;
    sum_ab += wa.cwiseProduct(b);
    sum_ab_swapped += wa.cwiseProduct(V(b.y(), b.x()));
    sum_aa += wa.cwiseProduct(a);
    sum_bb += wb.cwiseProduct(b);
  }
  const double checksum = sum_w + sum_a.sum() + sum_b.sum() + sum_ab.sum() + sum_ab_swapped.sum() + sum_aa.sum() + sum_bb.sum();
  if (!std::isfinite(checksum) || !std::isfinite(sum_kappa + sum_heading.sum())) return Error::kNonFiniteInput;
  if (!(min_w > 0.0) || !std::isfinite(sum_w)) return Error::kInvalidCovariance;
  const bool oriented = sum_kappa > 0.0;
  if (n < 2 && !oriented) return Error::kTooFewLandmarks;
  // W times the centred sums a . b and a x b, without a division, so that atan2 (the slowest
  // step) starts at once: the heading is atan2(W cross, W dot). A heading measured directly adds
  // kappa (cos phi, sin phi): its cost kappa (phi - h)^2 ~ 2 kappa (1 - cos(phi - h)).
  const double dot_w = sum_w * (sum_ab.sum() + sum_heading.x()) - sum_a.dot(sum_b);
  const double cross_w = sum_w * (sum_ab_swapped.x() - sum_ab_swapped.y() + sum_heading.y()) -
                         (sum_a.x() * sum_b.y() - sum_a.y() * sum_b.x());
  double heading = atan2ByAtan(cross_w, dot_w);
  const double inv_w = 1.0 / sum_w;  // three divisions in all: 1 / W, 1 / |(dot, cross)|, 1 / S
  const V mean_a = sum_a * inv_w;
  const V mean_b = sum_b * inv_w;
  const double dot = dot_w * inv_w;
  const double cross = cross_w * inv_w;
  const double spread_robot = sum_aa.sum() - sum_w * mean_a.squaredNorm();
  const double spread_map = sum_bb.sum() - sum_w * mean_b.squaredNorm();
  // Coincident: the weighted spread is at the level of rounding of the shifted coordinates.
  const double eps = std::numeric_limits<Scalar>::epsilon();
  const double tolerance = 16.0 * eps * (sum_aa.sum() + sum_bb.sum()) + std::numeric_limits<double>::min();
  if (!oriented && (!(spread_robot > tolerance) || !(spread_map > tolerance))) return Error::kCoincidentLandmarks;
  const double length = std::sqrt(dot * dot + cross * cross);
  if (!(length > 0.0)) return Error::kDegenerateGeometry;
  const double inv_spread = 1.0 / (std::max(spread_robot, 0.0) + sum_kappa);  // the heading's information
  const double max_sigma = static_cast<double>(gate.max_heading_sigma);
  if (!(max_sigma >= 0.0 && inv_spread <= max_sigma * max_sigma)) return Error::kDegenerateGeometry;
  const double inv_length = 1.0 / length;
  const double c = dot * inv_length;  // cos and sin of the heading, without trigonometry
  const double s = cross * inv_length;
  const V centroid_l = l0 + mean_a;
  const V rotated = V(c * centroid_l.x() - s * centroid_l.y(), s * centroid_l.x() + c * centroid_l.y());
  const V t = g0 + mean_b - rotated;
  if (heading <= -pi<double>) heading = pi<double>;
  Result<PoseEstimate<Scalar>> result = PoseEstimate<Scalar>{};  // filled in place, returned without a copy
  PoseEstimate<Scalar>& estimate = *result;
  estimate.T_map_robot = {Scalar(t.x()), Scalar(t.y()), Scalar(heading)};
  const double cost = std::max(0.0, spread_robot + spread_map + 2.0 * sum_kappa - 2.0 * length);
  // the points' own cost at this heading (the measured headings' part left out), for the RMS in metres
  const double point_cost =
      oriented ? std::max(0.0, spread_robot + spread_map - 2.0 * ((dot - sum_heading.x()) * c + (cross - sum_heading.y()) * s)) : cost;
  estimate.cost = Scalar(cost);
  estimate.rms_residual = Scalar(std::sqrt(point_cost * inv_w));
  estimate.num_used = static_cast<int>(n);
  estimate.num_oriented = measured_headings;
  // v = R S l_bar = (-(R l_bar)_y, (R l_bar)_x): the lever arm from the landmark centroid.
  const double vx = -rotated.y(), vy = rotated.x();
  estimate.cov_pose << Scalar(inv_w + vx * vx * inv_spread), Scalar(vx * vy * inv_spread), Scalar(-vx * inv_spread),
      Scalar(vx * vy * inv_spread), Scalar(inv_w + vy * vy * inv_spread), Scalar(-vy * inv_spread),
      Scalar(-vx * inv_spread), Scalar(-vy * inv_spread), Scalar(inv_spread);
  return result;
}

}  // namespace detail

/// @brief Weighted least-squares rigid alignment in 2-D (weighted Procrustes; Umeyama 1991 for
/// d = 2 without scale, with no SVD and no reflection): minimizes sum w_i |g_i - R l_i - t|^2 by
///   a_i = l_i - l_bar, b_i = g_i - g_bar (weighted centroids),
///   heading = atan2(sum w a_i x b_i, sum w a_i . b_i),  t = g_bar - R l_bar.
/// One pass, shifted by the first pair and accumulated in double, so map coordinates of 1e6 m
/// lose nothing; no allocation. cov_pose is the inverse information of the isotropic model
/// (w_i = 1 / sigma_i^2), in closed form:
///   Var(heading) = 1 / S,  Cov(t) = I / W + v v^T / S,  Cov(t, heading) = -v / S,
/// S = sum w |a_i|^2, W = sum w, v = R [0 -1; 1 0] l_bar (notes/estimation.md, section 3.3);
/// cost = sum w |r_i|^2 at the optimum (plus the measured headings' 2 kappa (1 - cos(phi - h))),
/// rms_residual = sqrt(sum w |r_i|^2 / W). Exact (ML) for isotropic
/// noise; with range-bearing noise it starts refinePose(). Oriented correspondences (their
/// heading phi = yaw_map - yaw_robot measured with information kappa = 1 / yaw_variance) add
/// kappa (cos phi, sin phi) to (dot, cross) and kappa to S, so that one oriented landmark alone
/// gives the pose: heading phi, t = g - R l.
/// @return kTooFewLandmarks (n < 2 and none oriented), kNonFiniteInput, kInvalidCovariance (a
/// weight <= 0 or not finite), kCoincidentLandmarks (all robot-frame points, or all map points, at
/// one point, none oriented),
/// kDegenerateGeometry (heading sigma above gate.max_heading_sigma)
template <typename Scalar>
Result<PoseEstimate<Scalar>> solvePose2(const std::vector<WeightedPointPair<Scalar>>& pairs, const GeometryGate& gate = {}) {
  static_assert(detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  return detail::solveClosedForm<Scalar>(pairs, gate);
}

/// @brief solvePose2() on correspondences, weighted by weightedPairsOf(); the covariances must be
/// positive definite (checkCorrespondence), not only of positive trace.
/// @return as above, and kInvalidCovariance for a covariance that is not
template <typename Scalar>
Result<PoseEstimate<Scalar>> solvePose2(const std::vector<Correspondence<Scalar>>& correspondences,
                                        const GeometryGate& gate = {}) {
  if (const Status enough = checkPoseCount(correspondences); !enough) return enough.error();
  for (const auto& c : correspondences) {
    if (const Status valid = checkCorrespondence(c); !valid) return valid.error();
  }
  return detail::solveClosedForm<Scalar>(correspondences, gate);
}

}  // namespace comap

#ifdef COMAP_CORE_INSTANCE
namespace comap {
COMAP_CORE_INSTANCE Result<PoseEstimate<float>> solvePose2(const std::vector<WeightedPointPair<float>>&, const GeometryGate&);
COMAP_CORE_INSTANCE Result<PoseEstimate<double>> solvePose2(const std::vector<WeightedPointPair<double>>&, const GeometryGate&);
COMAP_CORE_INSTANCE Result<PoseEstimate<float>> solvePose2(const std::vector<Correspondence<float>>&, const GeometryGate&);
COMAP_CORE_INSTANCE Result<PoseEstimate<double>> solvePose2(const std::vector<Correspondence<double>>&, const GeometryGate&);
}  // namespace comap
#endif
