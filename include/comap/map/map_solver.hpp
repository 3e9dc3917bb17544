/// @file
/// How a SharedMap is solved, as plain functions of what it holds: the solver dispatch, each
/// robot's pose alone or all of them jointly, the quality gates, the fusion gate's two passes.
#pragma once

#include <comap/core/area.hpp>
#include <comap/core/correspondence.hpp>
#include <comap/core/fit_test.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/ml_pose_solver.hpp>
#include <comap/core/pose_diagnostics.hpp>
#include <comap/core/pose_estimate.hpp>
#include <comap/core/pose_solver.hpp>
#include <comap/core/result.hpp>
#include <comap/core/robust_pose_solver.hpp>
#include <comap/core/study_pose_solver.hpp>
#include <comap/map/joint_solver.hpp>
#include <comap/map/landmark_fusion.hpp>
#include <comap/map/shared_map.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

namespace comap {

/// Options of SharedMap::solve() and solveMap().
template <typename Scalar> struct SharedMapOptions {
  PoseSolver solver = PoseSolver::kAuto;
  StudySolverOptions study;        ///< for kStudyPairwise
  RobustOptions<Scalar> robust;    ///< for kRobust; robust.refine also serves kMaximumLikelihood
  JointOptions<Scalar> joint;      ///< for kJoint (marginals: always all; initialization: robust)
  GeometryGate geometry;           ///< for kClosedForm
  /// Two robots' placements of one unknown id conflict when their squared Mahalanobis distance
  /// (p1 - p2)^T (C1 + C2)^-1 (p1 - p2) exceeds the chi-square (2 dof) quantile of this probability.
  Scalar fusion_gate_probability = Scalar(0.99);
  /// The region every unknown landmark is known to lie in (e.g. the room's outer walls); none by
  /// default, and then nothing below changes the estimates.
  std::optional<Area<Scalar>> area;
  AreaPolicy area_policy = AreaPolicy::kReport;
  /// A bearing error shared by all of one robot's observations (camera yaw jitter), which no
  /// solver can see: it rotates them all, so sigma^2 is added to each pose's heading variance
  /// [rad] (RangeBearingNoise::bearing_common_sigma). The unknown landmarks the robot saw are
  /// rotated alike, which the pose's heading error undoes: their placements do not change.
  Scalar heading_jitter_sigma = Scalar(0);
  /// Scale each pose covariance by the a-posteriori variance factor max(1, cost / (2 n + m - 3), m the oriented ones)
  /// (n landmarks used, when 2 n > 3): observations that disagree more than their covariances say
  /// widen the pose's covariance instead of being taken at their word.
  bool scale_by_fit = false;
  /// A pose whose position sigma sqrt(var x + var y) exceeds this is not localized in practice:
  /// the robot keeps kDegenerateGeometry [m]. Infinite (no limit) by default.
  Scalar max_position_sigma = std::numeric_limits<Scalar>::infinity();
  /// Every pose with redundancy (2 or more known landmarks used) must pass the chi-square fit
  /// test of the known landmarks it used (testFit()), else its robot is kInconsistentObservations.
  FitTestOptions fit_test;
};

/// @brief The fit test of @p estimate on the known landmarks its solver used (@p known without
/// the ids it rejected), refined from its pose.
/// @return the test (FitTest::dof 0 when fewer than 2 were used), or an error of the ML refit
template <typename Scalar>
Result<FitTest<Scalar>> testPoseFit(const std::vector<Correspondence<Scalar>>& known, const PoseEstimate<Scalar>& estimate,
                                    const FitTestOptions& options) {
  std::vector<Correspondence<Scalar>> used;
  used.reserve(known.size());
  for (const auto& c : known) {
    if (std::find(estimate.rejected.begin(), estimate.rejected.end(), c.id) == estimate.rejected.end()) used.push_back(c);
  }
  if (used.size() < 2 || !options.enabled) return FitTest<Scalar>{};
  return testFit(used, std::optional<Pose2<Scalar>>(estimate.T_map_robot), options);
}

/// @brief The pose quality options of @p options applied to @p estimate: variance factor applied,
/// position sigma gated (heading jitter is added after the placements).
/// @return kDegenerateGeometry past the gate
template <typename Scalar>
Status qualifyPose(PoseEstimate<Scalar>& estimate, const SharedMapOptions<Scalar>& options) {
  const int dof = 2 * estimate.num_used + estimate.num_oriented - 3;
  if (options.scale_by_fit && dof > 0) {
    estimate.cov_pose *= std::max(Scalar(1), estimate.cost / static_cast<Scalar>(dof));
  }
  if (!(std::sqrt(estimate.cov_pose(0, 0) + estimate.cov_pose(1, 1)) <= options.max_position_sigma)) {
    return Error::kDegenerateGeometry;
  }
  return {};
}

/// @brief Localize from correspondences with the solver @p options names (kJoint, which needs
/// the whole map, localizes one robot as kRobust does; kAuto as kMaximumLikelihood).
template <typename Scalar>
Result<PoseEstimate<Scalar>> solvePose(const std::vector<Correspondence<Scalar>>& correspondences,
                                       const SharedMapOptions<Scalar>& options) {
  switch (options.solver) {
    case PoseSolver::kStudyPairwise: return solvePoseStudy(correspondences, options.study);
    case PoseSolver::kClosedForm: return solvePose2(correspondences, options.geometry);
    case PoseSolver::kRobust:
    case PoseSolver::kJoint: return solvePoseRobust(correspondences, options.robust);
    case PoseSolver::kMaximumLikelihood:
    case PoseSolver::kAuto: break;
  }
  return solvePoseMaximumLikelihood(correspondences, options.robust.refine);
}

/// @brief Each robot alone: solvePose() from the known landmarks it sees, the fit test of the ones
/// it used (testPoseFit(): kInconsistentObservations when it fails), qualifyPose(), its
/// placements of the unknown landmarks, then every landmark's fusePlacements() and applyArea().
template <typename Scalar>
MapSolution<Scalar> solveIndependently(const SharedMap<Scalar>& map, const SharedMapOptions<Scalar>& options) {
  MapSolution<Scalar> solution;
  solution.solver_used = options.solver == PoseSolver::kAuto ? PoseSolver::kMaximumLikelihood : options.solver;
  PlacementsById<Scalar> unknown_by_id;
  for (const auto& robot : map.robots()) {
    const Association<Scalar> association = associate(map.knownLandmarks(), robot.observations);
    Result<PoseEstimate<Scalar>> estimate = solvePose(association.known, options);
    if (estimate) {
      const auto fit = testPoseFit(association.known, *estimate, options.fit_test);
      if (fit && !fit->consistent) estimate = Error::kInconsistentObservations;
    }
    if (estimate) {
      if (const Status qualified = qualifyPose(*estimate, options); !qualified) estimate = qualified.error();
    }
    if (estimate) {
      for (const auto& observation : association.unknown) addPlacement(unknown_by_id, robot.name, *estimate, observation);
      estimate->cov_pose(2, 2) += options.heading_jitter_sigma * options.heading_jitter_sigma;
    }
    solution.estimates.push_back(std::move(estimate));
  }
  const Scalar gate = chiSquare2Quantile(options.fusion_gate_probability);
  for (auto& entry : unknown_by_id) {
    fusePlacements(entry, gate);
    applyArea(entry, options.area, options.area_policy);
    solution.unknown.push_back(std::move(entry));
  }
  return solution;
}

namespace detail {

/// (landmark id, robot index) pairs: observations the fusion gate left out, sorted.
class LeftOut {
 public:
  void insert(LandmarkId id, std::size_t robot) {
    const auto at = std::lower_bound(pairs_.begin(), pairs_.end(), std::make_pair(id, robot));
    if (at == pairs_.end() || *at != std::make_pair(id, robot)) pairs_.insert(at, {id, robot});
  }
  bool contains(LandmarkId id, std::size_t robot) const {
    return std::binary_search(pairs_.begin(), pairs_.end(), std::make_pair(id, robot));
  }
  bool empty() const { return pairs_.empty(); }

 private:
  std::vector<std::pair<LandmarkId, std::size_t>> pairs_;
};

/// The robots whose own known landmarks, after the robust solver's rejections, fail the fit test.
template <typename Scalar> std::vector<char> inconsistentRobots(const SharedMap<Scalar>& map, const SharedMapOptions<Scalar>& options) {
  std::vector<char> inconsistent(map.robots().size(), 0);
  if (!options.fit_test.enabled) return inconsistent;
  for (std::size_t r = 0; r < map.robots().size(); ++r) {
    const auto known = associate(map.knownLandmarks(), map.robots()[r].observations).known;
    if (!checkPoseCount(known)) continue;
    const auto alone = solvePoseRobust(known, options.robust);
    if (!alone) continue;
    const auto fit = testPoseFit(known, *alone, options.fit_test);
    inconsistent[r] = fit && !fit->consistent;
  }
  return inconsistent;
}

/// The joint problem of @p map without the (landmark id, robot index) observations in @p left_out
/// and without the @p inconsistent robots' observations and sightings.
template <typename Scalar>
JointProblem<Scalar> jointProblemOf(const SharedMap<Scalar>& map, const LeftOut& left_out,
                                    const std::vector<char>& inconsistent) {
  JointProblem<Scalar> problem;
  problem.known = map.knownLandmarks();
  for (std::size_t r = 0; r < map.robots().size(); ++r) {
    problem.observations.emplace_back();
    if (inconsistent[r]) continue;
    for (const auto& observation : map.robots()[r].observations) {
      if (!left_out.contains(observation.id, r)) problem.observations.back().push_back(observation);
    }
  }
  for (const auto& sighting : map.sightings()) {
    if (!inconsistent[sighting.observer] && !inconsistent[sighting.target]) problem.sightings.push_back(sighting);
  }
  return problem;
}

/// Each robot's pose from the joint @p solution (qualified; an unreachable robot gets the error
/// its own known landmarks give, an @p inconsistent one kInconsistentObservations), and each
/// localized robot's placement of every unknown landmark it observed (those left out of the solve
/// included).
template <typename Scalar>
PlacementsById<Scalar> placeWithJointPoses(const SharedMap<Scalar>& map, const JointSolution<Scalar>& solution,
                                           const SharedMapOptions<Scalar>& options, const std::vector<char>& inconsistent,
                                           std::vector<Result<PoseEstimate<Scalar>>>& estimates) {
  PlacementsById<Scalar> unknown_by_id;
  SharedMapOptions<Scalar> quality = options;
  quality.scale_by_fit = false;  // the joint variance factor is already applied
  estimates.clear();
  for (std::size_t r = 0; r < map.robots().size(); ++r) {
    const auto& robot = map.robots()[r];
    const JointRobot<Scalar>& solved = solution.robots[r];
    if (inconsistent[r]) {
      estimates.push_back(Error::kInconsistentObservations);
      continue;
    }
    if (!solved.pose) {
      // Unreachable: say why it cannot be localized on its own (kTooFewLandmarks, ...).
      const auto alone = solvePoseRobust(associate(map.knownLandmarks(), robot.observations).known, options.robust);
      estimates.push_back(alone ? Result<PoseEstimate<Scalar>>(solved.pose.error()) : alone);
      continue;
    }
    PoseEstimate<Scalar> estimate;
    estimate.T_map_robot = *solved.pose;
    estimate.cov_pose = solved.covariance;
    estimate.num_used = solved.factors;
    estimate.num_oriented = solved.heading_factors;
    estimate.iterations = solution.iterations;
    estimate.cost = solved.cost;
    if (const Status qualified = qualifyPose(estimate, quality); !qualified) {
      estimates.push_back(qualified.error());
      continue;
    }
    for (const auto& observation : robot.observations) {
      if (!map.knownLandmarks().contains(observation.id)) addPlacement(unknown_by_id, robot.name, estimate, observation);
    }
    estimates.push_back(estimate);
  }
  return unknown_by_id;
}

}  // namespace detail

/// @brief All robots and unknown landmarks in one solveJoint() (marginals of all; the
/// initialization's robust options are options.robust; a robot whose own known landmarks fail the
/// fit test after the robust solver's rejections is left out, kInconsistentObservations), then: every covariance times the joint
/// a-posteriori variance factor max(1, JointSolution::variance_factor) when scale_by_fit, each
/// pose qualifyPose()'d (num_used: the robot's observations and sightings), placements with the
/// joint poses through the fusion gate; the observations it leaves out (`outliers`; all of a
/// `conflict`'s) are dropped and the joint problem solved once more without them. The second
/// pass keeps the first's verdicts (fuseAfterFirstPass): its conflicts stay conflicts, its
/// outliers stay outliers, and what the second pass's gate finds is added; a landmark the joint
/// solve does not determine reports the fusion of its placements that are not outliers.
/// @return the joint solve's error, or kNoConvergence when it did not converge
template <typename Scalar>
Result<MapSolution<Scalar>> solveJointly(const SharedMap<Scalar>& map, const SharedMapOptions<Scalar>& options) {
  JointOptions<Scalar> joint = options.joint;
  joint.initialization = options.robust;
  joint.marginals = JointMarginals::kAll;
  const Scalar gate = chiSquare2Quantile(options.fusion_gate_probability);
  detail::LeftOut left_out;              // what the first pass's gate left out
  std::vector<LandmarkId> first_conflicts;  // the first pass's conflicts, by id
  MapSolution<Scalar> result;
  result.solver_used = PoseSolver::kJoint;
  PlacementsById<Scalar> unknown_by_id;
  const std::vector<char> inconsistent = detail::inconsistentRobots(map, options);
  for (int pass = 0; pass < 2; ++pass) {
    auto solution = solveJoint(detail::jointProblemOf(map, left_out, inconsistent), joint);
    if (solution && !solution->converged) solution = Error::kNoConvergence;
    if (!solution) return solution.error();
    if (options.scale_by_fit) {
      const Scalar factor = std::max(Scalar(1), solution->variance_factor);
      for (auto& robot : solution->robots) robot.covariance *= factor;
      for (auto& landmark : solution->landmarks) landmark.covariance *= factor;
    }
    unknown_by_id = detail::placeWithJointPoses(map, *solution, options, inconsistent, result.estimates);
    if (pass == 0) {
      for (auto& entry : unknown_by_id) {
        fusePlacements(entry, gate);
        if (entry.conflict) first_conflicts.push_back(entry.id);
        for (std::size_t k = 0; k < entry.placements.size(); ++k) {
          const bool outlier = std::find(entry.outliers.begin(), entry.outliers.end(), k) != entry.outliers.end();
          if (entry.conflict || outlier) left_out.insert(entry.id, map.robotIndex(entry.robots[k]));
        }
      }
      if (!left_out.empty()) continue;  // solve again without what the gate left out
    } else {
      for (auto& entry : unknown_by_id) {
        std::vector<bool> was_left_out(entry.placements.size());
        for (std::size_t k = 0; k < entry.placements.size(); ++k) {
          was_left_out[k] = left_out.contains(entry.id, map.robotIndex(entry.robots[k]));
        }
        const bool was_conflict = std::binary_search(first_conflicts.begin(), first_conflicts.end(), entry.id);
        fuseAfterFirstPass(entry, was_left_out, was_conflict, gate);
      }
    }
    for (auto& entry : unknown_by_id) {
      if (entry.conflict) continue;
      const auto& landmarks = solution->landmarks;
      const auto solved = std::lower_bound(landmarks.begin(), landmarks.end(), entry.id,
                                           [](const JointLandmark<Scalar>& landmark, LandmarkId value) { return landmark.id < value; });
      if (solved != landmarks.end() && solved->id == entry.id && solved->determined) {
        entry.p_map = solved->p_map;
        entry.covariance = solved->covariance;
      }
    }
    break;
  }
  for (auto& entry : unknown_by_id) {
    applyArea(entry, options.area, options.area_policy);
    result.unknown.push_back(std::move(entry));
  }
  for (auto& estimate : result.estimates) {
    if (estimate) estimate->cov_pose(2, 2) += options.heading_jitter_sigma * options.heading_jitter_sigma;
  }
  return result;
}

/// @brief Solve @p map: localize every robot from the known landmarks it sees (qualifyPose() on
/// each pose), then place and fuse the unknown landmarks seen by localized robots
/// (solveIndependently()). A robot that cannot be localized keeps the solver's error. With
/// PoseSolver::kJoint, and kAuto when the map sharesInformation(), solveJointly() estimates every
/// robot and unknown landmark at once, sightings included; a robot it cannot reach keeps the
/// error its own known landmarks give (e.g. kTooFewLandmarks). When the joint solve fails
/// (kNoConvergence: no factorization, or max_iterations ran out), kAuto solves each robot alone
/// instead; kJoint gives every robot that error.
template <typename Scalar> MapSolution<Scalar> solveMap(const SharedMap<Scalar>& map, const SharedMapOptions<Scalar>& options) {
  const bool joint = options.solver == PoseSolver::kJoint || (options.solver == PoseSolver::kAuto && map.sharesInformation());
  if (!joint) return solveIndependently(map, options);
  auto solution = solveJointly(map, options);
  if (solution) return std::move(*solution);
  if (options.solver == PoseSolver::kAuto) return solveIndependently(map, options);
  MapSolution<Scalar> failed;
  failed.solver_used = PoseSolver::kJoint;
  failed.estimates.assign(map.robots().size(), solution.error());
  return failed;
}

}  // namespace comap

#ifdef COMAP_MAP_INSTANCE
namespace comap {
COMAP_MAP_INSTANCE MapSolution<float> solveIndependently(const SharedMap<float>&, const SharedMapOptions<float>&);
COMAP_MAP_INSTANCE MapSolution<double> solveIndependently(const SharedMap<double>&, const SharedMapOptions<double>&);
COMAP_MAP_INSTANCE Result<MapSolution<float>> solveJointly(const SharedMap<float>&, const SharedMapOptions<float>&);
COMAP_MAP_INSTANCE Result<MapSolution<double>> solveJointly(const SharedMap<double>&, const SharedMapOptions<double>&);
COMAP_MAP_INSTANCE MapSolution<float> solveMap(const SharedMap<float>&, const SharedMapOptions<float>&);
COMAP_MAP_INSTANCE MapSolution<double> solveMap(const SharedMap<double>&, const SharedMapOptions<double>&);
}  // namespace comap
#endif
