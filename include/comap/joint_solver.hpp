/// @file
/// Joint multi-robot estimation: every robot pose and unknown landmark at once, by robust
/// Levenberg-Marquardt on a sparse Cholesky factorization, tied by known landmarks, shared
/// unknown landmarks and robot-to-robot sightings.
#pragma once

#include <comap/correspondence.hpp>
#include <comap/fusion.hpp>
#include <comap/known_landmarks.hpp>
#include <comap/observation.hpp>
#include <comap/pose2.hpp>
#include <comap/pose_estimate.hpp>
#include <comap/projection.hpp>
#include <comap/result.hpp>
#include <comap/robust_pose_solver.hpp>
#include <comap/types.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <map>
#include <numeric>
#include <vector>

namespace comap {

/// Robot @p observer saw robot @p target at p_robot (observer's frame) with covariance [m, m^2].
template <typename Scalar> struct RobotSighting {
  std::size_t observer = 0;
  std::size_t target = 0;
  Vector2<Scalar> p_robot = Vector2<Scalar>::Zero();
  Matrix2<Scalar> covariance = Matrix2<Scalar>::Identity();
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
  /// 2 x factors - variables: the residual degrees of freedom, for the a-posteriori variance
  /// factor cost / degrees_of_freedom (about 1 when the covariances are right).
  int degrees_of_freedom = 0;
};

namespace detail {

/// True when @p block is finite with every eigenvalue positive, as every diagonal block of the
/// inverse of a positive definite matrix is; false where rounding broke that (H^-1 of an
/// ill-conditioned H, e.g. from an observation covariance of condition 1e83).
template <typename Matrix> bool isPositiveDefinite(const Matrix& block) {
  if (!block.allFinite()) return false;
  const Eigen::SelfAdjointEigenSolver<Matrix> eigen(block, Eigen::EigenvaluesOnly);
  return eigen.info() == Eigen::Success && eigen.eigenvalues().minCoeff() > 0;
}

/// One observation factor: robot `robot` saw, at l (covariance cov), either the fixed point g
/// (cov_g) or, when landmark >= 0, the landmark variable of that index, or, when target >= 0,
/// the position of robot variable `target`.
template <typename Scalar> struct JointFactor {
  int robot = -1;
  int landmark = -1;
  int target = -1;
  Vector2<Scalar> g = Vector2<Scalar>::Zero();
  Matrix2<Scalar> cov_g = Matrix2<Scalar>::Zero();
  Vector2<Scalar> l = Vector2<Scalar>::Zero();
  Matrix2<Scalar> cov = Matrix2<Scalar>::Identity();
};

/// Union-find over the variables, for the connected components.
struct DisjointSets {
  std::vector<int> parent;
  explicit DisjointSets(int n) : parent(static_cast<std::size_t>(n)) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int v) {
    while (parent[static_cast<std::size_t>(v)] != v) {
      parent[static_cast<std::size_t>(v)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(v)])];
      v = parent[static_cast<std::size_t>(v)];
    }
    return v;
  }
  void unite(int a, int b) { parent[static_cast<std::size_t>(find(a))] = find(b); }
};

}  // namespace detail

/// @brief One estimate of all robots and unknown landmarks (maximum likelihood under a Huber loss):
/// minimizes sum_f rho(|e_f|_W) over every observation factor, e = R_r^T (p - t_r) - l with p a
/// known landmark (W = (cov + R^T cov_map R)^-1), an unknown landmark variable or another robot's
/// position, by Levenberg-Marquardt on Eigen's SimplicialLDLT. Known landmarks fix the gauge.
/// A landmark that one localized robot alone sees tells nothing about that robot: it gets no
/// variable and is placed from the robot after the solve, with the marginal
/// J cov_pose J^T + R cov R^T.
/// Initialization without guesses: robots seeing >= 2 known or already placed points are
/// localized (solvePoseRobust), the unknown landmarks they see placed, localized robots' positions
/// offered to those who see them, a robot sighted by a localized one placed there and turned
/// towards a point it sees, until nothing changes; what stays unreachable is reported
/// (kRobotNotLocalized, `determined` false), never given a made-up value, and so is a marginal
/// covariance that comes out not positive definite (kDegenerateGeometry, `determined` false:
/// an ill-conditioned problem, such as an observation covariance of condition 1e83). Unreachable means that
/// this growth does not reach it: a fleet in which no robot sees 2 known landmarks stays
/// unlocalized even where the whole problem would determine it. The rotated map covariance of a
/// known landmark is held fixed within each step (its heading dependence is not differentiated).
/// @return kNonFiniteInput, kInvalidCovariance, kInvalidId (id 0), kDuplicateId (an id twice in
/// one robot's list), kInvalidSize (a sighting naming a robot that is not there or itself), or
/// kNoConvergence when the sparse factorization fails
template <typename Scalar>
Result<JointSolution<Scalar>> solveJoint(const JointProblem<Scalar>& problem, const JointOptions<Scalar>& options = {}) {
  const std::size_t robot_count = problem.observations.size();
  for (const auto& observations : problem.observations) {
    std::vector<LandmarkId> ids;
    for (const auto& observation : observations) {
      if (observation.id == 0) return Error::kInvalidId;
      if (const Status valid = checkObservation(observation); !valid) return valid.error();
      ids.push_back(observation.id);
    }
    std::sort(ids.begin(), ids.end());
    if (std::adjacent_find(ids.begin(), ids.end()) != ids.end()) return Error::kDuplicateId;
  }
  for (const auto& sighting : problem.sightings) {
    if (sighting.observer >= robot_count || sighting.target >= robot_count || sighting.observer == sighting.target) {
      return Error::kInvalidSize;
    }
    if (!sighting.p_robot.allFinite()) return Error::kNonFiniteInput;
    if (const Status valid = checkCovariance(sighting.covariance); !valid) return valid.error();
  }

  // Unknown landmark ids, in id order.
  std::map<LandmarkId, int> landmark_index;
  for (const auto& observations : problem.observations) {
    for (const auto& observation : observations) {
      if (!problem.known.contains(observation.id)) landmark_index.emplace(observation.id, 0);
    }
  }
  JointSolution<Scalar> solution;
  solution.robots.resize(robot_count);
  for (auto& [id, index] : landmark_index) {
    index = static_cast<int>(solution.landmarks.size());
    solution.landmarks.push_back({id});
  }

  // Initialization: grow the localized set until it stops.
  std::vector<bool> localized(robot_count, false);
  std::vector<Pose2<Scalar>> poses(robot_count);
  std::vector<Matrix3<Scalar>> pose_covariances(robot_count, Matrix3<Scalar>::Zero());
  std::vector<bool> placed(solution.landmarks.size(), false);
  std::vector<MappedLandmark<Scalar>> placement(solution.landmarks.size());
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t r = 0; r < robot_count; ++r) {
      if (localized[r]) continue;
      std::vector<Correspondence<Scalar>> correspondences;
      for (const auto& observation : problem.observations[r]) {
        if (const auto* known = problem.known.find(observation.id)) {
          correspondences.push_back({observation.id, observation.p_robot, observation.covariance, known->p_map, known->covariance});
        } else if (const int j = landmark_index.at(observation.id); placed[static_cast<std::size_t>(j)]) {
          const auto& mapped = placement[static_cast<std::size_t>(j)];
          correspondences.push_back({observation.id, observation.p_robot, observation.covariance, mapped.p_map, mapped.covariance});
        }
      }
      for (const auto& sighting : problem.sightings) {
        if (sighting.observer != r || !localized[sighting.target]) continue;
        correspondences.push_back({0, sighting.p_robot, sighting.covariance, poses[sighting.target].translation(),
                                   pose_covariances[sighting.target].template topLeftCorner<2, 2>()});
      }
      if (correspondences.size() >= 2) {
        const auto estimate = solvePoseRobust(correspondences, options.initialization);
        if (!estimate) continue;
        localized[r] = true;
        poses[r] = estimate->T_map_robot;
        pose_covariances[r] = estimate->cov_pose;
        changed = true;
        continue;
      }
      // Seen by a localized robot: the sighting gives the position, one point it sees the heading.
      if (correspondences.empty()) continue;
      for (const auto& sighting : problem.sightings) {
        if (sighting.target != r || !localized[sighting.observer]) continue;
        const Correspondence<Scalar>& seen = correspondences.front();
        const Pose2<Scalar>& observer = poses[sighting.observer];
        const Vector2<Scalar> t = observer * sighting.p_robot;
        const Vector2<Scalar> to_point = seen.p_map - t;
        if (!(to_point.norm() > Scalar(0)) || !(seen.p_robot.norm() > Scalar(0))) continue;
        const Scalar heading = wrapAngle(std::atan2(to_point.y(), to_point.x()) - std::atan2(seen.p_robot.y(), seen.p_robot.x()));
        const Matrix2<Scalar> rotation = observer.rotation();
        Matrix3<Scalar> covariance = Matrix3<Scalar>::Zero();
        covariance.template topLeftCorner<2, 2>() = pose_covariances[sighting.observer].template topLeftCorner<2, 2>() +
                                                    rotation * sighting.covariance * rotation.transpose();
        covariance(2, 2) = (covariance.template topLeftCorner<2, 2>().trace() + seen.cov_robot.trace() + seen.cov_map.trace()) /
                           seen.p_robot.squaredNorm();
        localized[r] = true;
        poses[r] = Pose2<Scalar>{t.x(), t.y(), heading};
        pose_covariances[r] = covariance;
        changed = true;
        break;
      }
    }
    // Place the unknown landmarks the localized robots see (fused over all of them).
    std::vector<std::vector<MappedLandmark<Scalar>>> placements(solution.landmarks.size());
    for (std::size_t r = 0; r < robot_count; ++r) {
      if (!localized[r]) continue;
      PoseEstimate<Scalar> estimate;
      estimate.T_map_robot = poses[r];
      estimate.cov_pose = pose_covariances[r];
      for (const auto& observation : problem.observations[r]) {
        if (problem.known.contains(observation.id)) continue;
        placements[static_cast<std::size_t>(landmark_index.at(observation.id))].push_back(projectToMap(estimate, observation));
      }
    }
    for (std::size_t j = 0; j < placements.size(); ++j) {
      if (placements[j].empty()) continue;
      if (!placed[j]) changed = true;
      placed[j] = true;
      placement[j] = fuseMapped(placements[j]);
    }
  }

  // A placed landmark that one localized robot alone sees is a leaf of the factor graph: its
  // factor is zero at the optimum and tells nothing about that robot, so it gets no variable and
  // is placed from the robot afterwards (the same estimate and marginal). In the system it only
  // adds cancelling terms, which rounding left behind as a heading variance of -5e-142 for a
  // mark 1.6e77 m away (found by fuzzing the shared map).
  std::vector<int> leaf_robot(solution.landmarks.size(), -1);
  std::vector<int> landmark_observers(solution.landmarks.size(), 0);
  std::vector<const Observation<Scalar>*> leaf_observation(solution.landmarks.size(), nullptr);
  for (std::size_t r = 0; r < robot_count; ++r) {
    if (!localized[r]) continue;
    for (const auto& observation : problem.observations[r]) {
      if (problem.known.contains(observation.id)) continue;
      const auto j = static_cast<std::size_t>(landmark_index.at(observation.id));
      if (++landmark_observers[j] == 1) {
        leaf_robot[j] = static_cast<int>(r);
        leaf_observation[j] = &observation;
      } else {
        leaf_robot[j] = -1;
      }
    }
  }

  // Variables: the localized robots (3 each), then the placed landmarks but leaves (2 each).
  std::vector<int> robot_offset(robot_count, -1), landmark_offset(solution.landmarks.size(), -1);
  int size = 0;
  for (std::size_t r = 0; r < robot_count; ++r) {
    if (localized[r]) {
      robot_offset[r] = size;
      size += 3;
    }
  }
  for (std::size_t j = 0; j < placed.size(); ++j) {
    if (placed[j] && leaf_robot[j] < 0) {
      landmark_offset[j] = size;
      size += 2;
    }
  }
  std::vector<detail::JointFactor<Scalar>> factors;
  std::vector<int> leaves_of(robot_count, 0);
  for (std::size_t r = 0; r < robot_count; ++r) {
    if (!localized[r]) continue;
    for (const auto& observation : problem.observations[r]) {
      if (!problem.known.contains(observation.id) && leaf_robot[static_cast<std::size_t>(landmark_index.at(observation.id))] >= 0) {
        ++leaves_of[r];
        continue;
      }
      detail::JointFactor<Scalar> factor;
      factor.robot = static_cast<int>(r);
      factor.l = observation.p_robot;
      factor.cov = observation.covariance;
      if (const auto* known = problem.known.find(observation.id)) {
        factor.g = known->p_map;
        factor.cov_g = known->covariance;
      } else {
        factor.landmark = landmark_index.at(observation.id);
      }
      factors.push_back(factor);
    }
  }
  for (const auto& sighting : problem.sightings) {
    if (!localized[sighting.observer] || !localized[sighting.target]) continue;
    detail::JointFactor<Scalar> factor;
    factor.robot = static_cast<int>(sighting.observer);
    factor.target = static_cast<int>(sighting.target);
    factor.l = sighting.p_robot;
    factor.cov = sighting.covariance;
    factors.push_back(factor);
  }

  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> x(size);
  for (std::size_t r = 0; r < robot_count; ++r) {
    if (robot_offset[r] >= 0) x.template segment<3>(robot_offset[r]) << poses[r].x, poses[r].y, poses[r].heading;
  }
  for (std::size_t j = 0; j < placed.size(); ++j) {
    if (landmark_offset[j] >= 0) x.template segment<2>(landmark_offset[j]) = placement[j].p_map;
  }

  using SparseMatrix = Eigen::SparseMatrix<Scalar>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  const Scalar k = options.huber_scale;
  // Robust cost, and (when wanted) the IRLS Gauss-Newton system H dx = -b at x.
  const auto evaluate = [&](const Vector& at, SparseMatrix* hessian, Vector* gradient,
                            std::vector<JointRobot<Scalar>>* robots = nullptr) {
    Scalar cost = Scalar(0);
    std::vector<Eigen::Triplet<Scalar>> triplets;
    if (hessian != nullptr) {
      triplets.reserve(factors.size() * 49);
      gradient->setZero(size);
    }
    for (const auto& f : factors) {
      const int ro = robot_offset[static_cast<std::size_t>(f.robot)];
      const Vector2<Scalar> t = at.template segment<2>(ro);
      const Scalar heading = at(ro + 2);
      const Scalar c = std::cos(heading), s = std::sin(heading);
      Matrix2<Scalar> rotation_t;
      rotation_t << c, s, -s, c;
      int po = -1;
      Vector2<Scalar> p = f.g;
      Matrix2<Scalar> covariance = f.cov;
      if (f.landmark >= 0) {
        po = landmark_offset[static_cast<std::size_t>(f.landmark)];
        p = at.template segment<2>(po);
      } else if (f.target >= 0) {
        po = robot_offset[static_cast<std::size_t>(f.target)];
        p = at.template segment<2>(po);
      } else if (!f.cov_g.isZero(Scalar(0))) {
        covariance += rotation_t * f.cov_g * rotation_t.transpose();
      }
      const Vector2<Scalar> predicted = rotation_t * (p - t);
      const Vector2<Scalar> e = predicted - f.l;
      const Matrix2<Scalar> weight = covariance.inverse();
      const Scalar s2 = e.dot(weight * e);
      const Scalar norm = std::sqrt(s2);
      const bool inlier = !(norm > k);
      const Scalar factor_cost = inlier ? s2 : Scalar(2) * k * norm - k * k;
      cost += factor_cost;
      if (robots != nullptr) {
        (*robots)[static_cast<std::size_t>(f.robot)].cost += factor_cost;
        ++(*robots)[static_cast<std::size_t>(f.robot)].factors;
      }
      if (hessian == nullptr) continue;
      const Scalar irls = inlier ? Scalar(1) : k / norm;
      const Matrix2<Scalar> w = irls * weight;
      Eigen::Matrix<Scalar, 2, 5> jacobian;  // by (t_x, t_y, heading | p_x, p_y)
      jacobian.template leftCols<2>() = -rotation_t;
      jacobian.col(2) = Vector2<Scalar>(predicted.y(), -predicted.x());
      jacobian.template rightCols<2>() = rotation_t;
      const int columns = po >= 0 ? 5 : 3;
      const auto offsetOf = [&](int column) { return column < 3 ? ro + column : po + column - 3; };
      const Eigen::Matrix<Scalar, 5, 5> block = jacobian.transpose() * w * jacobian;
      const Eigen::Matrix<Scalar, 5, 1> g = jacobian.transpose() * w * e;
      for (int a = 0; a < columns; ++a) {
        (*gradient)(offsetOf(a)) += g(a);
        for (int b = 0; b < columns; ++b) triplets.emplace_back(offsetOf(a), offsetOf(b), block(a, b));
      }
    }
    if (hessian != nullptr) {
      hessian->resize(size, size);
      hessian->setFromTriplets(triplets.begin(), triplets.end());
    }
    return cost;
  };

  SparseMatrix hessian;
  Vector gradient;
  Scalar cost = evaluate(x, &hessian, &gradient);
  Scalar lambda = Scalar(1e-4);
  Eigen::SimplicialLDLT<SparseMatrix> ldlt;
  int iteration = 0;
  for (; iteration < options.max_iterations && size > 0; ++iteration) {
    SparseMatrix damped = hessian;
    for (int i = 0; i < size; ++i) damped.coeffRef(i, i) += lambda * std::max(hessian.coeff(i, i), Scalar(1e-9));
    ldlt.compute(damped);
    if (ldlt.info() != Eigen::Success) return Error::kNoConvergence;
    const Vector step = ldlt.solve(-gradient);
    Vector candidate = x + step;
    for (std::size_t r = 0; r < robot_count; ++r) {
      if (robot_offset[r] >= 0) candidate(robot_offset[r] + 2) = wrapAngle(candidate(robot_offset[r] + 2));
    }
    const Scalar candidate_cost = evaluate(candidate, nullptr, nullptr);
    if (candidate_cost <= cost) {
      const Scalar drop = cost - candidate_cost;
      x = candidate;
      const bool converged = drop <= options.relative_cost_tolerance * std::max(cost, Scalar(1e-30));
      cost = evaluate(x, &hessian, &gradient);
      lambda = std::max(lambda / Scalar(10), Scalar(1e-12));
      if (converged) {
        ++iteration;
        solution.converged = true;
        break;
      }
    } else {
      lambda *= Scalar(10);
      if (lambda > Scalar(1e12)) {
        solution.converged = true;
        break;
      }
    }
  }
  solution.cost = evaluate(x, nullptr, nullptr, &solution.robots);
  for (std::size_t r = 0; r < robot_count; ++r) solution.robots[r].factors += leaves_of[r];
  solution.iterations = iteration;
  if (size == 0) solution.converged = true;
  solution.degrees_of_freedom = 2 * static_cast<int>(factors.size()) - size;

  // Connected components; those without a known landmark are not determined.
  detail::DisjointSets sets(static_cast<int>(robot_count + solution.landmarks.size()));
  std::vector<bool> anchored(robot_count + solution.landmarks.size(), false);
  for (const auto& f : factors) {
    if (f.landmark >= 0) sets.unite(f.robot, static_cast<int>(robot_count) + f.landmark);
    if (f.target >= 0) sets.unite(f.robot, f.target);
  }
  for (std::size_t j = 0; j < leaf_robot.size(); ++j) {
    if (leaf_robot[j] >= 0) sets.unite(leaf_robot[j], static_cast<int>(robot_count + j));
  }
  for (const auto& f : factors) {
    if (f.landmark < 0 && f.target < 0) anchored[static_cast<std::size_t>(sets.find(f.robot))] = true;
  }
  std::map<int, int> component_of_root;
  const auto componentOf = [&](int variable) {
    const int root = sets.find(variable);
    if (!anchored[static_cast<std::size_t>(root)]) return -1;
    return component_of_root.emplace(root, static_cast<int>(component_of_root.size())).first->second;
  };

  // Marginal covariances: the diagonal blocks of H^-1, one sparse solve per column asked for.
  std::vector<bool> robot_wanted(robot_count, options.marginals == JointMarginals::kAll ||
                                                  options.marginals == JointMarginals::kRobots);
  std::vector<bool> landmark_wanted(solution.landmarks.size(), options.marginals == JointMarginals::kAll);
  if (options.marginals == JointMarginals::kRequested) {
    for (const std::size_t r : options.marginal_robots) {
      if (r < robot_count) robot_wanted[r] = true;
    }
    for (const LandmarkId id : options.marginal_landmarks) {
      if (const auto found = landmark_index.find(id); found != landmark_index.end()) {
        landmark_wanted[static_cast<std::size_t>(found->second)] = true;
      }
    }
  }
  // A leaf's marginal is its robot's, carried through the projection: the robot's is needed too.
  std::vector<bool> robot_marginal = robot_wanted;
  for (std::size_t j = 0; j < leaf_robot.size(); ++j) {
    if (leaf_robot[j] >= 0 && landmark_wanted[j]) robot_marginal[static_cast<std::size_t>(leaf_robot[j])] = true;
  }
  const bool any_wanted = std::find(robot_marginal.begin(), robot_marginal.end(), true) != robot_marginal.end() ||
                          std::find(landmark_wanted.begin(), landmark_wanted.end(), true) != landmark_wanted.end();
  if (size > 0 && any_wanted) {
    ldlt.compute(hessian);
    if (ldlt.info() != Eigen::Success) return Error::kNoConvergence;
  }
  Vector unit = Vector::Zero(size);
  const auto marginal = [&](int offset, int dimension) {
    Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> block(dimension, dimension);
    for (int d = 0; d < dimension; ++d) {
      unit(offset + d) = Scalar(1);
      block.col(d) = ldlt.solve(unit).segment(offset, dimension);
      unit(offset + d) = Scalar(0);
    }
    return (Scalar(0.5) * (block + block.transpose())).eval();
  };
  std::vector<Result<Matrix3<Scalar>>> robot_covariance(robot_count, Error::kRobotNotLocalized);
  for (std::size_t r = 0; r < robot_count; ++r) {
    auto& robot = solution.robots[r];
    if (robot_offset[r] < 0) continue;
    const int o = robot_offset[r];
    robot.pose = Pose2<Scalar>{x(o), x(o + 1), x(o + 2)};
    robot.component = componentOf(static_cast<int>(r));
    if (!robot_marginal[r]) continue;
    const Matrix3<Scalar> covariance = marginal(o, 3);
    if (detail::isPositiveDefinite(covariance)) {
      robot_covariance[r] = covariance;
    } else {
      robot_covariance[r] = Error::kDegenerateGeometry;
    }
    if (!robot_wanted[r]) continue;
    if (robot_covariance[r]) {
      robot.covariance = *robot_covariance[r];
    } else {
      robot.pose = robot_covariance[r].error();
    }
  }
  for (std::size_t j = 0; j < solution.landmarks.size(); ++j) {
    auto& landmark = solution.landmarks[j];
    if (const int r = leaf_robot[j]; r >= 0) {
      const auto leaf = static_cast<std::size_t>(r);
      PoseEstimate<Scalar> estimate;
      estimate.T_map_robot = Pose2<Scalar>{x(robot_offset[leaf]), x(robot_offset[leaf] + 1), x(robot_offset[leaf] + 2)};
      landmark.determined = true;
      landmark.p_map = estimate.T_map_robot * leaf_observation[j]->p_robot;
      landmark.component = componentOf(static_cast<int>(robot_count + j));
      if (!landmark_wanted[j]) continue;
      if (robot_covariance[leaf]) estimate.cov_pose = *robot_covariance[leaf];
      const Matrix2<Scalar> covariance = projectToMap(estimate, *leaf_observation[j]).covariance;
      if (robot_covariance[leaf] && detail::isPositiveDefinite(covariance)) {
        landmark.covariance = covariance;
      } else {
        landmark.determined = false;
      }
      continue;
    }
    if (landmark_offset[j] < 0) continue;
    landmark.determined = true;
    landmark.p_map = x.template segment<2>(landmark_offset[j]);
    landmark.component = componentOf(static_cast<int>(robot_count + j));
    if (!landmark_wanted[j]) continue;
    const auto covariance = marginal(landmark_offset[j], 2);
    if (detail::isPositiveDefinite(covariance)) {
      landmark.covariance = covariance;
    } else {
      landmark.determined = false;
    }
  }
  solution.components = static_cast<int>(component_of_root.size());
  return solution;
}

}  // namespace comap
