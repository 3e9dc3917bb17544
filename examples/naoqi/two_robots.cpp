// comap-naoqi-two-robots: the study's program on real NAOs (libqi, NAOqi >= 2.5).
// Each robot sweeps its head three times, localizes from the known marks it sees, the unknown
// marks are mapped, the map is written to naoqi_map.csv, and the first robot says where the second is.
//   comap-naoqi-two-robots <url1> <url2> <mark diameter m> <id:x:y> <id:x:y> [<id:x:y> ...]
//   e.g. comap-naoqi-two-robots tcp://10.0.0.11:9559 tcp://10.0.0.12:9559 0.155 68:1.11:2.40 119:1.60:1.89
// Not built or run on comap's machines (no SDK there): see the README's NAOqi section.
#include "qi_interfaces.hpp"

#include <comap/comap.hpp>
#include <comap/io/map_csv.hpp>

#include <qi/session.hpp>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

namespace {

struct Robot {
  std::string name;
  qi::SessionPtr session;
};

/// Scan one robot and fuse its sweeps into observations (marks seen in every sweep).
comap::Result<std::vector<comap::Observation<double>>> scan(const Robot& robot, double mark_diameter) {
  naoqi_example::QiMotion motion(robot.session->service("ALMotion").value());
  naoqi_example::QiLandmarkMemory memory(robot.session->service("ALMemory").value(),
                                         robot.session->service("ALLandMarkDetection").value());
  comap::naoqi::HeadSweepOptions<double> options;
  options.mark_diameter = mark_diameter;
  options.subscriber = "comap_" + robot.name;
  const auto report = comap::naoqi::scanHeadSweeps(motion, memory, options);
  if (!report) return report.error();
  std::printf("%s: %d values, %d marks recorded, %d rejected\n", robot.name.c_str(), report->num_values,
              report->num_recorded, report->num_rejected);
  for (const auto& error : report->errors) std::printf("  %s\n", error.message.c_str());
  const auto fused = comap::fuseSweeps(report->sweeps);
  if (!fused) return fused.error();
  return comap::observationsOf(*fused);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 6) {
    std::fprintf(stderr, "usage: %s <url1> <url2> <mark diameter m> <id:x:y> <id:x:y> [<id:x:y> ...]\n", argv[0]);
    return 2;
  }
  const double mark_diameter = std::atof(argv[3]);
  comap::SharedMap<double> map;
  for (int i = 4; i < argc; ++i) {
    long long id = 0;
    double x = 0.0, y = 0.0;
    if (std::sscanf(argv[i], "%lld:%lf:%lf", &id, &x, &y) != 3 || !map.addKnownLandmark(id, {x, y})) {
      std::fprintf(stderr, "bad known landmark '%s' (want id:x:y, ids unique)\n", argv[i]);
      return 2;
    }
  }
  try {
    std::vector<Robot> robots = {{"robot1", qi::makeSession()}, {"robot2", qi::makeSession()}};
    for (int r = 0; r < 2; ++r) robots[r].session->connect(std::string(argv[1 + r])).value();
    for (const auto& robot : robots) {  // one after the other: each scan takes about 33 s
      const auto observations = scan(robot, mark_diameter);
      if (!observations) {
        std::fprintf(stderr, "%s: %s\n", robot.name.c_str(), comap::toString(observations.error()));
        return 1;
      }
      if (const comap::Status added = map.addRobot(robot.name, *observations); !added) {
        std::fprintf(stderr, "%s: %s\n", robot.name.c_str(), comap::toString(added.error()));
        return 1;
      }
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
  } catch (const std::exception& exception) {
    std::fprintf(stderr, "NAOqi: %s\n", exception.what());
    return 1;
  }
  return 0;
}
