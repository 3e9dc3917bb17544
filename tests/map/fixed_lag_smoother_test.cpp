#include <comap/map/fixed_lag_smoother.hpp>

#include "support/error_checks.hpp"
#include "support/moving_robot.hpp"

#include <doctest/doctest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>
#include <random>
#include <string>
#include <vector>

namespace {

using comap::LandmarkId;
using comap::Pose2d;
using LagPoint = comap::Vector2<double>;

/// A 7 m room: 8 known landmarks (ids below 10) at the corners and mid-walls, 4 unknown ones.
std::map<LandmarkId, LagPoint> lagRoom() {
  return {{1, {-3.5, -3.5}}, {2, {3.5, -3.5}}, {3, {3.5, 3.5}}, {4, {-3.5, 3.5}},
          {5, {0.0, -3.6}}, {6, {3.6, 0.4}}, {7, {-0.3, 3.6}}, {8, {-3.6, 0.0}},
          {11, {1.8, -3.6}}, {12, {3.6, 2.0}}, {13, {-1.9, 3.6}}, {14, {-3.6, -1.7}}};
}

const std::vector<std::string> kLagNames{"a", "b"};

/// Two robots on circles in lagRoom(), frames at 2 Hz, one sighting of b by a every 5 s. With
/// @p noise_free the motion follows the commands and the frames and sightings are exact (their
/// covariances those of the noisy case), so every estimate sits at the truth.
struct LagRun {
  comap::TrajectoryProblem<double> problem;
  std::vector<comap::test::MovingRobotRun> runs;
};

LagRun lagRun(bool noise_free, unsigned seed, double duration = 20.0) {
  std::mt19937 rng(seed);
  LagRun out;
  for (const auto& [id, p] : lagRoom()) {
    if (id < 10) REQUIRE(out.problem.known.add(id, p));
  }
  const comap::OdometryNoise<double> noise;
  for (int r = 0; r < 2; ++r) {
    comap::test::MovingRobotOptions options;
    options.duration = duration;
    options.start = r == 0 ? Pose2d{2.0, 0.0, 1.5707963267948966} : Pose2d{0.0, -1.0, -1.5707963267948966};  // 3 known marks in view
    options.w = r == 0 ? 0.15 : -0.2;
    if (noise_free) {
      options.noise = comap::OdometryNoise<double>{};
      options.noise.alpha1 = options.noise.alpha2 = options.noise.alpha3 = options.noise.alpha4 = 0.0;
      options.noise.lateral_per_forward = options.noise.forward_floor = options.noise.lateral_floor = options.noise.turn_floor = 0.0;
      options.sigma_range = options.sigma_bearing = 0.0;
    }
    auto run = comap::test::simulateMovingRobot(lagRoom(), rng, options);
    comap::RobotRun<double> robot;
    for (auto frame : run.frames) {
      for (auto& o : frame.observations) {
        o = comap::Observation<double>::fromRangeBearing(o.id, o.p_robot.norm(), std::atan2(o.p_robot.y(), o.p_robot.x()), 0.04, 0.015);
      }
      robot.frames.push_back(frame);
    }
    auto chain = comap::odometryChainFromCommands(run.commands, run.truth.back().first, noise);
    REQUIRE(chain);
    robot.odometry = *chain;
    out.problem.robots.push_back(robot);
    out.runs.push_back(run);
  }
  std::normal_distribution<double> normal;
  for (std::size_t f = 0; f < out.runs[0].frames.size(); f += 10) {
    const double time = out.runs[0].frames[f].time;
    const LagPoint p = out.runs[0].frame_truth[f].inverse() * comap::test::truthAt(out.runs[1], time).translation();
    const double sigma = noise_free ? 0.0 : 0.05;
    out.problem.sightings.push_back({time, 0, 1, p + sigma * LagPoint(normal(rng), normal(rng)), 0.0025 * Eigen::Matrix2d::Identity()});
  }
  return out;
}

comap::FixedLagOptions<double> lagOptions() {
  comap::FixedLagOptions<double> options;
  options.lag = 2.0;
  options.trajectory.range_bias_sigma = 0.05;
  options.trajectory.bearing_bias_sigma = 0.01;
  return options;
}

comap::FixedLagSmoother<double> replayed(const LagRun& run, const comap::FixedLagOptions<double>& options, double until) {
  auto smoother = comap::FixedLagSmoother<double>::make(run.problem.known, kLagNames, options);
  REQUIRE(smoother);
  for (const auto& event : comap::trajectoryEvents(run.problem)) {
    if (event.time > until) break;
    REQUIRE(comap::feedEvent(*smoother, run.problem, event, kLagNames));
  }
  return std::move(*smoother);
}

double relativeDifference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / b.norm(); }

}  // namespace

TEST_SUITE("fixed-lag smoother") {
TEST_CASE("FixedLagSmoother: what the marginalization keeps is the batch's information (noise-free, at the truth)") {
  // With exact data every estimate is the truth, so the prior's fixed linearization point is the
  // batch optimum and the smoother's marginals must be the batch's, to rounding.
  const LagRun run = lagRun(true, 3);
  auto batch_options = lagOptions().trajectory;
  const auto batch = comap::solveTrajectories(run.problem, batch_options);
  REQUIRE(batch);
  const auto smoother = replayed(run, lagOptions(), 1e300);
  const auto statistics = smoother.statistics();
  CHECK(statistics.marginalizations > 10);  // most of the 20 s run went into the prior
  CHECK(statistics.window_keyframes < 20);
  CHECK(statistics.sightings_used == static_cast<long>(run.problem.sightings.size()));
  for (std::size_t r = 0; r < 2; ++r) {
    const double last = run.problem.robots[r].frames.back().time;
    const auto online = smoother.poseAt(kLagNames[r], last);
    REQUIRE(online);
    const auto* offline = batch->robots[r].keyframeAt(last);
    REQUIRE(offline != nullptr);
    const Pose2d truth = comap::test::truthAt(run.runs[r], last);
    CHECK(std::hypot(online->T_map_robot.x - truth.x, online->T_map_robot.y - truth.y) < 1e-9);
    CHECK(relativeDifference(online->covariance, offline->covariance) < 1e-7);
  }
  const auto landmarks = smoother.landmarks();
  REQUIRE(landmarks.size() == batch->landmarks.size());
  for (std::size_t l = 0; l < landmarks.size(); ++l) {
    CHECK(landmarks[l].id == batch->landmarks[l].id);
    CHECK((landmarks[l].p_map - lagRoom().at(landmarks[l].id)).norm() < 1e-9);
    CHECK(relativeDifference(landmarks[l].covariance, batch->landmarks[l].covariance) < 1e-7);
  }
  // whereIs(): the relative position's covariance from the joint covariance of both robots.
  const double t = run.problem.robots[0].frames.back().time;
  const auto relative = smoother.whereIs("a", "b", t);
  REQUIRE(relative);
  const LagPoint truth = comap::test::truthAt(run.runs[0], t).inverse() * comap::test::truthAt(run.runs[1], t).translation();
  CHECK((relative->p_robot - truth).norm() < 1e-6);
  CHECK(relative->covariance.determinant() > 0.0);
}

TEST_CASE("RepeatSeries: the batch's repeats in bounded memory, entries inserted out of order") {
  const std::vector<double> times{0.0, 0.3, 0.35, 1.0, 2.5, 2.5, 4.0, 7.0};
  const double tau = 1.5;
  comap::detail::RepeatSeries series;
  for (const std::size_t i : {0u, 1u, 3u, 2u, 4u, 6u, 5u, 7u}) series.insert(times[i], tau);
  const std::vector<double> expected = comap::detail::effectiveRepeats(times, tau);
  // At a time held twice (2.5) both entries' repeats are the same sum.
  for (std::size_t i = 0; i < times.size(); ++i) CHECK(series.repeats(times[i], tau) == doctest::Approx(expected[i]).epsilon(1e-12));
  // Forgetting the entries before 2.5 keeps the last of them, whose forward sum carries the rest.
  series.dropBefore(2.5);
  CHECK(series.entries.size() == 5);
  for (std::size_t i = 4; i < times.size(); ++i) CHECK(series.repeats(times[i], tau) == doctest::Approx(expected[i]).epsilon(1e-12));
}

TEST_CASE("FixedLagSmoother: with a lag longer than the run, noisy data and every option on, it is the batch") {
  // Nothing is marginalized, so the window is the batch problem: after the last update the estimate
  // is the batch optimum (to the last warm-started iterations) and its covariances the batch's
  // marginals, repeats included.
  const LagRun run = lagRun(false, 41, 12.0);
  comap::FixedLagOptions<double> options = lagOptions();
  options.lag = 100.0;
  options.trajectory.error_correlation_time = 1.5;
  options.trajectory.common_bearing_correlation = 0.4;
  options.trajectory.odometry_repeats = {2.0, 3.0, 1.5};
  options.iterations = 20;
  const auto batch = comap::solveTrajectories(run.problem, options.trajectory);
  REQUIRE(batch);
  const auto smoother = replayed(run, options, 1e300);
  CHECK(smoother.statistics().marginalizations == 0);
  for (std::size_t r = 0; r < 2; ++r) {
    const double last = run.problem.robots[r].frames.back().time;
    const auto online = smoother.poseAt(kLagNames[r], last);
    REQUIRE(online);
    const auto* offline = batch->robots[r].keyframeAt(last);
    REQUIRE(offline != nullptr);
    CHECK(std::hypot(online->T_map_robot.x - offline->T_map_robot.x, online->T_map_robot.y - offline->T_map_robot.y) < 2e-5);  // measured 3.6e-6: the online relative cost tolerance is 1e-6
    CHECK(relativeDifference(online->covariance, offline->covariance) < 1e-4);
  }
  const auto landmarks = smoother.landmarks();
  REQUIRE(landmarks.size() == batch->landmarks.size());
  for (std::size_t l = 0; l < landmarks.size(); ++l) {
    CHECK((landmarks[l].p_map - batch->landmarks[l].p_map).norm() < 2e-5);
    CHECK(relativeDifference(landmarks[l].covariance, batch->landmarks[l].covariance) < 1e-4);
  }
}

TEST_CASE("FixedLagSmoother: with the lag, noisy data stay close to the batch on the same window") {
  // Marginalized with its prior's linearization point fixed, the estimate at the end of a noisy
  // run is the batch's to a fraction of its sigma.
  const LagRun run = lagRun(false, 43, 12.0);
  const auto batch = comap::solveTrajectories(run.problem, lagOptions().trajectory);
  REQUIRE(batch);
  const auto smoother = replayed(run, lagOptions(), 1e300);
  CHECK(smoother.statistics().marginalizations > 5);
  for (std::size_t r = 0; r < 2; ++r) {
    const double last = run.problem.robots[r].frames.back().time;
    const auto online = smoother.poseAt(kLagNames[r], last);
    REQUIRE(online);
    const auto* offline = batch->robots[r].keyframeAt(last);
    REQUIRE(offline != nullptr);
    const double sigma = std::sqrt(offline->covariance.topLeftCorner<2, 2>().trace());
    CHECK(std::hypot(online->T_map_robot.x - offline->T_map_robot.x, online->T_map_robot.y - offline->T_map_robot.y) < 0.2 * sigma);
    CHECK(relativeDifference(online->covariance, offline->covariance) < 0.1);
  }
}

TEST_CASE("FixedLagSmoother: a bias pair unseen for bias_memory leaves the prior exactly, and memory with it") {
  // Marginalizing a variable leaves the others' marginals as they were: right after a retirement
  // the smoother that forgot the pair and the one that keeps every pair give the same poses and
  // covariances, to rounding. Later (the pair seen again, from its prior) they may differ.
  const LagRun run = lagRun(false, 29);
  auto keeping = lagOptions();
  keeping.bias_memory = std::numeric_limits<double>::infinity();
  auto forgetting = lagOptions();
  forgetting.bias_memory = 1.0;  // shorter than the lag: only the pairs no window keyframe uses
  auto all = *comap::FixedLagSmoother<double>::make(run.problem.known, kLagNames, keeping);
  auto recent = *comap::FixedLagSmoother<double>::make(run.problem.known, kLagNames, forgetting);
  int compared = 0;
  for (const auto& event : comap::trajectoryEvents(run.problem)) {
    const long before = recent.statistics().biases_retired;
    REQUIRE(comap::feedEvent(all, run.problem, event, kLagNames));
    REQUIRE(comap::feedEvent(recent, run.problem, event, kLagNames));
    if (recent.statistics().biases_retired == before || compared >= 3) continue;
    for (const auto& name : kLagNames) {
      const auto a = all.currentPose(name), b = recent.currentPose(name);
      if (!a || !b) continue;
      CHECK(std::hypot(a->T_map_robot.x - b->T_map_robot.x, a->T_map_robot.y - b->T_map_robot.y) < 1e-6);
      CHECK(relativeDifference(b->covariance, a->covariance) < 1e-6);
      ++compared;
    }
  }
  CHECK(compared >= 2);
  CHECK(recent.statistics().biases_retired > 0);
  CHECK(all.statistics().biases_retired == 0);
  CHECK(recent.statistics().prior_variables < all.statistics().prior_variables);
}

TEST_CASE("FixedLagSmoother: an answer at time t uses only what came before t") {
  const LagRun run = lagRun(false, 11);
  const auto events = comap::trajectoryEvents(run.problem);
  auto smoother = *comap::FixedLagSmoother<double>::make(run.problem.known, kLagNames, lagOptions());
  std::vector<std::pair<double, comap::TimedPose<double>>> answers;
  std::size_t next = 0;
  // Three times: early, in the middle and late in the run.
  for (const double t : {3.5, 8.5, 15.5}) {
    for (; next < events.size() && events[next].time <= t; ++next) REQUIRE(comap::feedEvent(smoother, run.problem, events[next], kLagNames));
    const auto now = smoother.poseAt("b", t);
    REQUIRE(now);
    answers.emplace_back(t, *now);
    // A copy fed what came after t, until t's keyframes are marginalized (past t + lag), leaves this
    // smoother's answer as it was.
    auto copy = smoother;
    for (std::size_t later = next; later < events.size() && events[later].time <= t + 2.0 * lagOptions().lag; ++later) {
      REQUIRE(comap::feedEvent(copy, run.problem, events[later], kLagNames));
    }
    REQUIRE(copy.statistics().marginalizations > smoother.statistics().marginalizations);
    const auto again = smoother.poseAt("b", t);
    REQUIRE(again);
    CHECK(again->T_map_robot.x == now->T_map_robot.x);
    CHECK(again->covariance == now->covariance);
    CHECK(copy.now() > smoother.now());
  }
  // A fresh smoother fed only the prefix up to t gives the answer the replay gave at t, bit for bit.
  for (const auto& [t, answer] : answers) {
    const auto fresh = replayed(run, lagOptions(), t).poseAt("b", t);
    REQUIRE(fresh);
    CHECK(fresh->T_map_robot.x == answer.T_map_robot.x);
    CHECK(fresh->T_map_robot.y == answer.T_map_robot.y);
    CHECK(fresh->T_map_robot.heading == answer.T_map_robot.heading);
    CHECK(fresh->covariance == answer.covariance);
  }
}

TEST_CASE("FixedLagSmoother: the current poses' errors match their covariances (NEES over 8 seeded runs)") {
  // Filtered estimates at every frame of both robots, 8 seeds x 2 robots x ~38 frames: the mean
  // NEES of 3 degrees of freedom has a standard error near 0.15 if the errors were independent.
  double sum = 0.0;
  int count = 0;
  comap::FixedLagOptions<double> options;  // white noise, no biases: the simulation's own model
  for (unsigned seed = 0; seed < 8; ++seed) {
    const LagRun run = lagRun(false, 100 + seed);
    auto smoother = *comap::FixedLagSmoother<double>::make(run.problem.known, kLagNames, options);
    const auto events = comap::trajectoryEvents(run.problem);
    std::size_t next = 0;
    std::vector<std::pair<double, std::size_t>> queries;
    for (std::size_t r = 0; r < 2; ++r) {
      for (std::size_t f = 4; f < run.runs[r].frames.size(); ++f) queries.emplace_back(run.runs[r].frames[f].time + 0.01, r);
    }
    std::sort(queries.begin(), queries.end());
    for (const auto& [t, r] : queries) {
      for (; next < events.size() && events[next].time <= t; ++next) REQUIRE(comap::feedEvent(smoother, run.problem, events[next], kLagNames));
      const auto estimate = smoother.poseAt(kLagNames[r], t);
      REQUIRE(estimate);
      const Pose2d truth = comap::test::truthAt(run.runs[r], t);
      const Eigen::Vector3d e(estimate->T_map_robot.x - truth.x, estimate->T_map_robot.y - truth.y,
                              comap::wrapAngle(estimate->T_map_robot.heading - truth.heading));
      sum += e.dot(estimate->covariance.ldlt().solve(e));
      ++count;
    }
  }
  const double mean = sum / count;
  MESSAGE("mean NEES " << mean << " over " << count);
  CHECK(mean > 2.0);  // the batch's band (trajectory solver test): a covariance 2x off in variance fails it
  CHECK(mean < 4.5);
}

TEST_CASE("FixedLagSmoother: a frame late within the lag is placed between its keyframes; one older than the lag is refused") {
  const LagRun run = lagRun(false, 21);
  auto in_order = replayed(run, lagOptions(), 12.0);
  // The same run with robot b's frame at about 10.75 s held back until 12 s.
  const auto& frames = run.problem.robots[1].frames;
  std::size_t late = 0;
  while (frames[late].time < 10.7) ++late;
  auto smoother = *comap::FixedLagSmoother<double>::make(run.problem.known, kLagNames, lagOptions());
  for (const auto& event : comap::trajectoryEvents(run.problem)) {
    if (event.time > 12.0) break;
    if (event.kind == comap::TrajectoryEvent::kFrame && event.robot == 1 && event.index == late) continue;
    REQUIRE(comap::feedEvent(smoother, run.problem, event, kLagNames));
  }
  const long used = smoother.statistics().frames_used;
  CHECK(smoother.addFrame("b", frames[late]));
  CHECK(smoother.statistics().frames_used == used + 1);
  CHECK(comap::test::errorOf(smoother.addFrame("b", frames[late])) == comap::Error::kTimeOrder);  // twice
  const auto placed = smoother.poseAt("b", 12.0), reference = in_order.poseAt("b", 12.0);
  REQUIRE(placed);
  REQUIRE(reference);
  CHECK(std::hypot(placed->T_map_robot.x - reference->T_map_robot.x, placed->T_map_robot.y - reference->T_map_robot.y) < 0.01);
  // A frame from before now - lag: its keyframes are in the prior already.
  CHECK(comap::test::errorOf(smoother.addFrame("b", frames[late - 6])) == comap::Error::kTooOld);
  CHECK(comap::test::errorOf(smoother.addSighting("a", "b", frames[late - 6].time, {1.0, 0.0}, Eigen::Matrix2d::Identity())) ==
        comap::Error::kTooOld);
  CHECK(smoother.statistics().frames_used == used + 1);
}

TEST_CASE("FixedLagSmoother: a robot that loses its odometry waits for a new fix, then is tracked again") {
  LagRun run = lagRun(false, 31);
  // Cut robot a's odometry between 8 and 9 s.
  std::vector<comap::Odometry<double>> kept;
  for (const auto& o : run.problem.robots[0].odometry.increments()) {
    if (o.t_end <= 8.0 || o.t_begin >= 9.0) kept.push_back(o);
  }
  run.problem.robots[0].odometry = *comap::OdometryChain<double>::make(kept);
  auto smoother = *comap::FixedLagSmoother<double>::make(run.problem.known, kLagNames, lagOptions());
  const auto events = comap::trajectoryEvents(run.problem);
  std::size_t next = 0;
  const auto feed_until = [&](double t) {
    for (; next < events.size() && events[next].time <= t; ++next) REQUIRE(comap::feedEvent(smoother, run.problem, events[next], kLagNames));
  };
  feed_until(7.9);
  CHECK(smoother.poseAt("a", 7.9));
  feed_until(9.1);
  CHECK(comap::test::errorOf(smoother.poseAt("a", 9.1)) == comap::Error::kRobotNotLocalized);
  CHECK(smoother.poseAt("b", 9.1));
  feed_until(12.0);
  const auto again = smoother.poseAt("a", 12.0);
  REQUIRE(again);
  const Pose2d truth = comap::test::truthAt(run.runs[0], 12.0);
  CHECK(std::hypot(again->T_map_robot.x - truth.x, again->T_map_robot.y - truth.y) < 0.1);
  CHECK(smoother.firstFixTime("a") < 1.0);
}

TEST_CASE_TEMPLATE("FixedLagSmoother: bad input is a named error and leaves the estimator as it was", Scalar, float, double) {
  comap::KnownLandmarks<Scalar> known;
  REQUIRE(known.add(1, {Scalar(0), Scalar(3)}));
  REQUIRE(known.add(2, {Scalar(3), Scalar(0)}));
  CHECK(comap::test::errorOf(comap::FixedLagSmoother<Scalar>::make(known, {})) == comap::Error::kEmptyInput);
  CHECK(comap::test::errorOf(comap::FixedLagSmoother<Scalar>::make(known, {"a", "a"})) == comap::Error::kDuplicateId);
  comap::FixedLagOptions<Scalar> bad;
  bad.lag = 0.0;
  CHECK(comap::test::errorOf(comap::FixedLagSmoother<Scalar>::make(known, {"a"}, bad)) == comap::Error::kTimeOrder);
  bad.lag = std::nan("");
  CHECK(comap::test::errorOf(comap::FixedLagSmoother<Scalar>::make(known, {"a"}, bad)) == comap::Error::kNonFiniteInput);
  bad = {};
  bad.bias_memory = 0.0;
  CHECK(comap::test::errorOf(comap::FixedLagSmoother<Scalar>::make(known, {"a"}, bad)) == comap::Error::kTimeOrder);
  bad.bias_memory = std::nan("");
  CHECK(comap::test::errorOf(comap::FixedLagSmoother<Scalar>::make(known, {"a"}, bad)) == comap::Error::kNonFiniteInput);
  bad.bias_memory = std::numeric_limits<double>::infinity();
  CHECK(comap::FixedLagSmoother<Scalar>::make(known, {"a"}, bad));
  auto smoother = *comap::FixedLagSmoother<Scalar>::make(known, {"a", "b"});
  comap::Odometry<Scalar> step;
  step.covariance = comap::Matrix3<Scalar>::Identity() * Scalar(1e-4);
  step.delta = {Scalar(0.05), Scalar(0), Scalar(0)};
  const auto drive = [&](int from, int to) {
    for (int k = from; k < to; ++k) {
      step.t_begin = 0.1 * k;
      step.t_end = 0.1 * (k + 1);
      REQUIRE(smoother.addOdometry("a", step));
    }
  };
  drive(0, 25);
  comap::ObservationFrame<Scalar> frame{1.0, {}};
  frame.observations.push_back(comap::Observation<Scalar>::fromPoint(1, {Scalar(-0.05), Scalar(3)}, Scalar(0.02)));
  frame.observations.push_back(comap::Observation<Scalar>::fromPoint(2, {Scalar(2.95), Scalar(0)}, Scalar(0.02)));
  REQUIRE(smoother.addFrame("a", frame));
  comap::ObservationFrame<Scalar> later{2.0, {}};
  later.observations.push_back(comap::Observation<Scalar>::fromPoint(1, {Scalar(-0.55), Scalar(3)}, Scalar(0.02)));
  later.observations.push_back(comap::Observation<Scalar>::fromPoint(2, {Scalar(2.45), Scalar(0)}, Scalar(0.02)));
  REQUIRE(smoother.addFrame("a", later));
  drive(25, 40);
  const auto before = smoother.currentPose("a");
  REQUIRE(before);
  const auto unchanged = [&] {
    const auto after = smoother.currentPose("a");
    REQUIRE(after);
    CHECK(after->T_map_robot.x == before->T_map_robot.x);
    CHECK(after->covariance == before->covariance);
    CHECK(after->time == before->time);
  };
  step.t_begin = 3.0;  // odometry going backwards
  step.t_end = 3.5;
  CHECK(comap::test::errorOf(smoother.addOdometry("a", step)) == comap::Error::kTimeOrder);
  step.t_begin = 4.0;
  step.t_end = std::nan("");
  CHECK(comap::test::errorOf(smoother.addOdometry("a", step)) == comap::Error::kNonFiniteInput);
  step.t_end = 4.1;
  CHECK(comap::test::errorOf(smoother.addOdometry("c", step)) == comap::Error::kUnknownRobot);
  CHECK(comap::test::errorOf(smoother.addOdometry("b", {0.0, 0.5, step.delta, step.covariance})) == comap::Error::kTooOld);
  frame.time = 1.5;  // older than now - lag (4 - 2)
  CHECK(comap::test::errorOf(smoother.addFrame("a", frame)) == comap::Error::kTooOld);
  frame.time = std::nan("");
  CHECK(comap::test::errorOf(smoother.addFrame("a", frame)) == comap::Error::kNonFiniteInput);
  CHECK(comap::test::errorOf(smoother.addFrame("a", later)) == comap::Error::kTimeOrder);  // a second frame at 2 s
  frame.time = 3.5;
  frame.observations[0].p_robot.x() = Scalar(std::nan(""));
  CHECK(comap::test::errorOf(smoother.addFrame("a", frame)) == comap::Error::kNonFiniteInput);
  CHECK(comap::test::errorOf(smoother.addSighting("a", "a", 3.5, {Scalar(1), Scalar(0)}, comap::Matrix2<Scalar>::Identity())) ==
        comap::Error::kInvalidId);
  CHECK(comap::test::errorOf(smoother.addSighting("a", "x", 3.5, {Scalar(1), Scalar(0)}, comap::Matrix2<Scalar>::Identity())) ==
        comap::Error::kUnknownRobot);
  CHECK(comap::test::errorOf(smoother.addSighting("a", "b", 3.5, {Scalar(1), Scalar(0)}, -comap::Matrix2<Scalar>::Identity())) ==
        comap::Error::kInvalidCovariance);
  CHECK(comap::test::errorOf(smoother.poseAt("a", std::nan(""))) == comap::Error::kNonFiniteInput);
  CHECK(comap::test::errorOf(smoother.poseAt("b", 3.0)) == comap::Error::kRobotNotLocalized);
  CHECK(comap::test::errorOf(smoother.poseAt("a", 0.5)) == comap::Error::kRobotNotLocalized);  // before its first fix
  CHECK(comap::test::errorOf(smoother.currentPose("b")) == comap::Error::kRobotNotLocalized);
  CHECK(comap::test::errorOf(smoother.whereIs("a", "a", 3.0)) == comap::Error::kInvalidId);
  // Past the odometry's end its last motion is held for max_extrapolation (1 s), no further.
  const auto held = smoother.poseAt("a", 4.5);
  REQUIRE(held);
  CHECK(double(held->T_map_robot.x) == doctest::Approx(double(before->T_map_robot.x) + 0.25).epsilon(1e-3));
  CHECK(comap::test::errorOf(smoother.poseAt("a", 5.5)) == comap::Error::kRobotNotLocalized);
  unchanged();
  // The pose itself: 3 known marks' worth of a fix, carried 3 s at 0.5 m/s.
  CHECK(before->time == doctest::Approx(4.0));
  CHECK(double(before->T_map_robot.x) == doctest::Approx(0.05 + 1.5).epsilon(1e-3));
}
}
