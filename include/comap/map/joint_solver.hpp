/// @file
/// Joint multi-robot estimation: every robot pose and unknown landmark at once, by robust
/// Levenberg-Marquardt on a sparse Cholesky factorization, tied by known landmarks, shared
/// unknown landmarks and robot-to-robot sightings. solveJoint() runs named stages: check,
/// initialize (joint_initialization.hpp), find the leaves, assemble, iterate, components,
/// marginals, place the leaves.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/map_centre.hpp>
#include <comap/core/measurement.hpp>
#include <comap/core/observation.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/pose_estimate.hpp>
#include <comap/core/projection.hpp>
#include <comap/core/result.hpp>
#include <comap/core/small_matrix.hpp>
#include <comap/core/types.hpp>
#include <comap/map/joint_initialization.hpp>
#include <comap/map/joint_problem.hpp>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <vector>

namespace comap {

/// A factor counts as an inlier of the variance factor when |z|^2 is within the chi-square
/// (2 degrees of freedom) quantile of 0.999, -2 ln(0.001): wide enough that truncating there
/// biases nothing that matters (the inliers' mean drops by 0.7 %), narrow enough that a gross
/// outlier never enters.
inline constexpr double kJointInlierGate = 13.815510557964274;

namespace detail {

/// True when @p block is finite and positive definite (its Cholesky factorization exists), as
/// every diagonal block of the inverse of a positive definite matrix is; false where rounding broke
/// that (H^-1 of an ill-conditioned H, e.g. from an observation covariance of condition 1e83).
template <typename Scalar, int N> bool isPositiveDefinite(const Eigen::Matrix<Scalar, N, N>& block) {
  Eigen::Matrix<Scalar, N, N> lower;
  return block.allFinite() && choleskyLower(block, Scalar(0), lower);
}

/// @return the first problem in @p problem: kInvalidId, kNonFiniteInput, kInvalidCovariance,
/// kDuplicateId (an id twice in one robot's list), kInvalidSize (a sighting naming a robot that is
/// not there, or itself)
template <typename Scalar> Status checkJointProblem(const JointProblem<Scalar>& problem) {
  const std::size_t robot_count = problem.observations.size();
  for (const auto& observations : problem.observations) {
    if (const Status valid = checkObservationList(observations); !valid) return valid.error();
  }
  for (const auto& sighting : problem.sightings) {
    if (sighting.observer >= robot_count || sighting.target >= robot_count || sighting.observer == sighting.target) {
      return Error::kInvalidSize;
    }
    if (!sighting.p_robot.allFinite()) return Error::kNonFiniteInput;
    if (const Status valid = checkCovariance(sighting.covariance); !valid) return valid.error();
  }
  return {};
}

/// Every unknown landmark id observed, with its index in id order.
template <typename Scalar> LandmarkIndex unknownLandmarkIndex(const JointProblem<Scalar>& problem) {
  std::vector<LandmarkId> ids;
  for (const auto& observations : problem.observations) {
    for (const auto& observation : observations) {
      if (!problem.known.contains(observation.id)) ids.push_back(observation.id);
    }
  }
  return LandmarkIndex(std::move(ids));
}

/// A placed landmark that one localized robot alone sees is a leaf of the factor graph: its
/// factor is zero at the optimum and tells nothing about that robot, so it gets no variable and
/// is placed from the robot afterwards (the same estimate and marginal). In the system it would
/// only add cancelling terms, which rounding left behind as a heading variance of -5e-142 for a
/// mark 1.6e77 m away (found by fuzzing the shared map).
template <typename Scalar> struct JointLeaves {
  std::vector<int> robot;                           ///< per unknown landmark: its one robot, or -1
  std::vector<const Observation<Scalar>*> observation;  ///< that robot's observation of it
};

template <typename Scalar>
JointLeaves<Scalar> findLeaves(const JointProblem<Scalar>& problem, const LandmarkIndex& landmark_index,
                               const JointInitialization<Scalar>& start) {
  JointLeaves<Scalar> leaves;
  leaves.robot.assign(landmark_index.size(), -1);
  leaves.observation.assign(landmark_index.size(), nullptr);
  std::vector<int> observers(landmark_index.size(), 0);
  for (std::size_t r = 0; r < problem.observations.size(); ++r) {
    if (!start.localized[r]) continue;
    for (const auto& observation : problem.observations[r]) {
      if (problem.known.contains(observation.id)) continue;
      const auto j = landmark_index.at(observation.id);
      if (++observers[j] == 1) {
        leaves.robot[j] = static_cast<int>(r);
        leaves.observation[j] = &observation;
      } else {
        leaves.robot[j] = -1;
      }
    }
  }
  return leaves;
}

/// One observation factor: robot `robot` saw, at l (covariance cov), either the fixed point g
/// (cov_g) or, when landmark >= 0, the landmark variable of that index, or, when target >= 0,
/// the position of robot variable `target`. A heading factor (`heading` set) is an oriented known
/// landmark's yaw instead: z = wrap(heading_r + yaw_l - yaw_g) / sigma, sigma^2 = yaw_variance.
template <typename Scalar> struct JointFactor {
  int robot = -1;
  int landmark = -1;
  int target = -1;
  Vector2<Scalar> g = Vector2<Scalar>::Zero();
  Matrix2<Scalar> cov_g = Matrix2<Scalar>::Zero();
  Vector2<Scalar> l = Vector2<Scalar>::Zero();
  Matrix2<Scalar> cov = Matrix2<Scalar>::Identity();
  bool heading = false;
  Scalar yaw_l = Scalar(0), yaw_g = Scalar(0), yaw_variance = Scalar(1);
};

/// The sparse least-squares system: variable offsets (robots 3 each, non-leaf placed landmarks 2
/// each; -1: no variable), the factors, the leaves each robot has, and the initial point. Every
/// map coordinate in it (x, the factors' g) is relative to `centre`, the known landmarks'
/// centroid (MapCentre), so that a map far from its origin loses no precision in the iteration.
template <typename Scalar> struct JointSystem {
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  MapCentre<Scalar> centre;
  std::vector<int> robot_offset;
  std::vector<int> landmark_offset;
  int size = 0;
  std::vector<JointFactor<Scalar>> factors;
  std::vector<int> leaves_of;
  Vector x;

  /// The pose at @p offset of @p at, relative to the centre.
  Pose2<Scalar> poseAt(const Vector& at, int offset) const { return {at(offset), at(offset + 1), at(offset + 2)}; }
  /// The same in map coordinates.
  Pose2<Scalar> mapPoseAt(const Vector& at, int offset) const { return centre.toMap(poseAt(at, offset)); }
};

template <typename Scalar>
JointSystem<Scalar> assembleJoint(const JointProblem<Scalar>& problem, const LandmarkIndex& landmark_index,
                                  const JointInitialization<Scalar>& start, const JointLeaves<Scalar>& leaves) {
  const std::size_t robot_count = problem.observations.size();
  JointSystem<Scalar> system;
  std::vector<Vector2<Scalar>> known_points;
  for (const auto& landmark : problem.known.all()) known_points.push_back(landmark.p_map);
  system.centre = MapCentre<Scalar>::centroidOf(known_points);
  system.robot_offset.assign(robot_count, -1);
  system.landmark_offset.assign(landmark_index.size(), -1);
  system.leaves_of.assign(robot_count, 0);
  for (std::size_t r = 0; r < robot_count; ++r) {
    if (!start.localized[r]) continue;
    system.robot_offset[r] = system.size;
    system.size += 3;
  }
  for (std::size_t j = 0; j < start.placed.size(); ++j) {
    if (!start.placed[j] || leaves.robot[j] >= 0) continue;
    system.landmark_offset[j] = system.size;
    system.size += 2;
  }
  for (std::size_t r = 0; r < robot_count; ++r) {
    if (!start.localized[r]) continue;
    for (const auto& observation : problem.observations[r]) {
      const auto* known = problem.known.find(observation.id);
      const int landmark = known != nullptr ? -1 : landmark_index.find(observation.id);
      if (landmark >= 0 && leaves.robot[static_cast<std::size_t>(landmark)] >= 0) {
        ++system.leaves_of[r];
        continue;
      }
      JointFactor<Scalar> factor;
      factor.robot = static_cast<int>(r);
      factor.l = observation.p_robot;
      factor.cov = observation.covariance;
      factor.landmark = landmark;
      if (known != nullptr) {
        factor.g = system.centre.toLocal(known->p_map);
        factor.cov_g = known->covariance;
      }
      system.factors.push_back(factor);
      if (known != nullptr && known->oriented && observation.oriented) {
        JointFactor<Scalar> heading;
        heading.robot = static_cast<int>(r);
        heading.heading = true;
        heading.yaw_l = observation.yaw;
        heading.yaw_g = known->yaw;
        heading.yaw_variance = observation.yaw_variance + known->yaw_variance;
        system.factors.push_back(heading);
      }
    }
  }
  for (const auto& sighting : problem.sightings) {
    if (!start.localized[sighting.observer] || !start.localized[sighting.target]) continue;
    JointFactor<Scalar> factor;
    factor.robot = static_cast<int>(sighting.observer);
    factor.target = static_cast<int>(sighting.target);
    factor.l = sighting.p_robot;
    factor.cov = sighting.covariance;
    system.factors.push_back(factor);
  }
  system.x.resize(system.size);
  for (std::size_t r = 0; r < robot_count; ++r) {
    if (system.robot_offset[r] < 0) continue;
    const Pose2<Scalar> local = system.centre.toLocal(start.poses[r]);
    system.x.template segment<3>(system.robot_offset[r]) << local.x, local.y, local.heading;
  }
  for (std::size_t j = 0; j < start.placed.size(); ++j) {
    if (system.landmark_offset[j] >= 0) {
      system.x.template segment<2>(system.landmark_offset[j]) = system.centre.toLocal(start.placements[j].p_map);
    }
  }
  return system;
}

/// The robust cost at @p at and, when @p hessian is given, the IRLS Gauss-Newton system H dx = -b
/// of the Huber loss (each factor's whitened residual z of whitenedPointResidual, weight 1 inside
/// the Huber scale k and k / |z| beyond); when @p robots is given, each robot's cost and factors
/// are added to it, and when @p inliers is, the chi-square of the factors within kJointInlierGate.
/// The squared Mahalanobis residuals |z|^2 of the factors within kJointInlierGate, and how many.
template <typename Scalar> struct JointInlierFit {
  Scalar chi_square = Scalar(0);
  int factors = 0;          ///< 2-D factors
  int heading_factors = 0;  ///< 1-D ones
};


template <typename Scalar>
Scalar evaluateJoint(const JointSystem<Scalar>& system, const typename JointSystem<Scalar>::Vector& at, Scalar k,
                     Eigen::SparseMatrix<Scalar>* hessian, typename JointSystem<Scalar>::Vector* gradient,
                     std::vector<JointRobot<Scalar>>* robots = nullptr, JointInlierFit<Scalar>* inliers = nullptr) {
  Scalar cost = Scalar(0);
  std::vector<Eigen::Triplet<Scalar>> triplets;
  if (hessian != nullptr) {
    triplets.reserve(system.factors.size() * 25 + static_cast<std::size_t>(system.size));
    gradient->setZero(system.size);
    for (int i = 0; i < system.size; ++i) triplets.emplace_back(i, i, Scalar(0));  // every diagonal entry, for the damping
  }
  for (const auto& f : system.factors) {
    const int ro = system.robot_offset[static_cast<std::size_t>(f.robot)];
    const Pose2<Scalar> pose = system.poseAt(at, ro);
    if (f.heading) {
      const Scalar inverse_sigma = Scalar(1) / std::sqrt(f.yaw_variance);
      const Scalar z = wrapAngle(pose.heading + f.yaw_l - f.yaw_g) * inverse_sigma;
      const Scalar norm = std::abs(z);
      const bool inlier = !(norm > k);
      const Scalar factor_cost = inlier ? z * z : Scalar(2) * k * norm - k * k;
      cost += factor_cost;
      if (inliers != nullptr && z * z <= Scalar(kJointInlierGate)) {
        inliers->chi_square += z * z;
        ++inliers->heading_factors;
      }
      if (robots != nullptr) {
        (*robots)[static_cast<std::size_t>(f.robot)].cost += factor_cost;
        ++(*robots)[static_cast<std::size_t>(f.robot)].heading_factors;
      }
      if (hessian == nullptr) continue;
      const Scalar irls = inlier ? Scalar(1) : k / norm;
      (*gradient)(ro + 2) += irls * inverse_sigma * z;
      triplets.emplace_back(ro + 2, ro + 2, irls * inverse_sigma * inverse_sigma);
      continue;
    }
    int po = -1;
    Vector2<Scalar> p = f.g;
    Matrix2<Scalar> cov_map = f.cov_g;  // held fixed within a step: its heading dependence is not differentiated
    if (f.landmark >= 0) po = system.landmark_offset[static_cast<std::size_t>(f.landmark)];
    if (f.target >= 0) po = system.robot_offset[static_cast<std::size_t>(f.target)];
    if (po >= 0) {
      p = at.template segment<2>(po);
      cov_map.setZero();
    }
    const WhitenedResidual<Scalar> whitened = whitenedPointResidual(pose, p, f.l, f.cov, cov_map);
    const Scalar s2 = whitened.z.squaredNorm();
    const Scalar norm = std::sqrt(s2);
    const bool inlier = !(norm > k);
    const Scalar factor_cost = inlier ? s2 : Scalar(2) * k * norm - k * k;
    cost += factor_cost;
    if (inliers != nullptr && s2 <= Scalar(kJointInlierGate)) {
      inliers->chi_square += s2;
      ++inliers->factors;
    }
    if (robots != nullptr) {
      (*robots)[static_cast<std::size_t>(f.robot)].cost += factor_cost;
      ++(*robots)[static_cast<std::size_t>(f.robot)].factors;
    }
    if (hessian == nullptr) continue;
    const Scalar irls = inlier ? Scalar(1) : k / norm;
    Eigen::Matrix<Scalar, 2, 5> jacobian;  // by (t_x, t_y, heading | p_x, p_y)
    jacobian << whitened.d_pose(0, 0), whitened.d_pose(0, 1), whitened.d_pose(0, 2), whitened.d_point(0, 0),
        whitened.d_point(0, 1), whitened.d_pose(1, 0), whitened.d_pose(1, 1), whitened.d_pose(1, 2),
        whitened.d_point(1, 0), whitened.d_point(1, 1);
    const int columns = po >= 0 ? 5 : 3;
    const auto offsetOf = [&](int column) { return column < 3 ? ro + column : po + column - 3; };
    const Eigen::Matrix<Scalar, 5, 5> block = gram(jacobian);
    const Eigen::Matrix<Scalar, 5, 1> g = transposeProduct(jacobian, whitened.z);
    for (int a = 0; a < columns; ++a) {
      (*gradient)(offsetOf(a)) += irls * g(a);
      for (int b = 0; b < columns; ++b) triplets.emplace_back(offsetOf(a), offsetOf(b), irls * block(a, b));
    }
  }
  if (hessian != nullptr) {
    hessian->resize(system.size, system.size);
    hessian->setFromTriplets(triplets.begin(), triplets.end());
  }
  return cost;
}

/// The Levenberg-Marquardt iteration's outcome (system.x holds the solution).
template <typename Scalar> struct JointIteration {
  Eigen::SparseMatrix<Scalar> hessian;  ///< at the solution, undamped
  Scalar cost = Scalar(0);
  int iterations = 0;
  bool converged = false;
};

/// Levenberg-Marquardt on evaluateJoint() from system.x (updated in place): damping lambda
/// diag(H), divided by 10 after a step that lowers the cost, multiplied by 10 after one that does
/// not; converged on a relative cost drop below the tolerance or when no damped step helps.
/// @return kNoConvergence when the sparse factorization fails
template <typename Scalar>
Result<JointIteration<Scalar>> iterateJoint(JointSystem<Scalar>& system, const JointOptions<Scalar>& options) {
  using Vector = typename JointSystem<Scalar>::Vector;
  JointIteration<Scalar> result;
  Vector gradient;
  result.cost = evaluateJoint(system, system.x, options.huber_scale, &result.hessian, &gradient);
  if (system.size == 0) {
    result.converged = true;
    return result;
  }
  Scalar lambda = Scalar(1e-4);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<Scalar>> ldlt;
  for (; result.iterations < options.max_iterations; ++result.iterations) {
    Eigen::SparseMatrix<Scalar> damped = result.hessian;  // + lambda diag(H), every diagonal entry present
    for (int column = 0; column < damped.outerSize(); ++column) {
      for (typename Eigen::SparseMatrix<Scalar>::InnerIterator entry(damped, column); entry; ++entry) {
        if (entry.row() == entry.col()) entry.valueRef() += lambda * std::max(entry.value(), Scalar(1e-9));
      }
    }
    ldlt.compute(damped);
    if (ldlt.info() != Eigen::Success) return Error::kNoConvergence;
    const Vector newton = ldlt.solve(gradient);  // the step is -newton (one solve type with the marginals)
    Vector candidate = system.x - newton;
    for (const int offset : system.robot_offset) {
      if (offset >= 0) candidate(offset + 2) = wrapAngle(candidate(offset + 2));
    }
    const Scalar candidate_cost = evaluateJoint<Scalar>(system, candidate, options.huber_scale, nullptr, nullptr);
    if (candidate_cost <= result.cost) {
      const Scalar drop = result.cost - candidate_cost;
      system.x = candidate;
      const bool converged = drop <= options.relative_cost_tolerance * std::max(result.cost, Scalar(1e-30));
      result.cost = evaluateJoint(system, system.x, options.huber_scale, &result.hessian, &gradient);
      lambda = std::max(lambda / Scalar(10), Scalar(1e-12));
      if (converged) {
        ++result.iterations;
        result.converged = true;
        break;
      }
    } else {
      lambda *= Scalar(10);
      if (lambda > Scalar(1e12)) {
        result.converged = true;
        break;
      }
    }
  }
  return result;
}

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

/// The connected components of the factor graph (robots, then unknown landmarks, leaves included)
/// that hold a known landmark, numbered in the order componentOf() first meets them; -1 for the rest.
class JointComponents {
 public:
  template <typename Scalar>
  JointComponents(const JointSystem<Scalar>& system, const JointLeaves<Scalar>& leaves, std::size_t robot_count)
      : robot_count_(static_cast<int>(robot_count)),
        sets_(static_cast<int>(robot_count + leaves.robot.size())),
        anchored_(robot_count + leaves.robot.size(), false),
        number_of_root_(robot_count + leaves.robot.size(), -1) {
    for (const auto& f : system.factors) {
      if (f.landmark >= 0) sets_.unite(f.robot, robot_count_ + f.landmark);
      if (f.target >= 0) sets_.unite(f.robot, f.target);
    }
    for (std::size_t j = 0; j < leaves.robot.size(); ++j) {
      if (leaves.robot[j] >= 0) sets_.unite(leaves.robot[j], robot_count_ + static_cast<int>(j));
    }
    for (const auto& f : system.factors) {
      if (f.landmark < 0 && f.target < 0) anchored_[static_cast<std::size_t>(sets_.find(f.robot))] = true;
    }
  }

  int ofRobot(std::size_t r) { return componentOf(static_cast<int>(r)); }
  int ofLandmark(std::size_t j) { return componentOf(robot_count_ + static_cast<int>(j)); }
  int count() const { return count_; }

 private:
  int componentOf(int variable) {
    const int root = sets_.find(variable);
    if (!anchored_[static_cast<std::size_t>(root)]) return -1;
    int& number = number_of_root_[static_cast<std::size_t>(root)];
    if (number < 0) number = count_++;
    return number;
  }

  int robot_count_;
  DisjointSets sets_;
  std::vector<bool> anchored_;
  std::vector<int> number_of_root_;  ///< per root variable, its component's number; -1 before it is met
  int count_ = 0;
};

/// Which marginals solveJoint() computes: the robots and landmarks options.marginals asks for, and
/// the robots whose leaves were asked for (a leaf's marginal is its robot's, projected).
struct JointMarginalRequest {
  std::vector<bool> robot_wanted;
  std::vector<bool> landmark_wanted;
  std::vector<bool> robot_marginal;  ///< robot_wanted, plus the robots of wanted leaves

  bool any() const {
    return std::find(robot_marginal.begin(), robot_marginal.end(), true) != robot_marginal.end() ||
           std::find(landmark_wanted.begin(), landmark_wanted.end(), true) != landmark_wanted.end();
  }
};

template <typename Scalar>
JointMarginalRequest requestedMarginals(const JointOptions<Scalar>& options, std::size_t robot_count,
                                        const LandmarkIndex& landmark_index, const JointLeaves<Scalar>& leaves) {
  JointMarginalRequest request;
  request.robot_wanted.assign(robot_count, options.marginals == JointMarginals::kAll ||
                                               options.marginals == JointMarginals::kRobots);
  request.landmark_wanted.assign(landmark_index.size(), options.marginals == JointMarginals::kAll);
  if (options.marginals == JointMarginals::kRequested) {
    for (const std::size_t r : options.marginal_robots) {
      if (r < robot_count) request.robot_wanted[r] = true;
    }
    for (const LandmarkId id : options.marginal_landmarks) {
      if (const int found = landmark_index.find(id); found >= 0) request.landmark_wanted[static_cast<std::size_t>(found)] = true;
    }
  }
  request.robot_marginal = request.robot_wanted;
  for (std::size_t j = 0; j < leaves.robot.size(); ++j) {
    if (leaves.robot[j] >= 0 && request.landmark_wanted[j]) request.robot_marginal[static_cast<std::size_t>(leaves.robot[j])] = true;
  }
  return request;
}

/// Diagonal blocks of H^-1 from one factorization of H, one sparse solve per column.
template <typename Scalar> class JointMarginalBlocks {
 public:
  /// @return kNoConvergence when H cannot be factorized
  Status factorize(const Eigen::SparseMatrix<Scalar>& hessian) {
    ldlt_.compute(hessian);
    unit_ = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>::Zero(hessian.rows());
    return ldlt_.info() == Eigen::Success ? Status{} : Status(Error::kNoConvergence);
  }

  template <int N> Eigen::Matrix<Scalar, N, N> block(int offset) {
    Eigen::Matrix<Scalar, N, N> result;
    for (int d = 0; d < N; ++d) {
      unit_(offset + d) = Scalar(1);
      column_ = ldlt_.solve(unit_);
      unit_(offset + d) = Scalar(0);
      for (int e = 0; e < N; ++e) result(e, d) = column_(offset + e);
    }
    for (int d = 0; d < N; ++d) {
      for (int e = 0; e < d; ++e) result(e, d) = result(d, e) = Scalar(0.5) * (result(e, d) + result(d, e));
    }
    return result;
  }

 private:
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<Scalar>> ldlt_;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> unit_;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> column_;
};

}  // namespace detail

/// @brief The a-posteriori variance factor of a robust fit from its inliers: the squared
/// Mahalanobis residuals of the @p inlier_factors 2-D factors whose |z|^2 is within @p gate
/// (kJointInlierGate), over what they sum to when the covariances are right: c (2 n - p), p the
/// variables, c the mean of a chi-square (2 degrees of freedom) truncated at the gate over its
/// untruncated mean 2, c = 1 - (g / 2) e^(-g / 2) / (1 - e^(-g / 2)) (0.993 at the default).
/// Gross outliers, which the Huber loss only down-weights, do not enter it. 1 when 2 n <= p.
/// @p inlier_heading_factors 1-D heading factors (oriented landmarks) add one degree each (the
/// 2-degree truncation is applied to them too: 0.997 would be theirs, 0.993 is applied).
template <typename Scalar>
Scalar jointVarianceFactor(Scalar inlier_chi_square, int inlier_factors, int variables,
                           double gate = kJointInlierGate, int inlier_heading_factors = 0) {
  const int dof = 2 * inlier_factors + inlier_heading_factors - variables;
  if (dof <= 0) return Scalar(1);
  double truncation = 1.0;
  if (std::isfinite(gate)) {
    const double tail = std::exp(-0.5 * gate);
    truncation = tail < 1.0 ? 1.0 - 0.5 * gate * tail / (1.0 - tail) : 1.0;
  }
  if (!(truncation > 0.0)) return Scalar(1);
  return Scalar(static_cast<double>(inlier_chi_square) / (truncation * static_cast<double>(dof)));
}

/// @brief One estimate of all robots and unknown landmarks (maximum likelihood under a Huber loss):
/// minimizes sum_f rho(|z_f|) over every observation factor's whitened residual
/// (whitenedPointResidual: e = R_r^T (p - t_r) - l, p a known landmark with covariance
/// cov + R^T cov_map R, an unknown landmark variable or another robot's position), and of every
/// heading factor (an oriented observation of an oriented known landmark), by
/// Levenberg-Marquardt on Eigen's SimplicialLDLT. Known landmarks fix the gauge.
/// A landmark that one localized robot alone sees tells nothing about that robot: it gets no
/// variable and is placed from the robot after the solve, with the marginal
/// J cov_pose J^T + R cov R^T.
/// Initialization without guesses: initializeJoint(); what stays unreachable is reported
/// (kRobotNotLocalized, `determined` false), never given a made-up value, and so is a marginal
/// covariance that comes out not positive definite (kDegenerateGeometry, `determined` false:
/// an ill-conditioned problem, such as an observation covariance of condition 1e83). The rotated
/// map covariance of a known landmark is held fixed within each step (its heading dependence is
/// not differentiated).
/// @return kNonFiniteInput, kInvalidCovariance, kInvalidId (id 0), kDuplicateId (an id twice in
/// one robot's list), kInvalidSize (a sighting naming a robot that is not there or itself), or
/// kNoConvergence when the sparse factorization fails
template <typename Scalar>
Result<JointSolution<Scalar>> solveJoint(const JointProblem<Scalar>& problem, const JointOptions<Scalar>& options = {}) {
  if (const Status valid = detail::checkJointProblem(problem); !valid) return valid.error();
  const std::size_t robot_count = problem.observations.size();
  const LandmarkIndex landmark_index = detail::unknownLandmarkIndex(problem);
  const JointInitialization<Scalar> start = initializeJoint(problem, landmark_index, options.initialization);
  const detail::JointLeaves<Scalar> leaves = detail::findLeaves(problem, landmark_index, start);
  detail::JointSystem<Scalar> system = detail::assembleJoint(problem, landmark_index, start, leaves);
  auto iteration = detail::iterateJoint(system, options);
  if (!iteration) return iteration.error();

  JointSolution<Scalar> solution;
  solution.robots.resize(robot_count);
  for (const LandmarkId id : landmark_index.ids()) solution.landmarks.push_back({id});
  detail::JointInlierFit<Scalar> inliers;
  solution.cost =
      detail::evaluateJoint<Scalar>(system, system.x, options.huber_scale, nullptr, nullptr, &solution.robots, &inliers);
  solution.variance_factor =
      jointVarianceFactor(inliers.chi_square, inliers.factors, system.size, kJointInlierGate, inliers.heading_factors);
  for (std::size_t r = 0; r < robot_count; ++r) solution.robots[r].factors += system.leaves_of[r];
  solution.iterations = iteration->iterations;
  solution.converged = iteration->converged;
  const auto heading_factors = std::count_if(system.factors.begin(), system.factors.end(), [](const auto& f) { return f.heading; });
  solution.degrees_of_freedom = 2 * static_cast<int>(system.factors.size()) - static_cast<int>(heading_factors) - system.size;

  detail::JointComponents components(system, leaves, robot_count);
  const detail::JointMarginalRequest request = detail::requestedMarginals(options, robot_count, landmark_index, leaves);
  detail::JointMarginalBlocks<Scalar> marginals;
  if (system.size > 0 && request.any()) {
    if (const Status factorized = marginals.factorize(iteration->hessian); !factorized) return factorized.error();
  }
  std::vector<Result<Matrix3<Scalar>>> robot_covariance(robot_count, Error::kRobotNotLocalized);
  for (std::size_t r = 0; r < robot_count; ++r) {
    auto& robot = solution.robots[r];
    const int offset = system.robot_offset[r];
    if (offset < 0) continue;
    robot.pose = system.mapPoseAt(system.x, offset);
    robot.component = components.ofRobot(r);
    if (!request.robot_marginal[r]) continue;
    const Matrix3<Scalar> covariance = marginals.template block<3>(offset);
    robot_covariance[r] = detail::isPositiveDefinite(covariance) ? Result<Matrix3<Scalar>>(covariance)
                                                                  : Result<Matrix3<Scalar>>(Error::kDegenerateGeometry);
    if (!request.robot_wanted[r]) continue;
    if (robot_covariance[r]) {
      robot.covariance = *robot_covariance[r];
    } else {
      robot.pose = robot_covariance[r].error();
    }
  }
  for (std::size_t j = 0; j < solution.landmarks.size(); ++j) {
    auto& landmark = solution.landmarks[j];
    if (const int r = leaves.robot[j]; r >= 0) {  // a leaf, placed from its robot
      const auto leaf = static_cast<std::size_t>(r);
      PoseEstimate<Scalar> estimate;
      estimate.T_map_robot = system.mapPoseAt(system.x, system.robot_offset[leaf]);
      landmark.determined = true;
      landmark.p_map = estimate.T_map_robot * leaves.observation[j]->p_robot;
      landmark.component = components.ofLandmark(j);
      if (!request.landmark_wanted[j]) continue;
      if (robot_covariance[leaf]) estimate.cov_pose = *robot_covariance[leaf];
      const Matrix2<Scalar> covariance = projectToMap(estimate, *leaves.observation[j]).covariance;
      if (robot_covariance[leaf] && detail::isPositiveDefinite(covariance)) {
        landmark.covariance = covariance;
      } else {
        landmark.determined = false;
      }
      continue;
    }
    const int offset = system.landmark_offset[j];
    if (offset < 0) continue;
    landmark.determined = true;
    landmark.p_map = system.centre.toMap(system.x.template segment<2>(offset));
    landmark.component = components.ofLandmark(j);
    if (!request.landmark_wanted[j]) continue;
    const Matrix2<Scalar> covariance = marginals.template block<2>(offset);
    if (detail::isPositiveDefinite(covariance)) {
      landmark.covariance = covariance;
    } else {
      landmark.determined = false;
    }
  }
  solution.components = components.count();
  return solution;
}

}  // namespace comap

#ifdef COMAP_MAP_INSTANCE
namespace comap {
COMAP_MAP_INSTANCE Result<JointSolution<float>> solveJoint(const JointProblem<float>&, const JointOptions<float>&);
COMAP_MAP_INSTANCE Result<JointSolution<double>> solveJoint(const JointProblem<double>&, const JointOptions<double>&);
}  // namespace comap
#endif
