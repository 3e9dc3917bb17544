/// @file
/// SharedMap: a thin container of known landmarks, the robots that observed them, their sightings
/// of each other and, once solved, every robot's pose and the unknown landmarks they mapped. The
/// solving (map_solver.hpp) is a plain function of what the map holds.
#pragma once

#include <comap/core/area.hpp>
#include <comap/core/known_landmarks.hpp>
#include <comap/core/observation.hpp>
#include <comap/core/pose_estimate.hpp>
#include <comap/core/projection.hpp>
#include <comap/core/result.hpp>
#include <comap/map/joint_problem.hpp>
#include <comap/map/relative_position.hpp>

#include <algorithm>
#include <cstddef>
#include <string>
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

/// Options of SharedMap::solve(), defined in map_solver.hpp.
template <typename Scalar> struct SharedMapOptions;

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
  /// An oriented landmark seen with its yaw: the fused yaw of the placements used (fuseMapped;
  /// with the joint solver, placed with the joint poses), map frame [rad], and its variance [rad^2].
  bool oriented = false;
  Scalar yaw = Scalar(0);
  Scalar yaw_variance = Scalar(0);
};

/// What a solve of the map found: one pose (or error) per robot in order, the unknown landmarks by
/// id, and the solver that ran.
template <typename Scalar> struct MapSolution {
  std::vector<Result<PoseEstimate<Scalar>>> estimates;
  std::vector<UnknownLandmarkEstimate<Scalar>> unknown;
  PoseSolver solver_used = PoseSolver::kAuto;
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

  /// @brief A known landmark with its yaw in the map [rad] (KnownLandmarks::addOriented): a robot
  /// that sees it with its yaw is localized by it alone.
  /// @return addKnownLandmark()'s errors, kBearingOutOfRange (|yaw| > pi)
  Status addOrientedKnownLandmark(LandmarkId id, const Vector2<Scalar>& p_map, Scalar yaw,
                                  const Matrix2<Scalar>& covariance = Matrix2<Scalar>::Zero(), Scalar yaw_variance = Scalar(0)) {
    solved_ = false;
    return known_.addOriented(id, p_map, yaw, covariance, yaw_variance);
  }

  /// @brief Add a robot with the observations it made (robot frame). Nothing is added on error.
  /// @return kDuplicateId (robot name taken, or one id observed twice), kInvalidId (id 0),
  /// kNonFiniteInput, kInvalidCovariance, kEmptyInput (empty name)
  Status addRobot(const std::string& name, const std::vector<Observation<Scalar>>& observations) {
    if (name.empty()) return Error::kEmptyInput;
    if (findRobot(name) != nullptr) return Error::kDuplicateId;
    if (const Status valid = checkObservationList(observations); !valid) return valid.error();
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

  /// @brief Localize the robots and map the unknown landmarks: solveMap() (map_solver.hpp, which
  /// comap.hpp includes) of what the map holds, stored. See solveMap() for what each solver does.
  void solve(const SharedMapOptions<Scalar>& options = {}) { store(solveMap(*this, options)); }

  /// @brief Store @p solution (from solveMap() of this map, or a solver of your own): one
  /// estimate per robot, in order.
  void store(MapSolution<Scalar> solution) {
    COMAP_ASSERT(solution.estimates.size() == robots_.size());
    for (std::size_t r = 0; r < robots_.size(); ++r) robots_[r].estimate = std::move(solution.estimates[r]);
    unknown_ = std::move(solution.unknown);
    solver_used_ = solution.solver_used;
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
    std::vector<LandmarkId> unknown;  // each robot's unknown ids, once per robot (addRobot refuses repeats)
    for (const auto& robot : robots_) {
      for (const auto& observation : robot.observations) {
        if (!known_.contains(observation.id)) unknown.push_back(observation.id);
      }
    }
    std::sort(unknown.begin(), unknown.end());
    return std::adjacent_find(unknown.begin(), unknown.end()) != unknown.end();
  }
  const KnownLandmarks<Scalar>& knownLandmarks() const { return known_; }
  const std::vector<RobotEntry<Scalar>>& robots() const { return robots_; }
  /// Sorted by id; empty before solve().
  const std::vector<UnknownLandmarkEstimate<Scalar>>& unknownLandmarks() const { return unknown_; }

  /// @return the index of robot @p name in robots(), or robots().size() when there is none
  std::size_t robotIndex(const std::string& name) const {
    return static_cast<std::size_t>(std::find_if(robots_.begin(), robots_.end(),
                                                 [&](const RobotEntry<Scalar>& robot) { return robot.name == name; }) -
                                    robots_.begin());
  }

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
  const RobotEntry<Scalar>* findRobot(const std::string& name) const {
    const std::size_t index = robotIndex(name);
    return index == robots_.size() ? nullptr : &robots_[index];
  }

  KnownLandmarks<Scalar> known_;
  std::vector<RobotEntry<Scalar>> robots_;
  std::vector<RobotSighting<Scalar>> sightings_;
  std::vector<UnknownLandmarkEstimate<Scalar>> unknown_;
  PoseSolver solver_used_ = PoseSolver::kAuto;
  bool solved_ = false;
};

}  // namespace comap
