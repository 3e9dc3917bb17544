/// @file
/// SharedMap: known landmarks, the robots that observed them, and the unknown landmarks they mapped.
#pragma once

#include <comap/area.hpp>
#include <comap/correspondence.hpp>
#include <comap/fusion.hpp>
#include <comap/joint_solver.hpp>
#include <comap/known_landmarks.hpp>
#include <comap/ml_pose_solver.hpp>
#include <comap/observation.hpp>
#include <comap/pose_estimate.hpp>
#include <comap/pose_solver.hpp>
#include <comap/projection.hpp>
#include <comap/relative_position.hpp>
#include <comap/result.hpp>
#include <comap/robust_pose_solver.hpp>
#include <comap/study_pose_solver.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <unordered_set>
#include <utility>
#include <vector>

namespace comap {

/// The pose solver SharedMap::solve() runs for each robot.
enum class PoseSolver {
  kStudyPairwise,      ///< solvePoseStudy(): the study's pair averaging
  kClosedForm,         ///< solvePose2(): optimal for isotropic noise, one pass
  kMaximumLikelihood,  ///< solvePoseMaximumLikelihood(): full covariances, Gauss-Newton
  kRobust,             ///< solvePoseRobust(): ML on the consensus, misread ids rejected
  kJoint,              ///< solveJoint(): all robots and unknown landmarks in one estimate
  /// kJoint when robots share information (two see one unknown landmark, or a sighting was
  /// added), kMaximumLikelihood otherwise (the default of SharedMapOptions)
  kAuto,
};

/// @return "pairwise", "closed", "ml", "robust", "joint" or "auto", the solver's name in tools.
constexpr const char* toString(PoseSolver solver) noexcept {
  switch (solver) {
    case PoseSolver::kStudyPairwise: return "pairwise";
    case PoseSolver::kClosedForm: return "closed";
    case PoseSolver::kMaximumLikelihood: return "ml";
    case PoseSolver::kRobust: return "robust";
    case PoseSolver::kJoint: return "joint";
    case PoseSolver::kAuto: return "auto";
  }
  return "unknown";
}

/// What SharedMap::solve() does with an unknown landmark whose estimate falls outside the area.
enum class AreaPolicy {
  kReport,     ///< report it (UnknownLandmarkEstimate::area_check) and keep the estimate (default)
  kConstrain,  ///< also replace it by Area::constrain()'s, marked `constrained`, the original kept
};

/// Options of SharedMap::solve().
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
  /// Scale each pose covariance by the a-posteriori variance factor max(1, cost / (2 n - 3))
  /// (n landmarks used, when 2 n > 3): observations that disagree more than their covariances say
  /// widen the pose's covariance instead of being taken at their word.
  bool scale_by_fit = false;
  /// A pose whose position sigma sqrt(var x + var y) exceeds this is not localized in practice:
  /// the robot keeps kDegenerateGeometry [m]. Infinite (no limit) by default.
  Scalar max_position_sigma = std::numeric_limits<Scalar>::infinity();
};

/// @brief The pose quality options of @p options applied to @p estimate: variance factor applied,
/// position sigma gated (heading jitter is added by SharedMap::solve() after the placements).
/// @return kDegenerateGeometry past the gate
template <typename Scalar>
Status qualifyPose(PoseEstimate<Scalar>& estimate, const SharedMapOptions<Scalar>& options) {
  const int dof = 2 * estimate.num_used - 3;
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

/// One robot's contribution: its observations and, after solve(), its pose or why it has none.
template <typename Scalar> struct RobotEntry {
  std::string name;
  std::vector<Observation<Scalar>> observations;
  Result<PoseEstimate<Scalar>> estimate = Error::kRobotNotLocalized;
};

/// An unknown landmark after solve(): the information-weighted fusion of every robot's placement,
/// p = (sum C_i^-1)^-1 sum C_i^-1 p_i, covariance (sum C_i^-1)^-1 (robots' errors taken as
/// independent). When two placements fail the fusion gate, the placements consistent with the one
/// that most others agree with are fused if they are a strict majority, the rest listed in
/// `outliers`; without such a majority (e.g. two placements that disagree) nothing is averaged:
/// `conflict` is set and p_map, covariance are the most certain placement's (smallest trace).
/// With the joint solver the same gate runs on the placements made with the joint poses (only an
/// approximation: those placements are correlated, and a robot localized through a mark cannot
/// contradict it), the observations it leaves out are dropped, and p_map, covariance are the joint
/// estimate without them. With an area in the options, area_check tells whether and how far that
/// estimate is outside;
/// with AreaPolicy::kConstrain an estimate outside is replaced by the area's most likely point
/// (`constrained` set; unconstrained_p_map, unconstrained_covariance keep the original).
template <typename Scalar> struct UnknownLandmarkEstimate {
  LandmarkId id = 0;
  Vector2<Scalar> p_map = Vector2<Scalar>::Zero();
  Matrix2<Scalar> covariance = Matrix2<Scalar>::Zero();
  /// Area::check() of the unconstrained estimate; kEmptyInput when the options had no area, or
  /// the check's own error.
  Result<AreaCheck<Scalar>> area_check = Error::kEmptyInput;
  bool constrained = false;  ///< p_map, covariance are Area::constrain()'s (rank-1 covariance)
  Vector2<Scalar> unconstrained_p_map = Vector2<Scalar>::Zero();       ///< the fused estimate, always
  Matrix2<Scalar> unconstrained_covariance = Matrix2<Scalar>::Zero();  ///< its covariance, always
  bool conflict = false;                           ///< two marks with one id, or a misread, unresolved
  Scalar max_mahalanobis_squared = Scalar(0);      ///< largest pairwise squared distance found
  std::vector<std::size_t> outliers;               ///< placements left out of the majority's fusion
  std::vector<std::string> robots;                 ///< who saw it, in robot order
  std::vector<MappedLandmark<Scalar>> placements;  ///< each robot's own placement, same order
};

/// @brief The map the robots share (the study's section 3.2). Add known landmarks and robots'
/// observations, call solve(), then read robots, unknown landmarks and relative positions.
template <typename Scalar> class SharedMap {
 public:
  /// @return kInvalidId (id 0), kDuplicateId, kNonFiniteInput, kInvalidCovariance (see KnownLandmarks::add)
  Status addKnownLandmark(LandmarkId id, const Vector2<Scalar>& p_map,
                          const Matrix2<Scalar>& covariance = Matrix2<Scalar>::Zero()) {
    solved_ = false;
    return known_.add(id, p_map, covariance);
  }

  /// @brief Add a robot with the observations it made (robot frame). Nothing is added on error.
  /// @return kDuplicateId (robot name taken, or one id observed twice), kInvalidId (id 0),
  /// kNonFiniteInput, kInvalidCovariance, kEmptyInput (empty name)
  Status addRobot(const std::string& name, const std::vector<Observation<Scalar>>& observations) {
    if (name.empty()) return Error::kEmptyInput;
    if (findRobot(name) != nullptr) return Error::kDuplicateId;
    std::unordered_set<LandmarkId> ids;
    for (const auto& observation : observations) {
      if (observation.id == 0) return Error::kInvalidId;
      if (const Status valid = checkObservation(observation); !valid) return valid.error();
      if (!ids.insert(observation.id).second) return Error::kDuplicateId;
    }
    robots_.push_back({name, observations, Error::kRobotNotLocalized});
    solved_ = false;
    return {};
  }

  /// @brief Record that robot @p observer saw robot @p target at @p p_robot (observer's frame,
  /// covariance [m^2]). Only the joint solver uses sightings.
  /// @return kUnknownRobot, kDuplicateId (a robot seeing itself), kNonFiniteInput, kInvalidCovariance
  Status addSighting(const std::string& observer, const std::string& target, const Vector2<Scalar>& p_robot,
                     const Matrix2<Scalar>& covariance) {
    const std::size_t from = robotIndex(observer), to = robotIndex(target);
    if (from == robots_.size() || to == robots_.size()) return Error::kUnknownRobot;
    if (from == to) return Error::kDuplicateId;
    if (!p_robot.allFinite()) return Error::kNonFiniteInput;
    if (const Status valid = checkCovariance(covariance); !valid) return valid.error();
    sightings_.push_back({from, to, p_robot, covariance});
    solved_ = false;
    return {};
  }

  /// @brief Localize every robot from the known landmarks it sees (qualifyPose() on each pose),
  /// then place and fuse the unknown landmarks seen by localized robots. A robot that cannot be
  /// localized keeps the solver's error. With PoseSolver::kJoint (and kAuto when robots share
  /// an unknown landmark or sightings), solveJoint() estimates every robot and unknown landmark
  /// at once, sightings included; the poses and landmarks carry its marginal covariances, then
  /// qualifyPose() (scale_by_fit: every covariance times the joint a-posteriori variance factor
  /// max(1, cost / (2 factors - variables)); num_used: the robot's observations and sightings);
  /// a robot it cannot reach keeps the error its own known landmarks give (e.g. kTooFewLandmarks).
  /// When the joint solve fails (kNoConvergence: no factorization, or max_iterations ran out),
  /// kAuto solves each robot alone instead; kJoint gives every robot that error. The placements with the joint poses go through
  /// the fusion gate; the observations it leaves out (`outliers`; all of a `conflict`'s) are
  /// dropped and the joint problem solved once more without them.
  void solve(const SharedMapOptions<Scalar>& options = {}) {
    unknown_.clear();
    solver_used_ = options.solver;
    if (solver_used_ == PoseSolver::kAuto) {
      solver_used_ = sharesInformation() ? PoseSolver::kJoint : PoseSolver::kMaximumLikelihood;
    }
    if (solver_used_ == PoseSolver::kJoint) {
      if (solveJointly(options) || options.solver == PoseSolver::kJoint) return;
      solver_used_ = PoseSolver::kMaximumLikelihood;  // kAuto: the joint solve failed, each robot alone
      unknown_.clear();
    }
    std::map<LandmarkId, UnknownLandmarkEstimate<Scalar>> unknown_by_id;
    for (auto& robot : robots_) {
      const Association<Scalar> association = associate(known_, robot.observations);
      robot.estimate = solvePose(association.known, options);
      if (robot.estimate) {
        if (const Status qualified = qualifyPose(*robot.estimate, options); !qualified) robot.estimate = qualified.error();
      }
      if (!robot.estimate) continue;
      for (const auto& observation : association.unknown) addPlacement(unknown_by_id, robot.name, *robot.estimate, observation);
      robot.estimate->cov_pose(2, 2) += options.heading_jitter_sigma * options.heading_jitter_sigma;
    }
    const Scalar gate = chiSquare2Quantile(options.fusion_gate_probability);
    for (auto& [id, entry] : unknown_by_id) {
      fusePlacements(entry, gate);
      applyArea(entry, options);
      unknown_.push_back(std::move(entry));
    }
    solved_ = true;
  }

  bool solved() const { return solved_; }
  /// The robot-to-robot sightings addSighting() recorded, robots by index in robots().
  const std::vector<RobotSighting<Scalar>>& sightings() const { return sightings_; }
  /// The solver the last solve() ran, kAuto resolved to kJoint or kMaximumLikelihood.
  PoseSolver solverUsed() const { return solver_used_; }
  /// True when two robots observed one unknown landmark or a sighting was added: what kAuto
  /// solves jointly.
  bool sharesInformation() const {
    if (!sightings_.empty()) return true;
    std::unordered_set<LandmarkId> seen;
    for (const auto& robot : robots_) {
      std::unordered_set<LandmarkId> own;
      for (const auto& observation : robot.observations) {
        if (known_.contains(observation.id)) continue;
        if (seen.count(observation.id) != 0) return true;
        own.insert(observation.id);
      }
      seen.insert(own.begin(), own.end());
    }
    return false;
  }
  const KnownLandmarks<Scalar>& knownLandmarks() const { return known_; }
  const std::vector<RobotEntry<Scalar>>& robots() const { return robots_; }
  /// Sorted by id; empty before solve().
  const std::vector<UnknownLandmarkEstimate<Scalar>>& unknownLandmarks() const { return unknown_; }

  /// @return the robot's pose, or kUnknownRobot, kRobotNotLocalized, or the solver's own error
  Result<PoseEstimate<Scalar>> robotPose(const std::string& name) const {
    const RobotEntry<Scalar>* robot = findRobot(name);
    if (robot == nullptr) return Error::kUnknownRobot;
    return robot->estimate;
  }

  /// @brief Where map point @p p_map (a goal, a landmark) is as seen from robot @p from.
  /// @return kUnknownRobot or kRobotNotLocalized
  Result<RelativePosition<Scalar>> whereIs(const std::string& from, const Vector2<Scalar>& p_map) const {
    const RobotEntry<Scalar>* robot = findRobot(from);
    if (robot == nullptr) return Error::kUnknownRobot;
    if (!robot->estimate) return Error::kRobotNotLocalized;
    return relativePosition(robot->estimate->T_map_robot, p_map);
  }

  /// @brief Where robot @p to is as seen from robot @p from, without either seeing the other.
  /// @return kUnknownRobot or kRobotNotLocalized (for either robot)
  Result<RelativePosition<Scalar>> whereIsRobot(const std::string& from, const std::string& to) const {
    const RobotEntry<Scalar>* target = findRobot(to);
    if (target == nullptr) return Error::kUnknownRobot;
    if (!target->estimate) return Error::kRobotNotLocalized;
    return whereIs(from, target->estimate->T_map_robot.translation());
  }

 private:
  /// @return false when the joint solve failed (every robot then has its error)
  bool solveJointly(const SharedMapOptions<Scalar>& options) {
    JointOptions<Scalar> joint = options.joint;
    joint.initialization = options.robust;
    joint.marginals = JointMarginals::kAll;
    const Scalar gate = chiSquare2Quantile(options.fusion_gate_probability);
    // (landmark id, robot index) pairs the first pass's fusion gate left out.
    std::set<std::pair<LandmarkId, std::size_t>> left_out;
    std::map<LandmarkId, UnknownLandmarkEstimate<Scalar>> unknown_by_id;
    for (int pass = 0; pass < 2; ++pass) {
      JointProblem<Scalar> problem;
      problem.known = known_;
      for (std::size_t r = 0; r < robots_.size(); ++r) {
        problem.observations.emplace_back();
        for (const auto& observation : robots_[r].observations) {
          if (left_out.count({observation.id, r}) == 0) problem.observations.back().push_back(observation);
        }
      }
      problem.sightings = sightings_;
      auto solution = solveJoint(problem, joint);
      if (solution && !solution->converged) solution = Error::kNoConvergence;
      if (!solution) {
        for (auto& robot : robots_) robot.estimate = solution.error();
        solved_ = true;
        return false;
      }
      if (options.scale_by_fit && solution->degrees_of_freedom > 0) {
        const Scalar factor = std::max(Scalar(1), solution->cost / static_cast<Scalar>(solution->degrees_of_freedom));
        for (auto& robot : solution->robots) robot.covariance *= factor;
        for (auto& landmark : solution->landmarks) landmark.covariance *= factor;
      }
      unknown_by_id = placeWithJointPoses(*solution, options);
      for (auto& [id, entry] : unknown_by_id) {
        fusePlacements(entry, gate);
        if (pass == 1) continue;
        for (std::size_t k = 0; k < entry.placements.size(); ++k) {
          const bool outlier = std::find(entry.outliers.begin(), entry.outliers.end(), k) != entry.outliers.end();
          if (entry.conflict || outlier) left_out.insert({id, robotIndex(entry.robots[k])});
        }
      }
      if (pass == 0 && !left_out.empty()) continue;
      for (auto& [id, entry] : unknown_by_id) {
        if (pass == 1) markLeftOut(entry, left_out);
        if (entry.conflict) continue;
        const auto& landmarks = solution->landmarks;
        const auto solved = std::lower_bound(landmarks.begin(), landmarks.end(), id,
                                             [](const JointLandmark<Scalar>& landmark, LandmarkId value) { return landmark.id < value; });
        if (solved != landmarks.end() && solved->id == id && solved->determined) {
          entry.p_map = solved->p_map;
          entry.covariance = solved->covariance;
        }
      }
      break;
    }
    for (auto& [id, entry] : unknown_by_id) {
      applyArea(entry, options);
      unknown_.push_back(std::move(entry));
    }
    for (auto& robot : robots_) {
      if (robot.estimate) robot.estimate->cov_pose(2, 2) += options.heading_jitter_sigma * options.heading_jitter_sigma;
    }
    solved_ = true;
    return true;
  }

  /// Each robot's pose from @p solution (qualified), and every unknown landmark a localized robot
  /// observed, with each such robot's placement (those left out of the solve included).
  std::map<LandmarkId, UnknownLandmarkEstimate<Scalar>> placeWithJointPoses(const JointSolution<Scalar>& solution,
                                                                            const SharedMapOptions<Scalar>& options) {
    std::map<LandmarkId, UnknownLandmarkEstimate<Scalar>> unknown_by_id;
    SharedMapOptions<Scalar> quality = options;
    quality.scale_by_fit = false;  // the joint variance factor is already applied
    for (std::size_t r = 0; r < robots_.size(); ++r) {
      auto& robot = robots_[r];
      const JointRobot<Scalar>& solved = solution.robots[r];
      if (!solved.pose) {
        // Unreachable: say why it cannot be localized on its own (kTooFewLandmarks, ...).
        const auto alone = solvePoseRobust(associate(known_, robot.observations).known, options.robust);
        robot.estimate = alone ? Result<PoseEstimate<Scalar>>(solved.pose.error()) : alone;
        continue;
      }
      PoseEstimate<Scalar> estimate;
      estimate.T_map_robot = *solved.pose;
      estimate.cov_pose = solved.covariance;
      estimate.num_used = solved.factors;
      estimate.iterations = solution.iterations;
      estimate.cost = solved.cost;
      if (const Status qualified = qualifyPose(estimate, quality); !qualified) {
        robot.estimate = qualified.error();
        continue;
      }
      robot.estimate = estimate;
      for (const auto& observation : robot.observations) {
        if (!known_.contains(observation.id)) addPlacement(unknown_by_id, robot.name, estimate, observation);
      }
    }
    return unknown_by_id;
  }

  /// The first joint pass's verdict on @p entry's placements: those in @p left_out are its
  /// outliers, or, when all of them are, it is a conflict (most certain placement).
  void markLeftOut(UnknownLandmarkEstimate<Scalar>& entry, const std::set<std::pair<LandmarkId, std::size_t>>& left_out) const {
    entry.outliers.clear();
    for (std::size_t k = 0; k < entry.placements.size(); ++k) {
      if (left_out.count({entry.id, robotIndex(entry.robots[k])}) != 0) entry.outliers.push_back(k);
    }
    // All left out (a conflict; or what remains of one whose other robots the second pass lost).
    entry.conflict = !entry.outliers.empty() && entry.outliers.size() == entry.placements.size();
    if (!entry.conflict) return;
    entry.outliers.clear();
    keepMostCertain(entry);
  }

  /// A conflict's estimate: the placement with the smallest covariance trace.
  static void keepMostCertain(UnknownLandmarkEstimate<Scalar>& entry) {
    const auto most_certain = std::min_element(entry.placements.begin(), entry.placements.end(),
                                               [](const auto& a, const auto& b) { return a.covariance.trace() < b.covariance.trace(); });
    entry.p_map = most_certain->p_map;
    entry.covariance = most_certain->covariance;
  }

  /// Robot @p name's placement of @p observation, when it is finite: a covariance that overflows
  /// (an observation or pose covariance near the largest Scalar, found by fuzzing) carries no
  /// information, and the landmark is placed by the other robots or not at all.
  static void addPlacement(std::map<LandmarkId, UnknownLandmarkEstimate<Scalar>>& unknown_by_id, const std::string& name,
                           const PoseEstimate<Scalar>& estimate, const Observation<Scalar>& observation) {
    const MappedLandmark<Scalar> placement = projectToMap(estimate, observation);
    if (!placement.p_map.allFinite() || !placement.covariance.allFinite()) return;
    auto& entry = unknown_by_id[observation.id];
    entry.id = observation.id;
    entry.robots.push_back(name);
    entry.placements.push_back(placement);
  }

  std::size_t robotIndex(const std::string& name) const {
    return static_cast<std::size_t>(std::find_if(robots_.begin(), robots_.end(),
                                                 [&](const RobotEntry<Scalar>& robot) { return robot.name == name; }) -
                                    robots_.begin());
  }

  const RobotEntry<Scalar>* findRobot(const std::string& name) const {
    const std::size_t index = robotIndex(name);
    return index == robots_.size() ? nullptr : &robots_[index];
  }

  static void applyArea(UnknownLandmarkEstimate<Scalar>& entry, const SharedMapOptions<Scalar>& options) {
    entry.unconstrained_p_map = entry.p_map;
    entry.unconstrained_covariance = entry.covariance;
    if (!options.area) return;
    entry.area_check = options.area->check(entry.p_map, entry.covariance);
    if (options.area_policy != AreaPolicy::kConstrain || !entry.area_check || !entry.area_check->outside) return;
    const auto constrained = options.area->constrain(entry.p_map, entry.covariance);
    if (!constrained || !constrained->constrained) return;
    entry.p_map = constrained->p_map;
    entry.covariance = constrained->covariance;
    entry.constrained = true;
  }

  /// Fuses @p entry's placements (fuseMapped) after the chi^2 gate between every two of them
  /// (mahalanobisSquared on C_i + C_j): when some fail it, the placement most others agree with
  /// and those that agree with it, the rest left out as outliers; without such a majority, a
  /// conflict, and the most certain placement stands.
  static void fusePlacements(UnknownLandmarkEstimate<Scalar>& entry, Scalar gate) {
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
      // The placement most others agree with (ties: the most certain) and those that agree with it.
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
  }

  KnownLandmarks<Scalar> known_;
  std::vector<RobotEntry<Scalar>> robots_;
  std::vector<RobotSighting<Scalar>> sightings_;
  std::vector<UnknownLandmarkEstimate<Scalar>> unknown_;
  PoseSolver solver_used_ = PoseSolver::kAuto;
  bool solved_ = false;
};

}  // namespace comap
