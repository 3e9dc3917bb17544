/// @file
/// Scenario files: `Wall,x1,y1,x2,y2`, `KnownLandmark,id,x,y`, `UnknownLandmark,id,x,y` and
/// `Robot,name,x,y,heading` rows under a header, with `#` comments; reader and writer.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/geometry.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/result.hpp>
#include <comap/io/csv.hpp>
#include <comap/io/file_output.hpp>
#include <comap/map/scenario.hpp>

#include <filesystem>
#include <fstream>
#include <istream>
#include <limits>
#include <ostream>
#include <set>
#include <sstream>
#include <string>

namespace comap::io {

/// Options of readScenarioCsv().
template <typename Scalar> struct ScenarioCsvOptions {
  /// Height of every mark's centre above the floor [m]: the format has no height column.
  Scalar mark_height = kStudyMarkHeight<Scalar>;
};

/// @brief Parse a scenario. The first line that is neither blank nor a `#` comment is the header;
/// its first field must be `Type` (the rest is free text). Then one row per line (fields trimmed,
/// numbers in metres and radians, parsed strictly):
///   Wall,x1,y1,x2,y2            a full-height wall from (x1, y1) to (x2, y2)
///   KnownLandmark,id,x,y        a mark the robots are given (id an integer > 0)
///   UnknownLandmark,id,x,y      a mark the robots must place
///   Robot,name,x,y,heading      a robot's true pose (heading wrapped to (-pi, pi])
/// Rows of each kind keep their order. Marks get options.mark_height; the area is
/// areaFromWalls(walls) (the largest loop of walls joined end to end; empty if none closes).
/// @param name the scenario's name and the file name in errors
/// @return the scenario, or a ParseError at the offending field: kMalformedInput (missing or
/// wrong header, unknown row type, wrong field count, non-numeric field, empty robot name),
/// kNonFiniteInput, kInvalidId (id <= 0), kDuplicateId (a landmark id used twice, known or
/// unknown, or a robot name used twice), kEmptyInput (no header)
template <typename Scalar>
Result<Scenario<Scalar>, ParseError> readScenarioCsv(std::istream& in, const std::string& name,
                                                          const ScenarioCsvOptions<Scalar>& options = {}) {
  static_assert(comap::detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  auto table = readCsv(in, name);
  if (!table) return table.error();
  if (table->header.size() == 0 || table->header[0] != "Type") {
    return fieldError(table->header, 0, Error::kMalformedInput, "header must start with 'Type'");
  }
  Scenario<Scalar> scenario;
  scenario.name = name;
  std::set<LandmarkId> ids;
  std::set<std::string> robot_names;
  for (const CsvRow& row : table->rows) {
    const std::string& type = row[0];
    if (type == "Wall") {
      if (auto count = expectFieldCount(row, 5, "Wall,x1,y1,x2,y2"); !count) return count.error();
      Scalar values[4];
      static const char* const kNames[4] = {"x1", "y1", "x2", "y2"};
      for (std::size_t k = 0; k < 4; ++k) {
        const auto value = parseNumberField<Scalar>(row, k + 1, kNames[k]);
        if (!value) return value.error();
        values[k] = *value;
      }
      scenario.walls.push_back({Vector2<Scalar>(values[0], values[1]), Vector2<Scalar>(values[2], values[3])});
    } else if (type == "KnownLandmark" || type == "UnknownLandmark") {
      if (auto count = expectFieldCount(row, 4, type + ",id,x,y"); !count) return count.error();
      const auto id = parseIntegerField(row, 1, "id");
      if (!id) return id.error();
      if (*id <= 0 || *id > static_cast<long long>(std::numeric_limits<LandmarkId>::max())) {
        return fieldError(row, 1, Error::kInvalidId, "landmark id must be a positive integer, got " + row[1]);
      }
      const auto x = parseNumberField<Scalar>(row, 2, "x");
      if (!x) return x.error();
      const auto y = parseNumberField<Scalar>(row, 3, "y");
      if (!y) return y.error();
      const LandmarkId landmark_id = static_cast<LandmarkId>(*id);
      if (!ids.insert(landmark_id).second) {
        return fieldError(row, 1, Error::kDuplicateId, "landmark id " + row[1] + " is used twice");
      }
      const ScenarioMark<Scalar> mark{landmark_id, Vector2<Scalar>(*x, *y), options.mark_height};
      (type == "KnownLandmark" ? scenario.known : scenario.unknown).push_back(mark);
    } else if (type == "Robot") {
      if (auto count = expectFieldCount(row, 5, "Robot,name,x,y,heading"); !count) return count.error();
      if (row[1].empty()) return fieldError(row, 1, Error::kMalformedInput, "robot name is empty");
      const auto x = parseNumberField<Scalar>(row, 2, "x");
      if (!x) return x.error();
      const auto y = parseNumberField<Scalar>(row, 3, "y");
      if (!y) return y.error();
      const auto heading = parseNumberField<Scalar>(row, 4, "heading");
      if (!heading) return heading.error();
      if (!robot_names.insert(row[1]).second) {
        return fieldError(row, 1, Error::kDuplicateId, "robot name '" + row[1] + "' is used twice");
      }
      scenario.robots.push_back({row[1], Pose2<Scalar>{*x, *y, wrapAngle(*heading)}});
    } else {
      return fieldError(row, 0, Error::kMalformedInput,
                        "unknown row type '" + type + "' (expected Wall, KnownLandmark, UnknownLandmark or Robot)");
    }
  }
  scenario.area = areaFromWalls(scenario.walls);
  return scenario;
}

/// @brief readScenarioCsv() of the file at @p path; the scenario is named after the file's stem
/// (study_exp1.csv -> "study_exp1"), errors name @p path as given.
/// @return kIoError when it cannot be opened, else as readScenarioCsv()
template <typename Scalar>
Result<Scenario<Scalar>, ParseError> readScenarioCsvFile(const std::string& path,
                                                              const ScenarioCsvOptions<Scalar>& options = {}) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return ParseError{Error::kIoError, path, 0, 0, "cannot open file for reading"};
  auto scenario = readScenarioCsv(file, path, options);
  if (file.bad()) return ParseError{Error::kIoError, path, 0, 0, "read error"};
  if (scenario) scenario->name = std::filesystem::path(path).stem().string();
  return scenario;
}

/// @brief Write a scenario that readScenarioCsv() reads back to the same values: the header
/// `Type,ID,X,Y,Heading`, a comment naming the scenario, then the walls, known landmarks, unknown
/// landmarks and robots in order, numbers in the shortest text that reads back exactly. Mark
/// heights and the area are not written (the reader sets them from its options and the walls);
/// robot names are quoted as quoteCsvField() does (a name with a line break cannot be read back).
template <typename Scalar> void writeScenarioCsv(const Scenario<Scalar>& scenario, std::ostream& out) {
  std::ostringstream text;
  const auto number = [](Scalar value) { return shortestNumberText(value); };
  text << "Type,ID,X,Y,Heading\n";
  std::string title = scenario.name;
  for (char& ch : title) {
    if (ch == '\n' || ch == '\r') ch = ' ';
  }
  if (!title.empty()) text << "# " << title << '\n';
  for (const auto& wall : scenario.walls) {
    text << "Wall," << number(wall.a.x()) << ',' << number(wall.a.y()) << ',' << number(wall.b.x()) << ','
         << number(wall.b.y()) << '\n';
  }
  for (const auto& mark : scenario.known) {
    text << "KnownLandmark," << mark.id << ',' << number(mark.p_map.x()) << ',' << number(mark.p_map.y()) << '\n';
  }
  for (const auto& mark : scenario.unknown) {
    text << "UnknownLandmark," << mark.id << ',' << number(mark.p_map.x()) << ',' << number(mark.p_map.y()) << '\n';
  }
  for (const auto& robot : scenario.robots) {
    text << "Robot," << quoteCsvField(robot.name) << ',' << number(robot.T_map_robot.x) << ',' << number(robot.T_map_robot.y) << ','
         << number(robot.T_map_robot.heading) << '\n';
  }
  out << text.str();
}

/// @brief writeScenarioCsv() into a string.
template <typename Scalar> std::string scenarioCsvString(const Scenario<Scalar>& scenario) {
  std::ostringstream out;
  writeScenarioCsv(scenario, out);
  return out.str();
}

/// @brief writeScenarioCsv() to @p path whole or not at all (writeFileWhole).
/// @return kIoError when the file cannot be written or renamed into place
template <typename Scalar> Status writeScenarioCsvFile(const Scenario<Scalar>& scenario, const std::string& path) {
  return writeFileWhole(path, scenarioCsvString(scenario));
}

}  // namespace comap::io

#ifdef COMAP_IO_INSTANCE
namespace comap::io {
COMAP_IO_INSTANCE Result<Scenario<float>, ParseError> readScenarioCsv(std::istream&, const std::string&, const ScenarioCsvOptions<float>&);
COMAP_IO_INSTANCE Result<Scenario<double>, ParseError> readScenarioCsv(std::istream&, const std::string&, const ScenarioCsvOptions<double>&);
COMAP_IO_INSTANCE void writeScenarioCsv(const Scenario<float>&, std::ostream&);
COMAP_IO_INSTANCE void writeScenarioCsv(const Scenario<double>&, std::ostream&);
}  // namespace comap::io
#endif
