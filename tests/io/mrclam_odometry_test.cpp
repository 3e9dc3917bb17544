#include <comap/io/mrclam_odometry.hpp>

#include "support/error_checks.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <limits>
#include <random>
#include <vector>

using namespace comap;


TEST_SUITE("io/mrclam_odometry") {

TEST_CASE("mrclamVelocityCommands keeps the last of records at one time and names a robot whose times go backwards") {
  io::MrclamRobot robot;
  robot.subject = 3;
  robot.odometry = {{1.0, 0.1, 0.0}, {2.0, 0.2, 0.1}, {2.0, 0.2, 0.3}, {3.0, 0.0, 0.0}};
  const auto commands = mrclamVelocityCommands(robot);
  REQUIRE(commands);
  REQUIRE(commands->size() == 3);
  CHECK((*commands)[1].w == 0.3);
  CHECK(checkVelocityCommands(*commands));
  robot.odometry.push_back({2.5, 0.0, 0.0});
  const auto backwards = mrclamVelocityCommands(robot);
  CHECK(test::errorOf(backwards) == Error::kTimeOrder);
  REQUIRE(!backwards);
  CHECK(backwards.error().file == "Robot3_Odometry.dat");
  CHECK(backwards.error().message.find("robot 3, odometry record 5") != std::string::npos);
  robot.odometry.back() = {4.0, std::numeric_limits<double>::quiet_NaN(), 0.0};
  CHECK(test::errorOf(mrclamVelocityCommands(robot)) == Error::kNonFiniteInput);
}

TEST_CASE("interpolateGroundtruth: linear in position, shortest arc in heading, nothing outside or across gaps") {
  const std::vector<io::MrclamPose> groundtruth = {{10.0, 0.0, 0.0, 3.0}, {10.1, 1.0, 2.0, -3.0}, {11.0, 2.0, 2.0, 0.0}};
  const auto middle = io::interpolateGroundtruth(groundtruth, 10.05);
  REQUIRE(middle);
  CHECK(middle->x == doctest::Approx(0.5));
  CHECK(middle->y == doctest::Approx(1.0));
  // From 3 to -3 rad the short way is through pi: halfway is pi.
  CHECK(std::abs(wrapAngle(middle->heading - pi<double>)) < 1e-12);
  const auto at_sample = io::interpolateGroundtruth(groundtruth, 10.1);
  REQUIRE(at_sample);
  CHECK(at_sample->heading == -3.0);
  CHECK(!io::interpolateGroundtruth(groundtruth, 9.99));
  CHECK(!io::interpolateGroundtruth(groundtruth, 11.01));
  CHECK(!io::interpolateGroundtruth(groundtruth, 10.5));  // a 0.9 s gap
  CHECK(io::interpolateGroundtruth(groundtruth, 10.5, 1.0));
  CHECK(!io::interpolateGroundtruth(groundtruth, std::nan("")));
  CHECK(!io::interpolateGroundtruth({}, 10.0));
}

TEST_CASE("mrclamOdometrySamples and fitMrclamOdometryNoise on a small simulated robot") {
  io::MrclamDataset dataset;
  io::MrclamRobot robot;
  robot.subject = 1;
  for (int k = 0; k <= 600; ++k) robot.odometry.push_back({0.05 * k, 0.2, k % 200 < 100 ? 0.3 : -0.3});
  const auto commands = mrclamVelocityCommands(robot);
  REQUIRE(commands);
  // Groundtruth: the commands dead-reckoned, then a slowly growing error, at 50 Hz.
  for (int k = 0; k <= 1500; ++k) {
    const double t = 0.02 * k;
    const auto odometry = integrateVelocityCommands(*commands, -1.0, t, OdometryNoise<double>::zero());
    REQUIRE(odometry);
    robot.groundtruth.push_back({t, odometry->delta.x + 0.01 * std::sin(t), odometry->delta.y, odometry->delta.heading});
  }
  dataset.robots.push_back(robot);
  const auto samples = io::mrclamOdometrySamples(dataset, 1.0);
  REQUIRE(samples);
  CHECK(samples->size() == 30);  // [0, 30] s in 1 s windows, the last one ending with the record
  CHECK((*samples)[0].v == doctest::Approx(0.2));
  CHECK(io::fitMrclamOdometryNoise(dataset, 1.0));
  CHECK(test::errorOf(io::mrclamOdometrySamples(dataset, 0.0)) == Error::kTimeOrder);
  CHECK(test::errorOf(io::fitMrclamOdometryNoise(dataset, -1.0)) == Error::kTimeOrder);
  CHECK(test::errorOf(io::fitMrclamOdometryNoise(io::MrclamDataset{}, 1.0)) == Error::kEmptyInput);
}

TEST_CASE("fitMrclamCommandResponses finds a simulated robot's delay and scales; mrclamVelocityCommands carries them out") {
  io::MrclamDataset dataset;
  io::MrclamRobot robot;
  robot.subject = 1;
  for (int k = 0; k <= 120; ++k) robot.odometry.push_back({0.5 * k, 0.1 + 0.001 * (k % 7), 0.4 * std::sin(0.3 * k)});
  const auto logged = mrclamVelocityCommands(robot);
  REQUIRE(logged);
  // Groundtruth at 100 Hz: the commands carried out 0.2 s late at 0.9 and 0.8 of their speeds.
  const auto carried = respondedCommands(*logged, {0.2, 0.9, 0.8});
  REQUIRE(carried);
  for (int k = 0; k <= 6000; ++k) {
    const double t = 0.01 * k;
    const auto odometry = integrateVelocityCommands(*carried, -1.0, t, OdometryNoise<double>::zero());
    REQUIRE(odometry);
    robot.groundtruth.push_back({t, odometry->delta.x, odometry->delta.y, odometry->delta.heading});
  }
  dataset.robots.push_back(robot);
  io::MrclamRobot without_truth;  // left as logged
  without_truth.subject = 2;
  without_truth.odometry = robot.odometry;
  without_truth.has_groundtruth = false;
  dataset.robots.push_back(without_truth);
  io::MrclamRobot too_short = robot;  // 5 s of groundtruth: too few spans, left as logged
  too_short.subject = 3;
  too_short.groundtruth.resize(501);
  dataset.robots.push_back(too_short);
  const auto responses = io::fitMrclamCommandResponses(dataset);
  REQUIRE(responses);
  REQUIRE(responses->size() == 3);
  MESSAGE("fitted: delay " << (*responses)[0].delay << ", v " << (*responses)[0].v_scale << ", w " << (*responses)[0].w_scale);
  CHECK(std::abs((*responses)[0].delay - 0.2) <= 0.0051);  // the grid's step, 5 ms
  CHECK((*responses)[0].v_scale == doctest::Approx(0.9).epsilon(0.01).scale(0.0));
  CHECK((*responses)[0].w_scale == doctest::Approx(0.8).epsilon(0.01).scale(0.0));
  CHECK((*responses)[1].delay == 0.0);
  CHECK((*responses)[1].v_scale == 1.0);
  CHECK((*responses)[2].delay == 0.0);
  CHECK((*responses)[2].w_scale == 1.0);
  // Dead-reckoned as carried out, the odometry matches the groundtruth; as logged it does not.
  io::MrclamDataset first_only;
  first_only.robots = {dataset.robots[0]};
  const auto fitted = io::mrclamOdometrySamples(first_only, 1.0, *responses);
  const auto raw = io::mrclamOdometrySamples(first_only, 1.0);
  REQUIRE(fitted);
  REQUIRE(raw);
  double worst_fitted = 0.0, worst_raw = 0.0;
  for (const auto& sample : *fitted) worst_fitted = std::max(worst_fitted, odometrySampleError(sample).norm());
  for (const auto& sample : *raw) worst_raw = std::max(worst_raw, odometrySampleError(sample).norm());
  MESSAGE("largest 1 s error: " << worst_fitted << " carried out, " << worst_raw << " as logged");
  CHECK(worst_fitted < 0.1 * worst_raw);
  // A response that cannot be right names the robot.
  const auto bad = mrclamVelocityCommands(robot, {0.2, -1.0, 1.0});
  CHECK(test::errorOf(bad) == Error::kInvalidWeight);
  CHECK(bad.error().message.find("robot 1") != std::string::npos);
  CHECK(test::errorOf(io::fitMrclamCommandResponses(dataset, 0.0)) == Error::kTimeOrder);
  CHECK(test::errorOf(io::fitMrclamCommandResponses(dataset, 1e-9)) == Error::kTimeOrder);  // not 10^12 spans
  CHECK(test::errorOf(io::fitMrclamCommandResponses(dataset, std::nan(""))) == Error::kNonFiniteInput);
}

TEST_CASE("mrclamOdometryRepeats: a forward error that repeats as a first-order autoregression (phi = 0.5) gives n = 3") {
  // A robot commanded straight on at 0.2 m/s for 4000 s; in each 1 s window it travels 0.2 + e_k m,
  // e_k = 0.5 e_k-1 + sqrt(0.75) 0.01 w_k, and sideways a white 5 mm. Windows' errors correlate
  // as 0.5^k forward: n = 1 + 2 sum_k 0.5^k = 3; 1 for the lateral (white) and turn (none) errors.
  io::MrclamDataset dataset;
  io::MrclamRobot robot;
  robot.subject = 1;
  robot.odometry.push_back({0.0, 0.2, 0.0});
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  double x = 0.0, y = 0.0, e = 0.01 * normal(rng);
  for (int k = 0; k <= 4000; ++k) {
    robot.groundtruth.push_back({double(k), x, y, 0.0});
    e = 0.5 * e + std::sqrt(0.75) * 0.01 * normal(rng);
    x += 0.2 + e;
    y += 0.005 * normal(rng);
  }
  dataset.robots.push_back(robot);
  const auto repeats = io::mrclamOdometryRepeats(dataset, OdometryNoise<double>{});
  REQUIRE(repeats);
  MESSAGE("repeats " << repeats->transpose());
  CHECK((*repeats)(0) == doctest::Approx(3.0).epsilon(0.15));
  CHECK((*repeats)(1) > 0.8);  // white: Geyer's sequence stops where the correlations are noise
  CHECK((*repeats)(1) < 1.3);
  CHECK((*repeats)(2) == doctest::Approx(1.0));  // no turn error at all
  CHECK(test::errorOf(io::mrclamOdometryRepeats(dataset, OdometryNoise<double>{}, 0.0)) == Error::kTimeOrder);
  CHECK(test::errorOf(io::mrclamOdometryRepeats(dataset, OdometryNoise<double>{}, 1.0, std::nan(""))) == Error::kNonFiniteInput);
  CHECK(test::errorOf(io::mrclamOdometryRepeats(dataset, OdometryNoise<double>{}, 1e-4)) == Error::kTimeOrder);
  CHECK(test::errorOf(io::mrclamOdometryRepeats(dataset, OdometryNoise<double>{}, 1.0, 1e5)) == Error::kTimeOrder);
  // Too short to measure: white.
  dataset.robots[0].groundtruth.resize(20);
  CHECK(*io::mrclamOdometryRepeats(dataset, OdometryNoise<double>{}) == Vector3<double>::Ones());
}

}  // TEST_SUITE
