#include <comap/map/ekf_localizer.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "support/checks.hpp"
#include "support/error_checks.hpp"

using namespace comap;

namespace {

OdometryNoise<double> loopNoise() {
  OdometryNoise<double> noise = OdometryNoise<double>::zero();
  noise.alpha1 = 0.05;
  noise.alpha2 = 0.002;
  noise.alpha3 = 0.05;
  noise.alpha4 = 0.02;
  noise.lateral_per_forward = 0.01;
  noise.forward_floor = 1e-5;
  noise.lateral_floor = 1e-5;
  noise.turn_floor = 1e-5;
  return noise;
}

/// A simulated robot driving about a 2 m circle among 8 known landmarks on a 3.5 m circle: the
/// commands it logged (20 Hz), its true poses at the frames (every 0.5 s) and what it saw there
/// (range-bearing, sigma 5 cm and 0.02 rad, landmarks within 5 m).
template <typename Scalar> struct Loop {
  KnownLandmarks<Scalar> known;
  std::vector<VelocityCommand> commands;
  std::vector<ObservationFrame<Scalar>> frames;
  std::vector<Pose2d> truth;  ///< at each frame
  TimedPose<Scalar> start;
};

template <typename Scalar> Loop<Scalar> simulateLoop(unsigned seed, double duration) {
  Loop<Scalar> loop;
  std::vector<Vector2<double>> landmarks;
  for (int k = 0; k < 8; ++k) {
    const double angle = k * pi<double> / 4.0;
    landmarks.emplace_back(3.5 * std::cos(angle), 3.5 * std::sin(angle));
    REQUIRE(loop.known.add(k + 1, landmarks.back().cast<Scalar>()));
  }
  for (int k = 0; k * 0.05 < duration; ++k) {
    const double t = k * 0.05;
    loop.commands.push_back({t, 0.3, 0.15 + 0.1 * std::sin(0.5 * t)});
  }
  std::mt19937 rng(seed);
  std::normal_distribution<double> gaussian(0.0, 1.0);
  const OdometryNoise<double> noise = loopNoise();
  Pose2d pose{2.0, 0.0, pi<double> / 2.0};
  loop.start.time = 0.0;
  loop.start.T_map_robot = pose.cast<Scalar>();
  loop.start.covariance = Vector3<Scalar>(Scalar(1e-6), Scalar(1e-6), Scalar(1e-6)).asDiagonal();
  const double h = 0.01;
  const int steps_per_frame = 50;
  for (int k = 0; k * h < duration; ++k) {
    const auto& command = loop.commands[static_cast<std::size_t>(k / 5)];
    const double v = command.v, w = command.w, phi = w * h;
    Pose2d step{v / w * std::sin(phi), v / w * (1.0 - std::cos(phi)), phi};
    step.x += std::sqrt(noise.forwardDensity(v, w) * h) * gaussian(rng);
    step.y += std::sqrt(noise.lateralDensity(v) * h) * gaussian(rng);
    step.heading += std::sqrt(noise.turnDensity(v, w) * h) * gaussian(rng);
    pose = pose * step;
    if ((k + 1) % steps_per_frame == 0) {
      ObservationFrame<Scalar> frame;
      frame.time = (k + 1) * h;
      const Pose2d T_robot_map = pose.inverse();
      for (std::size_t j = 0; j < landmarks.size(); ++j) {
        const Vector2<double> p_robot = T_robot_map * landmarks[j];
        if (p_robot.norm() > 5.0) continue;
        const double range = p_robot.norm() + 0.05 * gaussian(rng);
        const double bearing = std::atan2(p_robot.y(), p_robot.x()) + 0.02 * gaussian(rng);
        frame.observations.push_back(Observation<Scalar>::fromRangeBearing(
            static_cast<LandmarkId>(j + 1), Scalar(range), Scalar(wrapAngle(bearing)), Scalar(0.05), Scalar(0.02)));
      }
      loop.frames.push_back(frame);
      loop.truth.push_back(pose);
    }
  }
  return loop;
}

template <typename Scalar> double nees(const TimedPose<Scalar>& estimate, const Pose2d& truth) {
  const Eigen::Vector3d e(double(estimate.T_map_robot.x) - truth.x, double(estimate.T_map_robot.y) - truth.y,
                          wrapAngle(double(estimate.T_map_robot.heading) - truth.heading));
  return e.dot(estimate.covariance.template cast<double>().ldlt().solve(e));
}

}  // namespace

TEST_SUITE("map/ekf_localizer") {

TEST_CASE_TEMPLATE("runEkf on a simulated loop among known landmarks: small errors, NEES near 3", Scalar, float, double) {
  double sum_nees = 0.0, sum_nees_dead_reckoning = 0.0, sum_squared_error = 0.0;
  int count = 0;
  for (const unsigned seed : {1u, 2u, 3u, 4u}) {
    const Loop<Scalar> loop = simulateLoop<Scalar>(seed, 40.0);
    std::vector<double> report_times;
    for (const auto& frame : loop.frames) report_times.push_back(frame.time);
    const auto noise = loopNoise().cast<Scalar>();
    const auto estimates = runEkf(loop.start, loop.commands, loop.frames, loop.known, noise, report_times);
    REQUIRE(estimates);
    REQUIRE(estimates->size() == loop.truth.size());
    const auto dead_reckoning = runEkf(loop.start, loop.commands, {}, loop.known, noise, report_times);
    REQUIRE(dead_reckoning);
    for (std::size_t k = 0; k < loop.truth.size(); ++k) {
      CHECK((*estimates)[k].time == report_times[k]);
      sum_nees += nees((*estimates)[k], loop.truth[k]);
      sum_nees_dead_reckoning += nees((*dead_reckoning)[k], loop.truth[k]);
      sum_squared_error += ((*estimates)[k].T_map_robot.translation().template cast<double>() - loop.truth[k].translation())
                               .squaredNorm();
      ++count;
    }
  }
  const double mean_nees = sum_nees / count, rmse = std::sqrt(sum_squared_error / count);
  const double mean_nees_dead_reckoning = sum_nees_dead_reckoning / count;
  CAPTURE(mean_nees);
  CAPTURE(mean_nees_dead_reckoning);
  CAPTURE(rmse);
  // 320 correlated NEES values from 4 runs (3.4 measured): a consistent filter lands inside [2, 4.5].
  CHECK(mean_nees > 2.0);
  CHECK(mean_nees < 4.5);
  // Dead reckoning alone: 4 random walks, each one strongly correlated sample; a covariance that
  // shrank with the command rate (the book's per-step form) would put it in the hundreds.
  CHECK(mean_nees_dead_reckoning > 0.7);
  CHECK(mean_nees_dead_reckoning < 7.0);
  CHECK(rmse < 0.05);
}

TEST_CASE_TEMPLATE("EkfLocalizer::update accepts a consistent observation, gates a gross outlier, ignores unknown ids",
                   Scalar, float, double) {
  KnownLandmarks<Scalar> known;
  REQUIRE(known.add(7, Vector2<Scalar>(Scalar(2), Scalar(0))));
  TimedPose<Scalar> start;
  start.time = 5.0;
  start.covariance = Vector3<Scalar>(Scalar(0.01), Scalar(0.01), Scalar(0.001)).asDiagonal();
  EkfLocalizer<Scalar> ekf(start, OdometryNoise<Scalar>{}, known);
  ObservationFrame<Scalar> frame;
  frame.time = 5.0;
  frame.observations = {Observation<Scalar>::fromPoint(7, Vector2<Scalar>(Scalar(1.95), Scalar(0.02)), Scalar(0.05)),
                        Observation<Scalar>::fromPoint(8, Vector2<Scalar>(Scalar(1), Scalar(1)), Scalar(0.05))};
  CHECK(ekf.update(frame) == 1);
  // Seen 5 cm nearer than the landmark: the robot moves forward, with a smaller x variance.
  CHECK(ekf.current().T_map_robot.x > Scalar(0.01));
  CHECK(ekf.current().covariance(0, 0) < Scalar(0.01));
  const TimedPose<Scalar> before = ekf.current();
  frame.observations = {Observation<Scalar>::fromPoint(7, Vector2<Scalar>(Scalar(0), Scalar(3)), Scalar(0.05))};
  CHECK(ekf.update(frame) == 0);
  CHECK(test::near(ekf.current().T_map_robot, before.T_map_robot, Scalar(0)));
  CHECK(ekf.current().covariance == before.covariance);
  frame.observations[0].covariance(0, 0) = std::numeric_limits<Scalar>::quiet_NaN();  // invalid: not used
  CHECK(ekf.update(frame) == 0);
  EkfOptions<Scalar> accept_all;
  accept_all.gate_probability = 1.0;
  EkfLocalizer<Scalar> ungated(start, OdometryNoise<Scalar>{}, known, accept_all);
  frame.observations = {Observation<Scalar>::fromPoint(7, Vector2<Scalar>(Scalar(0), Scalar(3)), Scalar(0.05))};
  CHECK(ungated.update(frame) == 1);
}

TEST_CASE("EkfLocalizer::predictTo composes mean and covariance with the odometry") {
  TimedPose<double> start;
  start.time = 1.0;
  start.T_map_robot = {1.0, 2.0, pi<double> / 2.0};
  start.covariance = Eigen::Vector3d(0.01, 0.02, 0.03).asDiagonal();
  const std::vector<VelocityCommand> commands = {{0.0, 0.5, 0.0}};
  OdometryNoise<double> noise = OdometryNoise<double>::zero();
  noise.alpha1 = 0.1;
  EkfLocalizer<double> ekf(start, noise, KnownLandmarks<double>{});
  REQUIRE(ekf.predictTo(commands, 3.0));
  CHECK(ekf.current().time == 3.0);
  CHECK(test::near(ekf.current().T_map_robot, Pose2d{1.0, 3.0, pi<double> / 2.0}, 1e-12));
  // Heading sigma carried 1 m forward along +y moves x: P_xx = 0.01 + 1^2 0.03; forward noise 0.1 0.25 2 along y.
  CHECK(ekf.current().covariance(0, 0) == doctest::Approx(0.04).epsilon(1e-9));
  CHECK(ekf.current().covariance(1, 1) == doctest::Approx(0.02 + 0.05).epsilon(1e-9));
  CHECK(ekf.current().covariance(0, 2) == doctest::Approx(-0.03).epsilon(1e-9));
  CHECK(test::errorOf(ekf.predictTo(commands, 2.0)) == Error::kTimeOrder);
  CHECK(test::errorOf(ekf.predictTo(commands, std::nan(""))) == Error::kNonFiniteInput);
  CHECK(ekf.predictTo(commands, 3.0));  // no time passes: no change
  CHECK(ekf.current().covariance(0, 0) == doctest::Approx(0.04).epsilon(1e-9));
}

TEST_CASE("runEkf is causal, skips report times before the start and names bad input") {
  const Loop<double> loop = simulateLoop<double>(9, 6.0);
  const auto noise = loopNoise();
  const std::vector<double> report_times = {-1.0, 0.5, 2.0, 2.2, 5.0};
  const auto all = runEkf(loop.start, loop.commands, loop.frames, loop.known, noise, report_times);
  REQUIRE(all);
  REQUIRE(all->size() == 4);
  CHECK((*all)[0].time == 0.5);
  std::vector<ObservationFrame<double>> up_to_2(loop.frames.begin(), loop.frames.begin() + 4);  // 0.5 .. 2.0 s
  const auto truncated = runEkf(loop.start, loop.commands, up_to_2, loop.known, noise, {2.0, 2.2});
  REQUIRE(truncated);
  CHECK(test::near((*truncated)[0].T_map_robot, (*all)[1].T_map_robot, 0.0));
  CHECK(test::near((*truncated)[1].T_map_robot, (*all)[2].T_map_robot, 0.0));
  SUBCASE("frames backwards") {
    auto frames = loop.frames;
    std::swap(frames[1], frames[2]);
    CHECK(test::errorOf(runEkf(loop.start, loop.commands, frames, loop.known, noise, report_times)) == Error::kTimeOrder);
  }
  SUBCASE("report times backwards") {
    CHECK(test::errorOf(runEkf(loop.start, loop.commands, loop.frames, loop.known, noise, {2.0, 1.0})) == Error::kTimeOrder);
  }
  SUBCASE("commands backwards, NaN") {
    auto commands = loop.commands;
    commands[3].time = commands[2].time;
    CHECK(test::errorOf(runEkf(loop.start, commands, loop.frames, loop.known, noise, report_times)) == Error::kTimeOrder);
    commands = loop.commands;
    commands[3].v = std::nan("");
    CHECK(test::errorOf(runEkf(loop.start, commands, loop.frames, loop.known, noise, report_times)) == Error::kNonFiniteInput);
  }
  SUBCASE("bad start and noise") {
    auto start = loop.start;
    start.covariance(0, 0) = -1.0;
    CHECK(test::errorOf(runEkf(start, loop.commands, loop.frames, loop.known, noise, report_times)) == Error::kInvalidCovariance);
    start = loop.start;
    start.T_map_robot.x = std::nan("");
    CHECK(test::errorOf(runEkf(start, loop.commands, loop.frames, loop.known, noise, report_times)) == Error::kNonFiniteInput);
    auto bad = noise;
    bad.alpha1 = -1.0;
    CHECK(test::errorOf(runEkf(loop.start, loop.commands, loop.frames, loop.known, bad, report_times)) == Error::kInvalidCovariance);
  }
}

}  // TEST_SUITE
