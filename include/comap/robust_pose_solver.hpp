/// @file
/// Misread-proof robot pose: pair hypotheses scored by chi-square gating, the best consensus
/// refitted by maximum likelihood, the rejected observations reported.
#pragma once

#include <comap/correspondence.hpp>
#include <comap/ml_pose_solver.hpp>
#include <comap/pose2.hpp>
#include <comap/pose_estimate.hpp>
#include <comap/result.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace comap {

/// Options of solvePoseRobust().
template <typename Scalar> struct RobustOptions {
  /// An observation is consistent with a pose when its squared Mahalanobis residual is within the
  /// chi-square (2 degrees of freedom) quantile of this probability: -2 ln(1 - p) (9.21 at 0.99).
  Scalar gate_probability = Scalar(0.99);
  /// Hypothesize from every pair while there are at most this many pairs, else sample pairs.
  int max_exhaustive_pairs = 2000;
  int sampled_pairs = 500;   ///< pairs drawn (seeded, reproducible) when there are too many
  std::uint32_t seed = 1;
  /// A consensus is trusted only with at least this many members (a pair plus one witness) and a
  /// strict majority of the observations; otherwise kInconsistentObservations.
  int min_consensus = 3;
  RefineOptions<Scalar> refine;
};

/// @brief -2 ln(1 - p): the chi-square quantile of probability p for 2 degrees of freedom.
template <typename Scalar> Scalar chiSquare2Quantile(Scalar probability) {
  return Scalar(-2) * std::log1p(-probability);
}

/// @brief Squared Mahalanobis residual of correspondence @p c at pose @p T (robot frame model of
/// refinePose(): e = R^T (g - t) - l, W = (cov_robot + R^T cov_map R)^-1).
template <typename Scalar> Scalar mahalanobisSquared(const Correspondence<Scalar>& c, const Pose2<Scalar>& T) {
  const auto terms = detail::residualTerms(c, T.rotation(), T.translation());
  return terms.residual.dot(terms.weight * terms.residual);
}

/// @brief The same with the pose's own uncertainty added: e^T (W^-1 + J cov_pose J^T)^-1 e with
/// J = [-R^T | -S R^T (g - t)], the gate for a correspondence tested against an estimated pose.
template <typename Scalar>
Scalar mahalanobisSquared(const Correspondence<Scalar>& c, const Pose2<Scalar>& T, const Matrix3<Scalar>& cov_pose) {
  const auto terms = detail::residualTerms(c, T.rotation(), T.translation());
  const Matrix2<Scalar> covariance = terms.weight.inverse() + terms.jacobian * cov_pose * terms.jacobian.transpose();
  return terms.residual.dot(covariance.inverse() * terms.residual);
}

namespace detail {

/// Pose from two correspondences: heading atan2(dl x dg, dl . dg), translation through the midpoints.
template <typename Scalar>
bool pairPose(const Correspondence<Scalar>& a, const Correspondence<Scalar>& b, Pose2<Scalar>& pose) {
  const Vector2<Scalar> dl = a.p_robot - b.p_robot;
  const Vector2<Scalar> dg = a.p_map - b.p_map;
  const Scalar dot = dl.dot(dg);
  const Scalar cross = dl.x() * dg.y() - dl.y() * dg.x();
  if (!(dl.squaredNorm() > Scalar(0)) || !(dg.squaredNorm() > Scalar(0)) || (dot == Scalar(0) && cross == Scalar(0))) {
    return false;
  }
  pose.heading = std::atan2(cross, dot);
  const Vector2<Scalar> t = Scalar(0.5) * (a.p_map + b.p_map) - Pose2<Scalar>{Scalar(0), Scalar(0), pose.heading}.rotation() *
                                                                 (Scalar(0.5) * (a.p_robot + b.p_robot));
  pose.x = t.x();
  pose.y = t.y();
  return true;
}

}  // namespace detail

/// @brief Misread-proof pose (RANSAC/MSAC-style hypothesize-and-verify; Fischler and Bolles 1981):
/// 1. the ML fit of all correspondences is returned if every one passes the gate (with the fit's
///    covariance added);
/// 2. else every pair (or sampled pairs) proposes a pose, scored by how many correspondences pass
///    the chi-square gate (ties: lower truncated Mahalanobis cost);
/// 3. the best consensus is refitted by refinePose() and re-gated, with the refitted pose's own
///    covariance added (mahalanobisSquared with cov_pose), until it is stable;
/// 4. it is accepted with at least min_consensus members and a strict majority; the others are
///    listed in `rejected`.
/// With 3 known landmarks and one misread the consensus is a bare pair, so the answer is
/// kInconsistentObservations, not a guess; with 4 or more the misread is identified.
/// @return the errors of refinePose(), or kInconsistentObservations
template <typename Scalar>
Result<PoseEstimate<Scalar>> solvePoseRobust(const std::vector<Correspondence<Scalar>>& correspondences,
                                             const RobustOptions<Scalar>& options = {}) {
  static_assert(detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  const std::size_t n = correspondences.size();
  if (n < 2) return Error::kTooFewLandmarks;
  for (const auto& c : correspondences) {
    if (const Status valid = checkCorrespondence(c); !valid) return valid.error();
  }
  const Scalar gate = chiSquare2Quantile(options.gate_probability);
  const auto allPass = [&](const PoseEstimate<Scalar>& estimate) {
    return std::all_of(correspondences.begin(), correspondences.end(), [&](const Correspondence<Scalar>& c) {
      return mahalanobisSquared(c, estimate.T_map_robot, estimate.cov_pose) <= gate;
    });
  };
  // A fit of everything that does not pass, or does not converge (a misread can stall Gauss-Newton),
  // goes on to the hypotheses; degenerate geometry is the answer as it is.
  if (auto all = solvePoseMaximumLikelihood(correspondences, options.refine); all && allPass(*all)) {
    return all;
  } else if (!all && all.error() != Error::kNoConvergence) {
    return all.error();
  }
  if (n < 3) return Error::kInconsistentObservations;

  // 2. Hypotheses.
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  const std::size_t total_pairs = n * (n - 1) / 2;
  if (total_pairs <= static_cast<std::size_t>(options.max_exhaustive_pairs)) {
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = i + 1; j < n; ++j) pairs.emplace_back(i, j);
    }
  } else {
    std::mt19937 rng(options.seed);
    std::uniform_int_distribution<std::size_t> pick(0, n - 1);
    while (pairs.size() < static_cast<std::size_t>(options.sampled_pairs)) {
      const std::size_t i = pick(rng);
      const std::size_t j = pick(rng);
      if (i != j) pairs.emplace_back(i, j);
    }
  }
  std::size_t best_count = 0;
  Scalar best_cost = std::numeric_limits<Scalar>::infinity();
  Pose2<Scalar> best_pose;
  for (const auto& [i, j] : pairs) {
    Pose2<Scalar> pose;
    if (!detail::pairPose(correspondences[i], correspondences[j], pose)) continue;
    std::size_t count = 0;
    Scalar cost = Scalar(0);
    for (const auto& c : correspondences) {
      const Scalar d2 = mahalanobisSquared(c, pose);
      if (d2 <= gate) ++count;
      cost += std::min(d2, gate);
    }
    if (count > best_count || (count == best_count && cost < best_cost)) {
      best_count = count;
      best_cost = cost;
      best_pose = pose;
    }
  }
  if (best_count == 0) return Error::kInconsistentObservations;

  // 3. Refit the consensus until its membership is stable.
  std::vector<char> inlier(n, 0);
  for (std::size_t k = 0; k < n; ++k) inlier[k] = mahalanobisSquared(correspondences[k], best_pose) <= gate;
  Result<PoseEstimate<Scalar>> refit = Error::kInconsistentObservations;
  for (int round = 0; round < 8; ++round) {
    std::vector<Correspondence<Scalar>> members;
    for (std::size_t k = 0; k < n; ++k) {
      if (inlier[k]) members.push_back(correspondences[k]);
    }
    if (members.size() < static_cast<std::size_t>(std::max(options.min_consensus, 2)) || 2 * members.size() <= n) {
      return Error::kInconsistentObservations;
    }
    refit = refinePose(members, best_pose, options.refine);
    if (!refit) return refit.error();
    best_pose = refit->T_map_robot;
    bool changed = false;
    for (std::size_t k = 0; k < n; ++k) {
      // Against the refitted pose, its own uncertainty counts: a precise near landmark outside the
      // consensus is not rejected for the pose's error.
      const char now = mahalanobisSquared(correspondences[k], best_pose, refit->cov_pose) <= gate;
      changed = changed || now != inlier[k];
      inlier[k] = now;
    }
    if (!changed) break;
    if (round == 7) return Error::kInconsistentObservations;
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (!inlier[k]) refit->rejected.push_back(correspondences[k].id);
  }
  return refit;
}

}  // namespace comap
