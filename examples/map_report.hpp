// What comap-map and comap-tags share after the inputs are read: the solver by name, the lines on
// standard error about the robots a map could not localize and the landmarks its fusion doubted,
// and the map CSV and SVG written all or none.
#pragma once

#include "command_line.hpp"

#include <comap/core/fit_test.hpp>
#include <comap/io/file_output.hpp>
#include <comap/io/map_csv.hpp>
#include <comap/io/svg_map.hpp>
#include <comap/map/map_solver.hpp>

#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace tools {

/// The exit statuses of the mapping tools (kExitBadInput: command_line.hpp).
inline constexpr int kExitMapComplete = 0;
inline constexpr int kExitRobotNotLocalized = 1;
inline constexpr int kExitCannotWrite = 3;

/// Every landmark of @p known into @p map, oriented ones with their yaw.
/// @return false after saying which one the map refused (a file's landmarks are checked as read)
inline bool addKnownLandmarks(const CommandLine& tool, comap::SharedMap<double>& map, const comap::KnownLandmarks<double>& known,
                              const std::string& file) {
  for (const auto& landmark : known.all()) {
    const comap::Status added =
        landmark.oriented
            ? map.addOrientedKnownLandmark(landmark.id, landmark.p_map, landmark.yaw, landmark.covariance, landmark.yaw_variance)
            : map.addKnownLandmark(landmark.id, landmark.p_map, landmark.covariance);
    if (!added) {
      tool.say(file + ": landmark " + std::to_string(landmark.id) + ": " + comap::toString(added.error()));
      return false;
    }
  }
  return true;
}

/// The pose solver named @p name (auto, joint, ml, closed, pairwise, robust), or nothing.
inline std::optional<comap::PoseSolver> poseSolverNamed(const std::string& name) {
  for (const auto candidate : {comap::PoseSolver::kAuto, comap::PoseSolver::kJoint, comap::PoseSolver::kMaximumLikelihood,
                               comap::PoseSolver::kClosedForm, comap::PoseSolver::kStudyPairwise, comap::PoseSolver::kRobust}) {
    if (name == comap::toString(candidate)) return candidate;
  }
  return std::nullopt;
}

/// @brief The --solver, --joint and --precision values the mapping tools share, checked.
/// @return the exit status of a bad value (reported), or nothing when they are good
inline std::optional<int> parseSolverAndPrecision(const CommandLine& tool, const std::string& solver, bool joint,
                                                  const std::string* precision, comap::PoseSolver& solver_out, int& precision_out) {
  if (!solver.empty()) {
    const auto named = poseSolverNamed(solver);
    if (!named) return tool.fail("unknown solver '" + solver + "' (expected auto, joint, ml, closed, pairwise or robust)");
    solver_out = *named;
  }
  if (joint) solver_out = comap::PoseSolver::kJoint;
  if (precision != nullptr) {
    if (precision->size() != 1 || (*precision)[0] < '0' || (*precision)[0] > '9') {
      return tool.fail("'--precision " + *precision + "': expected a digit from 0 to 9");
    }
    precision_out = (*precision)[0] - '0';
  }
  return std::nullopt;
}

/// The line "solver: ml (maximum likelihood[, chosen by auto])".
inline std::string solverLine(comap::PoseSolver used, comap::PoseSolver asked) {
  const char* words = "auto";
  switch (used) {
    case comap::PoseSolver::kStudyPairwise: words = "the study's pair averaging"; break;
    case comap::PoseSolver::kClosedForm: words = "closed form"; break;
    case comap::PoseSolver::kMaximumLikelihood: words = "maximum likelihood"; break;
    case comap::PoseSolver::kRobust: words = "maximum likelihood on the consensus, misread ids rejected"; break;
    case comap::PoseSolver::kJoint: words = "every robot and unknown landmark in one estimate"; break;
    case comap::PoseSolver::kAuto: break;
  }
  std::string line = std::string("solver: ") + comap::toString(used) + " (" + words;
  if (asked == comap::PoseSolver::kAuto) line += ", chosen by auto";
  return line + ")";
}

inline std::string joinIds(const std::vector<comap::LandmarkId>& ids) {
  std::string text;
  for (std::size_t k = 0; k < ids.size(); ++k) text += (k == 0 ? "" : ", ") + std::to_string(ids[k]);
  return text;
}

/// Why a robot's known landmarks fail the fit test, in metres: ": landmarks 3 and 7 are ...".
inline std::string inconsistency(const comap::SharedMap<double>& map, const comap::RobotEntry<double>& robot) {
  const auto fit = comap::testFit(comap::associate(map.knownLandmarks(), robot.observations).known);
  if (!fit || fit->consistent) return " (a misread id no majority outvotes?)";
  return ": " + comap::describe(*fit) + "; bearings in degrees, a wrong mark size or a misread id?";
}

/// One line per robot the map could not localize, and notes on rejected landmarks and conflicts.
/// @param sources what each robot was read from, in the map's robot order (named in the lines)
/// @return true when every robot was localized
inline bool reportRobots(const CommandLine& tool, const comap::SharedMap<double>& map, const std::vector<std::string>& sources) {
  bool all_localized = true;
  for (std::size_t r = 0; r < map.robots().size(); ++r) {
    const comap::RobotEntry<double>& robot = map.robots()[r];
    std::vector<comap::LandmarkId> known_seen;
    for (const auto& observation : robot.observations) {
      if (map.knownLandmarks().contains(observation.id)) known_seen.push_back(observation.id);
    }
    const std::string who = "robot '" + robot.name + "' (" + sources[r] + ")";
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
      tool.say(message);
    } else if (!robot.estimate->rejected.empty()) {
      tool.say("note: " + who + " localized without known landmark(s) " + joinIds(robot.estimate->rejected) +
               " (inconsistent with the others: misread id?)");
    }
  }
  for (const auto& landmark : map.unknownLandmarks()) {
    if (!landmark.outliers.empty()) {
      std::string names;
      for (std::size_t k = 0; k < landmark.outliers.size(); ++k) {
        names += (k == 0 ? "" : ", ") + landmark.robots[landmark.outliers[k]];
      }
      tool.say("note: unknown landmark " + std::to_string(landmark.id) + ": the placement(s) by " + names +
               " disagree with the majority and are left out of its fusion (a misread?)");
    }
    if (!landmark.conflict) continue;
    std::string names;
    for (std::size_t k = 0; k < landmark.robots.size(); ++k) names += (k == 0 ? "" : ", ") + landmark.robots[k];
    char distance[32];
    std::snprintf(distance, sizeof(distance), "%.1f", static_cast<double>(landmark.max_mahalanobis_squared));
    tool.say("warning: unknown landmark " + std::to_string(landmark.id) + ": the placements by " + names +
             " disagree (squared Mahalanobis distance " + distance +
             "); the map keeps the most certain one (two marks with one id, or a misread?)");
  }
  return all_localized;
}

/// Where and how to write a solved map.
struct MapOutputs {
  std::string out_file;  ///< the map CSV ("" or "-": standard output)
  std::string svg_file;  ///< "" for none
  comap::io::MapCsvOptions csv;
  std::string svg_title;
};

/// Both outputs made before either is written (a map that cannot be drawn writes nothing), then
/// written all or none, and the line saying what was written.
/// @return kExitMapComplete, kExitBadInput (cannot draw) or kExitCannotWrite
inline int writeMap(const CommandLine& tool, const comap::SharedMap<double>& map, const MapOutputs& outputs) {
  const std::string csv = comap::io::mapCsvString(map, outputs.csv);
  std::string svg;
  if (!outputs.svg_file.empty()) {
    comap::io::MapSvgOptions svg_options;
    svg_options.title = outputs.svg_title;
    auto drawn = comap::io::mapSvgString(map, {}, svg_options);
    if (!drawn) {
      tool.say(outputs.svg_file + ": cannot draw the map: " + comap::toString(drawn.error()) + " (nothing written)");
      return kExitBadInput;
    }
    svg = std::move(*drawn);
  }
  std::vector<comap::io::OutputFile> files = {{outputs.out_file.empty() ? "-" : outputs.out_file, csv}};
  if (!outputs.svg_file.empty()) files.push_back({outputs.svg_file, std::move(svg)});
  const comap::io::OutputReport report = comap::io::writeOutputs(files);
  tool.say(comap::io::describe(report));
  return report.ok() ? kExitMapComplete : kExitCannotWrite;
}

}  // namespace tools
