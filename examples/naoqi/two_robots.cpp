// comap-naoqi-two-robots: the study's program on real NAOs (libqi, NAOqi >= 2.5).
// Each robot sweeps its head three times, localizes from the known marks it sees, the unknown
// marks are mapped, the map is written to naoqi_map.csv, and the first robot says where the second is.
// Then robot2 walks to robot1 along a route planned from the map's poses round the walls
// (planRoute to robotGoal: it stops beside robot1, facing it), one ALMotion.moveTo per move
// (walkMoves), and rescans: an online FixedLagSmoother fed every scan's sweeps and the walk's
// odometry keeps both robots' poses current, says where robot2 is now and where robot1 is from it.
// The walls (and the area they enclose) come from an optional scenario CSV (`Wall,x1,y1,x2,y2`
// rows, in the frame of the known marks; its other rows are not used); without it, no walls.
//   comap-naoqi-two-robots <url1> <url2> <mark diameter m> <id:x:y> <id:x:y> [<id:x:y> ...] [--walls <scenario.csv>]
//   e.g. comap-naoqi-two-robots tcp://10.0.0.11:9559 tcp://10.0.0.12:9559 0.155 68:1.11:2.40 119:1.60:1.89 --walls room.csv
// Not built or run on comap's machines (no SDK there): see the README's NAOqi section.
#include "qi_interfaces.hpp"

#include <comap/adapters/naoqi_walk.hpp>
#include <comap/comap.hpp>
#include <comap/io/map_csv.hpp>
#include <comap/io/scenario_csv.hpp>
#include <comap/map/fixed_lag_smoother.hpp>
#include <comap/map/route_planner.hpp>

#include <qi/session.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace {

struct Robot {
  std::string name;
  qi::SessionPtr session;
  std::optional<comap::naoqi::OdometryReading<double>> last_reading = std::nullopt;  ///< the smoother's last
};

using Smoother = comap::FixedLagSmoother<double>;
const comap::OdometryPoseNoise<double> kOdometryNoise = comap::OdometryPoseNoise<double>::walkingNao();

/// Scan one robot: its sweeps, and its odometry read before and after each.
comap::Result<comap::naoqi::HeadSweepReport<double>> scan(const Robot& robot, double mark_diameter) {
  naoqi_example::QiMotion motion(robot.session->service("ALMotion").value());
  naoqi_example::QiLandmarkMemory memory(robot.session->service("ALMemory").value(),
                                         robot.session->service("ALLandMarkDetection").value());
  comap::naoqi::HeadSweepOptions<double> options;
  options.mark_diameter = mark_diameter;
  options.subscriber = "comap_" + robot.name;
  auto report = comap::naoqi::scanHeadSweeps(motion, memory, options);
  if (!report) return report.error();
  std::printf("%s: %d values, %d marks recorded, %d rejected\n", robot.name.c_str(), report->num_values,
              report->num_recorded, report->num_rejected);
  for (const auto& error : report->errors) std::printf("  %s\n", error.message.c_str());
  return report;
}

/// Feed one scan to the smoother: a frame per sweep and the odometry, continued from the last reading.
comap::Status track(Robot& robot, const comap::naoqi::HeadSweepReport<double>& report, Smoother& smoother) {
  const auto sweeps = robot.last_reading ? comap::naoqi::sweepTrack(report, kOdometryNoise, *robot.last_reading)
                                         : comap::naoqi::sweepTrack(report, kOdometryNoise);
  if (!sweeps) return sweeps.error();
  if (const comap::Status fed = comap::naoqi::feedSweepTrack(smoother, robot.name, *sweeps); !fed) return fed;
  robot.last_reading = report.odometry.back();
  return {};
}

/// Feed the motion from the robot's last reading through @p readings (later ones, in time order).
comap::Status feedReadings(Robot& robot, const std::vector<comap::naoqi::OdometryReading<double>>& readings,
                           Smoother& smoother) {
  if (readings.empty()) return {};
  if (!robot.last_reading) return comap::Error::kEmptyInput;  // tracked by a scan first
  std::vector<comap::naoqi::OdometryReading<double>> chain = {*robot.last_reading};
  chain.insert(chain.end(), readings.begin(), readings.end());
  const auto increments = comap::naoqi::odometryFromReadings(chain, kOdometryNoise);
  if (!increments) return increments.error();
  for (const auto& increment : *increments) {
    if (const comap::Status added = smoother.addOdometry(robot.name, increment); !added) return added;
  }
  robot.last_reading = readings.back();
  return {};
}

/// Read the robot's odometry now and feed the motion since its last reading (keeps its pose current).
comap::Status readOdometry(Robot& robot, Smoother& smoother) {
  naoqi_example::QiMotion motion(robot.session->service("ALMotion").value());
  const auto now = comap::naoqi::odometryReading<double>(comap::naoqi::steadySeconds(), motion.getRobotPosition(false));
  if (!now) return now.error().error;
  return feedReadings(robot, {*now}, smoother);
}

void printCurrentPose(const Smoother& smoother, const std::string& name) {
  const auto pose = smoother.currentPose(name);
  if (!pose) {
    std::printf("%s: not localized: %s\n", name.c_str(), comap::toString(pose.error()));
    return;
  }
  std::printf("%s now at (%.2f, %.2f) m, heading %.2f rad (sigma %.3f m)\n", name.c_str(), pose->T_map_robot.x,
              pose->T_map_robot.y, pose->T_map_robot.heading,
              std::sqrt(pose->covariance(0, 0) + pose->covariance(1, 1)));
}

/// Prints why @p what failed; @return 1, the exit code.
int fail(const std::string& what, comap::Error error) {
  std::fprintf(stderr, "%s: %s\n", what.c_str(), comap::toString(error));
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  const auto usage = [&] {
    std::fprintf(stderr,
                 "usage: %s <url1> <url2> <mark diameter m> <id:x:y> <id:x:y> [<id:x:y> ...] [--walls <scenario.csv>]\n",
                 argv[0]);
    return 2;
  };
  if (argc < 6) return usage();
  const double mark_diameter = std::atof(argv[3]);
  comap::SharedMap<double> map;
  comap::Scenario<double> room;  // only its walls and area are used: none without --walls
  int num_known = 0;
  for (int i = 4; i < argc; ++i) {
    if (std::string(argv[i]) == "--walls") {
      if (i + 1 >= argc) return usage();
      auto scenario = comap::io::readScenarioCsvFile<double>(argv[++i]);
      if (!scenario) {
        std::fprintf(stderr, "%s\n", comap::io::toString(scenario.error()).c_str());
        return 2;
      }
      room = std::move(*scenario);
      continue;
    }
    ++num_known;
    long long id = 0;
    double x = 0.0, y = 0.0;
    if (std::sscanf(argv[i], "%lld:%lf:%lf", &id, &x, &y) != 3 || !map.addKnownLandmark(id, {x, y})) {
      std::fprintf(stderr, "bad known landmark '%s' (want id:x:y, ids unique)\n", argv[i]);
      return 2;
    }
  }
  if (num_known < 2) return usage();
  try {
    std::vector<Robot> robots = {{"robot1", qi::makeSession()}, {"robot2", qi::makeSession()}};
    for (int r = 0; r < 2; ++r) robots[r].session->connect(std::string(argv[1 + r])).value();
    // The online estimate, fed each scan as it ends (a smoother refuses what is older than its lag).
    comap::FixedLagOptions<double> tracking;
    tracking.trajectory.keyframe_interval = 2.0;  // the robots stand while sweeping, 10 s a sweep
    auto smoother = Smoother::make(map.knownLandmarks(), {robots[0].name, robots[1].name}, tracking);
    if (!smoother) return fail("smoother", smoother.error());
    for (auto& robot : robots) {  // one after the other: each scan takes about 33 s
      const auto report = scan(robot, mark_diameter);
      if (!report) return fail(robot.name, report.error());
      const auto fused = comap::fuseSweeps(report->sweeps);  // the study: marks seen in every sweep
      if (!fused) return fail(robot.name, fused.error());
      if (const comap::Status added = map.addRobot(robot.name, comap::observationsOf(*fused)); !added) {
        return fail(robot.name, added.error());
      }
      if (const comap::Status fed = track(robot, *report, *smoother); !fed) return fail(robot.name, fed.error());
    }
    map.solve();
    for (const auto& robot : robots) {
      const auto pose = map.robotPose(robot.name);
      if (!pose) {
        std::printf("%s: not localized: %s\n", robot.name.c_str(), comap::toString(pose.error()));
        continue;
      }
      std::printf("%s at (%.2f, %.2f) m, heading %.2f rad\n", robot.name.c_str(), pose->T_map_robot.x,
                  pose->T_map_robot.y, pose->T_map_robot.heading);
    }
    for (const auto& mark : map.unknownLandmarks()) {
      std::printf("unknown mark %lld at (%.2f, %.2f) m%s\n", static_cast<long long>(mark.id), mark.p_map.x(),
                  mark.p_map.y(), mark.conflict ? " (robots disagree)" : "");
    }
    if (const comap::Status written = comap::io::writeMapCsvFile(map, "naoqi_map.csv"); !written) {
      std::fprintf(stderr, "naoqi_map.csv: %s\n", comap::toString(written.error()));
      return 1;
    }
    if (const auto relative = map.whereIsRobot("robot1", "robot2")) {
      const std::string sentence = "robot2 is " + comap::describeRelativePosition(*relative);
      std::printf("robot1 says: %s\n", sentence.c_str());
      robots[0].session->service("ALTextToSpeech").value().call<void>("say", sentence);
    }

    // robot2 walks to robot1 while robot1 stands: a route from the map's poses round the walls,
    // stopping beside robot1 and facing it; the rescan ties the walk to the marks robot2 sees again.
    const auto from = map.robotPose(robots[1].name);
    if (!from) return fail(robots[1].name + " route", from.error());
    const auto to = map.robotPose(robots[0].name);
    if (!to) return fail(robots[0].name + " route", to.error());
    const comap::RouteOptions<double> route_options;  // a NAO's footprint and margin, and 2 sigma more
    const comap::Matrix2<double> position_covariance = from->cov_pose.topLeftCorner<2, 2>();
    const auto route = comap::planRoute(room.walls, room.area, from->T_map_robot,
                                        comap::robotGoal(to->T_map_robot.translation(), route_options), route_options,
                                        position_covariance);
    if (!route) {
      std::fprintf(stderr, "route: %s\n", comap::toString(route.error()).c_str());
      return 1;
    }
    std::printf("route: %.2f m in %zu moves to (%.2f, %.2f) m, heading %.2f rad, %.2f m from every wall\n",
                route->length, route->moves.size(), route->end.x, route->end.y, route->end.heading, route->clearance);
    naoqi_example::QiMotion walker(robots[1].session->service("ALMotion").value());
    const auto walk = comap::naoqi::walkMoves(walker, route->moves);  // wakes robot2 up first
    for (const auto& error : walk.errors) std::printf("  %s\n", error.message.c_str());
    // the odometry walked, also when the walk stopped short: the smoother follows robot2 either way
    if (const comap::Status fed = feedReadings(robots[1], walk.odometry, *smoother); !fed) {
      return fail(robots[1].name, fed.error());
    }
    if (walk.failure) {
      std::fprintf(stderr, "%s: walk stopped after %zu of %zu moves: %s\n", robots[1].name.c_str(), walk.moves_done,
                   walk.num_moves, walk.failure->message.c_str());
      printCurrentPose(*smoother, robots[1].name);  // by its odometry since the last scan
      return 1;
    }
    const auto report = scan(robots[1], mark_diameter);
    if (!report) return fail(robots[1].name, report.error());
    if (const comap::Status fed = track(robots[1], *report, *smoother); !fed) return fail(robots[1].name, fed.error());
    // robot1 stood: its odometry, read now, says so, and keeps its pose current as well
    if (const comap::Status fed = readOdometry(robots[0], *smoother); !fed) return fail(robots[0].name, fed.error());
    for (const auto& robot : robots) printCurrentPose(*smoother, robot.name);
    const auto now = smoother->currentPose(robots[1].name);
    if (now) {
      if (const auto relative = smoother->whereIs(robots[1].name, robots[0].name, now->time)) {
        std::printf("robot2 says: robot1 is %s\n", comap::describeRelativePosition(*relative).c_str());
      }
    }
  } catch (const std::exception& exception) {
    std::fprintf(stderr, "NAOqi: %s\n", exception.what());
    return 1;
  }
  return 0;
}
