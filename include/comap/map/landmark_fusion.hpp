/// @file
/// An unknown landmark from the robots' placements: the chi-square gate between every two of them,
/// the majority's information-weighted fusion, conflicts, and the area check.
#pragma once

#include <comap/core/area.hpp>
#include <comap/core/fusion.hpp>
#include <comap/core/measurement.hpp>
#include <comap/core/pose_estimate.hpp>
#include <comap/core/projection.hpp>
#include <comap/map/shared_map.hpp>

#include <algorithm>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace comap {

/// What SharedMap::solve() does with an unknown landmark whose estimate falls outside the area.
enum class AreaPolicy {
  kReport,     ///< report it (UnknownLandmarkEstimate::area_check) and keep the estimate (default)
  kConstrain,  ///< also replace it by Area::constrain()'s, marked `constrained`, the original kept
};

/// Unknown landmarks while their placements are gathered, sorted by id.
template <typename Scalar> using PlacementsById = std::vector<UnknownLandmarkEstimate<Scalar>>;

/// @brief Adds robot @p name's placement of @p observation from @p estimate (projectToMap), when it
/// is finite: a covariance that overflows (an observation or pose covariance near the largest
/// Scalar, found by fuzzing) carries no information, and the landmark is placed by the other
/// robots or not at all.
template <typename Scalar>
void addPlacement(PlacementsById<Scalar>& unknown_by_id, const std::string& name, const PoseEstimate<Scalar>& estimate,
                  const Observation<Scalar>& observation) {
  const MappedLandmark<Scalar> placement = projectToMap(estimate, observation);
  if (!placement.p_map.allFinite() || !placement.covariance.allFinite()) return;
  auto at = std::lower_bound(unknown_by_id.begin(), unknown_by_id.end(), observation.id,
                             [](const UnknownLandmarkEstimate<Scalar>& entry, LandmarkId id) { return entry.id < id; });
  if (at == unknown_by_id.end() || at->id != observation.id) {
    at = unknown_by_id.insert(at, UnknownLandmarkEstimate<Scalar>{});
    at->id = observation.id;
  }
  auto& entry = *at;
  entry.robots.push_back(name);
  entry.placements.push_back(placement);
}

/// @brief A conflict's estimate: the placement with the smallest covariance trace.
template <typename Scalar> void keepMostCertain(UnknownLandmarkEstimate<Scalar>& entry) {
  const auto most_certain = std::min_element(entry.placements.begin(), entry.placements.end(),
                                             [](const auto& a, const auto& b) { return a.covariance.trace() < b.covariance.trace(); });
  entry.p_map = most_certain->p_map;
  entry.covariance = most_certain->covariance;
  entry.oriented = most_certain->oriented;
  entry.yaw = most_certain->yaw;
  entry.yaw_variance = most_certain->yaw_variance;
}

/// @brief Fuses @p entry's placements (fuseMapped) after the chi^2 gate between every two of them
/// (mahalanobisSquared on C_i + C_j against @p gate): when some fail it, the placement most others
/// agree with (ties: the most certain) and those that agree with it are fused, the rest left out
/// as `outliers`; without such a strict majority, a `conflict`, and the most certain placement stands.
template <typename Scalar> void fusePlacements(UnknownLandmarkEstimate<Scalar>& entry, Scalar gate) {
  const auto& placements = entry.placements;
  const std::size_t n = placements.size();
  std::vector<bool> agree(n * n, true);  // agree[i n + j]: placements i and j pass the gate
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const Scalar d2 = mahalanobisSquared<Scalar>(placements[i].p_map - placements[j].p_map,
                                                   placements[i].covariance + placements[j].covariance);
      entry.max_mahalanobis_squared = std::max(entry.max_mahalanobis_squared, d2);
      agree[i * n + j] = agree[j * n + i] = d2 <= gate;
    }
  }
  std::vector<std::size_t> members(n);
  for (std::size_t i = 0; i < n; ++i) members[i] = i;
  if (!(entry.max_mahalanobis_squared <= gate)) {
    std::size_t seed = 0, seed_support = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto support = static_cast<std::size_t>(std::count(agree.begin() + static_cast<std::ptrdiff_t>(i * n),
                                                               agree.begin() + static_cast<std::ptrdiff_t>((i + 1) * n), true));
      if (support > seed_support ||
          (support == seed_support && placements[i].covariance.trace() < placements[seed].covariance.trace())) {
        seed = i;
        seed_support = support;
      }
    }
    members.clear();
    for (std::size_t j = 0; j < n; ++j) (agree[seed * n + j] ? members : entry.outliers).push_back(j);
    if (2 * members.size() <= n) {
      entry.conflict = true;
      entry.outliers.clear();
      members.clear();
    }
  }
  if (members.size() <= 1) {
    keepMostCertain(entry);
    return;
  }
  std::vector<MappedLandmark<Scalar>> fused_members;
  fused_members.reserve(members.size());
  for (const std::size_t member : members) fused_members.push_back(placements[member]);
  const MappedLandmark<Scalar> fused = fuseMapped(fused_members);
  entry.p_map = fused.p_map;
  entry.covariance = fused.covariance;
  entry.oriented = fused.oriented;
  entry.yaw = fused.yaw;
  entry.yaw_variance = fused.yaw_variance;
}

/// @brief The second joint pass's fusion of @p entry, keeping what the first pass found: the
/// placements @p left_out flags (the first pass's outliers, or all of its conflict's) stay
/// outliers; the others go through fusePlacements() with @p gate, whose outliers are added; the
/// entry is a conflict when the first pass said so (@p was_conflict), when the rest is one, or
/// when nothing is left; else p_map and covariance are the fusion of the placements not left out
/// (consistent with them; the joint solve's own estimate may replace them afterwards).
template <typename Scalar>
void fuseAfterFirstPass(UnknownLandmarkEstimate<Scalar>& entry, const std::vector<bool>& left_out, bool was_conflict,
                        Scalar gate) {
  UnknownLandmarkEstimate<Scalar> rest;
  rest.id = entry.id;
  std::vector<std::size_t> index_of_rest;
  for (std::size_t k = 0; k < entry.placements.size(); ++k) {
    if (k < left_out.size() && left_out[k]) continue;
    index_of_rest.push_back(k);
    rest.robots.push_back(entry.robots[k]);
    rest.placements.push_back(entry.placements[k]);
  }
  if (!rest.placements.empty()) fusePlacements(rest, gate);
  entry.max_mahalanobis_squared = Scalar(0);  // the largest pairwise distance over every placement
  for (std::size_t i = 0; i < entry.placements.size(); ++i) {
    for (std::size_t j = i + 1; j < entry.placements.size(); ++j) {
      entry.max_mahalanobis_squared =
          std::max(entry.max_mahalanobis_squared,
                   mahalanobisSquared<Scalar>(entry.placements[i].p_map - entry.placements[j].p_map,
                                              entry.placements[i].covariance + entry.placements[j].covariance));
    }
  }
  entry.conflict = was_conflict || rest.conflict || rest.placements.empty();
  entry.outliers.clear();
  if (entry.conflict) {
    keepMostCertain(entry);
    return;
  }
  for (std::size_t k = 0; k < entry.placements.size(); ++k) {
    if (k < left_out.size() && left_out[k]) entry.outliers.push_back(k);
  }
  for (const std::size_t r : rest.outliers) entry.outliers.push_back(index_of_rest[r]);
  std::sort(entry.outliers.begin(), entry.outliers.end());
  entry.p_map = rest.p_map;
  entry.covariance = rest.covariance;
  entry.oriented = rest.oriented;
  entry.yaw = rest.yaw;
  entry.yaw_variance = rest.yaw_variance;
}

/// @brief Keeps @p entry's estimate as its unconstrained one, checks it against @p area when there
/// is one (area_check) and, with AreaPolicy::kConstrain and an estimate outside, replaces it by
/// Area::constrain()'s (`constrained`).
template <typename Scalar>
void applyArea(UnknownLandmarkEstimate<Scalar>& entry, const std::optional<Area<Scalar>>& area, AreaPolicy policy) {
  entry.unconstrained_p_map = entry.p_map;
  entry.unconstrained_covariance = entry.covariance;
  if (!area) return;
  entry.area_check = area->check(entry.p_map, entry.covariance);
  if (policy != AreaPolicy::kConstrain || !entry.area_check || !entry.area_check->outside) return;
  const auto constrained = area->constrain(entry.p_map, entry.covariance);
  if (!constrained || !constrained->constrained) return;
  entry.p_map = constrained->p_map;
  entry.covariance = constrained->covariance;
  entry.constrained = true;
}

}  // namespace comap
