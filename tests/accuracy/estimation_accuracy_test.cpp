/// @file
/// Statistical accuracy of the ML and robust pose solvers against the Cramer-Rao bound (fixed
/// seeds, 2000 trials per figure, double only).
///
/// Bounds: for the range-bearing layouts, predictPoseCovariance() at the true pose with the
/// sensor model below (sigma_range = 0.02 + 0.02 r^2 at the true range r, sigma_bearing 0.01);
/// for the study's experiment 1, whose Naomark covariances depend on the random head yaw of each
/// sighting, the mean over trials of poseInformation()^-1 at the true pose (each trial's fused
/// covariances at the noise-free robot-frame points), i.e. the bound given the sensing geometry.
/// Position bound sqrt(trace of the position block), heading bound sqrt(heading variance).
/// NEES: e^T cov_pose^-1 e of the 3-D error e = (dx, dy, wrapped d heading) with the estimate's
/// own cov_pose; 3 for a consistent estimator.
#include <comap/core/correspondence.hpp>
#include <comap/core/crlb.hpp>
#include <comap/core/known_landmarks.hpp>
#include <comap/core/ml_pose_solver.hpp>
#include <comap/core/robust_pose_solver.hpp>
#include <comap/core/study_pose_solver.hpp>
#include <comap/sim/pipeline.hpp>
#include <comap/sim/scenario.hpp>

#include "support/error_checks.hpp"

#include <doctest/doctest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

using Matrix2d = comap::Matrix2<double>;
using Matrix3d = comap::Matrix3<double>;
using Pose2d = comap::Pose2<double>;
using Vector2d = comap::Vector2<double>;

constexpr int kTrials = 2000;

/// Range-bearing sensor whose range noise grows with the square of the range.
struct QuadraticRangeBearing {
  double sigma_bearing = 0.01;
  static double sigmaRange(double range) { return 0.02 + 0.02 * range * range; }
  Matrix2d covarianceAt(const Vector2d& p_robot) const {
    const double range = p_robot.norm();
    return comap::Observation<double>::fromRangeBearing(0, range, std::atan2(p_robot.y(), p_robot.x()),
                                                        sigmaRange(range), sigma_bearing)
        .covariance;
  }
};

/// Squared errors and NEES of a solver over the trials.
struct Tally {
  double position2 = 0.0;
  double heading2 = 0.0;
  double nees = 0.0;
  int count = 0;
  int failures = 0;

  void add(const comap::PoseEstimate<double>& estimate, const Pose2d& truth) {
    const comap::Vector3<double> error(estimate.T_map_robot.x - truth.x, estimate.T_map_robot.y - truth.y,
                                comap::wrapAngle(estimate.T_map_robot.heading - truth.heading));
    position2 += error.head<2>().squaredNorm();
    heading2 += error.z() * error.z();
    nees += error.dot(estimate.cov_pose.ldlt().solve(error));
    ++count;
  }
  double positionRmse() const { return std::sqrt(position2 / count); }
  double headingRmse() const { return std::sqrt(heading2 / count); }
  double meanNees() const { return nees / count; }
};

struct Bound {
  double position = 0.0;
  double heading = 0.0;
};

Bound boundOf(const Matrix3d& covariance) {
  return {std::sqrt(covariance(0, 0) + covariance(1, 1)), std::sqrt(covariance(2, 2))};
}

std::vector<Vector2d> randomLayout(std::mt19937& rng, const Pose2d& robot, int count) {
  std::uniform_real_distribution<double> range(0.5, 5.0);
  std::uniform_real_distribution<double> bearing(-comap::pi<double>, comap::pi<double>);
  std::vector<Vector2d> layout;
  for (int k = 0; k < count; ++k) {
    const double r = range(rng);
    const double b = bearing(rng);
    layout.push_back(robot * Vector2d(r * std::cos(b), r * std::sin(b)));
  }
  return layout;
}

/// One noisy range-bearing look at @p layout from @p truth (ids 1, 2, ...); the covariance is the
/// sensor model's at the measured bearing and range, with sigma_range of the true range.
std::vector<comap::Correspondence<double>> observeLayout(const Pose2d& truth, const std::vector<Vector2d>& layout,
                                                         std::mt19937& rng) {
  std::normal_distribution<double> gaussian(0.0, 1.0);
  const QuadraticRangeBearing model;
  const Pose2d T_robot_map = truth.inverse();
  std::vector<comap::Correspondence<double>> correspondences;
  for (std::size_t k = 0; k < layout.size(); ++k) {
    const Vector2d p_robot = T_robot_map * layout[k];
    const double range = p_robot.norm();
    const double sigma_range = QuadraticRangeBearing::sigmaRange(range);
    const double measured_range = range + sigma_range * gaussian(rng);
    const double measured_bearing = std::atan2(p_robot.y(), p_robot.x()) + model.sigma_bearing * gaussian(rng);
    const auto observation = comap::Observation<double>::fromRangeBearing(
        static_cast<comap::LandmarkId>(k + 1), measured_range, measured_bearing, sigma_range, model.sigma_bearing);
    correspondences.push_back({observation.id, observation.p_robot, observation.covariance, layout[k], Matrix2d::Zero()});
  }
  return correspondences;
}

std::string figures(const char* name, const Tally& tally, const Bound& bound) {
  std::ostringstream out;
  out << name << ": position RMSE " << tally.positionRmse() << " m (" << tally.positionRmse() / bound.position
      << " x bound), heading RMSE " << tally.headingRmse() << " rad (" << tally.headingRmse() / bound.heading
      << " x bound), mean NEES " << tally.meanNees() << ", " << tally.count << " poses, " << tally.failures
      << " failures";
  return out.str();
}

void checkEfficient(const Tally& ml, const Bound& bound) {
  CHECK(ml.failures == 0);
  CHECK(ml.positionRmse() / bound.position >= 0.9);
  CHECK(ml.positionRmse() / bound.position <= 1.1);
  CHECK(ml.headingRmse() / bound.heading >= 0.9);
  CHECK(ml.headingRmse() / bound.heading <= 1.1);
  CHECK(ml.meanNees() >= 2.8);
  CHECK(ml.meanNees() <= 3.2);
}

/// ML on kTrials looks at @p layout from @p truth, checked against the Cramer-Rao bound; the study's
/// pairwise solver (and optionally its arithmetic heading mean) on every other look, reported and
/// checked to be less accurate.
void checkRandomLayout(const Pose2d& truth, const std::vector<Vector2d>& layout, unsigned seed, bool arithmetic) {
  const auto crlb = comap::predictPoseCovariance(truth, layout, QuadraticRangeBearing{});
  REQUIRE(crlb);
  const Bound bound = boundOf(*crlb);
  std::mt19937 rng(seed);
  Tally ml;
  Tally study;
  Tally study_arithmetic;
  comap::StudySolverOptions arithmetic_options;
  arithmetic_options.heading_mean = comap::HeadingMean::kArithmetic;
  for (int trial = 0; trial < kTrials; ++trial) {
    const auto correspondences = observeLayout(truth, layout, rng);
    if (const auto estimate = comap::solvePoseMaximumLikelihood(correspondences)) {
      ml.add(*estimate, truth);
    } else {
      ++ml.failures;
    }
    if (trial % 2 != 0) continue;  // the pairwise solver is O(n^2) and slow in Debug: every other trial
    if (const auto estimate = comap::solvePoseStudy(correspondences)) {
      study.add(*estimate, truth);
    } else {
      ++study.failures;
    }
    if (!arithmetic) continue;
    if (const auto estimate = comap::solvePoseStudy(correspondences, arithmetic_options)) {
      study_arithmetic.add(*estimate, truth);
    } else {
      ++study_arithmetic.failures;
    }
  }
  MESSAGE("bound: position " << bound.position << " m, heading " << bound.heading << " rad");
  MESSAGE(figures("ML", ml, bound));
  MESSAGE(figures("study (circular mean)", study, bound));
  checkEfficient(ml, bound);
  REQUIRE(study.count > 0);
  CHECK(study.positionRmse() > ml.positionRmse());
  CHECK(study.headingRmse() > ml.headingRmse());
  if (arithmetic) {
    MESSAGE(figures("study (arithmetic mean)", study_arithmetic, bound));
    REQUIRE(study_arithmetic.count > 0);
    CHECK(study_arithmetic.positionRmse() > ml.positionRmse());
    CHECK(study_arithmetic.headingRmse() > ml.headingRmse());
  }
}

/// The robot and the 10 landmark random layout of the range-bearing tests (heading 2.2 rad).
Pose2d layoutRobot(double heading) { return {1.0, -2.0, heading}; }

std::vector<Vector2d> tenLandmarkLayout(const Pose2d& robot) {
  std::mt19937 rng(77);
  return randomLayout(rng, robot, 10);
}

/// What solvePoseRobust made of kTrials looks at 5 (or 3) known landmarks, one of them misread
/// per trial: the observation of landmark `seen` given the id and map position of `read_as`.
struct MisreadStats {
  Tally clean_ml;             ///< ML on the same looks without the misread
  Tally robust;               ///< solvePoseRobust with the misread, over the poses it returned
  int identified = 0;         ///< rejected == {misread id}, num_used == n - 1, misread outside the gate
  int extra_rejections = 0;   ///< the misread and a correct observation rejected
  int misread_accepted = 0;   ///< a pose whose consensus holds the misread (inside the gate)
  int outside_gate = 0;       ///< a pose with every correspondence used yet one outside the gate
  int inconsistent = 0;       ///< kInconsistentObservations
  int no_convergence = 0;     ///< kNoConvergence
  int other_errors = 0;       ///< any other error
  std::map<std::string, int> other_error_counts;  ///< by message
};

MisreadStats runMisreads(const std::vector<Vector2d>& layout, unsigned seed) {
  const Pose2d truth = layoutRobot(2.2);
  const int num_known = static_cast<int>(layout.size());
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, layout.size() - 1);
  const double gate = comap::chiSquare2Quantile(0.99);
  MisreadStats stats;
  for (int trial = 0; trial < kTrials; ++trial) {
    const auto clean = observeLayout(truth, layout, rng);
    const std::size_t seen = pick(rng);
    std::size_t read_as = seen;
    while (read_as == seen) read_as = pick(rng);
    auto correspondences = clean;
    correspondences[seen].id = clean[read_as].id;
    correspondences[seen].p_map = clean[read_as].p_map;
    if (const auto estimate = comap::solvePoseMaximumLikelihood(clean)) {
      stats.clean_ml.add(*estimate, truth);
    } else {
      ++stats.clean_ml.failures;
    }
    const auto estimate = comap::solvePoseRobust(correspondences);
    if (!estimate) {
      ++stats.robust.failures;
      if (estimate.error() == comap::Error::kInconsistentObservations) {
        ++stats.inconsistent;
      } else if (estimate.error() == comap::Error::kNoConvergence) {
        ++stats.no_convergence;
      } else {
        ++stats.other_errors;
        ++stats.other_error_counts[comap::toString(estimate.error())];
      }
      continue;
    }
    stats.robust.add(*estimate, truth);
    const bool misread_out = comap::mahalanobisSquared(correspondences[seen], estimate->T_map_robot, estimate->cov_pose) > gate;
    const auto outside = std::count_if(correspondences.begin(), correspondences.end(), [&](const auto& c) {
      return comap::mahalanobisSquared(c, estimate->T_map_robot, estimate->cov_pose) > gate;
    });
    if (static_cast<std::size_t>(outside) != estimate->rejected.size()) ++stats.outside_gate;
    if (!misread_out) {
      ++stats.misread_accepted;
    } else if (estimate->rejected == std::vector<comap::LandmarkId>{clean[read_as].id} &&
               estimate->num_used == num_known - 1) {
      ++stats.identified;
    } else {
      ++stats.extra_rejections;
    }
  }
  return stats;
}

/// The first @p count landmarks of the 10 landmark layout.
std::vector<Vector2d> firstOfLayout(std::size_t count) {
  auto layout = tenLandmarkLayout(layoutRobot(2.2));
  layout.resize(count);
  return layout;
}

const MisreadStats& fiveKnownMisreads() {
  static const MisreadStats stats = runMisreads(firstOfLayout(5), 303);
  return stats;
}

const MisreadStats& threeKnownMisreads() {
  static const MisreadStats stats = runMisreads(firstOfLayout(3), 404);
  return stats;
}

/// Three far known landmarks (another draw of the random layout: 3.91, 3.18 and 4.94 m away,
/// range sigmas 0.33, 0.22 and 0.51 m).
const MisreadStats& threeFarKnownMisreads() {
  static const MisreadStats stats = [] {
    std::mt19937 layout_rng(2024);
    auto layout = randomLayout(layout_rng, layoutRobot(2.2), 5);
    layout.resize(3);
    return runMisreads(layout, 505);
  }();
  return stats;
}

std::string describe(const MisreadStats& stats) {
  std::ostringstream out;
  out << stats.identified << " identified exactly (" << 100.0 * stats.identified / kTrials << " %), "
      << stats.extra_rejections << " with a correct observation rejected too, " << stats.misread_accepted
      << " with the misread accepted, " << stats.outside_gate << " poses with a used correspondence outside the gate, "
      << stats.inconsistent << " kInconsistentObservations, " << stats.no_convergence << " kNoConvergence, "
      << stats.other_errors << " other errors";
  for (const auto& [name, count] : stats.other_error_counts) out << " (" << count << " " << name << ")";
  out
      << "; position RMSE clean ML " << stats.clean_ml.positionRmse() << " m, robust "
      << (stats.robust.count > 0 ? stats.robust.positionRmse() : 0.0) << " m";
  return out.str();
}

}  // namespace

TEST_SUITE("accuracy") {

TEST_CASE("ML pose on the study experiment 1 layout with simulated Naomarks reaches the Cramer-Rao bound") {
  // Three head sweeps per trial, fused (the study's protocol and the simulator's default): each
  // mark's position is the mean of its three sightings, its covariance the mean covariance / 3.
  const auto scenario = comap::sim::studyExperiment1<double>();
  const Pose2d truth = scenario.robots.front().T_map_robot;  // bluenao (0.75, 0.60, 1.57)
  REQUIRE(scenario.robots.front().name == "bluenao");
  comap::KnownLandmarks<double> known;
  for (const auto& mark : scenario.known) REQUIRE(known.add(mark.id, mark.p_map));
  REQUIRE(known.size() == 3);
  const comap::sim::SweepSimulationOptions<double> options;
  REQUIRE(options.num_sweeps == 3);
  std::mt19937 rng(1957);
  Tally ml;
  Tally study;
  Matrix3d mean_bound = Matrix3d::Zero();
  int incomplete = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const auto fused = comap::sim::observeBySweeps(truth, scenario.known, options, rng);
    const auto correspondences = comap::associate(known, comap::observationsOf(fused)).known;
    if (correspondences.size() != 3) {
      ++incomplete;
      continue;
    }
    auto at_truth = correspondences;
    for (auto& c : at_truth) c.p_robot = truth.inverse() * c.p_map;
    mean_bound += comap::poseInformation(at_truth, truth).inverse();
    if (const auto estimate = comap::solvePoseMaximumLikelihood(correspondences)) {
      ml.add(*estimate, truth);
    } else {
      ++ml.failures;
    }
    if (const auto estimate = comap::solvePoseStudy(correspondences)) {
      study.add(*estimate, truth);
    } else {
      ++study.failures;
    }
  }
  CHECK(incomplete == 0);
  REQUIRE(ml.count > 0);
  mean_bound /= static_cast<double>(ml.count + ml.failures);
  const Bound bound = boundOf(mean_bound);
  const auto predicted = comap::predictPoseCovariance(
      truth, std::vector<Vector2d>{scenario.known[0].p_map, scenario.known[1].p_map, scenario.known[2].p_map},
      comap::NaomarkModel<double>{});
  REQUIRE(predicted);
  const Bound naomark_model = boundOf(*predicted / 3.0);
  MESSAGE("bound (mean per-trial): position " << bound.position << " m, heading " << bound.heading
                                              << " rad; NaomarkModel, 3 sweeps: position " << naomark_model.position
                                              << " m, heading " << naomark_model.heading << " rad");
  MESSAGE(figures("ML", ml, bound));
  MESSAGE(figures("study (circular mean)", study, bound));
  checkEfficient(ml, bound);
  REQUIRE(study.count > 0);
  CHECK(study.positionRmse() > ml.positionRmse());
  CHECK(study.headingRmse() > ml.headingRmse());
}

TEST_CASE("ML pose on a random 10 landmark range-bearing layout reaches the Cramer-Rao bound") {
  const Pose2d truth = layoutRobot(2.2);
  checkRandomLayout(truth, tenLandmarkLayout(truth), 101, false);
}

TEST_CASE("ML pose with the robot heading near 0 reaches the bound where an arithmetic heading mean fails") {
  // The same layout in the robot frame, the robot turned to heading 0.01 rad.
  const Pose2d truth = layoutRobot(0.01);
  checkRandomLayout(truth, tenLandmarkLayout(truth), 202, true);
}

// Five known landmarks (the first 5 of the 10 landmark layout: 0.65, 0.68, 2.04, 3.89 and 2.71 m
// from the robot), one misread per trial, 2000 trials.
TEST_CASE("solvePoseRobust never keeps a misread among five known landmarks") {
  const auto& stats = fiveKnownMisreads();
  MESSAGE("5 known, one misread: " << describe(stats));
  CHECK(stats.clean_ml.failures == 0);
  CHECK(stats.misread_accepted == 0);
  CHECK(stats.outside_gate == 0);
}

TEST_CASE("solvePoseRobust identifies exactly the misread among five known landmarks in 99 percent of trials") {
  // The misses left (0.75 %) are noise tails: a correct observation outside the 99 % gate even of
  // the fit that leaves only the misread out.
  const auto& stats = fiveKnownMisreads();
  MESSAGE("5 known, one misread: " << describe(stats));
  CHECK(static_cast<double>(stats.identified) / kTrials >= 0.99);
  REQUIRE(stats.robust.count > 0);
  CHECK(stats.robust.positionRmse() <= 1.5 * stats.clean_ml.positionRmse());
}

TEST_CASE("solvePoseRobust never returns a pose outside the gate for three known landmarks with a misread") {
  const auto& stats = threeKnownMisreads();
  MESSAGE("3 known, one misread: " << describe(stats));
  CHECK(stats.outside_gate == 0);
  CHECK(stats.misread_accepted == 0);
}

TEST_CASE("solvePoseRobust answers kInconsistentObservations or a gated pose for three known with a misread") {
  const auto& stats = threeKnownMisreads();
  MESSAGE("3 known, one misread: " << describe(stats));
  CHECK(stats.no_convergence == 0);
  CHECK(stats.other_errors == 0);
  CHECK(stats.inconsistent + stats.robust.count == kTrials);
}

TEST_CASE("solvePoseRobust never returns a pose outside the gate for three far known landmarks with a misread") {
  const auto& stats = threeFarKnownMisreads();
  MESSAGE("3 far known, one misread: " << describe(stats));
  CHECK(stats.outside_gate == 0);
  CHECK(stats.misread_accepted == 0);
}

TEST_CASE("solvePoseRobust answers kInconsistentObservations or a gated pose for three far known with a misread") {
  const auto& stats = threeFarKnownMisreads();
  MESSAGE("3 far known, one misread: " << describe(stats));
  CHECK(stats.no_convergence == 0);
  CHECK(stats.other_errors == 0);
  CHECK(stats.inconsistent + stats.robust.count == kTrials);
}

}  // TEST_SUITE
