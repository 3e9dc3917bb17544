// Two simulated NAOs scanned again and again through scanHeadSweeps() on recording fakes: one
// stands, the other walks between its scans. Each scan's sweepTrack() goes to one FixedLagSmoother,
// which keeps both robots' poses current, follows the walk and says where one robot is from the other.
#include <comap/adapters/naoqi_convert.hpp>
#include <comap/adapters/naoqi_scanner.hpp>
#include <comap/core/angles.hpp>
#include <comap/core/geometry.hpp>
#include <comap/core/known_landmarks.hpp>
#include <comap/core/naomark.hpp>
#include <comap/core/observation_frame.hpp>
#include <comap/core/odometry.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/types.hpp>
#include <comap/map/fixed_lag_smoother.hpp>
#include <comap/map/scenario.hpp>
#include <comap/sim/nao_sensor.hpp>

#include "support/error_checks.hpp"
#include "support/fake_naoqi_value.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace {

using comap::Error;
using comap::test::FakeValue;

/// Position6D [x, y, z, wx, wy, wz] of a transform, with R = Rz(wz) Ry(wy) Rx(wx) (ALMath).
FakeValue walkingPosition6D(const comap::Isometry3<double>& T) {
  const auto& R = T.linear();
  const auto& t = T.translation();
  return {t.x(), t.y(), t.z(), std::atan2(R(2, 1), R(2, 2)), -std::asin(R(2, 0)), std::atan2(R(1, 0), R(0, 0))};
}

/// The NAOqi 2.x LandmarkDetected value of one image holding @p mark, with its camera pose.
FakeValue walkingLandmarkValue(const comap::MarkDetection<double>& mark) {
  const FakeValue shape{1, mark.alpha, mark.beta, mark.size_x, mark.size_y, mark.heading};
  return {FakeValue{1507108853, 407227}, FakeValue::list({comap::test::markInfo(shape, static_cast<int>(mark.id))}),
          comap::test::realTorsoPose(), walkingPosition6D(mark.T_robot_camera), "CameraTop"};
}

/// The time both robots share [s] (HeadSweepOptions::clock): every call takes `tick`, a head move
/// or a walk its duration.
struct WalkingClock {
  double now = 1000.0;
  double tick = 0.02;
  double operator()() {
    now += tick;
    return now;
  }
};

/// The room: posts with known marks (free standing, seen from every side) inside four walls.
struct WalkingRoom {
  std::vector<comap::ScenarioMark<double>> known = {{68, {0.6, 2.6}, 0.35}, {119, {1.5, 2.9}, 0.35},
                                                    {85, {2.4, 3.0}, 0.35}, {64, {3.2, 2.6}, 0.35},
                                                    {107, {2.0, 2.2}, 0.35}};
  std::vector<comap::Segment2<double>> walls = {{{0.0, 0.0}, {3.6, 0.0}}, {{3.6, 0.0}, {3.6, 3.4}},
                                                {{3.6, 3.4}, {0.0, 3.4}}, {{0.0, 3.4}, {0.0, 0.0}}};
};

/// ALMemory + ALLandMarkDetection stand-in: keeps the callback while subscribed.
struct WalkingMemory {
  using Value = FakeValue;
  std::function<void(const Value&)> on_value;
  int subscriptions = 0;

  void subscribe(const std::string&, int, float, std::function<void(const Value&)> callback) {
    ++subscriptions;
    on_value = std::move(callback);
  }
  void unsubscribe(const std::string&) { on_value = nullptr; }
};

/// ALMotion stand-in for a NAO in the room: a head move takes its time on the clock, and while the
/// detector is subscribed each HeadYaw move delivers one simulated sweep seen from the true pose;
/// getRobotPosition(false) answers the odometry pose, in an odometry frame of its own, which
/// moveTo() moves by what the robot believes it walked (forward_gain, heading_drift) while the truth
/// moves by the command.
struct WalkingMotion {
  WalkingClock* clock = nullptr;
  WalkingMemory* memory = nullptr;
  const WalkingRoom* room = nullptr;
  comap::Pose2d truth;
  comap::Pose2d odometry;
  double forward_gain = 1.0;
  double heading_drift = 0.0;  ///< [rad per m walked]
  double walking_speed = 0.1;  ///< [m/s]
  std::mt19937 rng{7};
  comap::sim::SweepSimulationOptions<double> sensor;
  int sweeps_seen = 0;

  WalkingMotion() { sensor.num_sweeps = 1; }

  void setStiffnesses(const std::string&, float) {}
  void angleInterpolation(const std::string& joint, float, float seconds, bool) {
    clock->now += static_cast<double>(seconds);
    if (joint != "HeadYaw" || !memory->on_value) return;
    ++sweeps_seen;
    for (const auto& sweep : comap::sim::simulateSweeps(truth, room->known, room->walls, sensor, rng)) {
      for (const auto& detection : sweep) memory->on_value(walkingLandmarkValue(detection));
    }
  }
  std::vector<float> getAngles(const std::string&, bool) { return {0.3f}; }
  std::vector<float> getTransform(const std::string&, int, bool) {  // 2.x values carry their camera pose
    return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  }
  std::vector<float> getRobotPosition(bool) {
    return {static_cast<float>(odometry.x), static_cast<float>(odometry.y), static_cast<float>(odometry.heading)};
  }
  /// ALMotion.moveTo(x, y, theta) in the robot frame, blocking until the walk ends.
  void moveTo(float x, float y, float theta) {
    const double distance = std::hypot(double(x), double(y));
    truth = truth * comap::Pose2d{double(x), double(y), double(theta)};
    odometry = odometry * comap::Pose2d{forward_gain * double(x), forward_gain * double(y),
                                        double(theta) + heading_drift * distance};
    clock->now += distance / walking_speed;
  }
};

/// One simulated NAO with its fakes and the last odometry reading fed to the smoother.
struct WalkingRobot {
  std::string name;
  WalkingMemory memory;
  WalkingMotion motion;
  std::optional<comap::naoqi::OdometryReading<double>> last_reading;

  WalkingRobot(std::string robot_name, WalkingClock& clock, const WalkingRoom& room, comap::Pose2d truth,
               comap::Pose2d odometry, unsigned seed)
      : name(std::move(robot_name)) {
    motion.clock = &clock;
    motion.memory = &memory;
    motion.room = &room;
    motion.truth = truth;
    motion.odometry = odometry;
    motion.rng.seed(seed);
  }
};

/// Scans @p robot and feeds the scan's track (continuing its odometry from the last reading) to
/// @p smoother; @return the number of frames fed.
std::size_t walkingScanAndFeed(WalkingRobot& robot, WalkingClock& clock, comap::FixedLagSmoother<double>& smoother) {
  comap::naoqi::HeadSweepOptions<double> options;
  options.mark_diameter = 0.155;
  options.subscriber = "comap_" + robot.name;
  options.clock = std::ref(clock);
  const auto report = comap::naoqi::scanHeadSweeps(robot.motion, robot.memory, options);
  REQUIRE(report);
  CHECK(report->num_rejected == 0);
  REQUIRE(report->odometry.size() == 4);
  const auto noise = comap::OdometryPoseNoise<double>::walkingNao();
  const auto track = robot.last_reading ? comap::naoqi::sweepTrack(*report, noise, *robot.last_reading)
                                        : comap::naoqi::sweepTrack(*report, noise);
  REQUIRE(track);
  CHECK(track->frames.size() == 3);
  CHECK(track->odometry.size() == (robot.last_reading ? 4u : 3u));
  for (std::size_t k = 0; k < track->frames.size(); ++k) {
    const auto& sweep = report->sweep_times[k];
    CHECK(track->frames[k].time == doctest::Approx(0.5 * (sweep.t_begin + sweep.t_end)).epsilon(1e-12));
    CHECK(track->frames[k].observations.size() >= 3);
  }
  REQUIRE(comap::naoqi::feedSweepTrack(smoother, robot.name, *track));
  robot.last_reading = report->odometry.back();
  return track->frames.size();
}

/// Extends @p robot's odometry to now with one more getRobotPosition(false) reading.
void walkingTopUp(WalkingRobot& robot, WalkingClock& clock, comap::FixedLagSmoother<double>& smoother) {
  const double time = clock();
  const auto reading = comap::naoqi::odometryReading<double>(time, robot.motion.getRobotPosition(false));
  REQUIRE(reading);
  const auto increments = comap::naoqi::odometryFromReadings(
      std::vector<comap::naoqi::OdometryReading<double>>{*robot.last_reading, *reading},
      comap::OdometryPoseNoise<double>::walkingNao());
  REQUIRE(increments);
  REQUIRE(increments->size() == 1);
  REQUIRE(smoother.addOdometry(robot.name, increments->front()));
  robot.last_reading = *reading;
}

/// The error of @p pose against @p truth, and whether it lies within 3 sigma in each component.
struct WalkingPoseError {
  double position = 0.0;
  double heading = 0.0;
  bool within_3_sigma = false;
};

WalkingPoseError walkingPoseError(const comap::TimedPose<double>& pose, const comap::Pose2d& truth) {
  const double dx = pose.T_map_robot.x - truth.x;
  const double dy = pose.T_map_robot.y - truth.y;
  const double dh = comap::wrapAngle(pose.T_map_robot.heading - truth.heading);
  WalkingPoseError error;
  error.position = std::hypot(dx, dy);
  error.heading = std::abs(dh);
  error.within_3_sigma = std::abs(dx) <= 3.0 * std::sqrt(pose.covariance(0, 0)) &&
                         std::abs(dy) <= 3.0 * std::sqrt(pose.covariance(1, 1)) &&
                         std::abs(dh) <= 3.0 * std::sqrt(pose.covariance(2, 2));
  return error;
}

/// Two sweeps of a standing robot, with readings before, between and after them.
template <typename Scalar> comap::naoqi::HeadSweepReport<Scalar> walkingReport() {
  comap::naoqi::HeadSweepReport<Scalar> report;
  report.sweeps.resize(2);
  report.sweep_times = {{10.0, 20.0}, {20.5, 30.5}};
  report.odometry = {{9.5, comap::Pose2<Scalar>{}}, {20.2, comap::Pose2<Scalar>{Scalar(0.1), Scalar(0), Scalar(0)}},
                     {31.0, comap::Pose2<Scalar>{Scalar(0.2), Scalar(0), Scalar(0)}}};
  return report;
}

}  // namespace

TEST_SUITE("adapters/naoqi_walking") {
TEST_CASE("two NAOs rescanned: a FixedLagSmoother fed their sweep tracks keeps both current while one walks") {
  const double half_pi = 1.5707963267948966;
  WalkingRoom room;
  WalkingClock clock;
  // A stands; B walks 0.5 m straight ahead after each of its scans, its odometry reading 4 % short
  // and turning 0.02 rad per metre it does not truly turn. Each odometry frame is its own.
  WalkingRobot a("robotA", clock, room, {1.0, 0.8, half_pi}, {0.3, -0.2, 0.1}, 11);
  WalkingRobot b("robotB", clock, room, {2.6, 0.4, half_pi}, {-1.0, 2.0, -0.5}, 12);
  b.motion.forward_gain = 0.96;
  b.motion.heading_drift = 0.02;
  const comap::Pose2d forward{0.5, 0.0, 0.0};
  for (const auto& pose : {a.motion.truth, b.motion.truth, b.motion.truth * forward, b.motion.truth * forward * forward}) {
    CHECK(comap::sim::visibleMarks(pose, room.known, room.walls, a.motion.sensor).size() >= 3);
  }
  comap::KnownLandmarks<double> known;
  for (const auto& mark : room.known) REQUIRE(known.add(mark.id, mark.p_map));
  comap::FixedLagOptions<double> walking_options;
  walking_options.trajectory.keyframe_interval = 2.0;  // as the example: sweeps are 10 s, the robots stand while scanning
  auto smoother = comap::FixedLagSmoother<double>::make(known, {a.name, b.name}, walking_options);
  REQUIRE(smoother);

  std::size_t frames = 0;
  std::optional<comap::Pose2d> previous_b;
  for (int scan = 0; scan < 3; ++scan) {
    CAPTURE(scan);
    frames += walkingScanAndFeed(a, clock, *smoother);
    frames += walkingScanAndFeed(b, clock, *smoother);
    walkingTopUp(a, clock, *smoother);  // A's odometry up to now: both poses current

    const auto pose_a = smoother->currentPose(a.name);
    const auto pose_b = smoother->currentPose(b.name);
    REQUIRE(pose_a);
    REQUIRE(pose_b);
    CHECK(pose_a->time == a.last_reading->time);
    CHECK(pose_b->time == b.last_reading->time);
    const WalkingPoseError error_a = walkingPoseError(*pose_a, a.motion.truth);
    const WalkingPoseError error_b = walkingPoseError(*pose_b, b.motion.truth);
    CHECK(error_a.within_3_sigma);
    CHECK(error_b.within_3_sigma);
    CHECK(error_a.position < 0.05);
    CHECK(error_b.position < 0.05);
    CHECK(error_a.heading < 0.05);
    CHECK(error_b.heading < 0.05);
    comap::Pose2d step;  // B's estimate follows its 0.5 m walk straight ahead (its odometry said 0.48 m)
    if (previous_b) {
      step = previous_b->inverse() * pose_b->T_map_robot;
      CHECK(step.x == doctest::Approx(0.5).epsilon(0.08));
      CHECK(std::abs(step.y) < 0.04);
    }
    previous_b = pose_b->T_map_robot;

    const auto relative = smoother->whereIs(a.name, b.name, b.last_reading->time);
    REQUIRE(relative);
    const comap::Vector2<double> truth = a.motion.truth.inverse() * b.motion.truth.translation();
    const comap::Vector2<double> off = relative->p_robot - truth;
    MESSAGE("scan " << scan << ": A off by " << error_a.position << " m, " << error_a.heading << " rad (sigma "
                    << std::sqrt(pose_a->covariance(0, 0)) << " m); B off by " << error_b.position << " m, "
                    << error_b.heading << " rad (sigma " << std::sqrt(pose_b->covariance(0, 0)) << " m), moved "
                    << step.x << " m ahead; whereIs(A, B) off by " << off.norm() << " m (sigma "
                    << std::sqrt(relative->covariance.trace()) << " m)");
    CHECK(off.norm() < 0.06);
    CHECK(off.dot(relative->covariance.inverse() * off) < 11.83);  // chi-square(2) at 3 sigma's 99.73 %

    if (scan < 2) b.motion.moveTo(0.5f, 0.0f, 0.0f);
  }
  CHECK(frames == 18);
  CHECK(a.motion.sweeps_seen == 9);
  CHECK(b.motion.sweeps_seen == 9);
  CHECK(b.motion.truth.y == doctest::Approx(1.4));
  const comap::FixedLagStatistics statistics = smoother->statistics();
  CHECK(statistics.frames_used == 18);
  CHECK(statistics.frames_unused == 0);
  CHECK(statistics.pending == 0);
  CHECK(smoother->firstFixTime(a.name) < smoother->firstFixTime(b.name));
}

TEST_CASE_TEMPLATE("sweepTrack puts each sweep's frame at its middle, inside the odometry", Scalar, float, double) {
  const auto noise = comap::OdometryPoseNoise<Scalar>::walkingNao();
  const auto report = walkingReport<Scalar>();
  const auto track = comap::naoqi::sweepTrack(report, noise);
  REQUIRE(track);
  REQUIRE(track->frames.size() == 2);
  CHECK(track->frames[0].time == 15.0);
  CHECK(track->frames[1].time == 25.5);
  REQUIRE(track->odometry.size() == 2);
  CHECK(track->odometry.front().t_begin == 9.5);
  CHECK(track->odometry.back().t_end == 31.0);
  const comap::naoqi::OdometryReading<Scalar> since{2.0, comap::Pose2<Scalar>{Scalar(-0.5), Scalar(0), Scalar(0)}};
  const auto continued = comap::naoqi::sweepTrack(report, noise, since);
  REQUIRE(continued);
  REQUIRE(continued->odometry.size() == 3);
  CHECK(continued->odometry.front().t_begin == 2.0);
  CHECK(continued->odometry.front().t_end == 9.5);
  CHECK(continued->odometry.front().delta.x == doctest::Approx(0.5));

  // fed in time order, no frame is left waiting for odometry; an unknown robot is named
  comap::KnownLandmarks<Scalar> known;
  REQUIRE(known.add(68, {Scalar(0), Scalar(2)}));
  REQUIRE(known.add(119, {Scalar(1), Scalar(2)}));
  auto smoother = comap::FixedLagSmoother<Scalar>::make(known, {"bluenao"});
  REQUIRE(smoother);
  REQUIRE(comap::naoqi::feedSweepTrack(*smoother, "bluenao", *continued));
  CHECK(smoother->statistics().pending == 0);
  CHECK(smoother->statistics().frames_before_fix == 2);  // the sweeps saw nothing
  CHECK(smoother->statistics().odometry_held == 3);
  CHECK(comap::test::errorOf(comap::naoqi::feedSweepTrack(*smoother, "orangenao", *track)) == Error::kUnknownRobot);
}

TEST_CASE_TEMPLATE("sweepTrack names what is wrong with a report", Scalar, float, double) {
  using Reading = comap::naoqi::OdometryReading<Scalar>;
  const auto noise = comap::OdometryPoseNoise<Scalar>::walkingNao();
  SUBCASE("odometry readings out of time order: kTimeOrder") {
    auto report = walkingReport<Scalar>();
    std::swap(report.odometry[1].time, report.odometry[2].time);
    CHECK(comap::test::errorOf(comap::naoqi::sweepTrack(report, noise)) == Error::kTimeOrder);
  }
  SUBCASE("a reading after the first sweep began (the first was rejected): kTimeOrder") {
    auto report = walkingReport<Scalar>();
    report.odometry.erase(report.odometry.begin());
    CHECK(comap::test::errorOf(comap::naoqi::sweepTrack(report, noise)) == Error::kTimeOrder);
    const Reading since{2.0, comap::Pose2<Scalar>{}};
    CHECK(comap::test::errorOf(comap::naoqi::sweepTrack(report, noise, since)) == Error::kTimeOrder);
  }
  SUBCASE("no reading after the last sweep: kTimeOrder") {
    auto report = walkingReport<Scalar>();
    report.odometry.pop_back();
    CHECK(comap::test::errorOf(comap::naoqi::sweepTrack(report, noise)) == Error::kTimeOrder);
    report.odometry.clear();
    CHECK(comap::test::errorOf(comap::naoqi::sweepTrack(report, noise)) == Error::kTimeOrder);
  }
  SUBCASE("since not before the first reading: kTimeOrder") {
    const Reading since{9.5, comap::Pose2<Scalar>{}};
    CHECK(comap::test::errorOf(comap::naoqi::sweepTrack(walkingReport<Scalar>(), noise, since)) == Error::kTimeOrder);
  }
  SUBCASE("sweeps overlapping or running backwards: kTimeOrder") {
    auto report = walkingReport<Scalar>();
    report.sweep_times[1].t_begin = 19.0;
    CHECK(comap::test::errorOf(comap::naoqi::sweepTrack(report, noise)) == Error::kTimeOrder);
    report.sweep_times[1] = {25.0, 24.0};
    CHECK(comap::test::errorOf(comap::naoqi::sweepTrack(report, noise)) == Error::kTimeOrder);
    report.sweep_times = {{20.0, 20.0}, {20.0, 20.0}};  // a clock standing still: one middle
    CHECK(comap::test::errorOf(comap::naoqi::sweepTrack(report, noise)) == Error::kTimeOrder);
  }
  SUBCASE("a time not finite: kNonFiniteInput") {
    auto report = walkingReport<Scalar>();
    report.sweep_times[0].t_end = std::numeric_limits<double>::quiet_NaN();
    CHECK(comap::test::errorOf(comap::naoqi::sweepTrack(report, noise)) == Error::kNonFiniteInput);
    report = walkingReport<Scalar>();
    report.odometry[1].time = std::numeric_limits<double>::infinity();
    CHECK(comap::test::errorOf(comap::naoqi::sweepTrack(report, noise)) == Error::kNonFiniteInput);
  }
  SUBCASE("sweeps without their times: kMalformedInput; none at all: kEmptyInput") {
    auto report = walkingReport<Scalar>();
    report.sweep_times.pop_back();
    CHECK(comap::test::errorOf(comap::naoqi::sweepTrack(report, noise)) == Error::kMalformedInput);
    CHECK(comap::test::errorOf(comap::naoqi::sweepTrack(comap::naoqi::HeadSweepReport<Scalar>{}, noise)) ==
          Error::kEmptyInput);
  }
  SUBCASE("a negative noise field: kInvalidCovariance") {
    auto negative = noise;
    negative.alpha3 = Scalar(-1);
    CHECK(comap::test::errorOf(comap::naoqi::sweepTrack(walkingReport<Scalar>(), negative)) ==
          Error::kInvalidCovariance);
  }
}
}  // TEST_SUITE
