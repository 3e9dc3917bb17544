/// @file
/// Misread-proof robot pose: pair hypotheses scored by chi-square gating, the best consensus
/// refitted by maximum likelihood, the rejected observations reported.
#pragma once

#include <comap/core/correspondence.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/map_centre.hpp>
#include <comap/core/measurement.hpp>
#include <comap/core/ml_pose_solver.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/pose_estimate.hpp>
#include <comap/core/result.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <utility>
#include <vector>

namespace comap {

/// Options of solvePoseRobust().
template <typename Scalar> struct RobustOptions {
  /// An observation is consistent with a pose when its squared Mahalanobis residual is within the
  /// chi-square (2 degrees of freedom) quantile of this probability: -2 ln(1 - p) (9.21 at 0.99).
  Scalar gate_probability = Scalar(0.99);
  /// Hypothesize from every pair while there are at most this many pairs, else sample pairs.
  int max_exhaustive_pairs = 2000;
  int sampled_pairs = 500;   ///< at most this many pairs drawn (seeded, reproducible) when there are too many
  /// Sampling stops early once a pair of consensus members has been drawn with this probability:
  /// after k >= ln(1 - confidence) / ln(1 - q^2) draws, q the best consensus fraction so far.
  double confidence = 0.999;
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

/// @brief Squared Mahalanobis residual of correspondence @p c at pose @p T: |z|^2 of
/// whitenedPointResidual (e = R^T (g - t) - l, covariance cov_robot + R^T cov_map R).
template <typename Scalar> Scalar mahalanobisSquared(const Correspondence<Scalar>& c, const Pose2<Scalar>& T) {
  return whitenedPointResidual(T, c.p_map, c.p_robot, c.cov_robot, c.cov_map).z.squaredNorm();
}

/// @brief The same with the pose's own uncertainty added: e^T (Sigma + J cov_pose J^T)^-1 e with
/// J = de / d(pose) of pointResidual, the gate for a correspondence tested against an estimated pose.
template <typename Scalar>
Scalar mahalanobisSquared(const Correspondence<Scalar>& c, const Pose2<Scalar>& T, const Matrix3<Scalar>& cov_pose) {
  const PointResidual<Scalar> residual = pointResidual(T, c.p_map, c.p_robot);
  const Matrix2<Scalar> covariance =
      pointResidualCovariance(T, c.cov_robot, c.cov_map) + congruence(residual.d_pose, cov_pose);
  return mahalanobisSquared(residual.error, covariance);
}

namespace detail {

/// mahalanobisSquared() of correspondences against one pose (with its covariance added, when
/// given), the pose's cosine and sine computed once.
template <typename Scalar> class PoseGate {
 public:
  explicit PoseGate(const Pose2<Scalar>& pose, const Matrix3<Scalar>* cov_pose = nullptr)
      : pose_(pose), cos_(std::cos(pose.heading)), sin_(std::sin(pose.heading)), cov_pose_(cov_pose) {}

  /// The point's d^2 (2 degrees of freedom); for an oriented correspondence d^2 + d_h^2 with its
  /// heading's (3 degrees) mapped to the 2-degree value of equal probability, -2 ln Q_3(x) with
  /// Q_3(x) = erfc(sqrt(x / 2)) + sqrt(2 x / pi) e^(-x / 2), so that one gate serves both.
  Scalar operator()(const Correspondence<Scalar>& c) const {
    const PointResidual<Scalar> residual = pointResidual(pose_, cos_, sin_, c.p_map, c.p_robot);
    Matrix2<Scalar> covariance = pointResidualCovariance(pose_, c.cov_robot, c.cov_map);
    if (cov_pose_ != nullptr) covariance += congruence(residual.d_pose, *cov_pose_);
    const Scalar d2 = mahalanobisSquared(residual.error, covariance);
    if (!c.oriented) return d2;
    const double error = double(wrapAngle(pose_.heading + c.yaw_robot - c.yaw_map));
    const double variance = double(c.yaw_variance) + (cov_pose_ != nullptr ? double((*cov_pose_)(2, 2)) : 0.0);
    const double total = double(d2) + error * error / variance;
    const double upper_tail = std::erfc(std::sqrt(0.5 * total)) + std::sqrt(2.0 * total / 3.14159265358979323846) * std::exp(-0.5 * total);
    return Scalar(std::min(-2.0 * std::log(upper_tail), double(std::numeric_limits<Scalar>::max())));
  }

 private:
  Pose2<Scalar> pose_;
  Scalar cos_, sin_;
  const Matrix3<Scalar>* cov_pose_;
};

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
  const Vector2<Scalar> robot_mid = Scalar(0.5) * (a.p_robot + b.p_robot);
  const Vector2<Scalar> t = Scalar(0.5) * (a.p_map + b.p_map) -
                            product(Pose2<Scalar>{Scalar(0), Scalar(0), pose.heading}.rotation(), robot_mid);
  pose.x = t.x();
  pose.y = t.y();
  return true;
}

/// The pose one oriented correspondence gives: heading yaw_map - yaw_robot, t = g - R l.
template <typename Scalar> Pose2<Scalar> orientedPose(const Correspondence<Scalar>& c) {
  Pose2<Scalar> pose{Scalar(0), Scalar(0), wrapAngle(c.yaw_map - c.yaw_robot)};
  const Vector2<Scalar> t = c.p_map - product(pose.rotation(), c.p_robot);
  pose.x = t.x();
  pose.y = t.y();
  return pose;
}

/// A consensus: its members, its ML fit and its truncated cost sum min(d_i^2, gate).
template <typename Scalar> struct Consensus {
  std::vector<char> inlier;
  std::size_t size = 0;
  Scalar cost = std::numeric_limits<Scalar>::infinity();
  Result<PoseEstimate<Scalar>> fit = Error::kInconsistentObservations;
};

/// Local optimization of a membership (LO-RANSAC; Chum, Matas and Kittler 2003): refit the
/// members @p inlier names by refinePose() from @p pose, re-gate everyone with the refitted
/// pose's covariance added, until the membership is stable. A consensus that cannot be fitted or
/// does not settle is empty.
template <typename Scalar>
Consensus<Scalar> settleConsensus(const std::vector<Correspondence<Scalar>>& correspondences,
                                  const std::vector<Matrix2<Scalar>>& roots, Pose2<Scalar> pose,
                                  std::vector<char>&& inlier, Scalar gate, const RefineOptions<Scalar>& options) {
  const std::size_t n = correspondences.size();
  Consensus<Scalar> consensus;
  consensus.inlier = std::move(inlier);
  std::vector<Correspondence<Scalar>> members;
  std::vector<Matrix2<Scalar>> member_roots;
  for (int round = 0; round < 8; ++round) {
    members.clear();
    member_roots.clear();
    for (std::size_t k = 0; k < n; ++k) {
      if (!consensus.inlier[k]) continue;
      members.push_back(correspondences[k]);
      member_roots.push_back(roots[k]);
    }
    if (members.size() < 2) return {};
    auto fit = refineValidated(members, pose, options, &member_roots);
    if (!fit) return {};
    pose = fit->T_map_robot;
    const PoseGate<Scalar> gate_at_fit(pose, &fit->cov_pose);
    bool changed = false;
    Scalar cost = Scalar(0);
    std::size_t size = 0;
    for (std::size_t k = 0; k < n; ++k) {
      // Against a fitted pose its own uncertainty counts: a precise near landmark outside the
      // consensus is not rejected for the pose's error.
      const Scalar d2 = gate_at_fit(correspondences[k]);
      const char now = d2 <= gate;
      changed = changed || now != consensus.inlier[k];
      consensus.inlier[k] = now;
      size += static_cast<std::size_t>(now);
      cost += std::min(d2, gate);
    }
    if (!changed) {
      consensus.size = size;
      consensus.cost = cost;
      consensus.fit = std::move(fit);
      return consensus;
    }
  }
  return {};
}

/// settleConsensus() of the hypothesis @p pose: its members those within the gate at it.
template <typename Scalar>
Consensus<Scalar> optimizeConsensus(const std::vector<Correspondence<Scalar>>& correspondences,
                                    const std::vector<Matrix2<Scalar>>& roots, const Pose2<Scalar>& pose, Scalar gate,
                                    const RefineOptions<Scalar>& options) {
  std::vector<char> inlier(correspondences.size(), 0);
  const PoseGate<Scalar> gate_at(pose);
  for (std::size_t k = 0; k < correspondences.size(); ++k) inlier[k] = gate_at(correspondences[k]) <= gate;
  return settleConsensus(correspondences, roots, pose, std::move(inlier), gate, options);
}

/// Grows a settled consensus: an outsider in the grey zone (d^2 <= 4 gate) joins when the fit with
/// it keeps every member and itself inside the gate. A fit of m members tests an outsider against
/// a looser predictive covariance than a fit of m + 1 tests a member, so a correct observation just
/// outside a smaller consensus can be a member of the larger one; a gross misread never is.
template <typename Scalar>
void growConsensus(const std::vector<Correspondence<Scalar>>& correspondences, const std::vector<Matrix2<Scalar>>& roots,
                   Consensus<Scalar>& consensus, Scalar gate, const RefineOptions<Scalar>& options) {
  const std::size_t n = correspondences.size();
  bool grown = true;
  while (grown && consensus.fit) {
    grown = false;
    std::size_t candidate = n;
    Scalar candidate_d2 = Scalar(4) * gate;
    const PoseGate<Scalar> gate_at_fit(consensus.fit->T_map_robot, &consensus.fit->cov_pose);
    for (std::size_t k = 0; k < n; ++k) {
      if (consensus.inlier[k]) continue;
      const Scalar d2 = gate_at_fit(correspondences[k]);
      if (d2 <= candidate_d2) {
        candidate = k;
        candidate_d2 = d2;
      }
    }
    if (candidate == n) return;
    std::vector<Correspondence<Scalar>> members;
    std::vector<Matrix2<Scalar>> member_roots;
    for (std::size_t k = 0; k < n; ++k) {
      if (!consensus.inlier[k] && k != candidate) continue;
      members.push_back(correspondences[k]);
      member_roots.push_back(roots[k]);
    }
    auto fit = refineValidated(members, consensus.fit->T_map_robot, options, &member_roots);
    if (!fit) return;
    Scalar cost = Scalar(0);
    bool members_pass = true;
    const PoseGate<Scalar> gate_at_new_fit(fit->T_map_robot, &fit->cov_pose);
    for (std::size_t k = 0; k < n; ++k) {
      const Scalar d2 = gate_at_new_fit(correspondences[k]);
      const bool member = consensus.inlier[k] || k == candidate;
      // Outsiders stay out: re-admitting everyone who now passes is the LO loop's job.
      members_pass = members_pass && (!member || d2 <= gate);
      cost += std::min(d2, gate);
    }
    if (!members_pass) return;
    consensus.inlier[candidate] = 1;
    ++consensus.size;
    consensus.cost = cost;
    consensus.fit = std::move(fit);
    grown = true;
  }
}

/// solvePoseRobust() after its fit of all: on the checked @p correspondences relative to their
/// centre, with @p roots their informationSqrt(cov_robot) and @p all that fit (relative to the
/// centre too), which failed the gate or did not converge.
template <typename Scalar>
Result<PoseEstimate<Scalar>> solveRobustValidated(const std::vector<Correspondence<Scalar>>& correspondences,
                                                  const std::vector<Matrix2<Scalar>>& roots,
                                                  const Result<PoseEstimate<Scalar>>& all,
                                                  const RobustOptions<Scalar>& options) {
  const std::size_t n = correspondences.size();
  const Scalar gate = chiSquare2Quantile(options.gate_probability);
  if (n < 3) return Error::kInconsistentObservations;
  const auto accepted = [&](const detail::Consensus<Scalar>& consensus) {
    return consensus.fit && consensus.size >= static_cast<std::size_t>(std::max(options.min_consensus, 2)) &&
           2 * consensus.size > n;
  };
  const auto withRejected = [&](detail::Consensus<Scalar>& consensus) {
    for (std::size_t k = 0; k < n; ++k) {
      if (!consensus.inlier[k]) consensus.fit->rejected.push_back(correspondences[k].id);
    }
    return std::move(consensus.fit);
  };
  // One misread, the likeliest case: leave out the observation farthest from the fit of all. When
  // the rest settles as a consensus of n - 1 it is a largest one (all n failed), and the search
  // over pairs cannot find a larger one.
  if (all) {
    std::size_t worst = 0;
    Scalar worst_d2 = Scalar(-1);
    const detail::PoseGate<Scalar> gate_at(all->T_map_robot, &all->cov_pose);
    for (std::size_t k = 0; k < n; ++k) {
      const Scalar d2 = gate_at(correspondences[k]);
      if (d2 > worst_d2) {
        worst = k;
        worst_d2 = d2;
      }
    }
    std::vector<char> inlier(n, 1);
    inlier[worst] = 0;
    auto consensus = settleConsensus(correspondences, roots, all->T_map_robot, std::move(inlier), gate, options.refine);
    if (consensus.size + 1 == n && accepted(consensus)) return withRejected(consensus);
  }

  const std::size_t total_pairs = n * (n - 1) / 2;
  const bool exhaustive = total_pairs <= static_cast<std::size_t>(options.max_exhaustive_pairs);
  const std::size_t max_draws = exhaustive ? total_pairs : static_cast<std::size_t>(std::max(options.sampled_pairs, 0));
  std::mt19937 rng(options.seed);
  std::uniform_int_distribution<std::size_t> pick(0, n - 1);
  std::size_t i = 0, j = 0;  // the exhaustive walk: (0, 1), (0, 2), ..., (n - 2, n - 1)
  std::size_t needed_draws = max_draws;
  std::size_t best_raw_count = 0;
  detail::Consensus<Scalar> best;
  const auto hypothesis = [&](const Pose2<Scalar>& pose) {
    std::size_t count = 0;
    const detail::PoseGate<Scalar> gate_at(pose);
    for (const auto& c : correspondences) count += static_cast<std::size_t>(gate_at(c) <= gate);
    if (count < 2 || count < best_raw_count) return;
    best_raw_count = count;
    auto consensus = optimizeConsensus(correspondences, roots, pose, gate, options.refine);
    growConsensus(correspondences, roots, consensus, gate, options.refine);
    if (consensus.size > best.size || (consensus.size == best.size && consensus.cost < best.cost)) {
      best = std::move(consensus);
      if (!exhaustive && best.size < n) {
        const double q = static_cast<double>(best.size) / static_cast<double>(n);
        const double draws = std::ceil(std::log1p(-options.confidence) / std::log1p(-q * q));
        if (std::isfinite(draws) && draws >= 0.0 && draws < static_cast<double>(max_draws)) {
          needed_draws = static_cast<std::size_t>(draws);
        }
      }
    }
  };
  // An oriented landmark proposes a pose on its own (heading yaw_map - yaw_robot), before the pairs.
  for (const auto& c : correspondences) {
    if (c.oriented) hypothesis(detail::orientedPose(c));
  }
  for (std::size_t draw = 0; draw < std::min(max_draws, needed_draws); ++draw) {
    if (exhaustive) {
      if (++j == n) j = ++i + 1;
    } else {
      do {
        i = pick(rng);
        j = pick(rng);
      } while (i == j);
    }
    Pose2<Scalar> pose;
    if (detail::pairPose(correspondences[i], correspondences[j], pose)) hypothesis(pose);
  }
  if (!accepted(best)) return Error::kInconsistentObservations;
  return withRejected(best);
}

}  // namespace detail

/// @brief Misread-proof pose (RANSAC/MSAC-style hypothesize-and-verify, Fischler and Bolles 1981,
/// with local optimization, Chum et al. 2003):
/// 1. the ML fit of all correspondences is returned if every one passes the gate (with the fit's
///    covariance added);
/// 2. else every pair (or, above max_exhaustive_pairs, seeded random pairs until the adaptive
///    RANSAC bound of `confidence` or sampled_pairs) proposes a pose; every hypothesis whose gated count
///    reaches the best so far is locally optimized: its consensus refitted by refinePose() and
///    re-gated with the fit's covariance added until stable;
/// 3. the largest settled consensus wins (ties: lower truncated Mahalanobis cost); it is accepted
///    with at least min_consensus members and a strict majority; the others are listed in `rejected`.
/// With 3 known landmarks and one misread the consensus is a bare pair, so the answer is
/// kInconsistentObservations, not a guess; with 4 or more the misread is identified. An oriented
/// correspondence also proposes the pose it gives alone, and is gated on its heading too
/// (PoseGate).
/// The work is done relative to the landmarks' centroid (MapCentre), so that the gates and the
/// hypotheses lose nothing to map coordinates far from the origin.
/// @return the errors of refinePose(), or kInconsistentObservations
template <typename Scalar>
Result<PoseEstimate<Scalar>> solvePoseRobust(const std::vector<Correspondence<Scalar>>& correspondences,
                                             const RobustOptions<Scalar>& options = {}) {
  static_assert(detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  const std::size_t n = correspondences.size();
  if (const Status enough = checkPoseCount(correspondences); !enough) return enough.error();
  for (const auto& c : correspondences) {
    if (const Status valid = checkCorrespondence(c); !valid) return valid.error();
  }
  std::vector<Matrix2<Scalar>> roots(n);  // of each cov_robot, for every refit
  for (std::size_t k = 0; k < n; ++k) roots[k] = informationSqrt(correspondences[k].cov_robot);
  // The fit of all, exactly solvePoseMaximumLikelihood()'s; it is the answer when all of them
  // pass the gate. One that does not pass, or does not converge (a misread can stall
  // Gauss-Newton), goes on to the hypotheses; degenerate geometry is the answer as it is.
  auto all = detail::maximumLikelihoodValidated(correspondences, options.refine, &roots);
  if (!all && all.error() != Error::kNoConvergence) return all.error();
  const MapCentre<Scalar> centre = MapCentre<Scalar>::of(correspondences);
  const std::vector<Correspondence<Scalar>> local = centre.toLocal(correspondences);
  Result<PoseEstimate<Scalar>> local_all = all;
  if (local_all) {
    local_all->T_map_robot = centre.toLocal(all->T_map_robot);
    const Scalar gate = chiSquare2Quantile(options.gate_probability);
    const detail::PoseGate<Scalar> gate_at(local_all->T_map_robot, &local_all->cov_pose);
    if (std::all_of(local.begin(), local.end(), [&](const Correspondence<Scalar>& c) { return gate_at(c) <= gate; })) {
      return all;
    }
  }
  auto estimate = detail::solveRobustValidated(local, roots, local_all, options);
  if (estimate) estimate->T_map_robot = centre.toMap(estimate->T_map_robot);
  return estimate;
}

}  // namespace comap

#ifdef COMAP_CORE_INSTANCE
namespace comap {
COMAP_CORE_INSTANCE Result<PoseEstimate<float>> solvePoseRobust(const std::vector<Correspondence<float>>&, const RobustOptions<float>&);
COMAP_CORE_INSTANCE Result<PoseEstimate<double>> solvePoseRobust(const std::vector<Correspondence<double>>&, const RobustOptions<double>&);
}  // namespace comap
#endif
