// comap-plan: where should the known landmarks go? For a scenario file, the predicted position
// standard deviation (Cramer-Rao bound after the NAO's head sweeps, with the simulator's field of
// view, detection range, tilt limit and walls) of a robot at every point of the area, as an SVG
// heat map, and the figure at each of the scenario's robots.
#include "command_line.hpp"

#include <comap/io/file_output.hpp>
#include <comap/io/scenario_csv.hpp>
#include <comap/io/svg_heat_map.hpp>
#include <comap/sim/planner.hpp>

#include <cmath>
#include <cstdio>
#include <exception>
#include <algorithm>
#include <cstdlib>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace {

constexpr const char* kUsage =
    "usage: comap-plan SCENARIO.csv [--out plan.svg] [--cell M] [--heading RAD] [--camera v5|v6] [--sweeps N]\n"
    "\n"
    "Writes an SVG heat map of the predicted position standard deviation sqrt(var x + var y) [m]\n"
    "of a NAO standing at each cell of the scenario's area (the largest loop of its walls) and\n"
    "sweeping its head, localized from the known landmarks it can see. Grey cells: the robot\n"
    "cannot stand there (outside the area, within 0.15 m of a wall) or sees fewer than 2 known\n"
    "landmarks. Also prints the prediction at each robot of the scenario, and on stderr the file\n"
    "it wrote.\n"
    "\n"
    "  --out FILE      the SVG to write (default plan.svg), whole or not at all; '-' is\n"
    "                  standard output, and the predictions then go to stderr\n"
    "  --cell M        grid spacing in metres (default 0.05)\n"
    "  --heading RAD   the robots' heading everywhere (default: the first robot's, else pi/2)\n"
    "  --camera v5|v6  NAO top camera: V5 60.97 x 47.64 deg (default) or V6 56.3 x 43.7 deg\n"
    "  --sweeps N      head sweeps whose detections are averaged (default 3)\n"
    "  --help          this text\n"
    "\n"
    "Sensor model: 0.155 m Naomarks, half a QVGA pixel (1.66 mrad) of noise on alpha, beta and\n"
    "sizeX, detected from 14 to 160 px and up to 60 deg of tilt. Exit status: 0 written, 2 bad\n"
    "arguments or scenario, 3 the file could not be written.\n";

struct Arguments {
  std::string scenario;
  std::string out = "plan.svg";
  double cell = 0.05;
  std::optional<double> heading;
  bool v6 = false;
  int sweeps = 3;
};

/// Parse the command line. @return the exit status to stop with (help printed, or a bad command
/// line reported), or nothing to go on
std::optional<int> parseArguments(int argc, char** argv, tools::CommandLine& command_line, Arguments& arguments) {
  CLI::App& app = command_line.app();
  std::vector<std::string> scenarios;
  std::string camera;
  double heading = 0.0;
  app.add_option("scenario", scenarios);
  app.add_option("--out", arguments.out);
  app.add_option("--cell", arguments.cell)->check(CLI::Range(0.005, 10.0));
  app.add_option("--heading", heading)->check(CLI::Validator([](const std::string& text) {
    return std::isfinite(std::strtod(text.c_str(), nullptr)) ? std::string() : std::string("not a finite number");
  }, "NUMBER"));
  app.add_option("--camera", camera)->check(CLI::IsMember({"v5", "v6"}));
  app.add_option("--sweeps", arguments.sweeps)->check(CLI::Range(1, 100));
  if (const auto stop = command_line.parse(argc, argv)) return stop;
  if (scenarios.size() > 1) return command_line.fail("one scenario file only");
  if (scenarios.empty()) return command_line.fail("no scenario file");
  arguments.scenario = scenarios.front();
  if (app.count("--heading") > 0) arguments.heading = heading;
  arguments.v6 = camera == "v6";
  return std::nullopt;
}

}  // namespace

int main(int argc, char** argv) try {
  tools::CommandLine command_line("comap-plan", kUsage);
  Arguments arguments;
  if (const auto stop = parseArguments(argc, argv, command_line, arguments)) return *stop;
  const auto scenario = comap::io::readScenarioCsvFile<double>(arguments.scenario);
  if (!scenario) {
    std::fprintf(stderr, "%s\n", comap::io::toString(scenario.error()).c_str());
    return 2;
  }
  comap::sim::LayoutPlanOptions<double> options;
  options.cell_size = arguments.cell;
  options.sensing.num_sweeps = arguments.sweeps;
  if (arguments.v6) options.sensing.camera = comap::sim::naoV6TopCamera<double>();
  options.heading = arguments.heading ? *arguments.heading
                    : scenario->robots.empty() ? comap::pi<double> / 2.0
                                               : scenario->robots.front().T_map_robot.heading;
  const auto grid = comap::sim::planLayout(*scenario, options);
  if (!grid) {
    std::fprintf(stderr, "comap-plan: %s: %s\n", arguments.scenario.c_str(), comap::toString(grid.error()));
    return 2;
  }

  std::FILE* const text = arguments.out == "-" ? stderr : stdout;  // standard output carries the SVG alone
  std::fprintf(text, "%s: predicted position sigma (Cramer-Rao bound, %d sweeps, %s camera)\n", scenario->name.c_str(),
              options.sensing.num_sweeps, arguments.v6 ? "V6" : "V5");
  for (const auto& robot : scenario->robots) {
    const auto sigma = comap::sim::predictPositionSigma(robot.T_map_robot, scenario->known, scenario->walls, options.sensing);
    if (sigma) {
      std::fprintf(text, "  %-12s at (%.2f, %.2f, %.2f): %.4f m\n", robot.name.c_str(), robot.T_map_robot.x, robot.T_map_robot.y,
                  robot.T_map_robot.heading, *sigma);
    } else {
      std::fprintf(text, "  %-12s at (%.2f, %.2f, %.2f): %s\n", robot.name.c_str(), robot.T_map_robot.x, robot.T_map_robot.y,
                  robot.T_map_robot.heading, comap::toString(sigma.error()));
    }
  }
  int localizable = 0, standing = 0;
  double best = INFINITY;
  for (const double value : grid->values) {
    if (!std::isnan(value)) {
      ++localizable;
      best = std::min(best, value);
    }
  }
  for (int row = 0; row < grid->rows; ++row) {
    for (int column = 0; column < grid->columns; ++column) {
      const auto centre = grid->cellCentre(column, row);
      standing += scenario->area.empty() || comap::pointInPolygon(centre, scenario->area) ? 1 : 0;
    }
  }
  std::fprintf(text, "  grid %d x %d cells of %.3f m at heading %.2f rad: %d of %d cells in the area localizable",
              grid->columns, grid->rows, options.cell_size, options.heading, localizable, standing);
  if (localizable > 0) std::fprintf(text, ", best %.4f m", best);
  std::fprintf(text, "\n");

  comap::io::HeatMapOverlay<double> overlay;
  overlay.walls = scenario->walls;
  overlay.area = scenario->area;
  for (const auto& mark : scenario->known) overlay.known_landmarks.push_back({mark.id, mark.p_map});
  for (const auto& mark : scenario->unknown) overlay.unknown_landmarks.push_back({mark.id, mark.p_map});
  for (const auto& robot : scenario->robots) overlay.robots.push_back({robot.name, robot.T_map_robot});
  comap::io::HeatMapOptions svg;
  char heading[32];
  std::snprintf(heading, sizeof heading, "%.2f", options.heading);
  svg.title = scenario->name + ": predicted position sigma, robots facing " + heading + " rad";
  svg.value_label = "position sigma [m]";
  svg.missing_label = "no prediction";
  svg.value_decimals = 3;
  auto drawn = comap::io::heatMapSvgString(*grid, overlay, svg);
  if (!drawn) {
    command_line.say("cannot draw the heat map: " + std::string(comap::toString(drawn.error())) + "; nothing written");
    return 3;
  }
  const comap::io::OutputReport report = comap::io::writeOutputs({{arguments.out, std::move(*drawn)}});
  command_line.say(comap::io::describe(report));  // "wrote plan.svg", or what failed and why
  return report.ok() ? 0 : 3;
} catch (const std::exception& error) {  // CLI11 or the standard library, never comap
  std::fprintf(stderr, "%s: internal error: %s\n", "comap-plan", error.what());
  return tools::kExitBadInput;
}
