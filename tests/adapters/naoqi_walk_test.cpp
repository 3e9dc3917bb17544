#include <comap/adapters/naoqi_walk.hpp>
#include <comap/core/angles.hpp>
#include <comap/core/odometry.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/robot_moves.hpp>
#include <comap/core/types.hpp>

#include "support/error_checks.hpp"
#include "support/geometry_oracles.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <initializer_list>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using comap::Error;
using comap::RobotMove;

std::string walkNumber(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%g", value);
  return buffer;
}

/// ALMotion stand-in without wakeUp(): logs every call; its odometry integrates the moves it is
/// sent, pose = pose * (x, y, theta), from `pose` (half of a move that throws). Its n-th
/// getRobotPosition answers `readings[n]` when given there (non-empty), else the pose, as float.
struct WalkFakeMotion {
  std::vector<std::string> log;
  comap::Pose2d pose;
  int throw_on_move = -1;      ///< index of the moveTo() that throws
  int throw_on_position = -1;  ///< index of the getRobotPosition() that throws
  std::vector<std::vector<float>> readings;
  int moves = 0;
  int positions = 0;

  void moveTo(float x, float y, float theta) {
    log.push_back("moveTo " + walkNumber(x) + " " + walkNumber(y) + " " + walkNumber(theta));
    const int move = moves++;
    if (move == throw_on_move) {
      pose = pose * comap::Pose2d{0.5 * x, 0.5 * y, 0.5 * theta};  // stopped halfway
      throw std::runtime_error("ALMotion: the robot fell");
    }
    pose = pose * comap::Pose2d{x, y, theta};
  }
  std::vector<float> getRobotPosition(bool use_sensors) {
    log.push_back(std::string("getRobotPosition") + (use_sensors ? " sensors" : " commands"));
    const int reading = positions++;
    if (reading == throw_on_position) throw std::runtime_error("ALMotion: no robot position");
    if (reading < static_cast<int>(readings.size()) && !readings[static_cast<std::size_t>(reading)].empty()) {
      return readings[static_cast<std::size_t>(reading)];
    }
    return {static_cast<float>(pose.x), static_cast<float>(pose.y), static_cast<float>(pose.heading)};
  }
};

/// WalkFakeMotion with ALMotion's wakeUp(), which can throw.
struct WalkFakeAwakeMotion : WalkFakeMotion {
  bool throw_on_wake_up = false;
  void wakeUp() {
    log.push_back("wakeUp");
    if (throw_on_wake_up) throw std::runtime_error("ALMotion: motors too hot");
  }
};

/// A fake clock: logs "clock <t>" into @p log and answers 100, 101, ...
struct WalkFakeClock {
  std::vector<std::string>* log = nullptr;
  double next = 100.0;
  double operator()() {
    log->push_back("clock " + walkNumber(next));
    return next++;
  }
};

comap::naoqi::WalkOptions walkClockOptions(std::vector<std::string>& log) {
  comap::naoqi::WalkOptions options;
  options.clock = WalkFakeClock{&log};
  return options;
}

/// The calls walkMoves() makes for one odometry read with the fake clock at @p time.
std::vector<std::string> walkRead(double time) { return {"clock " + walkNumber(time), "getRobotPosition commands"}; }

std::vector<std::string> walkMoveLine(double x, double y, double theta) {
  return {"moveTo " + walkNumber(float(x)) + " " + walkNumber(float(y)) + " " + walkNumber(float(theta))};
}

std::vector<std::string> walkConcat(std::initializer_list<std::vector<std::string>> parts) {
  std::vector<std::string> all;
  for (const auto& part : parts) all.insert(all.end(), part.begin(), part.end());
  return all;
}

long walkMoveCount(const std::vector<std::string>& log) {
  return std::count_if(log.begin(), log.end(), [](const std::string& line) { return line.rfind("moveTo ", 0) == 0; });
}

/// |a - b| per field, the heading's difference wrapped.
template <typename Scalar> bool walkNear(const comap::Pose2<Scalar>& a, const comap::Pose2<Scalar>& b, double tol) {
  return std::abs(double(a.x) - double(b.x)) <= tol && std::abs(double(a.y) - double(b.y)) <= tol &&
         std::abs(double(comap::wrapAngle(a.heading - b.heading))) <= tol;
}

template <typename Scalar> std::vector<RobotMove<Scalar>> walkThreeMoves() {
  return {{Scalar(0.5), Scalar(0), Scalar(0)}, {Scalar(0), Scalar(0), Scalar(1.5)}, {Scalar(0.25), Scalar(-0.125), Scalar(0)}};
}

}  // namespace

TEST_SUITE("adapters/naoqi_walk") {
TEST_CASE_TEMPLATE("walkMoves wakes the robot, then sends each move in order with the odometry read around each", Scalar,
                   float, double) {
  WalkFakeAwakeMotion motion;
  const auto moves = walkThreeMoves<Scalar>();
  const auto report = comap::naoqi::walkMoves(motion, moves, walkClockOptions(motion.log));
  const auto expected = walkConcat({{"wakeUp"}, walkRead(100), walkMoveLine(0.5, 0, 0), walkRead(101),
                                    walkMoveLine(0, 0, 1.5), walkRead(102), walkMoveLine(0.25, -0.125, 0), walkRead(103)});
  CHECK(motion.log == expected);
  CHECK_FALSE(report.failure.has_value());
  CHECK(report.num_moves == 3);
  CHECK(report.moves_done == 3);
  CHECK(report.num_rejected == 0);
  CHECK(report.errors.empty());
  REQUIRE(report.odometry.size() == 4);
  for (std::size_t k = 0; k < 4; ++k) CHECK(report.odometry[k].time == 100.0 + double(k));
  const double tol = 1e-6;  // float data
  CHECK(walkNear(report.odometry[0].T_odom_robot, comap::Pose2<Scalar>{}, tol));
  CHECK(walkNear(report.odometry[1].T_odom_robot, comap::Pose2<Scalar>{Scalar(0.5), Scalar(0), Scalar(0)}, tol));
  CHECK(walkNear(report.odometry[2].T_odom_robot, comap::Pose2<Scalar>{Scalar(0.5), Scalar(0), Scalar(1.5)}, tol));
  // at heading 1.5 ahead is (c, s) and left (-s, c): (0.5, 0) + 0.25 (c, s) - 0.125 (-s, c)
  const double c = std::cos(1.5), s = std::sin(1.5);
  const comap::Pose2<Scalar> last{Scalar(0.5 + 0.25 * c + 0.125 * s), Scalar(0.25 * s - 0.125 * c), Scalar(1.5)};
  CHECK(walkNear(report.odometry[3].T_odom_robot, last, tol));

  SUBCASE("wake_up false leaves the robot as it is") {
    WalkFakeAwakeMotion asleep;
    auto options = walkClockOptions(asleep.log);
    options.wake_up = false;
    const auto walked = comap::naoqi::walkMoves(asleep, moves, options);
    CHECK_FALSE(walked.failure.has_value());
    CHECK(asleep.log == std::vector<std::string>(expected.begin() + 1, expected.end()));
  }
  SUBCASE("a Motion without wakeUp() is walked as it is") {
    WalkFakeMotion plain;
    const auto walked = comap::naoqi::walkMoves(plain, moves, walkClockOptions(plain.log));
    CHECK_FALSE(walked.failure.has_value());
    CHECK(plain.log == std::vector<std::string>(expected.begin() + 1, expected.end()));
  }
}

TEST_CASE_TEMPLATE("walkMoves' readings on an integrating robot are poseAfterMoves and their increments the moves", Scalar,
                   float, double) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> step(-0.6, 0.6), turn(-3.0, 3.0);
  for (int trial = 0; trial < 20; ++trial) {
    CAPTURE(trial);
    const comap::Pose2<Scalar> start{Scalar(step(rng) * 3.0), Scalar(step(rng) * 3.0), Scalar(turn(rng))};
    std::vector<RobotMove<Scalar>> moves;
    for (int k = 0; k < 12; ++k) moves.push_back({Scalar(step(rng)), Scalar(step(rng)), Scalar(turn(rng))});
    WalkFakeMotion motion;
    motion.pose = {double(start.x), double(start.y), double(start.heading)};
    const auto report = comap::naoqi::walkMoves(motion, moves, walkClockOptions(motion.log));
    CHECK_FALSE(report.failure.has_value());
    CHECK(report.moves_done == moves.size());
    REQUIRE(report.odometry.size() == moves.size() + 1);
    const double tol = comap::test::pick<Scalar>(3e-5, 1e-5);  // the fake answers float
    for (std::size_t k = 0; k <= moves.size(); ++k) {
      CAPTURE(k);
      const std::vector<RobotMove<Scalar>> done(moves.begin(), moves.begin() + static_cast<std::ptrdiff_t>(k));
      CHECK(walkNear(report.odometry[k].T_odom_robot, comap::poseAfterMoves(start, done), tol));
    }
    // what an online estimator is fed: increment k is move k
    const auto increments =
        comap::naoqi::odometryFromReadings(report.odometry, comap::OdometryPoseNoise<Scalar>::walkingNao());
    REQUIRE(increments);
    REQUIRE(increments->size() == moves.size());
    for (std::size_t k = 0; k < moves.size(); ++k) {
      CAPTURE(k);
      const auto& move = moves[k];
      CHECK(walkNear((*increments)[k].delta, comap::Pose2<Scalar>{move.x, move.y, move.theta}, tol));
      CHECK((*increments)[k].t_begin == 100.0 + double(k));
      CHECK((*increments)[k].t_end == 101.0 + double(k));
    }
  }
}

TEST_CASE_TEMPLATE("walkMoves of movesAlong() through waypoints passes each and ends at the last, facing the heading",
                   Scalar, float, double) {
  const comap::Pose2<Scalar> start{Scalar(0.2), Scalar(0.3), Scalar(0.4)};
  const std::vector<comap::Vector2<Scalar>> waypoints = {
      {Scalar(1.0), Scalar(0.3)}, {Scalar(1.0), Scalar(1.5)}, {Scalar(-0.5), Scalar(1.5)}, {Scalar(-0.5), Scalar(0.5)}};
  const Scalar final_heading = Scalar(0);  // the last leg heads -pi/2: a quarter turn left at the end
  const auto moves = comap::movesAlong(start, waypoints, final_heading);
  // four legs, each after a turn (the start faces none of them), then the turn to the heading
  REQUIRE(moves.size() == 9);
  WalkFakeMotion motion;
  motion.pose = {double(start.x), double(start.y), double(start.heading)};
  const auto report = comap::naoqi::walkMoves(motion, moves, walkClockOptions(motion.log));
  CHECK_FALSE(report.failure.has_value());
  CHECK(walkMoveCount(motion.log) == 9);
  REQUIRE(report.odometry.size() == 10);
  const double tol = comap::test::pick<Scalar>(1e-5, 1e-6);
  std::size_t next = 0;
  for (std::size_t k = 0; k < moves.size(); ++k) {
    if (moves[k].x == Scalar(0)) continue;  // a turn on the spot
    CAPTURE(k);
    REQUIRE(next < waypoints.size());
    const auto& reached = report.odometry[k + 1].T_odom_robot;
    CHECK(std::abs(double(reached.x) - double(waypoints[next].x())) <= tol);
    CHECK(std::abs(double(reached.y) - double(waypoints[next].y())) <= tol);
    ++next;
  }
  CHECK(next == waypoints.size());
  const comap::Pose2<Scalar> end{Scalar(-0.5), Scalar(0.5), final_heading};
  CHECK(walkNear(report.odometry.back().T_odom_robot, end, tol));
}

TEST_CASE_TEMPLATE("walkMoves stops at a moveTo that throws, names it and keeps the odometry so far", Scalar, float,
                   double) {
  std::vector<RobotMove<Scalar>> moves;
  for (int k = 0; k < 5; ++k) moves.push_back({Scalar(0.25), Scalar(0), Scalar(0.5)});
  for (int failing = 0; failing < 5; ++failing) {
    CAPTURE(failing);
    WalkFakeAwakeMotion motion;
    motion.throw_on_move = failing;
    const auto report = comap::naoqi::walkMoves(motion, moves, walkClockOptions(motion.log));
    REQUIRE(report.failure.has_value());
    CHECK((report.failure->error == Error::kMalformedInput));
    CHECK(report.failure->message == "moveTo " + std::to_string(failing + 1) + " of 5: ALMotion: the robot fell");
    CHECK(report.num_moves == 5);
    CHECK(report.moves_done == std::size_t(failing));
    CHECK(walkMoveCount(motion.log) == failing + 1);  // none after the one that threw
    // wakeUp, the read before, per move done a moveTo and a read, then the failed moveTo and a read
    CHECK(motion.log.size() == std::size_t(1 + 2 + 3 * failing + 1 + 2));
    CHECK(motion.log.back() == "getRobotPosition commands");
    REQUIRE(report.odometry.size() == std::size_t(failing + 2));
    CHECK(report.odometry.back().time == 100.0 + double(failing + 1));
    // the last reading is where the robot stopped, halfway through the failed move
    std::vector<RobotMove<Scalar>> walked(moves.begin(), moves.begin() + failing);
    walked.push_back({Scalar(0.125), Scalar(0), Scalar(0.25)});
    CHECK(walkNear(report.odometry.back().T_odom_robot, comap::poseAfterMoves(comap::Pose2<Scalar>{}, walked), 1e-5));
    CHECK(report.num_rejected == 0);
  }

  SUBCASE("a read after the failed move that throws too is kept in errors") {
    WalkFakeMotion motion;
    motion.throw_on_move = 2;
    motion.throw_on_position = 3;  // before, after 1, after 2, after the failed third
    const auto report = comap::naoqi::walkMoves(motion, moves, walkClockOptions(motion.log));
    REQUIRE(report.failure.has_value());
    CHECK(report.failure->message == "moveTo 3 of 5: ALMotion: the robot fell");
    CHECK(report.moves_done == 2);
    CHECK(report.odometry.size() == 3);
    CHECK(report.num_rejected == 1);
    REQUIRE(report.errors.size() == 1);
    CHECK(report.errors[0].message == "after failed move 3 of 5: getRobotPosition: ALMotion: no robot position");
  }
}

TEST_CASE("walkMoves stops at a getRobotPosition or wakeUp that throws, naming it") {
  const auto moves = walkThreeMoves<double>();
  SUBCASE("before the first move: the robot is not moved") {
    WalkFakeMotion motion;
    motion.throw_on_position = 0;
    const auto report = comap::naoqi::walkMoves(motion, moves, walkClockOptions(motion.log));
    REQUIRE(report.failure.has_value());
    CHECK((report.failure->error == Error::kMalformedInput));
    CHECK(report.failure->message == "before move 1 of 3: getRobotPosition: ALMotion: no robot position");
    CHECK(motion.log == walkRead(100));
    CHECK(report.moves_done == 0);
    CHECK(report.odometry.empty());
  }
  SUBCASE("after the second move: the third is not sent") {
    WalkFakeMotion motion;
    motion.throw_on_position = 2;
    const auto report = comap::naoqi::walkMoves(motion, moves, walkClockOptions(motion.log));
    REQUIRE(report.failure.has_value());
    CHECK(report.failure->message == "after move 2 of 3: getRobotPosition: ALMotion: no robot position");
    CHECK(walkMoveCount(motion.log) == 2);
    CHECK(motion.log.back() == "getRobotPosition commands");
    CHECK(report.moves_done == 2);
    CHECK(report.odometry.size() == 2);
    CHECK(report.num_rejected == 0);
  }
  SUBCASE("wakeUp: nothing else is called") {
    WalkFakeAwakeMotion motion;
    motion.throw_on_wake_up = true;
    const auto report = comap::naoqi::walkMoves(motion, moves, walkClockOptions(motion.log));
    REQUIRE(report.failure.has_value());
    CHECK(report.failure->message == "wakeUp: ALMotion: motors too hot");
    CHECK(motion.log == std::vector<std::string>{"wakeUp"});
    CHECK(report.moves_done == 0);
    CHECK(report.odometry.empty());
  }
}

TEST_CASE_TEMPLATE("walkMoves refuses a move that is not finite before sending anything", Scalar, float, double) {
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  auto moves = walkThreeMoves<Scalar>();
  std::string expected;
  SUBCASE("x") {
    moves[0].x = nan;
    expected = "move 1 of 3: x not finite (nan)";
  }
  SUBCASE("y") {
    moves[1].y = -inf;
    expected = "move 2 of 3: y not finite (-inf)";
  }
  SUBCASE("theta of the last") {
    moves[2].theta = nan;
    expected = "move 3 of 3: theta not finite (nan)";
  }
  WalkFakeAwakeMotion motion;
  const auto report = comap::naoqi::walkMoves(motion, moves, walkClockOptions(motion.log));
  REQUIRE(report.failure.has_value());
  CHECK((report.failure->error == Error::kNonFiniteInput));
  CHECK(report.failure->message == expected);
  CHECK(motion.log.empty());  // not even wakeUp
  CHECK(report.num_moves == 3);
  CHECK(report.moves_done == 0);
  CHECK(report.odometry.empty());
}

TEST_CASE("walkMoves refuses a double move beyond float, which moveTo takes") {
  auto moves = walkThreeMoves<double>();
  moves[1].x = 1e300;
  WalkFakeMotion motion;
  const auto report = comap::naoqi::walkMoves(motion, moves, walkClockOptions(motion.log));
  REQUIRE(report.failure.has_value());
  CHECK((report.failure->error == Error::kNonFiniteInput));
  CHECK(report.failure->message == "move 2 of 3: x beyond float (1e+300)");
  CHECK(motion.log.empty());
}

TEST_CASE_TEMPLATE("walkMoves of no moves calls nothing and finishes", Scalar, float, double) {
  WalkFakeAwakeMotion motion;
  const auto report = comap::naoqi::walkMoves(motion, std::vector<RobotMove<Scalar>>{}, walkClockOptions(motion.log));
  CHECK_FALSE(report.failure.has_value());
  CHECK(motion.log.empty());
  CHECK(report.num_moves == 0);
  CHECK(report.moves_done == 0);
  CHECK(report.odometry.empty());
  CHECK(report.num_rejected == 0);
}

TEST_CASE_TEMPLATE("walkMoves counts malformed readings, keeps their reasons and walks on", Scalar, float, double) {
  WalkFakeMotion motion;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  motion.readings = {{}, {1.0f, 2.0f}, {nan, 0.0f, 0.0f}};  // after moves 1 and 2
  const auto moves = walkThreeMoves<Scalar>();
  const auto report = comap::naoqi::walkMoves(motion, moves, walkClockOptions(motion.log));
  CHECK_FALSE(report.failure.has_value());
  CHECK(report.moves_done == 3);
  CHECK(walkMoveCount(motion.log) == 3);
  CHECK(report.num_rejected == 2);
  REQUIRE(report.errors.size() == 2);
  CHECK((report.errors[0].error == Error::kMalformedInput));
  CHECK(report.errors[0].message == "after move 1 of 3: getRobotPosition: expected 3 numbers, got 2");
  CHECK((report.errors[1].error == Error::kNonFiniteInput));
  CHECK(report.errors[1].message == "after move 2 of 3: getRobotPosition[0]: not finite (nan)");
  REQUIRE(report.odometry.size() == 2);  // before the walk and after the last move
  CHECK(report.odometry[0].time == 100.0);
  CHECK(report.odometry[1].time == 103.0);
  // the increment across the rejected readings is the three moves together
  const auto increments = comap::naoqi::odometryFromReadings(report.odometry, comap::OdometryPoseNoise<Scalar>::walkingNao());
  REQUIRE(increments);
  REQUIRE(increments->size() == 1);
  CHECK(walkNear((*increments)[0].delta, comap::poseAfterMoves(comap::Pose2<Scalar>{}, moves), 2e-6));

  SUBCASE("max_kept_errors bounds the reasons kept, not the count") {
    WalkFakeMotion bounded;
    bounded.readings = motion.readings;
    auto options = walkClockOptions(bounded.log);
    options.max_kept_errors = 1;
    const auto kept = comap::naoqi::walkMoves(bounded, moves, options);
    CHECK(kept.num_rejected == 2);
    REQUIRE(kept.errors.size() == 1);
    CHECK(kept.errors[0].message == "after move 1 of 3: getRobotPosition: expected 3 numbers, got 2");
  }
}

TEST_CASE("walkMoves stamps with steadySeconds() when the clock is empty") {
  WalkFakeMotion motion;
  comap::naoqi::WalkOptions options;
  options.clock = nullptr;
  const double before = comap::naoqi::steadySeconds();
  const auto report = comap::naoqi::walkMoves(motion, walkThreeMoves<double>(), options);
  const double after = comap::naoqi::steadySeconds();
  CHECK_FALSE(report.failure.has_value());
  REQUIRE(report.odometry.size() == 4);
  CHECK(report.odometry.front().time >= before);
  CHECK(report.odometry.back().time <= after);
  for (std::size_t k = 1; k < report.odometry.size(); ++k) CHECK(report.odometry[k].time >= report.odometry[k - 1].time);
}
}
