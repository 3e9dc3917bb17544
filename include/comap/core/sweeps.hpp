/// @file
/// Head sweeps: record observations per sweep with the study's rules, then fuse the sweeps.
#pragma once

#include <comap/core/observation.hpp>
#include <comap/core/result.hpp>
#include <comap/core/types.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <vector>

namespace comap {

/// What SweepRecorder::record did with an observation.
enum class SweepRecord {
  kRecorded,       ///< first sighting of this id in the current sweep
  kIgnoredNoMark,  ///< id 0: NAOqi's "no mark" (data vanished before it was read)
  kIgnoredRepeat,  ///< id already recorded in this sweep (the study keeps the first sighting)
  kIgnoredInvalid, ///< non-finite point or invalid covariance
};

/// @brief Collects observations sweep by sweep (the study's Pseudocode 3): drops id 0, invalid
/// values and repeats of an id within one sweep. record() before startSweep() opens sweep 1.
template <typename Scalar> class SweepRecorder {
 public:
  /// Open a new sweep; later record() calls go into it.
  void startSweep() { sweeps_.emplace_back(); }

  SweepRecord record(const Observation<Scalar>& observation) {
    if (observation.id == 0) return SweepRecord::kIgnoredNoMark;
    if (!checkObservation(observation)) return SweepRecord::kIgnoredInvalid;
    if (sweeps_.empty()) startSweep();
    auto& sweep = sweeps_.back();
    const bool seen = std::any_of(sweep.begin(), sweep.end(),
                                  [&](const Observation<Scalar>& o) { return o.id == observation.id; });
    if (seen) return SweepRecord::kIgnoredRepeat;
    sweep.push_back(observation);
    return SweepRecord::kRecorded;
  }

  const std::vector<std::vector<Observation<Scalar>>>& sweeps() const { return sweeps_; }

 private:
  std::vector<std::vector<Observation<Scalar>>> sweeps_;
};

/// A mark kept by fuseSweeps().
template <typename Scalar> struct FusedObservation {
  /// Mean position over the sweeps; covariance = mean of the sweeps' covariances / num_sweeps
  /// (sweeps taken as independent).
  Observation<Scalar> observation;
  int num_sweeps = 0;                                            ///< sweeps that saw the mark
  Scalar spread = Scalar(0);                                     ///< RMS distance of sightings from the mean [m]
  Matrix2<Scalar> sample_covariance = Matrix2<Scalar>::Zero();   ///< (1/n) sum (p - mean)(p - mean)^T [m^2]
};

/// Options of fuseSweeps().
struct SweepFusionOptions {
  /// Keep marks seen in at least this many sweeps; 0 = in every non-empty sweep (the study's rule;
  /// a sweep that recorded nothing, e.g. while the detector was not yet running, does not count).
  int min_sweeps = 0;
};

/// @brief Fuse sweeps (the study's section 3.1.4): keep ids seen in at least min_sweeps sweeps and
/// average their positions (the first sighting in each sweep, as SweepRecorder keeps). Sightings
/// SweepRecorder would have dropped (id 0, non-finite point, invalid covariance) are ignored.
/// Sorted by id.
/// @return kEmptyInput when no sweep holds a valid sighting
template <typename Scalar>
Result<std::vector<FusedObservation<Scalar>>> fuseSweeps(const std::vector<std::vector<Observation<Scalar>>>& sweeps,
                                                         const SweepFusionOptions& options = {}) {
  std::map<LandmarkId, std::vector<const Observation<Scalar>*>> by_id;
  int non_empty_sweeps = 0;
  for (const auto& sweep : sweeps) {
    std::set<LandmarkId> seen_in_sweep;  // a sweep counts once per id: its first sighting
    for (const auto& observation : sweep) {
      if (observation.id == 0 || !checkObservation(observation)) continue;
      if (seen_in_sweep.insert(observation.id).second) by_id[observation.id].push_back(&observation);
    }
    if (!seen_in_sweep.empty()) ++non_empty_sweeps;
  }
  if (non_empty_sweeps == 0) return Error::kEmptyInput;
  const int needed = options.min_sweeps > 0 ? options.min_sweeps : non_empty_sweeps;
  std::vector<FusedObservation<Scalar>> fused;
  for (const auto& [id, sightings] : by_id) {
    const int n = static_cast<int>(sightings.size());
    if (n < needed) continue;
    FusedObservation<Scalar> result;
    result.num_sweeps = n;
    result.observation.id = id;
    Vector2<Scalar> mean = Vector2<Scalar>::Zero();
    Matrix2<Scalar> mean_covariance = Matrix2<Scalar>::Zero();
    for (const auto* sighting : sightings) {
      mean += sighting->p_robot;
      mean_covariance += sighting->covariance;
    }
    mean /= Scalar(n);
    mean_covariance /= Scalar(n);
    for (const auto* sighting : sightings) {
      const Vector2<Scalar> deviation = sighting->p_robot - mean;
      result.sample_covariance += deviation * deviation.transpose();
    }
    result.sample_covariance /= Scalar(n);
    result.spread = std::sqrt(result.sample_covariance.trace());
    result.observation.p_robot = mean;
    result.observation.covariance = mean_covariance / Scalar(n);
    fused.push_back(result);
  }
  return fused;
}

/// The observations of fused marks, ready for a solver or the shared map.
template <typename Scalar>
std::vector<Observation<Scalar>> observationsOf(const std::vector<FusedObservation<Scalar>>& fused) {
  std::vector<Observation<Scalar>> observations;
  observations.reserve(fused.size());
  for (const auto& mark : fused) observations.push_back(mark.observation);
  return observations;
}

}  // namespace comap
