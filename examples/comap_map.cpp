// comap-map: map real robots' observations without writing C++. Reads the known landmarks and one
// observation file per robot, localizes every robot, places and fuses the unknown landmarks, and
// writes the study's map CSV (stdout or --out) and, on request, an SVG picture of the map.
#include "command_line.hpp"

#include <comap/io/csv.hpp>
#include <comap/io/file_output.hpp>
#include <comap/io/known_landmarks_csv.hpp>
#include <comap/io/map_csv.hpp>
#include <comap/io/observations_csv.hpp>
#include <comap/io/svg_map.hpp>
#include <comap/map/map_solver.hpp>

#include <algorithm>
#include <optional>
#include <cstdio>
#include <exception>
#include <string>
#include <utility>
#include <vector>

namespace {

constexpr int kExitMapComplete = 0;
constexpr int kExitRobotNotLocalized = 1;
constexpr int kExitBadInput = tools::kExitBadInput;
constexpr int kExitCannotWrite = 3;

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
  known landmarks   id,x,y            id an integer > 0, each id once; x, y in the map frame;
                                      at least one landmark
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
for each localized robot, KnownLandmark,id,x,y,- and UnknownLandmark,id,x,y,- (by id,
fused over the robots that saw it).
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
  if (!solver.empty()) {
    bool found = false;
    for (const auto candidate : {comap::PoseSolver::kAuto, comap::PoseSolver::kJoint, comap::PoseSolver::kMaximumLikelihood,
                                 comap::PoseSolver::kClosedForm, comap::PoseSolver::kStudyPairwise, comap::PoseSolver::kRobust}) {
      if (solver == comap::toString(candidate)) {
        arguments.solver = candidate;
        found = true;
      }
    }
    if (!found) return command_line.fail("unknown solver '" + solver + "' (expected auto, joint, ml, closed, pairwise or robust)");
  }
  if (joint) arguments.solver = comap::PoseSolver::kJoint;
  if (app.count("--precision") > 0) {
    if (precision.size() != 1 || precision[0] < '0' || precision[0] > '9') {
      return command_line.fail("'--precision " + precision + "': expected a digit from 0 to 9");
    }
    arguments.precision = precision[0] - '0';
  }
  if (arguments.known_file.empty()) return command_line.fail("missing '--known FILE'");
  if (arguments.robots.empty()) return command_line.fail("missing '--robot NAME=FILE'");
  if (!arguments.out_file.empty() && arguments.out_file == arguments.svg_file) {
    return command_line.fail("'--out' and '--svg' name the same file");
  }
  return std::nullopt;
}

void complain(const std::string& message) { std::fprintf(stderr, "comap-map: %s\n", message.c_str()); }

std::string joinIds(const std::vector<comap::LandmarkId>& ids) {
  std::string text;
  for (std::size_t k = 0; k < ids.size(); ++k) text += (k == 0 ? "" : ", ") + std::to_string(ids[k]);
  return text;
}

/// Why a robot's known landmarks fail the fit test, in metres: ": landmarks 3 and 7 are ...".
std::string inconsistency(const comap::SharedMap<double>& map, const comap::RobotEntry<double>& robot) {
  const auto fit = comap::testFit(comap::associate(map.knownLandmarks(), robot.observations).known);
  if (!fit || fit->consistent) return " (a misread id no majority outvotes?)";
  return ": " + comap::describe(*fit) + "; bearings in degrees, a wrong mark size or a misread id?";
}

/// One line per robot the map could not localize, and notes on rejected landmarks and conflicts.
/// @return true when every robot was localized
bool reportRobots(const comap::SharedMap<double>& map, const std::vector<RobotArgument>& robots) {
  bool all_localized = true;
  for (std::size_t r = 0; r < robots.size(); ++r) {
    const comap::RobotEntry<double>& robot = map.robots()[r];
    std::vector<comap::LandmarkId> known_seen;
    for (const auto& observation : robot.observations) {
      if (map.knownLandmarks().contains(observation.id)) known_seen.push_back(observation.id);
    }
    const std::string who = "robot '" + robot.name + "' (" + robots[r].file + ")";
    if (!robot.estimate) {
      all_localized = false;
      const std::string seen = known_seen.empty() ? "it sees no known landmark"
                                                  : "it sees " + std::to_string(known_seen.size()) + ": " + joinIds(known_seen);
      const std::size_t others = robot.observations.size() - known_seen.size();
      const bool joint = map.solverUsed() == comap::PoseSolver::kJoint &&
                         robot.estimate.error() == comap::Error::kTooFewLandmarks;
      std::string message = who;
      message += " not localized: ";
      message += comap::toString(robot.estimate.error());
      if (joint) message += ", and the joint solve cannot reach it through the others' landmarks";
      if (robot.estimate.error() == comap::Error::kInconsistentObservations) message += inconsistency(map, robot);
      message.append(" (").append(seen).append("); left out of the map");
      if (others > 0) message.append(" with its ").append(std::to_string(others)).append(" other observation(s)");
      complain(message);
    } else if (!robot.estimate->rejected.empty()) {
      complain("note: " + who + " localized without known landmark(s) " + joinIds(robot.estimate->rejected) +
               " (inconsistent with the others: misread id?)");
    }
  }
  for (const auto& landmark : map.unknownLandmarks()) {
    if (!landmark.outliers.empty()) {
      std::string names;
      for (std::size_t k = 0; k < landmark.outliers.size(); ++k) {
        names += (k == 0 ? "" : ", ") + landmark.robots[landmark.outliers[k]];
      }
      complain("note: unknown landmark " + std::to_string(landmark.id) + ": the placement(s) by " + names +
               " disagree with the majority and are left out of its fusion (a misread?)");
    }
    if (!landmark.conflict) continue;
    std::string names;
    for (std::size_t k = 0; k < landmark.robots.size(); ++k) names += (k == 0 ? "" : ", ") + landmark.robots[k];
    char distance[32];
    std::snprintf(distance, sizeof(distance), "%.1f", static_cast<double>(landmark.max_mahalanobis_squared));
    complain("warning: unknown landmark " + std::to_string(landmark.id) + ": the placements by " + names +
             " disagree (squared Mahalanobis distance " + distance +
             "); the map keeps the most certain one (two marks with one id, or a misread?)");
  }
  return all_localized;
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
    return kExitBadInput;
  }
  for (const auto& landmark : known->all()) {
    if (const comap::Status added = map.addKnownLandmark(landmark.id, landmark.p_map, landmark.covariance); !added) {
      complain(arguments.known_file + ": landmark " + std::to_string(landmark.id) + ": " + comap::toString(added.error()));
      return kExitBadInput;
    }
  }
  for (const auto& robot : arguments.robots) {
    const auto observations = comap::io::readObservationsCsvFile<double>(robot.file);
    if (!observations) {
      std::fprintf(stderr, "%s\n", comap::io::toString(observations.error()).c_str());
      return kExitBadInput;
    }
    if (const comap::Status added = map.addRobot(robot.name, *observations); !added) {
      complain(robot.file + ": robot '" + robot.name + "': " + comap::toString(added.error()));
      return kExitBadInput;
    }
  }

  comap::SharedMapOptions<double> options;
  options.solver = arguments.solver;
  map.solve(options);
  const auto solver_in_words = [](comap::PoseSolver solver) {
    switch (solver) {
      case comap::PoseSolver::kStudyPairwise: return "the study's pair averaging";
      case comap::PoseSolver::kClosedForm: return "closed form";
      case comap::PoseSolver::kMaximumLikelihood: return "maximum likelihood";
      case comap::PoseSolver::kRobust: return "maximum likelihood on the consensus, misread ids rejected";
      case comap::PoseSolver::kJoint: return "every robot and unknown landmark in one estimate";
      case comap::PoseSolver::kAuto: break;
    }
    return "auto";
  };
  std::string solver_line = std::string("solver: ") + comap::toString(map.solverUsed()) + " (" +
                            solver_in_words(map.solverUsed());
  if (arguments.solver == comap::PoseSolver::kAuto) solver_line += ", chosen by auto";
  complain(solver_line + ")");
  const bool all_localized = reportRobots(map, arguments.robots);

  comap::io::MapCsvOptions csv_options;
  csv_options.with_std = arguments.with_std;
  csv_options.precision = arguments.precision;
  const std::string csv = comap::io::mapCsvString(map, csv_options);
  // Both outputs are made before either is written, so a map that cannot be drawn writes nothing.
  std::string svg;
  if (!arguments.svg_file.empty()) {
    comap::io::MapSvgOptions svg_options;
    svg_options.title = std::string("comap-map: ") + comap::toString(map.solverUsed()) + " solver";
    auto drawn = comap::io::mapSvgString(map, {}, svg_options);
    if (!drawn) {
      complain(arguments.svg_file + ": cannot draw the map: " + comap::toString(drawn.error()) + " (nothing written)");
      return kExitBadInput;
    }
    svg = std::move(*drawn);
  }
  std::vector<comap::io::OutputFile> outputs = {{arguments.out_file.empty() ? "-" : arguments.out_file, csv}};
  if (!arguments.svg_file.empty()) outputs.push_back({arguments.svg_file, std::move(svg)});
  const comap::io::OutputReport report = comap::io::writeOutputs(outputs);
  complain(comap::io::describe(report));
  if (!report.ok()) return kExitCannotWrite;
  return all_localized ? kExitMapComplete : kExitRobotNotLocalized;
} catch (const std::exception& error) {  // CLI11 or the standard library, never comap
  std::fprintf(stderr, "%s: internal error: %s\n", "comap-map", error.what());
  return tools::kExitBadInput;
}
