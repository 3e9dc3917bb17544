#include <comap/adapters/naoqi_scanner.hpp>
#include <comap/core/odometry_chain.hpp>

#include "support/error_checks.hpp"
#include "support/fake_naoqi_value.hpp"
#include "support/geometry_oracles.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <functional>
#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using comap::Error;
using comap::test::FakeValue;
using comap::test::landmarkValue;
using comap::test::markInfo;
using comap::test::realShapeInfo;

std::string number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%g", value);
  return buffer;
}

/// ALMemory + ALLandMarkDetection stand-in: records calls, keeps the callback it is given.
struct FakeMemory {
  using Value = FakeValue;
  std::vector<std::string>* log = nullptr;
  std::function<void(const Value&)> on_value;
  bool throw_on_subscribe = false;
  std::vector<FakeValue> deliver_on_unsubscribe;

  void subscribe(const std::string& subscriber, int period_ms, float precision, std::function<void(const Value&)> callback) {
    log->push_back("subscribe " + subscriber + " " + std::to_string(period_ms) + " " + number(precision));
    if (throw_on_subscribe) throw std::runtime_error("ALLandMarkDetection is not running");
    on_value = std::move(callback);
  }
  void unsubscribe(const std::string& subscriber) {
    log->push_back("unsubscribe " + subscriber);
    for (const auto& value : deliver_on_unsubscribe) on_value(value);  // late values, as the SDK may send
  }
};

/// ALMotion stand-in: records calls; during move n it delivers script[n] to the memory's callback
/// (only while subscribed, as the detector runs only then); can throw on one move. Its n-th
/// getRobotPosition answers robot_positions[n] ({0, 0, 0} beyond them); it can throw on one.
struct FakeMotion {
  std::vector<std::string>* log = nullptr;
  FakeMemory* memory = nullptr;
  float head_yaw = 0.3f;
  std::vector<std::vector<FakeValue>> script;  // index: move number (0 pitch, 1 yaw setup, 2.. sweeps)
  int throw_on_move = -1;
  std::vector<float> camera_transform = {0, -1, 0, 0.05f, 1, 0, 0, 0, 0, 0, 1, 0.5f, 0, 0, 0, 1};
  int moves = 0;
  std::vector<std::vector<float>> robot_positions;
  int throw_on_position = -1;
  int positions = 0;

  void setStiffnesses(const std::string& names, float stiffness) {
    log->push_back("setStiffnesses " + names + " " + number(stiffness));
  }
  void angleInterpolation(const std::string& joint, float angle, float seconds, bool absolute) {
    log->push_back("angleInterpolation " + joint + " " + number(angle) + " " + number(seconds) +
                   (absolute ? " absolute" : " relative"));
    const int move = moves++;
    if (move == throw_on_move) throw std::runtime_error("HeadYaw: joint overheated");
    if (move < static_cast<int>(script.size()) && memory->on_value) {
      for (const auto& value : script[static_cast<std::size_t>(move)]) memory->on_value(value);
    }
  }
  std::vector<float> getAngles(const std::string& joint, bool use_sensors) {
    log->push_back("getAngles " + joint + (use_sensors ? " sensors" : " commands"));
    return {head_yaw};
  }
  std::vector<float> getTransform(const std::string& name, int space, bool use_sensors) {
    log->push_back("getTransform " + name + " " + std::to_string(space) + (use_sensors ? " sensors" : " commands"));
    return camera_transform;
  }
  std::vector<float> getRobotPosition(bool use_sensors) {
    log->push_back(std::string("getRobotPosition") + (use_sensors ? " sensors" : " commands"));
    const int reading = positions++;
    if (reading == throw_on_position) throw std::runtime_error("ALMotion: no robot position");
    if (reading < static_cast<int>(robot_positions.size())) return robot_positions[static_cast<std::size_t>(reading)];
    return {0.0f, 0.0f, 0.0f};
  }
};

struct Robot {
  std::vector<std::string> log;
  FakeMemory memory;
  FakeMotion motion;
  Robot() {
    memory.log = &log;
    motion.log = &log;
    motion.memory = &memory;
  }
};

template <typename Scalar> comap::naoqi::HeadSweepOptions<Scalar> studyOptions() {
  comap::naoqi::HeadSweepOptions<Scalar> options;
  options.mark_diameter = Scalar(0.155);
  return options;
}

std::vector<std::string> move(const std::string& joint, const std::string& angle, const std::string& seconds) {
  return {"setStiffnesses Head 1", "angleInterpolation " + joint + " " + angle + " " + seconds + " absolute",
          "setStiffnesses Head 0"};
}

std::vector<std::string> concat(std::initializer_list<std::vector<std::string>> parts) {
  std::vector<std::string> all;
  for (const auto& part : parts) all.insert(all.end(), part.begin(), part.end());
  return all;
}

FakeValue mark85() { return markInfo({1, 0.3, 0.05, 0.08, 0.08, 0.0}, 85); }

/// The scanner's odometry read, as FakeMotion logs it: getRobotPosition(false).
std::vector<std::string> scannerOdometryRead() { return {"getRobotPosition commands"}; }

/// A fake clock: logs "clock <t>" and answers start, start + step, ... (or start forever, step 0).
struct ScannerOdometryClock {
  std::vector<std::string>* log = nullptr;
  double next = 100.0;
  double step = 1.0;
  double operator()() {
    const double now = next;
    next += step;
    log->push_back("clock " + number(now));
    return now;
  }
};

template <typename Scalar> comap::naoqi::OdometryReading<Scalar> scannerOdometryAt(double time, double x, double y,
                                                                                   double heading) {
  return {time, comap::Pose2<Scalar>{Scalar(x), Scalar(y), Scalar(heading)}};
}

}  // namespace

TEST_SUITE("adapters/naoqi_scanner") {
TEST_CASE_TEMPLATE("scanHeadSweeps makes the study moves in order with the head nearer the left", Scalar, float, double) {
  Robot robot;
  robot.motion.head_yaw = 0.3f;
  const auto report = comap::naoqi::scanHeadSweeps(robot.motion, robot.memory, studyOptions<Scalar>());
  REQUIRE(report);
  const auto expected = concat({move("HeadPitch", "0", "0.5"), {"getAngles HeadYaw sensors"},
                                move("HeadYaw", "1.57", "1.5"), {"subscribe comap 100 0"}, scannerOdometryRead(),
                                move("HeadYaw", "-1.57", "10"), scannerOdometryRead(), move("HeadYaw", "1.57", "10"),
                                scannerOdometryRead(), move("HeadYaw", "-1.57", "10"), scannerOdometryRead(),
                                {"unsubscribe comap"}});
  CHECK(robot.log == expected);
  CHECK(report->sweeps.size() == 3);
  CHECK(report->num_values == 0);
  CHECK(report->odometry.size() == 4);
  CHECK(report->sweep_times.size() == 3);
}

TEST_CASE_TEMPLATE("scanHeadSweeps starts at the right extreme when the head is turned right", Scalar, float, double) {
  Robot robot;
  robot.motion.head_yaw = -0.2f;
  auto options = studyOptions<Scalar>();
  options.num_sweeps = 2;
  options.sweep_seconds = Scalar(12.5);
  options.subscriber = "bluenao_scan";
  options.period_ms = 250;
  const auto report = comap::naoqi::scanHeadSweeps(robot.motion, robot.memory, options);
  REQUIRE(report);
  const auto expected = concat({move("HeadPitch", "0", "0.5"), {"getAngles HeadYaw sensors"},
                                move("HeadYaw", "-1.57", "1.5"), {"subscribe bluenao_scan 250 0"},
                                scannerOdometryRead(), move("HeadYaw", "1.57", "12.5"), scannerOdometryRead(),
                                move("HeadYaw", "-1.57", "12.5"), scannerOdometryRead(), {"unsubscribe bluenao_scan"}});
  CHECK(robot.log == expected);
  CHECK(report->sweeps.size() == 2);
}

TEST_CASE_TEMPLATE("scanHeadSweeps records per sweep with the study rules and fuseSweeps keeps marks seen in all", Scalar,
                   float, double) {
  const Scalar tol = comap::test::pick<Scalar>(2e-6, 1e-13);
  Robot robot;
  const FakeValue real = comap::test::realRobotValue();
  const FakeValue both = landmarkValue({markInfo(realShapeInfo(), 64), mark85()});
  const FakeValue no_mark = landmarkValue({markInfo(realShapeInfo(), 0)});
  const FakeValue broken = landmarkValue({markInfo({1, 0.1}, 64)});
  robot.motion.script = {{real}, {real}, {real, real, both}, {both, FakeValue::list({}), no_mark}, {real, broken}};
  robot.memory.deliver_on_unsubscribe = {both};
  const auto report = comap::naoqi::scanHeadSweeps(robot.motion, robot.memory, studyOptions<Scalar>());
  REQUIRE(report);
  // moves 0 and 1 happen before the subscription: their values never arrive
  REQUIRE(report->sweeps.size() == 3);
  CHECK(report->sweeps[0].size() == 2);  // 64, 85 (64 repeated twice)
  CHECK(report->sweeps[1].size() == 2);  // 64, 85
  CHECK(report->sweeps[2].size() == 1);  // 64
  CHECK(report->num_values == 8);
  CHECK(report->num_empty == 1);
  CHECK(report->num_recorded == 5);
  CHECK(report->num_ignored_repeat == 2);  // sweep 1: the second real value's 64 and both's 64
  CHECK(report->num_ignored_no_mark == 1);
  CHECK(report->num_ignored_invalid == 0);
  CHECK(report->num_rejected == 1);
  CHECK(report->num_outside_sweeps == 1);  // the value delivered while unsubscribing
  REQUIRE(report->errors.size() == 1);
  CHECK((report->errors[0].error == Error::kMalformedInput));  // not decomposed: doctest cannot print Error
  CHECK(report->errors[0].message == "LandmarkDetected[1][0][0]: expected 6 numbers, got 2");

  const auto fused = comap::fuseSweeps(report->sweeps);
  REQUIRE(fused);
  REQUIRE(fused->size() == 1);  // 85 was missed in the third sweep: the study drops it
  const auto& mark = (*fused)[0];
  CHECK(mark.observation.id == 64);
  CHECK(mark.num_sweeps == 3);
  // the chain worked by hand in naoqi_convert_test.cpp, 0.155 m marks
  CHECK(mark.observation.p_robot.x() == doctest::Approx(1.1354747149388489).epsilon(tol));
  CHECK(mark.observation.p_robot.y() == doctest::Approx(0.3522677656903851).epsilon(tol));
  // a value delivered after the scan returned finds the shared state alive and is ignored
  robot.memory.on_value(real);
}

TEST_CASE_TEMPLATE("scanHeadSweeps asks getTransform for values in the 1.x layout", Scalar, float, double) {
  Robot robot;
  const FakeValue old = {FakeValue{1507108853, 0}, FakeValue{markInfo({0, 0.0, 0.0, 0.1262, 0.1262, 0.0}, 107)}};
  robot.motion.script = {{}, {}, {old}};
  auto options = studyOptions<Scalar>();
  options.num_sweeps = 1;
  const auto report = comap::naoqi::scanHeadSweeps(robot.motion, robot.memory, options);
  REQUIRE(report);
  CHECK(std::count(robot.log.begin(), robot.log.end(), "getTransform CameraTop 2 sensors") == 1);
  REQUIRE(report->sweeps.size() == 1);
  REQUIRE(report->sweeps[0].size() == 1);
  // camera turned 90 deg left, 0.05 m ahead: the mark straight ahead of it is d to the robot's left
  const Scalar d = *comap::distanceFromAngularSize(Scalar(0.155), Scalar(0.1262));
  const Scalar tol = comap::test::pick<Scalar>(2e-6, 1e-7);  // the transform is float data
  CHECK(report->sweeps[0][0].p_robot.x() == doctest::Approx(0.05).epsilon(tol));
  CHECK(report->sweeps[0][0].p_robot.y() == doctest::Approx(d).epsilon(tol));

  SUBCASE("a getTransform that is not a rigid motion rejects the value") {
    Robot bad;
    bad.motion.camera_transform = std::vector<float>(12, 0.0f);
    bad.motion.script = {{}, {}, {old}};
    const auto rejected = comap::naoqi::scanHeadSweeps(bad.motion, bad.memory, options);
    REQUIRE(rejected);
    CHECK(rejected->sweeps[0].empty());
    REQUIRE(rejected->errors.size() == 1);
    CHECK(rejected->errors[0].message == "getTransform: expected 16 numbers, got 12");
  }
}

TEST_CASE_TEMPLATE("scanHeadSweeps releases stiffness and subscription when a move throws", Scalar, float, double) {
  Robot robot;
  robot.motion.throw_on_move = 3;  // the second sweep
  CHECK_THROWS_AS(static_cast<void>(comap::naoqi::scanHeadSweeps(robot.motion, robot.memory, studyOptions<Scalar>())),
                  std::runtime_error);
  const auto expected = concat({move("HeadPitch", "0", "0.5"), {"getAngles HeadYaw sensors"},
                                move("HeadYaw", "1.57", "1.5"), {"subscribe comap 100 0"}, scannerOdometryRead(),
                                move("HeadYaw", "-1.57", "10"), scannerOdometryRead(), move("HeadYaw", "1.57", "10"),
                                {"unsubscribe comap"}});
  CHECK(robot.log == expected);
  robot.memory.on_value(comap::test::realRobotValue());  // late value after the throw: ignored, no crash
}

TEST_CASE_TEMPLATE("scanHeadSweeps does not unsubscribe a subscription that failed", Scalar, float, double) {
  Robot robot;
  robot.memory.throw_on_subscribe = true;
  CHECK_THROWS_AS(static_cast<void>(comap::naoqi::scanHeadSweeps(robot.motion, robot.memory, studyOptions<Scalar>())),
                  std::runtime_error);
  CHECK(robot.log.back() == "subscribe comap 100 0");
  CHECK(std::count(robot.log.begin(), robot.log.end(), "unsubscribe comap") == 0);
}

TEST_CASE_TEMPLATE("scanHeadSweeps rejects bad options before moving the head", Scalar, float, double) {
  Robot robot;
  SUBCASE("kInvalidSize") {
    auto options = studyOptions<Scalar>();
    options.mark_diameter = Scalar(0);
    CHECK(comap::test::errorOf(comap::naoqi::scanHeadSweeps(robot.motion, robot.memory, options)) == Error::kInvalidSize);
  }
  SUBCASE("kEmptyInput") {
    auto options = studyOptions<Scalar>();
    options.num_sweeps = 0;
    CHECK(comap::test::errorOf(comap::naoqi::scanHeadSweeps(robot.motion, robot.memory, options)) == Error::kEmptyInput);
  }
  SUBCASE("kNonFiniteInput") {
    auto options = studyOptions<Scalar>();
    options.sweep_seconds = std::numeric_limits<Scalar>::quiet_NaN();
    CHECK(comap::test::errorOf(comap::naoqi::scanHeadSweeps(robot.motion, robot.memory, options)) ==
          Error::kNonFiniteInput);
    options.sweep_seconds = Scalar(10);
    options.yaw_extreme = Scalar(-1.57);
    CHECK(comap::test::errorOf(comap::naoqi::scanHeadSweeps(robot.motion, robot.memory, options)) ==
          Error::kNonFiniteInput);
  }
  CHECK(robot.log.empty());
}

TEST_CASE_TEMPLATE("scanHeadSweeps reads the odometry before the first sweep and after each, on the clock", Scalar,
                   float, double) {
  Robot robot;
  ScannerOdometryClock clock{&robot.log};
  robot.motion.robot_positions = {{1.0f, 2.0f, 0.0f}, {1.5f, 2.0f, 0.5f}, {2.0f, 2.5f, 1.0f}};
  auto options = studyOptions<Scalar>();
  options.num_sweeps = 2;
  options.clock = std::ref(clock);
  const auto report = comap::naoqi::scanHeadSweeps(robot.motion, robot.memory, options);
  REQUIRE(report);
  // reading: clock then getRobotPosition(false); sweep: clock, move, clock
  const auto expected = concat({move("HeadPitch", "0", "0.5"), {"getAngles HeadYaw sensors"},
                                move("HeadYaw", "1.57", "1.5"), {"subscribe comap 100 0"},
                                {"clock 100"}, scannerOdometryRead(),
                                {"clock 101"}, move("HeadYaw", "-1.57", "10"), {"clock 102"},
                                {"clock 103"}, scannerOdometryRead(),
                                {"clock 104"}, move("HeadYaw", "1.57", "10"), {"clock 105"},
                                {"clock 106"}, scannerOdometryRead(), {"unsubscribe comap"}});
  CHECK(robot.log == expected);
  REQUIRE(report->odometry.size() == 3);  // num_sweeps + 1
  const double times[] = {100.0, 103.0, 106.0};
  const double headings[] = {0.0, 0.5, 1.0};
  for (std::size_t k = 0; k < 3; ++k) {
    CHECK(report->odometry[k].time == times[k]);
    CHECK(report->odometry[k].T_odom_robot.heading == Scalar(static_cast<float>(headings[k])));
  }
  CHECK(report->odometry[2].T_odom_robot.x == Scalar(2.0));
  CHECK(report->odometry[2].T_odom_robot.y == Scalar(2.5));
  REQUIRE(report->sweep_times.size() == 2);
  CHECK(report->sweep_times[0].t_begin == 101.0);
  CHECK(report->sweep_times[0].t_end == 102.0);
  CHECK(report->sweep_times[1].t_begin == 104.0);
  CHECK(report->sweep_times[1].t_end == 105.0);
  CHECK(report->num_rejected == 0);
}

TEST_CASE_TEMPLATE("a walking NAO's readings give the relative poses as odometry increments", Scalar, float, double) {
  const double half_pi = 1.5707963267948966;
  const double tol = 1e-6;  // the readings are float data, in float or double
  Robot robot;
  ScannerOdometryClock clock{&robot.log, 10.0, 2.5};
  // (1, 2, 0) -> (1.5, 2, pi/2): 0.5 m ahead of the first pose, turned a quarter left;
  // -> (1.5, 3, 3pi/4): 1 m world +y is 1 m straight ahead when facing +y, then 45 deg left;
  // -> (0.5, 3, 3pi/4): 1 m world -x, facing 3pi/4: R^T (-1, 0) = (sqrt(1/2), sqrt(1/2)), no turn.
  robot.motion.robot_positions = {{1.0f, 2.0f, 0.0f},
                                  {1.5f, 2.0f, static_cast<float>(half_pi)},
                                  {1.5f, 3.0f, static_cast<float>(1.5 * half_pi)},
                                  {0.5f, 3.0f, static_cast<float>(1.5 * half_pi)}};
  auto options = studyOptions<Scalar>();
  options.clock = std::ref(clock);
  const auto report = comap::naoqi::scanHeadSweeps(robot.motion, robot.memory, options);
  REQUIRE(report);
  REQUIRE(report->odometry.size() == 4);
  const auto increments = comap::naoqi::odometryFromReadings(report->odometry,
                                                             comap::OdometryPoseNoise<Scalar>::walkingNao());
  REQUIRE(increments);
  REQUIRE(increments->size() == 3);
  const double expected[3][3] = {{0.5, 0.0, half_pi}, {1.0, 0.0, 0.5 * half_pi}, {std::sqrt(0.5), std::sqrt(0.5), 0.0}};
  for (std::size_t k = 0; k < 3; ++k) {
    const auto& increment = (*increments)[k];
    CAPTURE(k);
    CHECK(increment.t_begin == report->odometry[k].time);
    CHECK(increment.t_end == report->odometry[k + 1].time);
    CHECK(increment.t_end - increment.t_begin == 7.5);  // a reading, then a sweep's two clock calls
    CHECK(increment.delta.x == doctest::Approx(expected[k][0]).epsilon(tol));
    CHECK(increment.delta.y == doctest::Approx(expected[k][1]).epsilon(tol));
    CHECK(increment.delta.heading == doctest::Approx(expected[k][2]).epsilon(tol));
    // the same by Pose2 composition: T_odom_k^-1 T_odom_k+1
    const auto oracle = report->odometry[k].T_odom_robot.inverse() * report->odometry[k + 1].T_odom_robot;
    const double same = comap::test::pick<Scalar>(1e-6, 1e-12);
    CHECK(increment.delta.x == doctest::Approx(oracle.x).epsilon(same));
    CHECK(increment.delta.y == doctest::Approx(oracle.y).epsilon(same));
    CHECK(increment.delta.heading == doctest::Approx(oracle.heading).epsilon(same));
  }
  // they chain: the motion over the whole scan is the first to the last reading
  const auto chain = comap::OdometryChain<Scalar>::make(*increments);
  REQUIRE(chain);
  CHECK(chain->increments().size() == 3);
}

TEST_CASE_TEMPLATE("a malformed getRobotPosition reading is counted and left out, not a crash", Scalar, float, double) {
  Robot robot;
  ScannerOdometryClock clock{&robot.log};
  robot.motion.robot_positions = {{1.0f, 2.0f, 0.0f},
                                  {1.0f, 2.0f},
                                  {std::numeric_limits<float>::quiet_NaN(), 2.0f, 0.0f},
                                  {1.0f, 2.0f, 0.25f}};
  auto options = studyOptions<Scalar>();
  options.clock = std::ref(clock);
  const auto report = comap::naoqi::scanHeadSweeps(robot.motion, robot.memory, options);
  REQUIRE(report);
  CHECK(report->sweeps.size() == 3);
  CHECK(report->sweep_times.size() == 3);
  REQUIRE(report->odometry.size() == 2);  // the first and the last
  CHECK(report->odometry[0].time == 100.0);
  CHECK(report->odometry[1].time == 109.0);
  CHECK(report->num_rejected == 2);
  REQUIRE(report->errors.size() == 2);
  CHECK((report->errors[0].error == Error::kMalformedInput));
  CHECK(report->errors[0].message == "getRobotPosition: expected 3 numbers, got 2");
  CHECK((report->errors[1].error == Error::kNonFiniteInput));
  CHECK(report->errors[1].message == "getRobotPosition[0]: not finite (nan)");
  const auto increments = comap::naoqi::odometryFromReadings(report->odometry, comap::OdometryPoseNoise<Scalar>());
  REQUIRE(increments);
  REQUIRE(increments->size() == 1);  // across the gap the rejected readings leave
  CHECK((*increments)[0].delta.heading == doctest::Approx(0.25));

  SUBCASE("odometryReading names the bad element and wraps the heading") {
    const float inf = std::numeric_limits<float>::infinity();
    const auto infinite = comap::naoqi::odometryReading<Scalar>(1.0, std::vector<float>{0.0f, 0.0f, inf});
    CHECK(comap::test::errorOf(infinite) == Error::kNonFiniteInput);
    CHECK(infinite.error().message == "getRobotPosition[2]: not finite (inf)");
    CHECK(comap::test::errorOf(comap::naoqi::odometryReading<Scalar>(1.0, std::vector<float>{})) ==
          Error::kMalformedInput);
    const auto wrapped = comap::naoqi::odometryReading<Scalar>(1.0, std::vector<float>{0.0f, 0.0f, 4.0f});
    REQUIRE(wrapped);
    CHECK(wrapped->T_odom_robot.heading == doctest::Approx(4.0 - 2.0 * 3.141592653589793).epsilon(1e-6));
  }
}

TEST_CASE_TEMPLATE("odometryFromReadings: kTimeOrder when time does not increase, nothing from fewer than 2", Scalar,
                   float, double) {
  const comap::OdometryPoseNoise<Scalar> noise;
  SUBCASE("a clock that stands still, through the scanner") {
    Robot robot;
    ScannerOdometryClock clock{&robot.log, 5.0, 0.0};
    auto options = studyOptions<Scalar>();
    options.clock = std::ref(clock);
    const auto report = comap::naoqi::scanHeadSweeps(robot.motion, robot.memory, options);
    REQUIRE(report);
    REQUIRE(report->odometry.size() == 4);
    CHECK(comap::test::errorOf(comap::naoqi::odometryFromReadings(report->odometry, noise)) == Error::kTimeOrder);
  }
  SUBCASE("time going backwards") {
    const std::vector<comap::naoqi::OdometryReading<Scalar>> readings = {
        scannerOdometryAt<Scalar>(1.0, 0, 0, 0), scannerOdometryAt<Scalar>(2.0, 1, 0, 0),
        scannerOdometryAt<Scalar>(1.5, 2, 0, 0)};
    CHECK(comap::test::errorOf(comap::naoqi::odometryFromReadings(readings, noise)) == Error::kTimeOrder);
  }
  SUBCASE("a NaN time") {
    const std::vector<comap::naoqi::OdometryReading<Scalar>> readings = {
        scannerOdometryAt<Scalar>(1.0, 0, 0, 0),
        scannerOdometryAt<Scalar>(std::numeric_limits<double>::quiet_NaN(), 1, 0, 0)};
    CHECK(comap::test::errorOf(comap::naoqi::odometryFromReadings(readings, noise)) == Error::kNonFiniteInput);
  }
  SUBCASE("0 or 1 readings: no increment") {
    const auto none = comap::naoqi::odometryFromReadings(std::vector<comap::naoqi::OdometryReading<Scalar>>{}, noise);
    REQUIRE(none);
    CHECK(none->empty());
    const auto one = comap::naoqi::odometryFromReadings(
        std::vector<comap::naoqi::OdometryReading<Scalar>>{scannerOdometryAt<Scalar>(1.0, 0, 0, 0)}, noise);
    REQUIRE(one);
    CHECK(one->empty());
  }
  SUBCASE("a negative noise field, whatever the readings") {
    comap::OdometryPoseNoise<Scalar> negative;
    negative.alpha3 = Scalar(-1);
    CHECK(comap::test::errorOf(comap::naoqi::odometryFromReadings(
              std::vector<comap::naoqi::OdometryReading<Scalar>>{}, negative)) == Error::kInvalidCovariance);
  }
}

TEST_CASE_TEMPLATE("scanHeadSweeps releases the subscription when getRobotPosition throws", Scalar, float, double) {
  Robot robot;
  robot.motion.throw_on_position = 1;  // after the first sweep
  CHECK_THROWS_AS(static_cast<void>(comap::naoqi::scanHeadSweeps(robot.motion, robot.memory, studyOptions<Scalar>())),
                  std::runtime_error);
  const auto expected = concat({move("HeadPitch", "0", "0.5"), {"getAngles HeadYaw sensors"},
                                move("HeadYaw", "1.57", "1.5"), {"subscribe comap 100 0"}, scannerOdometryRead(),
                                move("HeadYaw", "-1.57", "10"), scannerOdometryRead(), {"unsubscribe comap"}});
  CHECK(robot.log == expected);
  robot.memory.on_value(comap::test::realRobotValue());  // late value: ignored, no crash
}

TEST_CASE_TEMPLATE("scanHeadSweeps uses the steady clock when the clock is empty", Scalar, float, double) {
  Robot robot;
  auto options = studyOptions<Scalar>();
  options.clock = nullptr;
  const auto report = comap::naoqi::scanHeadSweeps(robot.motion, robot.memory, options);
  REQUIRE(report);
  REQUIRE(report->odometry.size() == 4);
  REQUIRE(report->sweep_times.size() == 3);
  for (std::size_t k = 0; k < 3; ++k) {
    CHECK(report->odometry[k].time <= report->sweep_times[k].t_begin);
    CHECK(report->sweep_times[k].t_begin <= report->sweep_times[k].t_end);
    CHECK(report->sweep_times[k].t_end <= report->odometry[k + 1].time);
  }
}
}
