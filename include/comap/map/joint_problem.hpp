/// @file
/// The joint problem and its solution: every robot's observations and the robots' sightings of
/// each other in, every robot pose and unknown landmark with marginal covariances out.
#pragma once

#include <comap/core/known_landmarks.hpp>
#include <comap/core/observation.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/result.hpp>
#include <comap/core/robust_pose_solver.hpp>
#include <comap/core/types.hpp>

#include <algorithm>
#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

namespace comap {

/// Robot @p observer saw robot @p target at p_robot (observer's frame) with covariance [m, m^2].
template <typename Scalar> struct RobotSighting {
  std::size_t observer = 0;
  std::size_t target = 0;
  Vector2<Scalar> p_robot = Vector2<Scalar>::Zero();
  Matrix2<Scalar> covariance = Matrix2<Scalar>::Identity();
};

/// The unknown landmark ids of a joint problem in ascending order, each with its index there.
class LandmarkIndex {
 public:
  /// @param ids any order, repeats allowed
  explicit LandmarkIndex(std::vector<LandmarkId> ids) : ids_(std::move(ids)) {
    std::sort(ids_.begin(), ids_.end());
    ids_.erase(std::unique(ids_.begin(), ids_.end()), ids_.end());
  }
  /// @return the index of @p id, or -1 when it is not one of the ids
  int find(LandmarkId id) const {
    const auto found = std::lower_bound(ids_.begin(), ids_.end(), id);
    return found != ids_.end() && *found == id ? static_cast<int>(found - ids_.begin()) : -1;
  }
  /// The index of @p id, which must be one of the ids.
  std::size_t at(LandmarkId id) const {
    const int index = find(id);
    COMAP_ASSERT(index >= 0);
    return static_cast<std::size_t>(index);
  }
  std::size_t size() const { return ids_.size(); }
  const std::vector<LandmarkId>& ids() const { return ids_; }

 private:
  std::vector<LandmarkId> ids_;
};

/// A joint problem: the known landmarks, each robot's landmark observations (robot frame), and
/// the robots' sightings of each other. Ids not in `known` are unknown landmarks.
template <typename Scalar> struct JointProblem {
  KnownLandmarks<Scalar> known;
  std::vector<std::vector<Observation<Scalar>>> observations;  ///< one list per robot
  std::vector<RobotSighting<Scalar>> sightings;
};

/// Which marginal covariances solveJoint() computes (each costs one sparse solve per variable).
enum class JointMarginals {
  kAll,        ///< every robot and every unknown landmark
  kRobots,     ///< every robot, no landmark
  kRequested,  ///< only JointOptions::marginal_robots and marginal_landmarks
  kNone,
};

/// Options of solveJoint().
template <typename Scalar> struct JointOptions {
  /// Levenberg-Marquardt steps at most (MR.CLAM Dataset 7's 1 093 snapshots converge in about 50);
  /// reaching it leaves JointSolution::converged false.
  int max_iterations = 100;
  /// Huber loss on the whitened residual norm s = sqrt(e^T W e): s^2 up to this, 2 k s - k^2
  /// beyond, so a misread pulls linearly instead of quadratically. 2.4477 is the 95 % chi-square
  /// quantile of 2 degrees of freedom, sqrt(5.991); infinity turns the loss off.
  Scalar huber_scale = Scalar(2.4477);
  /// Converged when the cost drops by less than this fraction in a step (1e-12 lets a Huber
  /// cost on real data creep on for hundreds of steps: MR.CLAM Dataset 7 split B needs 978).
  Scalar relative_cost_tolerance = sizeof(Scalar) >= 8 ? Scalar(1e-9) : Scalar(1e-6);
  JointMarginals marginals = JointMarginals::kAll;
  std::vector<std::size_t> marginal_robots;   ///< robot indices, for JointMarginals::kRequested
  std::vector<LandmarkId> marginal_landmarks;  ///< unknown landmark ids, for kRequested
  RobustOptions<Scalar> initialization;  ///< solvePoseRobust() settings of the initialization
};

/// A robot after solveJoint(): its pose with the marginal covariance, or why it has none.
template <typename Scalar> struct JointRobot {
  /// kRobotNotLocalized: unreachable; kDegenerateGeometry: its marginal covariance, asked for,
  /// came out not positive definite (an ill-conditioned information matrix)
  Result<Pose2<Scalar>> pose = Error::kRobotNotLocalized;
  Matrix3<Scalar> covariance = Matrix3<Scalar>::Zero();     ///< marginal; zero when not computed
  int component = -1;  ///< connected component of the factor graph (-1: unreachable)
  Scalar cost = Scalar(0);  ///< robust cost of this robot's observations and sightings at the solution
  int factors = 0;          ///< how many (each a 2-D residual)
  int heading_factors = 0;  ///< and how many 1-D heading residuals (oriented known landmarks)
};

/// An unknown landmark after solveJoint().
template <typename Scalar> struct JointLandmark {
  LandmarkId id = 0;
  /// false: seen by no reachable robot, or its marginal covariance, asked for, came out not
  /// positive definite (an ill-conditioned information matrix; for a mark that one robot alone
  /// sees, also when that robot's marginal did, even if it was not asked for); p_map is then
  /// meaningless
  bool determined = false;
  Vector2<Scalar> p_map = Vector2<Scalar>::Zero();
  Matrix2<Scalar> covariance = Matrix2<Scalar>::Zero();  ///< marginal; zero when not computed
  int component = -1;
};

/// What solveJoint() found.
template <typename Scalar> struct JointSolution {
  std::vector<JointRobot<Scalar>> robots;        ///< in problem order
  std::vector<JointLandmark<Scalar>> landmarks;  ///< every unknown id observed, by id
  Scalar cost = Scalar(0);                       ///< robust cost at the solution
  int iterations = 0;
  int components = 0;  ///< connected components with at least one known landmark
  /// The relative cost drop fell below the tolerance, or no damped step lowers the cost any more
  /// (a minimum to working precision); false when max_iterations ran out first.
  bool converged = false;
  /// 2 x factors - variables: the residual degrees of freedom.
  int degrees_of_freedom = 0;
  /// The a-posteriori variance factor from the inlier factors' squared Mahalanobis residuals
  /// (jointVarianceFactor; about 1 when the covariances are right, outliers left out of it).
  Scalar variance_factor = Scalar(1);
};

}  // namespace comap
