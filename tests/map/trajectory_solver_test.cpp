#include <comap/map/trajectory_solver.hpp>

#include "support/error_checks.hpp"
#include "support/moving_robot.hpp"

#include <doctest/doctest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>
#include <random>
#include <vector>

namespace {

using comap::LandmarkId;
using comap::Pose2d;
using Point = comap::Vector2<double>;

/// A 7 m room: 8 known landmarks (ids below 10) at the corners and mid-walls, 4 unknown ones between.
std::map<LandmarkId, Point> roomLandmarks() {
  return {{1, {-3.5, -3.5}}, {2, {3.5, -3.5}}, {3, {3.5, 3.5}}, {4, {-3.5, 3.5}},
          {5, {0.0, -3.6}}, {6, {3.6, 0.4}}, {7, {-0.3, 3.6}}, {8, {-3.6, 0.0}},
          {11, {1.8, -3.6}}, {12, {3.6, 2.0}}, {13, {-1.9, 3.6}}, {14, {-3.6, -1.7}}};
}

comap::TrajectoryProblem<double> problemOf(const std::vector<comap::test::MovingRobotRun>& runs,
                                           const comap::OdometryNoise<double>& noise) {
  comap::TrajectoryProblem<double> problem;
  for (const auto& [id, p] : roomLandmarks()) {
    if (id < 10) REQUIRE(problem.known.add(id, p));
  }
  for (const auto& run : runs) {
    comap::RobotRun<double> robot;
    robot.frames = run.frames;
    auto chain = comap::odometryChainFromCommands(run.commands, run.truth.back().first, noise);
    REQUIRE(chain);
    robot.odometry = *chain;
    problem.robots.push_back(robot);
  }
  return problem;
}

/// The 4 mid-wall known landmarks of roomLandmarks() (ids 5 to 8).
comap::TrajectoryProblem<double> midWallProblem() {
  comap::TrajectoryProblem<double> problem;
  for (const auto& [id, p] : roomLandmarks()) {
    if (id >= 5 && id < 10) REQUIRE(problem.known.add(id, p));
  }
  return problem;
}

/// A frame at @p time seeing the 4 mid-wall landmarks exactly from @p pose, isotropic @p sigma.
comap::ObservationFrame<double> midWallFrame(double time, const Pose2d& pose, double sigma) {
  comap::ObservationFrame<double> frame{time, {}};
  for (const auto& [id, p] : roomLandmarks()) {
    if (id >= 5 && id < 10) frame.observations.push_back(comap::Observation<double>::fromPoint(id, pose.inverse() * p, sigma));
  }
  return frame;
}

/// The squared Mahalanobis error of an estimate against the truth (position and wrapped heading).
double nees(const comap::TimedPose<double>& estimate, const Pose2d& truth) {
  const Eigen::Vector3d e(estimate.T_map_robot.x - truth.x, estimate.T_map_robot.y - truth.y,
                          comap::wrapAngle(estimate.T_map_robot.heading - truth.heading));
  return e.dot(estimate.covariance.inverse() * e);
}

/// The pose between keyframes a and b by the information form, iterated to convergence in long
/// double with LDLT solves: H = J1b^T W1 J1b + J2a^T W2 J2a, covariance H^-1 + G Sigma_ab G^T.
comap::TimedPose<double> bridgeReference(const comap::TimedPose<double>& a, const comap::TimedPose<double>& b,
                                         const Eigen::Matrix3d& cross, const comap::Odometry<double>& d1,
                                         const comap::Odometry<double>& d2) {
  using Wide = Eigen::Matrix<long double, 3, 3>;
  const auto wide = [](const Eigen::Matrix3d& m) -> Wide { return m.cast<long double>(); };
  const Wide w1 = wide(d1.covariance).ldlt().solve(Wide::Identity());
  const Wide w2 = wide(d2.covariance).ldlt().solve(Wide::Identity());
  Pose2d x = a.T_map_robot * d1.delta;
  Wide h_inverse;
  Eigen::Matrix<long double, 3, 6> g;
  for (int iteration = 0; iteration < 8; ++iteration) {
    const auto e1 = comap::odometryResidual(a.T_map_robot, x, d1), e2 = comap::odometryResidual(x, b.T_map_robot, d2);
    const Wide h = wide(e1.J_b).transpose() * w1 * wide(e1.J_b) + wide(e2.J_a).transpose() * w2 * wide(e2.J_a);
    h_inverse = h.ldlt().solve(Wide::Identity());
    g.leftCols<3>() = -h_inverse * wide(e1.J_b).transpose() * w1 * wide(e1.J_a);
    g.rightCols<3>() = -h_inverse * wide(e2.J_a).transpose() * w2 * wide(e2.J_b);
    const Eigen::Matrix<long double, 3, 1> gradient = wide(e1.J_b).transpose() * w1 * e1.error.cast<long double>() +
                                                      wide(e2.J_a).transpose() * w2 * e2.error.cast<long double>();
    const Eigen::Vector3d step = (-h_inverse * gradient).cast<double>();
    x = {x.x + step(0), x.y + step(1), comap::wrapAngle(x.heading + step(2))};
  }
  Eigen::Matrix<long double, 6, 6> joint;
  joint << wide(a.covariance), wide(cross), wide(cross.transpose()), wide(b.covariance);
  return {d1.t_end, x, (h_inverse + g * joint * g.transpose()).cast<double>()};
}

}  // namespace

TEST_SUITE("trajectory solver") {
TEST_CASE("solveTrajectories: a robot driving a circle among 4 known marks is smoothed at its noise and maps the 4 unknown ones") {
  std::mt19937 rng(11);
  comap::test::MovingRobotOptions options;
  const auto run = comap::test::simulateMovingRobot(roomLandmarks(), rng, options);
  const auto problem = problemOf({run}, options.noise);
  const auto solution = comap::solveTrajectories(problem);
  REQUIRE(solution);
  CHECK(solution->converged);
  const auto& robot = solution->robots[0];
  REQUIRE(robot.status);
  // Every frame is counted once: before the first fix, used, or after an odometry gap (none here).
  CHECK(robot.frames_unlinked == 0);
  CHECK(robot.frames_before_fix + robot.frames_used == static_cast<int>(run.frames.size()));
  REQUIRE(robot.frames_before_fix < static_cast<int>(run.frames.size()));
  CHECK(robot.first_fix_time == run.frames[static_cast<std::size_t>(robot.frames_before_fix)].time);
  CHECK(robot.frames_before_fix < 3);  // 2 known marks are in view within the first second
  double squared = 0.0, nees_sum = 0.0;
  int count = 0;
  for (const auto& keyframe : robot.keyframes) {
    const Pose2d truth = comap::test::truthAt(run, keyframe.time);
    squared += std::pow(keyframe.T_map_robot.x - truth.x, 2) + std::pow(keyframe.T_map_robot.y - truth.y, 2);
    nees_sum += nees(keyframe, truth);
    ++count;
  }
  const double rmse = std::sqrt(squared / count);
  MESSAGE("keyframes " << count << " rmse " << rmse << " nees " << nees_sum / count << " iterations " << solution->iterations);
  CHECK(rmse < 0.05);
  CHECK(solution->landmarks.size() == 4);
  for (const auto& landmark : solution->landmarks) {
    const Point truth = roomLandmarks().at(landmark.id);
    const Point e = landmark.p_map - truth;
    MESSAGE("landmark " << landmark.id << " error " << e.norm() << " nees " << e.dot(landmark.covariance.inverse() * e));
    CHECK(e.norm() < 0.1);
  }
  // Between keyframes: the pose at the true times of the truth samples.
  double between = 0.0;
  int samples = 0;
  for (const auto& [time, truth] : run.truth) {
    const auto pose = comap::poseAt(robot, problem.robots[0].odometry, time);
    if (!pose) continue;
    between += std::pow(pose->T_map_robot.x - truth.x, 2) + std::pow(pose->T_map_robot.y - truth.y, 2);
    ++samples;
  }
  MESSAGE("samples " << samples << " rmse " << std::sqrt(between / samples));
  CHECK(samples > 700);
  CHECK(std::sqrt(between / samples) < 0.05);
}

TEST_CASE("solveTrajectories: the keyframes' errors match their marginal covariances (NEES over 3 seeded runs)") {
  // Mean NEES of the keyframe poses (3 dof) and of the 4 unknown landmarks (2 dof) over 3 runs.
  // Errors along one trajectory are correlated, so the mean over ~240 keyframes is far from 240
  // independent draws: the band is wide, but a covariance off by 2x in variance fails it.
  double pose_nees = 0.0, landmark_nees = 0.0;
  int poses = 0, landmarks = 0;
  for (const unsigned seed : {21u, 22u, 23u}) {
    std::mt19937 rng(seed);
    comap::test::MovingRobotOptions options;
    const auto run = comap::test::simulateMovingRobot(roomLandmarks(), rng, options);
    const auto solution = comap::solveTrajectories(problemOf({run}, options.noise));
    REQUIRE(solution);
    for (const auto& keyframe : solution->robots[0].keyframes) {
      pose_nees += nees(keyframe, comap::test::truthAt(run, keyframe.time));
      ++poses;
    }
    for (const auto& landmark : solution->landmarks) {
      const Point e = landmark.p_map - roomLandmarks().at(landmark.id);
      landmark_nees += e.dot(landmark.covariance.inverse() * e);
      ++landmarks;
    }
  }
  MESSAGE("pose NEES " << pose_nees / poses << " landmark NEES " << landmark_nees / landmarks);
  CHECK(pose_nees / poses > 2.0);
  CHECK(pose_nees / poses < 4.5);
  CHECK(landmark_nees / landmarks < 4.0);
}

TEST_CASE("solveTrajectories: two known marks seen one after the other fix a robot through its odometry") {
  // Only 4 known corners and a narrow view: no frame holds 2 known landmarks, so the first fix
  // must come from frames tied by odometry (fix_window).
  std::mt19937 rng(11);
  comap::test::MovingRobotOptions options;
  std::map<LandmarkId, Point> sparse = {{1, {-3.5, -3.5}}, {2, {3.5, -3.5}}, {3, {3.5, 3.5}}, {4, {-3.5, 3.5}}};
  const auto run = comap::test::simulateMovingRobot(sparse, rng, options);
  for (const auto& frame : run.frames) CHECK(frame.observations.size() <= 1);
  comap::TrajectoryProblem<double> problem = problemOf({run}, options.noise);
  comap::TrajectoryOptions<double> no_window;
  no_window.fix_window = 0.0;
  const auto never = comap::solveTrajectories(problem, no_window);
  REQUIRE(never);
  CHECK(comap::test::errorOf(never->robots[0].status) == comap::Error::kRobotNotLocalized);
  CHECK(never->robots[0].frames_before_fix == static_cast<int>(run.frames.size()));
  const auto solution = comap::solveTrajectories(problem);
  REQUIRE(solution);
  const auto& robot = solution->robots[0];
  REQUIRE(robot.status);
  CHECK(robot.first_fix_time > run.frames.front().time);
  CHECK(robot.frames_before_fix + robot.frames_used == static_cast<int>(run.frames.size()));
  for (const auto& keyframe : robot.keyframes) {
    const Pose2d truth = comap::test::truthAt(run, keyframe.time);
    CHECK(std::hypot(keyframe.T_map_robot.x - truth.x, keyframe.T_map_robot.y - truth.y) < 0.35);
    CHECK(nees(keyframe, truth) < 25.0);
  }
  // Before the first fix nothing is guessed.
  CHECK(comap::test::errorOf(comap::poseAt(robot, problem.robots[0].odometry, run.frames.front().time)) == comap::Error::kRobotNotLocalized);
}

TEST_CASE("poseAt: between two keyframes, the pose and covariance a keyframe at that time would have had") {
  // Frames every 2 s: solved once with keyframes only at the frames, once with one every 0.25 s.
  // Between the first solution's keyframes, poseAt() must give what the second solved for there.
  std::mt19937 rng(12);
  comap::test::MovingRobotOptions options;
  options.frame_rate = 0.5;
  options.duration = 30.0;
  const auto run = comap::test::simulateMovingRobot(roomLandmarks(), rng, options);
  const auto problem = problemOf({run}, options.noise);
  comap::TrajectoryOptions<double> sparse, dense;
  sparse.keyframe_interval = 2.0;
  dense.keyframe_interval = 0.25;
  const auto coarse = comap::solveTrajectories(problem, sparse);
  const auto fine = comap::solveTrajectories(problem, dense);
  REQUIRE(coarse);
  REQUIRE(fine);
  REQUIRE(fine->robots[0].keyframes.size() > 3 * coarse->robots[0].keyframes.size());
  double worst_position = 0.0, worst_in_sigmas = 0.0, worst_sigma_ratio = 0.0;
  int compared = 0;
  for (const auto& keyframe : fine->robots[0].keyframes) {
    const auto pose = comap::poseAt(coarse->robots[0], problem.robots[0].odometry, keyframe.time);
    REQUIRE(pose);
    const double difference = std::hypot(pose->T_map_robot.x - keyframe.T_map_robot.x, pose->T_map_robot.y - keyframe.T_map_robot.y);
    worst_position = std::max(worst_position, difference);
    worst_in_sigmas = std::max(worst_in_sigmas, difference / std::sqrt(keyframe.covariance.topLeftCorner<2, 2>().trace()));
    for (int i = 0; i < 3; ++i) {
      const double ratio = std::sqrt(pose->covariance(i, i) / keyframe.covariance(i, i));
      worst_sigma_ratio = std::max(worst_sigma_ratio, std::abs(ratio - 1.0));
    }
    ++compared;
  }
  MESSAGE("compared " << compared << ": worst position difference " << worst_position << " m (" << worst_in_sigmas
                      << " sigma), worst sigma ratio - 1 " << worst_sigma_ratio);
  CHECK(compared > 100);
  CHECK(worst_in_sigmas < 0.1);
  CHECK(worst_sigma_ratio < 0.05);
}

TEST_CASE("poseAt: a stiff odometry piece (a robot turning on the spot) gives the exact bridge, not metres of variance") {
  // Measured on MR.CLAM Dataset 7, robot 2: 0.25 s between keyframes, a turn on the spot whose
  // last 5 ms carry 3.6e-11 m^2 of lateral variance. The information form in double gave this
  // pose 1199 m^2 of variance (its true sigma is 19 mm).
  comap::Odometry<double> first{0.0, 0.245, {0.0, 0.0, -0.138424}, Eigen::Matrix3d::Zero()};
  first.covariance << 2.61503e-4, -1.62188e-5, 0.0, -1.62188e-5, 1.40348e-6, 0.0, 0.0, 0.0, 8.18737e-3;
  comap::Odometry<double> second{0.245, 0.25, {0.0, 0.0, -0.00294778}, Eigen::Matrix3d::Zero()};
  second.covariance << 5.59863e-6, -4.0428e-9, 0.0, -4.0428e-9, 3.56507e-11, 0.0, 0.0, 0.0, 1.74352e-4;
  const auto chain = comap::OdometryChain<double>::make({first, second});
  REQUIRE(chain);
  comap::TimedPose<double> begin{0.0, {2.6970589127296436, -0.25123050347659404, -0.14512519257096806}, Eigen::Matrix3d::Zero()};
  comap::TimedPose<double> end{0.25, {2.6933779704969689, -0.25040470073806664, -0.30204872600345389}, Eigen::Matrix3d::Zero()};
  begin.covariance << 3.40827e-4, -8.9894e-5, -4.39478e-5, -8.9894e-5, 2.69089e-4, 5.49381e-4, -4.39478e-5, 5.49381e-4, 1.0495e-2;
  end.covariance << 3.45206e-4, -1.07428e-4, -4.6916e-5, -1.07428e-4, 2.7229e-4, 4.31119e-4, -4.6916e-5, 4.31119e-4, 1.2504e-2;
  Eigen::Matrix3d cross;
  cross << 2.40956e-4, -6.86515e-5, -2.36782e-5, -8.56483e-5, 2.65854e-4, 4.57492e-4, -8.10781e-5, 5.16353e-4, 8.04426e-3;
  comap::RobotTrajectory<double> trajectory;
  trajectory.status = {};
  trajectory.keyframes = {begin, end};
  trajectory.cross_covariance = {cross};
  trajectory.linked = {0, 1};
  const auto pose = comap::poseAt(trajectory, *chain, 0.245);
  REQUIRE(pose);
  const auto reference = bridgeReference(begin, end, cross, first, second);
  CHECK(pose->T_map_robot.x == doctest::Approx(reference.T_map_robot.x).epsilon(1e-6));
  CHECK(pose->T_map_robot.y == doctest::Approx(reference.T_map_robot.y).epsilon(1e-6));
  CHECK(pose->T_map_robot.heading == doctest::Approx(reference.T_map_robot.heading).epsilon(1e-5));
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const double scale = std::sqrt(reference.covariance(i, i) * reference.covariance(j, j));
      CHECK(std::abs(pose->covariance(i, j) - reference.covariance(i, j)) < 1e-3 * scale);
    }
  }
  CHECK(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(pose->covariance).eigenvalues().minCoeff() > 0.0);
}

TEST_CASE("effectiveRepeats and repeatedCovariance: worked by hand") {
  // times 0, 1, 3 with tau = 1: n_0 = 1 + e^-1 + e^-3, n_1 = e^-1 + 1 + e^-2, n_2 = e^-3 + e^-2 + 1.
  const std::vector<double> repeats = comap::detail::effectiveRepeats({0.0, 1.0, 3.0}, 1.0);
  REQUIRE(repeats.size() == 3);
  CHECK(repeats[0] == doctest::Approx(1.0 + std::exp(-1.0) + std::exp(-3.0)).epsilon(1e-12));
  CHECK(repeats[1] == doctest::Approx(1.0 + std::exp(-1.0) + std::exp(-2.0)).epsilon(1e-12));
  CHECK(repeats[2] == doctest::Approx(1.0 + std::exp(-2.0) + std::exp(-3.0)).epsilon(1e-12));
  CHECK(comap::detail::effectiveRepeats({}, 1.0).empty());
  // A sighting along +y at 2 m, range sigma 0.1, bearing sigma 0.01 rad: C = diag(0.02^2, 0.1^2).
  // Range variance x4 and bearing variance x9: diag((3 * 0.02)^2, (2 * 0.1)^2).
  Eigen::Matrix2d covariance;
  covariance << 0.0004, 0.0, 0.0, 0.01;
  const Eigen::Matrix2d repeated = comap::detail::repeatedCovariance(covariance, {0.0, 2.0}, {4.0, 9.0});
  CHECK(repeated(0, 0) == doctest::Approx(0.0036).epsilon(1e-12));
  CHECK(repeated(1, 1) == doctest::Approx(0.04).epsilon(1e-12));
  CHECK(std::abs(repeated(0, 1)) < 1e-15);
}

TEST_CASE("solveTrajectories: error_correlation_time keeps the estimate and multiplies each frame's covariance by its repeats") {
  // Without odometry each frame is solved on its own; its 4 landmarks are seen at the same 3 times,
  // so every observation of frame k has the same repeats n_k and its pose covariance is n_k times
  // the white one (isotropic sightings, no survey covariance, no biases).
  comap::TrajectoryProblem<double> problem = midWallProblem();
  const Pose2d truth{0.3, -0.2, 0.4};
  comap::RobotRun<double> robot;
  for (const double time : {0.0, 1.0, 3.0}) robot.frames.push_back(midWallFrame(time, truth, 0.03));
  problem.robots.push_back(robot);
  comap::TrajectoryOptions<double> correlated;
  correlated.error_correlation_time = 1.0;
  const auto white = comap::solveTrajectories(problem);
  const auto repeated = comap::solveTrajectories(problem, correlated);
  REQUIRE(white);
  REQUIRE(repeated);
  const std::vector<double> n = comap::detail::effectiveRepeats({0.0, 1.0, 3.0}, 1.0);
  for (std::size_t k = 0; k < 3; ++k) {
    const auto& a = white->robots[0].keyframes[k];
    const auto& b = repeated->robots[0].keyframes[k];
    CHECK(b.T_map_robot.x == doctest::Approx(a.T_map_robot.x).epsilon(1e-12));
    CHECK(b.T_map_robot.heading == doctest::Approx(a.T_map_robot.heading).epsilon(1e-12));
    CHECK((b.covariance - n[k] * a.covariance).norm() < 1e-9 * a.covariance.norm());
  }
  correlated.error_correlation_time = -1.0;
  CHECK(comap::test::errorOf(comap::solveTrajectories(problem, correlated)) == comap::Error::kTimeOrder);
  correlated.error_correlation_time = std::nan("");
  CHECK(comap::test::errorOf(comap::solveTrajectories(problem, correlated)) == comap::Error::kNonFiniteInput);
  correlated.error_correlation_time = 1.0;
  correlated.common_bearing_correlation = 1.5;
  CHECK(comap::test::errorOf(comap::solveTrajectories(problem, correlated)) == comap::Error::kInvalidWeight);
}

TEST_CASE("solveTrajectories: sighting errors correlated in time (first-order Gauss-Markov) are consistent with error_correlation_time") {
  // A robot standing still 20 s sees 4 known marks at 5 Hz; each mark's range and bearing errors
  // follow e_k+1 = phi e_k + sqrt(1 - phi^2) sigma w (tau = 2 s, phi = e^-0.1). Mean NEES of the
  // middle keyframe over 20 seeded runs: as white noise the 100 frames look like 100 independent
  // ones and NEES is far above 3 (measured 20.5); counting the repeats brings it back to its 3
  // degrees of freedom (measured 3.32; the mean of 20 has a standard error near 0.55).
  const double tau = 2.0, rate = 5.0, duration = 20.0, sigma_range = 0.05, sigma_bearing = 0.01;
  const double phi = std::exp(-1.0 / (rate * tau));
  const Pose2d truth{0.3, -0.2, 0.4};
  double white_nees = 0.0, correlated_nees = 0.0;
  const int runs = 20;
  for (int seed = 0; seed < runs; ++seed) {
    std::mt19937 rng(static_cast<unsigned>(500 + seed));
    std::normal_distribution<double> normal;
    comap::TrajectoryProblem<double> problem;
    std::map<LandmarkId, std::pair<double, double>> errors;  // range, bearing
    for (const auto& [id, p] : roomLandmarks()) {
      if (id >= 5 && id < 10) {
        REQUIRE(problem.known.add(id, p));
        errors[id] = {sigma_range * normal(rng), sigma_bearing * normal(rng)};
      }
    }
    comap::RobotRun<double> robot;
    for (int k = 0; k <= static_cast<int>(duration * rate); ++k) {
      comap::ObservationFrame<double> frame{k / rate, {}};
      for (auto& [id, error] : errors) {
        if (k > 0) {
          error.first = phi * error.first + std::sqrt(1.0 - phi * phi) * sigma_range * normal(rng);
          error.second = phi * error.second + std::sqrt(1.0 - phi * phi) * sigma_bearing * normal(rng);
        }
        const Point p = truth.inverse() * roomLandmarks().at(id);
        frame.observations.push_back(comap::Observation<double>::fromRangeBearing(
            id, p.norm() + error.first, std::atan2(p.y(), p.x()) + error.second, sigma_range, sigma_bearing));
      }
      robot.frames.push_back(frame);
    }
    auto chain = comap::odometryChainFromCommands(std::vector<comap::VelocityCommand>{{0.0, 0.0, 0.0}}, duration,
                                                  comap::OdometryNoise<double>{});
    REQUIRE(chain);
    robot.odometry = *chain;
    problem.robots.push_back(robot);
    comap::TrajectoryOptions<double> options;
    const auto white = comap::solveTrajectories(problem, options);
    options.error_correlation_time = tau;
    const auto correlated = comap::solveTrajectories(problem, options);
    REQUIRE(white);
    REQUIRE(correlated);
    const auto middle = [&](const comap::TrajectorySolution<double>& solution) {
      const auto& keyframes = solution.robots[0].keyframes;
      const auto found = std::find_if(keyframes.begin(), keyframes.end(), [&](const auto& k) { return k.time >= duration / 2; });
      REQUIRE(found != keyframes.end());
      return nees(*found, truth);
    };
    white_nees += middle(*white) / runs;
    correlated_nees += middle(*correlated) / runs;
  }
  MESSAGE("mean NEES of the middle keyframe: as white " << white_nees << ", with the repeats " << correlated_nees);
  CHECK(white_nees > 10.0);
  CHECK(correlated_nees > 1.5);
  CHECK(correlated_nees < 4.5);
}

TEST_CASE("solveTrajectories: odometry_repeats keeps the estimate and multiplies the odometry's variances in the marginals") {
  // One frame fixes the robot at t = 0, then 5 s of odometry alone. Headings compose linearly, so a
  // later keyframe's heading variance is the frame's plus the odometry's, the latter times n_turn.
  comap::TrajectoryProblem<double> problem = midWallProblem();
  comap::RobotRun<double> robot;
  robot.frames.push_back(midWallFrame(0.0, {0.3, -0.2, 0.4}, 0.03));
  auto chain = comap::odometryChainFromCommands(std::vector<comap::VelocityCommand>{{0.0, 0.2, 0.1}}, 5.0, comap::OdometryNoise<double>{});
  REQUIRE(chain);
  robot.odometry = *chain;
  problem.robots.push_back(robot);
  comap::TrajectoryOptions<double> repeated;
  repeated.odometry_repeats << 2.0, 3.0, 4.0;
  const auto white = comap::solveTrajectories(problem);
  const auto correlated = comap::solveTrajectories(problem, repeated);
  REQUIRE(white);
  REQUIRE(correlated);
  const auto& a = white->robots[0].keyframes;
  const auto& b = correlated->robots[0].keyframes;
  REQUIRE(a.size() == 11);  // t = 0, 0.5, ..., 5
  REQUIRE(b.size() == a.size());
  CHECK(b[0].covariance(2, 2) == doctest::Approx(a[0].covariance(2, 2)).epsilon(1e-9));
  for (std::size_t k = 1; k < a.size(); ++k) {
    CHECK(b[k].T_map_robot.x == doctest::Approx(a[k].T_map_robot.x).epsilon(1e-12));
    const double white_odometry = a[k].covariance(2, 2) - a[0].covariance(2, 2);
    CHECK(white_odometry > 0.0);
    CHECK(b[k].covariance(2, 2) - b[0].covariance(2, 2) == doctest::Approx(4.0 * white_odometry).epsilon(1e-6));
    CHECK(b[k].covariance.topLeftCorner<2, 2>().trace() > a[k].covariance.topLeftCorner<2, 2>().trace());
  }
  // Between keyframes poseAt() counts them as the marginals did (to its linearization: 0.2 %).
  const auto white_between = comap::poseAt(white->robots[0], problem.robots[0].odometry, 0.25);
  const auto repeated_between = comap::poseAt(correlated->robots[0], problem.robots[0].odometry, 0.25);
  REQUIRE(white_between);
  REQUIRE(repeated_between);
  CHECK(repeated_between->covariance(2, 2) - b[0].covariance(2, 2) ==
        doctest::Approx(4.0 * (white_between->covariance(2, 2) - a[0].covariance(2, 2))).epsilon(0.005));
  repeated.odometry_repeats << 1.0, 0.0, 1.0;
  CHECK(comap::test::errorOf(comap::solveTrajectories(problem, repeated)) == comap::Error::kInvalidWeight);
  repeated.odometry_repeats << 1.0, std::nan(""), 1.0;
  CHECK(comap::test::errorOf(comap::solveTrajectories(problem, repeated)) == comap::Error::kNonFiniteInput);
}

TEST_CASE("solveTrajectories: a robot without odometry is the snapshot case, each frame on its own") {
  comap::TrajectoryProblem<double> problem;
  for (const auto& [id, p] : roomLandmarks()) {
    if (id < 10) REQUIRE(problem.known.add(id, p));
  }
  const std::vector<Pose2d> truths = {{0.5, 0.2, 0.3}, {-1.0, 1.0, 2.5}, {1.5, -1.0, -1.2}};
  comap::RobotRun<double> robot;
  for (std::size_t k = 0; k < truths.size(); ++k) {
    comap::ObservationFrame<double> frame{double(k), {}};
    for (const auto& [id, p] : roomLandmarks()) {
      if (id < 10) frame.observations.push_back(comap::Observation<double>::fromPoint(id, truths[k].inverse() * p, 0.02));
    }
    robot.frames.push_back(frame);
  }
  problem.robots.push_back(robot);
  const auto solution = comap::solveTrajectories(problem);
  REQUIRE(solution);
  const auto& trajectory = solution->robots[0];
  REQUIRE(trajectory.keyframes.size() == 3);
  for (std::size_t k = 0; k < 3; ++k) {
    CHECK(trajectory.linked[k] == 0);
    CHECK(trajectory.keyframes[k].T_map_robot.x == doctest::Approx(truths[k].x).epsilon(1e-9));
    CHECK(trajectory.keyframes[k].T_map_robot.heading == doctest::Approx(truths[k].heading).epsilon(1e-9));
  }
  CHECK(solution->odometry_factors == 0);
  // Between two frames there is no odometry: no pose.
  CHECK(comap::test::errorOf(comap::poseAt(trajectory, problem.robots[0].odometry, 0.5)) == comap::Error::kRobotNotLocalized);
}

TEST_CASE("solveTrajectories: two robots tied by a sighting at the time it was made") {
  std::mt19937 rng(31);
  comap::test::MovingRobotOptions first, second;
  second.start = {-2.0, 0.0, -1.5707963267948966};
  const auto run_a = comap::test::simulateMovingRobot(roomLandmarks(), rng, first);
  const auto run_b = comap::test::simulateMovingRobot(roomLandmarks(), rng, second);
  auto problem = problemOf({run_a, run_b}, first.noise);
  // Robot 0 sees robot 1 at t = 10.05 s (a time between robot 1's own frames).
  const double time = 10.05;
  const Pose2d a = comap::test::truthAt(run_a, time), b = comap::test::truthAt(run_b, time);
  problem.sightings.push_back({time, 0, 1, a.inverse() * b.translation(), 0.0004 * Eigen::Matrix2d::Identity()});
  const auto solution = comap::solveTrajectories(problem);
  REQUIRE(solution);
  CHECK(solution->sighting_factors == 1);
  const auto seen = comap::poseAt(solution->robots[1], problem.robots[1].odometry, time);
  REQUIRE(seen);
  CHECK(std::hypot(seen->T_map_robot.x - b.x, seen->T_map_robot.y - b.y) < 0.05);
}

TEST_CASE_TEMPLATE("solveTrajectories: bad input is a named error", Scalar, float, double) {
  comap::TrajectoryProblem<Scalar> problem;
  REQUIRE(problem.known.add(1, {Scalar(0), Scalar(0)}));
  comap::RobotRun<Scalar> robot;
  robot.frames.push_back({1.0, {comap::Observation<Scalar>::fromPoint(1, {Scalar(1), Scalar(0)}, Scalar(0.1))}});
  robot.frames.push_back({0.5, {comap::Observation<Scalar>::fromPoint(1, {Scalar(1), Scalar(0)}, Scalar(0.1))}});
  problem.robots.push_back(robot);
  CHECK(comap::test::errorOf(comap::solveTrajectories(problem)) == comap::Error::kTimeOrder);
  problem.robots[0].frames[1].time = 1.0;  // equal times: one frame, not two
  CHECK(comap::test::errorOf(comap::solveTrajectories(problem)) == comap::Error::kTimeOrder);
  problem.robots[0].frames[1].time = std::nan("");
  CHECK(comap::test::errorOf(comap::solveTrajectories(problem)) == comap::Error::kNonFiniteInput);
  problem.robots[0].frames.pop_back();
  problem.sightings.push_back({1.0, 0, 3, {Scalar(1), Scalar(0)}, comap::Matrix2<Scalar>::Identity()});
  CHECK(comap::test::errorOf(comap::solveTrajectories(problem)) == comap::Error::kUnknownRobot);
  problem.sightings.back().target = 0;
  CHECK(comap::test::errorOf(comap::solveTrajectories(problem)) == comap::Error::kInvalidId);
  problem.sightings.clear();
  // Odometry out of order never enters a chain.
  std::vector<comap::Odometry<Scalar>> increments(2);
  increments[0].t_begin = 0.0;
  increments[0].t_end = 1.0;
  increments[1].t_begin = 0.5;
  increments[1].t_end = 2.0;
  CHECK(comap::test::errorOf(comap::OdometryChain<Scalar>::make(increments)) == comap::Error::kTimeOrder);
  increments[1].t_begin = 1.0;
  increments[1].t_end = 1.0;
  CHECK(comap::test::errorOf(comap::OdometryChain<Scalar>::make(increments)) == comap::Error::kTimeOrder);
  // A covariance a solver cannot weigh (here the default zero) never enters a chain either.
  increments[1].t_end = 2.0;
  CHECK(comap::test::errorOf(comap::OdometryChain<Scalar>::make(increments)) == comap::Error::kInvalidCovariance);
  increments[0].covariance = increments[1].covariance = comap::Matrix3<Scalar>::Identity() * Scalar(1e-4);
  increments[1].covariance(0, 1) = Scalar(1e-5);  // not symmetric
  CHECK(comap::test::errorOf(comap::OdometryChain<Scalar>::make(increments)) == comap::Error::kInvalidCovariance);
  increments[1].covariance(0, 1) = Scalar(0);
  // A robot with odometry but no observation: reported not localized, the others solved.
  comap::RobotRun<Scalar> silent;
  const auto chain = comap::OdometryChain<Scalar>::make(increments);
  REQUIRE(chain);
  silent.odometry = *chain;
  problem.robots.push_back(silent);
  const auto solution = comap::solveTrajectories(problem);
  REQUIRE(solution);
  CHECK(comap::test::errorOf(solution->robots[1].status) == comap::Error::kRobotNotLocalized);
}
}
