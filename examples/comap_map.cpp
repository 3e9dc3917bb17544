// comap-map: map real robots' observations without writing C++. Reads the known landmarks and one
// observation file per robot, localizes every robot, places and fuses the unknown landmarks, and
// writes the study's map CSV (stdout or --out) and, on request, an SVG picture of the map.
#include "map_report.hpp"

#include <comap/io/csv.hpp>
#include <comap/io/known_landmarks_csv.hpp>
#include <comap/io/observations_csv.hpp>

#include <algorithm>
#include <optional>
#include <cstdio>
#include <exception>
#include <string>
#include <utility>
#include <vector>

namespace {

const char* const kHelp = R"(Usage: comap-map --known FILE --robot NAME=FILE [--robot NAME=FILE ...]
                 [--solver auto|joint|ml|closed|pairwise|robust] [--joint] [--out FILE]
                 [--svg FILE] [--with-std]
                 [--precision N]

Localize each robot from the known landmarks it observed, place the unknown landmarks it
observed in the map, fuse the robots' placements, and print the shared map as CSV.

Options:
  --known FILE          known landmarks, map frame (required)
  --robot NAME=FILE     one robot's observations, robot frame (at least one; NAME unique)
  --solver NAME         pose solver: auto (default) joint when two robots see one unknown
                        landmark, else ml; joint  every robot and unknown landmark in one
                        estimate, so a robot seeing one known landmark and marks the others
                        mapped is localized; ml  each robot alone, maximum likelihood with
                        full covariances; closed  closed form, isotropic noise; pairwise
                        the study's pair averaging; robust  ml on the consensus set,
                        misread ids rejected
  --joint               the same as --solver joint
  --out FILE            write the map CSV to FILE ('-' or left out: standard output)
  --svg FILE            also draw the map as SVG (landmarks, robots, 95 % ellipses)
  --with-std            add the columns SigmaX, SigmaY [m] and SigmaOrientation [rad]
  --precision N         digits after the decimal point in the CSV, 0 to 9 (default 3)
  -h, --help            print this help and exit
Options that take a value also accept --option=VALUE.

Input files are CSV: a header line naming the columns (any order, any case), one row per
line, '#' comment lines and blank lines ignored, fields may be quoted. Metres and radians.
  known landmarks   id,x,y[,yaw]      id an integer > 0, each id once; x, y in the map frame;
                                      at least one landmark; yaw [rad] (optional, '-' for
                                      none): the landmark's orientation (a tag's normal),
                                      written in the map's Orientation column
  observations      id,x,y            the landmark in the robot frame (x forward, y left),
                                      the study's per-robot export; optional columns
                                      sigma_x,sigma_y [m] (default 0.05 m each) and either
                                      sigma_xy [m^2] (the covariance entry, may be < 0) or
                                      correlation (rho in (-1, 1): sigma_xy = rho sx sy)
               or   id,range,bearing  range [m] > 0, bearing [rad] in [-pi, pi] counter-
                                      clockwise from x (a bearing beyond is refused: given
                                      in degrees?); optional columns sigma_range [m]
                                      (default 0.05 m), sigma_bearing [rad] (default 0.02)
  A sigma must be > 0 and the covariance positive definite. An id appears at most once per
  observation file (fuse repeated sightings first: a repeat is an error, not averaged).
  Ids in the known-landmark file localize the robot; all other ids are unknown landmarks.

Output: the study's map CSV, header Type,ID,X,Y,Orientation (with --with-std also
SigmaX,SigmaY,SigmaOrientation), 3 decimals unless --precision: Robot,NAME,x,y,heading
for each localized robot, KnownLandmark,id,x,y,yaw and UnknownLandmark,id,x,y,- (by id,
fused over the robots that saw it; yaw '-' for a landmark without one).
The outputs are written all or none: a file through a temporary file beside it, renamed
into place once every output is ready (a symbolic link stays a link, its target is
replaced); a FIFO, a device and '-' (standard output) are written through.

Messages go to standard error: bad input as FILE:LINE:COLUMN: message; the solver that
ran; a robot that sees fewer than 2 known landmarks (or cannot be localized for another
reason) gets one line saying why, and the rest of the map is still written, without that
robot and what only it saw; last, which outputs were written ("wrote map.csv, map.svg").

Exit status:
  0  map written, every robot localized
  1  map written, but at least one robot could not be localized (see standard error)
  2  bad command line or bad input file; nothing written
  3  an output could not be written (standard error names it and what was written)
)";

struct RobotArgument {
  std::string name;
  std::string file;
};

struct Arguments {
  std::string known_file;
  std::vector<RobotArgument> robots;
  comap::PoseSolver solver = comap::PoseSolver::kAuto;
  std::string out_file;
  std::string svg_file;
  bool with_std = false;
  int precision = 3;
};

/// Parse the command line. @return the exit status to stop with (help printed, or a bad command
/// line reported), or nothing to go on
std::optional<int> parseArguments(int argc, char** argv, tools::CommandLine& command_line, Arguments& arguments) {
  CLI::App& app = command_line.app();
  std::vector<std::string> known, robots;
  std::string solver;
  bool joint = false;
  app.add_option("--known", known);
  app.add_option("--robot", robots);
  app.add_option("--solver", solver);
  app.add_flag("--joint", joint);
  app.add_option("--out", arguments.out_file);
  app.add_option("--svg", arguments.svg_file);
  app.add_flag("--with-std", arguments.with_std);
  std::string precision;
  app.add_option("--precision", precision);
  if (const auto stop = command_line.parse(argc, argv)) return stop;
  if (known.size() > 1) return command_line.fail("option '--known' given twice");
  for (const std::string* value : {&arguments.out_file, &arguments.svg_file}) {
    if (value->empty() && (value == &arguments.out_file ? app.count("--out") : app.count("--svg")) > 0) {
      return command_line.fail(std::string("option '") + (value == &arguments.out_file ? "--out" : "--svg") +
                               "' needs a non-empty value");
    }
  }
  if (!known.empty()) arguments.known_file = known.front();
  for (const std::string& value : robots) {
    const std::size_t equals = value.find('=');
    if (equals == std::string::npos || equals == 0 || equals + 1 == value.size()) {
      return command_line.fail("'--robot " + value + "': expected NAME=FILE");
    }
    RobotArgument robot{value.substr(0, equals), value.substr(equals + 1)};
    const bool taken = std::any_of(arguments.robots.begin(), arguments.robots.end(),
                                   [&](const RobotArgument& other) { return other.name == robot.name; });
    if (taken) return command_line.fail("robot name '" + robot.name + "' given twice");
    arguments.robots.push_back(robot);
  }
  if (const auto stop = tools::parseSolverAndPrecision(command_line, solver, joint, app.count("--precision") > 0 ? &precision : nullptr,
                                                         arguments.solver, arguments.precision)) {
    return stop;
  }
  if (arguments.known_file.empty()) return command_line.fail("missing '--known FILE'");
  if (arguments.robots.empty()) return command_line.fail("missing '--robot NAME=FILE'");
  if (!arguments.out_file.empty() && arguments.out_file == arguments.svg_file) {
    return command_line.fail("'--out' and '--svg' name the same file");
  }
  return std::nullopt;
}

}  // namespace

int main(int argc, char** argv) try {
  tools::CommandLine command_line("comap-map", kHelp);
  Arguments arguments;
  if (const auto stop = parseArguments(argc, argv, command_line, arguments)) return *stop;
  if (arguments.svg_file == "-" && (arguments.out_file.empty() || arguments.out_file == "-")) {
    return command_line.fail("'--svg -' and the map CSV would both go to standard output: give '--out FILE'");
  }

  comap::SharedMap<double> map;
  const auto known = comap::io::readKnownLandmarksCsvFile<double>(arguments.known_file);
  if (!known) {
    std::fprintf(stderr, "%s\n", comap::io::toString(known.error()).c_str());
    return tools::kExitBadInput;
  }
  if (!tools::addKnownLandmarks(command_line, map, *known, arguments.known_file)) return tools::kExitBadInput;
  for (const auto& robot : arguments.robots) {
    const auto observations = comap::io::readObservationsCsvFile<double>(robot.file);
    if (!observations) {
      std::fprintf(stderr, "%s\n", comap::io::toString(observations.error()).c_str());
      return tools::kExitBadInput;
    }
    if (const comap::Status added = map.addRobot(robot.name, *observations); !added) {
      command_line.say(robot.file + ": robot '" + robot.name + "': " + comap::toString(added.error()));
      return tools::kExitBadInput;
    }
  }

  comap::SharedMapOptions<double> options;
  options.solver = arguments.solver;
  map.solve(options);
  command_line.say(tools::solverLine(map.solverUsed(), arguments.solver));
  std::vector<std::string> sources;
  for (const auto& robot : arguments.robots) sources.push_back(robot.file);
  const bool all_localized = tools::reportRobots(command_line, map, sources);

  tools::MapOutputs outputs;
  outputs.out_file = arguments.out_file;
  outputs.svg_file = arguments.svg_file;
  outputs.csv.with_std = arguments.with_std;
  outputs.csv.precision = arguments.precision;
  outputs.svg_title = std::string("comap-map: ") + comap::toString(map.solverUsed()) + " solver";
  if (const int written = tools::writeMap(command_line, map, outputs); written != tools::kExitMapComplete) return written;
  return all_localized ? tools::kExitMapComplete : tools::kExitRobotNotLocalized;
} catch (const std::exception& error) {  // CLI11 or the standard library, never comap
  std::fprintf(stderr, "%s: internal error: %s\n", "comap-map", error.what());
  return tools::kExitBadInput;
}
