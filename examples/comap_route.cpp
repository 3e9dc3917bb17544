// comap-route: walk a robot of a scenario to a point, a landmark or another robot by the shortest
// route that keeps its clearance from the known walls; prints the route, its waypoints and the
// moves ALMotion.moveTo takes, and draws it over the room.
#include "command_line.hpp"

#include <comap/io/file_output.hpp>
#include <comap/io/scenario_csv.hpp>
#include <comap/io/svg_route.hpp>
#include <comap/map/route_planner.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace {

constexpr const char* kUsage =
    "usage: comap-route SCENARIO.csv --robot NAME (--to X,Y | --to-landmark ID | --to-robot NAME)\n"
    "                   [--heading RAD] [--radius M] [--margin M] [--sigma M] [--k K] [--svg FILE]\n"
    "\n"
    "The shortest route of robot NAME of the scenario (its Robot row: where it stands and faces)\n"
    "that keeps a clearance from every wall of the scenario and from its other robots (a square of\n"
    "the radius round each) and stays in its area (the largest loop of its walls): straight legs\n"
    "and arcs round the wall ends. Prints the route's pieces,\n"
    "the waypoints to walk (map frame; each arc by tangents at most 1 cm outside it) and the\n"
    "moves NAO's ALMotion.moveTo(x, y, theta) takes for them (robot frame: turn, walk, turn).\n"
    "\n"
    "  --to X,Y          a map point [m]; the robot ends facing along its last leg, or --heading\n"
    "  --to-landmark ID  a landmark of the scenario: stand 0.5 m in front of the wall it is on, on\n"
    "                    the side that sees it, facing it\n"
    "  --to-robot NAME   another robot of the scenario: stop 2 radius + margin from it, in sight, facing it\n"
    "  --heading RAD     the final heading with --to [rad, map frame]\n"
    "  --radius M        the robot's radius (default 0.21, a NAO) [m]\n"
    "  --margin M        kept beyond the radius (default 0.05) [m]\n"
    "  --sigma M         the robot's position standard deviation [m] (default 0): the clearance\n"
    "                    grows by K times it\n"
    "  --k K             the sigma multiplier (default 2)\n"
    "  --svg FILE        draw the route over the room (whole or not at all; '-' is standard output,\n"
    "                    and the text then goes to stderr)\n"
    "  --help            this text\n"
    "\n"
    "Exit status: 0 a route, 1 no route (the reason on stderr), 2 bad arguments or scenario\n"
    "(file:line:column), 3 the picture could not be written.\n";

struct Arguments {
  std::string scenario;
  std::string robot;
  std::optional<comap::Vector2<double>> to;
  std::optional<long long> to_landmark;
  std::optional<std::string> to_robot;
  std::optional<double> heading;
  comap::RouteOptions<double> options;
  double sigma = 0.0;
  std::string svg;
};

/// Parse the command line. @return the exit status to stop with, or nothing to go on
std::optional<int> parseArguments(int argc, char** argv, tools::CommandLine& command_line, Arguments& arguments) {
  CLI::App& app = command_line.app();
  std::vector<std::string> scenarios;
  std::string to, to_landmark, to_robot, heading, radius, margin, sigma, k;
  app.add_option("scenario", scenarios);
  app.add_option("--robot", arguments.robot);
  app.add_option("--to", to);
  app.add_option("--to-landmark", to_landmark);
  app.add_option("--to-robot", to_robot);
  app.add_option("--heading", heading);
  app.add_option("--radius", radius);
  app.add_option("--margin", margin);
  app.add_option("--sigma", sigma);
  app.add_option("--k", k);
  app.add_option("--svg", arguments.svg);
  if (const auto stop = command_line.parse(argc, argv)) return stop;
  if (scenarios.size() > 1) return command_line.fail("one scenario file only");
  if (scenarios.empty()) return command_line.fail("no scenario file");
  arguments.scenario = scenarios.front();
  if (arguments.robot.empty()) return command_line.fail("--robot NAME is required");
  const int goals = int(app.count("--to") > 0) + int(app.count("--to-landmark") > 0) + int(app.count("--to-robot") > 0);
  if (goals != 1) return command_line.fail("give one goal: --to X,Y, --to-landmark ID or --to-robot NAME");
  if (app.count("--to") > 0) {
    const std::size_t comma = to.find(',');
    const auto x = comma == std::string::npos ? std::nullopt : tools::finiteNumber(to.substr(0, comma));
    const auto y = comma == std::string::npos ? std::nullopt : tools::finiteNumber(to.substr(comma + 1));
    if (!x || !y) return command_line.fail("--to wants X,Y in metres, two finite numbers, got '" + to + "'");
    arguments.to = comap::Vector2<double>(*x, *y);
  }
  if (app.count("--to-landmark") > 0) {
    const auto id = tools::finiteNumber(to_landmark);
    if (!id || *id != std::floor(*id) || *id <= 0 || *id > 9e15) {
      return command_line.fail("--to-landmark wants a landmark id (an integer > 0), got '" + to_landmark + "'");
    }
    arguments.to_landmark = static_cast<long long>(*id);
  }
  if (app.count("--to-robot") > 0) arguments.to_robot = to_robot;
  if (app.count("--heading") > 0) {
    if (!arguments.to) return command_line.fail("--heading goes with --to (the other goals face what they go to)");
    const auto value = tools::finiteNumber(heading);
    if (!value || std::abs(*value) > 2.0 * comap::pi<double>) {
      return command_line.fail("--heading wants radians in [-2 pi, 2 pi], got '" + heading + "' (degrees?)");
    }
    arguments.heading = *value;
  }
  // Lengths in metres: a NAO is 0.21 m round; 21 would be centimetres.
  const auto length = [&](const char* name, const std::string& text, bool zero_allowed, double& into) -> std::optional<int> {
    if (app.count(name) == 0) return std::nullopt;
    const auto value = tools::finiteNumber(text);
    if (!value || *value < 0.0 || (*value == 0.0 && !zero_allowed) || *value > 5.0) {
      return command_line.fail(std::string(name) + " wants metres in " + (zero_allowed ? "[0" : "(0") + ", 5], got '" + text + "'");
    }
    into = *value;
    return std::nullopt;
  };
  if (const auto stop = length("--radius", radius, false, arguments.options.robot_radius)) return stop;
  if (const auto stop = length("--margin", margin, true, arguments.options.margin)) return stop;
  if (const auto stop = length("--sigma", sigma, true, arguments.sigma)) return stop;
  if (app.count("--k") > 0) {
    const auto value = tools::finiteNumber(k);
    if (!value || *value < 0.0 || *value > 10.0) return command_line.fail("--k wants a multiplier in [0, 10], got '" + k + "'");
    arguments.options.sigma_multiplier = *value;
  }
  return std::nullopt;
}

const comap::ScenarioRobot<double>* findRobot(const comap::Scenario<double>& scenario, const std::string& name) {
  for (const auto& robot : scenario.robots) {
    if (robot.name == name) return &robot;
  }
  return nullptr;
}

std::string robotNames(const comap::Scenario<double>& scenario) {
  std::string names;
  for (const auto& robot : scenario.robots) names += (names.empty() ? "" : ", ") + robot.name;
  return names.empty() ? "none" : names;
}

}  // namespace

int main(int argc, char** argv) try {
  tools::CommandLine command_line("comap-route", kUsage);
  Arguments arguments;
  if (const auto stop = parseArguments(argc, argv, command_line, arguments)) return *stop;
  const auto scenario = comap::io::readScenarioCsvFile<double>(arguments.scenario);
  if (!scenario) {
    std::fprintf(stderr, "%s\n", comap::io::toString(scenario.error()).c_str());
    return tools::kExitBadInput;
  }
  const comap::ScenarioRobot<double>* robot = findRobot(*scenario, arguments.robot);
  if (robot == nullptr) {
    command_line.say(arguments.scenario + ": no robot '" + arguments.robot + "' (robots: " + robotNames(*scenario) + ")");
    return tools::kExitBadInput;
  }

  // The goal(s) and how the report names them.
  std::vector<comap::RouteGoal<double>> goals;
  char what[160];
  if (arguments.to) {
    goals.push_back(comap::pointGoal<double>(*arguments.to, arguments.heading));
    std::snprintf(what, sizeof what, "(%.3f, %.3f)", arguments.to->x(), arguments.to->y());
  } else if (arguments.to_robot) {
    const comap::ScenarioRobot<double>* other = findRobot(*scenario, *arguments.to_robot);
    if (other == nullptr || other == robot) {
      command_line.say(arguments.scenario + ": --to-robot '" + *arguments.to_robot + "' is " +
                       (other == robot ? "the robot itself" : "no robot of it (robots: " + robotNames(*scenario) + ")"));
      return tools::kExitBadInput;
    }
    goals.push_back(comap::robotGoal<double>(other->T_map_robot.translation(), arguments.options));
    std::snprintf(what, sizeof what, "%s at (%.3f, %.3f)", other->name.c_str(), other->T_map_robot.x, other->T_map_robot.y);
  } else {
    const std::vector<comap::ScenarioMark<double>> marks = comap::allMarks(*scenario);
    const comap::ScenarioMark<double>* mark = nullptr;
    for (const auto& candidate : marks) {
      if (candidate.id == *arguments.to_landmark) mark = &candidate;
    }
    if (mark == nullptr) {
      command_line.say(arguments.scenario + ": no landmark " + std::to_string(*arguments.to_landmark));
      return tools::kExitBadInput;
    }
    goals = comap::landmarkGoals<double>(scenario->walls, scenario->area, mark->p_map, arguments.options);
    std::snprintf(what, sizeof what, "landmark %lld at (%.3f, %.3f)", *arguments.to_landmark, mark->p_map.x(), mark->p_map.y());
  }
  if (goals.empty()) {
    command_line.say(std::string("no route for ") + robot->name + " to " + what +
                     ": no place 0.5 m in front of it in the area that sees it; nothing written");
    return 1;
  }
  // The other robots stand where they are: each a square of the robot radius round it (the one
  // gone to is not one: its goal keeps clear of it).
  std::vector<comap::Segment2<double>> walls = scenario->walls;
  std::string obstacles;
  for (const auto& other : scenario->robots) {
    if (&other == robot || (arguments.to_robot && other.name == *arguments.to_robot)) continue;
    for (const auto& side : comap::robotFootprint(other.T_map_robot, arguments.options.robot_radius)) walls.push_back(side);
    obstacles += (obstacles.empty() ? "" : ", ") + other.name;
  }
  const comap::Matrix2<double> covariance = arguments.sigma * arguments.sigma * comap::Matrix2<double>::Identity();
  const auto route = comap::planRoute(walls, scenario->area, robot->T_map_robot, goals, arguments.options, covariance);
  if (!route) {
    if (route.error().error != comap::Error::kNoRoute) {
      command_line.say(arguments.scenario + ": " + comap::toString(route.error()));
      return tools::kExitBadInput;
    }
    std::string reason = comap::toString(route.error());
    if (!obstacles.empty() &&
        comap::planRoute(scenario->walls, scenario->area, robot->T_map_robot, goals, arguments.options, covariance)) {
      reason = obstacles + " in the way (without the other robots there is a route)";
    }
    command_line.say(std::string("no route for ") + robot->name + " to " + what + ": " + reason + "; nothing written");
    return 1;
  }

  std::FILE* const text = arguments.svg == "-" ? stderr : stdout;  // standard output carries the SVG alone
  std::fprintf(text, "%s: %s to %s, clearance %.3f m%s\n", scenario->name.c_str(), robot->name.c_str(), what, route->clearance,
               obstacles.empty() ? "" : (", round " + obstacles).c_str());
  std::fprintf(text, "route: %.3f m, %zu pieces (its end %.3f m away as the crow flies)\n", route->length, route->pieces.size(),
               (route->end.translation() - robot->T_map_robot.translation()).norm());
  for (const auto& piece : route->pieces) {
    std::fprintf(text, "  %s (%.3f, %.3f) -> (%.3f, %.3f) %.3f m", piece.is_arc ? "arc" : "leg", piece.from.x(), piece.from.y(),
                 piece.to.x(), piece.to.y(), piece.length);
    if (piece.is_arc) {
      std::fprintf(text, " round (%.3f, %.3f), %s", piece.centre.x(), piece.centre.y(),
                   piece.counter_clockwise ? "counter-clockwise" : "clockwise");
    }
    std::fprintf(text, "\n");
  }
  std::fprintf(text, "waypoints (map frame, m; arcs by tangents):\n");
  for (const auto& waypoint : route->waypoints) std::fprintf(text, "  %.3f,%.3f\n", waypoint.x(), waypoint.y());
  std::fprintf(text, "moves (ALMotion.moveTo x, y, theta; robot frame):\n");
  for (const auto& move : route->moves) {
    if (move.x == 0.0 && move.y == 0.0) {
      std::fprintf(text, "  moveTo(0, 0, %.4f)    turn %.1f deg\n", move.theta, move.theta * 180.0 / comap::pi<double>);
    } else {
      std::fprintf(text, "  moveTo(%.4f, 0, 0)    walk %.3f m\n", move.x, move.x);
    }
  }
  std::fprintf(text, "ends at (%.3f, %.3f), heading %.3f rad\n", route->end.x, route->end.y, route->end.heading);

  if (arguments.svg.empty()) return 0;
  comap::io::RouteSvgOptions svg;
  svg.title = scenario->name + ": " + robot->name + " to " + what;
  auto drawn = comap::io::routeSvgString(comap::io::routeSvgScene(*scenario, robot->name, *route), svg);
  if (!drawn) {
    command_line.say("cannot draw the route: " + std::string(comap::toString(drawn.error())) + "; nothing written");
    return 3;
  }
  const comap::io::OutputReport report = comap::io::writeOutputs({{arguments.svg, std::move(*drawn)}});
  command_line.say(comap::io::describe(report));
  return report.ok() ? 0 : 3;
} catch (const std::exception& error) {  // CLI11 or the standard library, never comap
  std::fprintf(stderr, "%s: internal error: %s\n", "comap-route", error.what());
  return tools::kExitBadInput;
}
