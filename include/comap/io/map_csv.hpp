/// @file
/// The study's map CSV (Type,ID,X,Y,Orientation; optional sigma columns): written from a SharedMap
/// to a stream, a string or a file written whole, and read back with every error at file:line:column.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/result.hpp>
#include <comap/io/csv.hpp>
#include <comap/io/csv_columns.hpp>
#include <comap/io/file_output.hpp>
#include <comap/io/known_landmarks_csv.hpp>
#include <comap/map/shared_map.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <iomanip>
#include <istream>
#include <locale>
#include <map>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

namespace comap::io {

/// A robot row of a map CSV file: its name, pose and, when the file has them, the standard
/// deviations of x, y [m] and heading [rad].
template <typename Scalar> struct MapCsvRobot {
  std::string name;
  Pose2<Scalar> T_map_robot;
  std::optional<Vector3<Scalar>> sigma;
};

/// A landmark row of a map CSV file: its id, map position and, when the file has them, the
/// standard deviations of x and y [m]; an oriented landmark's yaw [rad] (the Orientation column)
/// and that yaw's standard deviation (SigmaOrientation).
template <typename Scalar> struct MapCsvLandmark {
  LandmarkId id = 0;
  Vector2<Scalar> p_map = Vector2<Scalar>::Zero();
  std::optional<Vector2<Scalar>> sigma;
  std::optional<Scalar> yaw;
  std::optional<Scalar> yaw_sigma;
};

/// The rows of a map CSV file by type, each in file order.
template <typename Scalar> struct MapCsv {
  std::vector<MapCsvRobot<Scalar>> robots;
  std::vector<MapCsvLandmark<Scalar>> known_landmarks;
  std::vector<MapCsvLandmark<Scalar>> unknown_landmarks;
};

/// Options of writeMapCsv().
struct MapCsvOptions {
  /// digits after the decimal point for X, Y [m] and Orientation [rad]; < 0: the shortest text that
  /// reads back as the same number (exact round trips)
  int precision = 3;
  /// Add the columns SigmaX, SigmaY [m] and SigmaOrientation [rad]: square roots of the diagonal of
  /// the robot's cov_pose or the landmark's covariance (0 for a surveyed known landmark; for a
  /// landmark's orientation its yaw's, `-` when it has none).
  bool with_std = false;
};

namespace detail {
/// @p value with -0 after rounding to @p precision digits turned into 0, so no "-0.000" is written.
inline double withoutNegativeZero(double value, int precision) {
  return std::abs(value) < 0.5 * std::pow(10.0, -precision) ? 0.0 : value;
}
}  // namespace detail

/// @brief The rows writeMapCsv() writes for @p map: each localized robot (in the order added;
/// heading in (-pi, pi]), the known landmarks (order added) and the fused unknown landmarks (by
/// id), every sigma the square root of its variance (0 for a surveyed known landmark); oriented
/// landmarks with their yaw.
template <typename Scalar> MapCsv<Scalar> mapCsvOf(const SharedMap<Scalar>& map) {
  const auto sigma = [](Scalar variance) { return std::sqrt(std::max(Scalar(0), variance)); };
  const auto landmarkRow = [&](const auto& landmark) {
    MapCsvLandmark<Scalar> row{landmark.id, landmark.p_map,
                               Vector2<Scalar>(sigma(landmark.covariance(0, 0)), sigma(landmark.covariance(1, 1))), std::nullopt,
                               std::nullopt};
    if (landmark.oriented) {
      row.yaw = landmark.yaw;
      row.yaw_sigma = sigma(landmark.yaw_variance);
    }
    return row;
  };
  MapCsv<Scalar> rows;
  for (const auto& robot : map.robots()) {
    if (!robot.estimate) continue;
    const Matrix3<Scalar>& covariance = robot.estimate->cov_pose;
    rows.robots.push_back({robot.name, robot.estimate->T_map_robot,
                           Vector3<Scalar>(sigma(covariance(0, 0)), sigma(covariance(1, 1)), sigma(covariance(2, 2)))});
  }
  for (const auto& landmark : map.knownLandmarks().all()) rows.known_landmarks.push_back(landmarkRow(landmark));
  for (const auto& landmark : map.unknownLandmarks()) rows.unknown_landmarks.push_back(landmarkRow(landmark));
  return rows;
}

/// @brief Write @p rows: the header, then `Robot,name,x,y,heading` per robot, `KnownLandmark,id,x,y,-`
/// and `UnknownLandmark,id,x,y,-` (an oriented landmark's yaw in place of the `-`). With
/// options.with_std each row goes on with `,sx,sy,sheading` (robots) or `,sx,sy,-` (landmarks;
/// an oriented one's yaw sigma in place of the `-`), or `,-,-,-` for a row without sigmas. -0 is
/// written as 0.
template <typename Scalar> void writeMapCsv(const MapCsv<Scalar>& rows, std::ostream& out, const MapCsvOptions& options = {}) {
  std::ostringstream text;
  text.imbue(std::locale::classic());
  if (options.precision >= 0) text << std::fixed << std::setprecision(options.precision);
  text << (options.with_std ? "Type,ID,X,Y,Orientation,SigmaX,SigmaY,SigmaOrientation\n" : "Type,ID,X,Y,Orientation\n");
  const auto number = [&](Scalar value) {
    if (options.precision < 0) {
      text << (value == Scalar(0) ? std::string("0") : shortestNumberText(value));
    } else {
      text << detail::withoutNegativeZero(static_cast<double>(value), options.precision);
    }
  };
  const auto numbers = [&](std::initializer_list<Scalar> values) {
    for (const Scalar value : values) {
      text << ',';
      number(value);
    }
  };
  for (const auto& robot : rows.robots) {
    text << "Robot," << quoteCsvField(robot.name);
    numbers({robot.T_map_robot.x, robot.T_map_robot.y, robot.T_map_robot.heading});
    if (options.with_std && robot.sigma) numbers({robot.sigma->x(), robot.sigma->y(), robot.sigma->z()});
    if (options.with_std && !robot.sigma) text << ",-,-,-";
    text << '\n';
  }
  const auto landmarks = [&](const char* type, const std::vector<MapCsvLandmark<Scalar>>& list) {
    for (const auto& landmark : list) {
      text << type << ',' << landmark.id;
      numbers({landmark.p_map.x(), landmark.p_map.y()});
      if (landmark.yaw) {
        numbers({*landmark.yaw});
      } else {
        text << ",-";
      }
      if (options.with_std && landmark.sigma) {
        numbers({landmark.sigma->x(), landmark.sigma->y()});
        if (landmark.yaw && landmark.yaw_sigma) {
          numbers({*landmark.yaw_sigma});
        } else {
          text << ",-";
        }
      }
      if (options.with_std && !landmark.sigma) {
        text << ",-,-";
        if (landmark.yaw && landmark.yaw_sigma) {
          numbers({*landmark.yaw_sigma});
        } else {
          text << ",-";
        }
      }
      text << '\n';
    }
  };
  landmarks("KnownLandmark", rows.known_landmarks);
  landmarks("UnknownLandmark", rows.unknown_landmarks);
  out << text.str();
}

/// @brief Write the map: writeMapCsv() of mapCsvOf(@p map). Robots without a pose are left out.
template <typename Scalar>
void writeMapCsv(const SharedMap<Scalar>& map, std::ostream& out, const MapCsvOptions& options = {}) {
  writeMapCsv(mapCsvOf(map), out, options);
}

/// @brief writeMapCsv() into a string.
template <typename Scalar> std::string mapCsvString(const SharedMap<Scalar>& map, const MapCsvOptions& options = {}) {
  std::ostringstream out;
  writeMapCsv(map, out, options);
  return out.str();
}

/// @brief Write the map CSV to @p path whole or not at all (writeFileWhole: a regular file replaced
/// through a temporary beside it, a symbolic link's target replaced, a FIFO or "-" written through).
/// @return kIoError when the temporary file cannot be written or renamed (it is then removed)
template <typename Scalar>
Status writeMapCsvFile(const SharedMap<Scalar>& map, const std::string& path, const MapCsvOptions& options = {}) {
  return writeFileWhole(path, mapCsvString(map, options));
}

namespace detail {

/// The sigma fields of @p row from @p first on (@p count numbers >= 0 then, for a landmark, `-`),
/// or nullopt when they are all `-`.
template <typename Scalar, int Count>
Result<std::optional<Eigen::Matrix<Scalar, Count, 1>>, ParseError> parseMapSigmas(const CsvRow& row, std::size_t first,
                                                                                bool landmark, bool oriented = false) {
  const char* names[3] = {"SigmaX", "SigmaY", "SigmaOrientation"};
  bool all_dashes = true;
  for (std::size_t k = 0; k < 3; ++k) all_dashes = all_dashes && row[first + k] == "-";
  if (all_dashes || (landmark && oriented && row[first] == "-" && row[first + 1] == "-")) {
    return std::optional<Eigen::Matrix<Scalar, Count, 1>>();
  }
  Eigen::Matrix<Scalar, Count, 1> sigma;
  for (int k = 0; k < Count; ++k) {
    const std::size_t index = first + static_cast<std::size_t>(k);
    const auto value = parseNumberField<Scalar>(row, index, names[k]);
    if (!value) return value.error();
    if (*value < Scalar(0)) return fieldError(row, index, Error::kInvalidCovariance, std::string(names[k]) + " must be >= 0, got " + row[index]);
    sigma(k) = *value;
  }
  if (landmark && !oriented && row[first + 2] != "-") {
    return fieldError(row, first + 2, Error::kMalformedInput,
                      "a landmark without an orientation has no SigmaOrientation: it must be -, got " + row[first + 2]);
  }
  return std::optional<Eigen::Matrix<Scalar, Count, 1>>(sigma);
}

}  // namespace detail

/// @brief Parse a map CSV file as writeMapCsv() writes it: the header `Type,ID,X,Y,Orientation`,
/// optionally with `SigmaX,SigmaY,SigmaOrientation` (any order, any ASCII case), then rows
/// `Robot,name,x,y,heading` (a heading outside (-pi, pi] is wrapped), `KnownLandmark,id,x,y,-` or
/// `UnknownLandmark,id,x,y,-` (an oriented landmark: its yaw for the `-`, wrapped); sigmas are
/// numbers >= 0 (`-` for the orientation of a landmark without one; an oriented landmark's may be
/// `-` too) or all three `-`. csv.hpp's rules: `#` comment and blank lines skipped, fields
/// trimmed, quotes allowed.
/// @param name the file name in errors
/// @return the rows, or a ParseError at the offending field: kEmptyInput (no header, an empty
/// robot name), kMalformedInput (unknown, repeated or missing column, wrong field count, unknown
/// row type, a SigmaOrientation for a landmark without orientation, non-numeric field), kNonFiniteInput, kInvalidId
/// (landmark id <= 0), kInvalidCovariance (a negative sigma), kDuplicateId (a robot name or a
/// landmark id used twice; the message names the line of its first use)
template <typename Scalar> Result<MapCsv<Scalar>, ParseError> readMapCsv(std::istream& in, const std::string& name) {
  static_assert(comap::detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  auto table = readCsv(in, name);
  if (!table) return table.error();
  const std::vector<std::string> known_columns = {"type", "id", "x", "y", "orientation", "sigmax", "sigmay", "sigmaorientation"};
  const auto columns = findCsvColumns(table->header, known_columns);
  if (!columns) return columns.error();
  for (const char* required : {"type", "id", "x", "y", "orientation"}) {
    if (auto present = requireCsvColumn(*columns, table->header, required, "a map needs Type, ID, X, Y, Orientation"); !present) {
      return present.error();
    }
  }
  const bool with_std = columns->has("sigmax") || columns->has("sigmay") || columns->has("sigmaorientation");
  for (const char* required : {"sigmax", "sigmay", "sigmaorientation"}) {
    if (!with_std) break;
    if (auto present = requireCsvColumn(*columns, table->header, required, "sigma columns come as SigmaX, SigmaY, SigmaOrientation"); !present) {
      return present.error();
    }
  }
  // Reorder each row's fields into the written order, so the sigma fields are consecutive.
  const std::vector<std::size_t> order = [&] {
    std::vector<std::size_t> indices;
    for (std::size_t k = 0; k < (with_std ? 8u : 5u); ++k) indices.push_back((*columns)[known_columns[k]]);
    return indices;
  }();
  MapCsv<Scalar> map;
  std::map<std::string, int> line_of_robot;
  std::map<LandmarkId, int> line_of_landmark;
  for (const CsvRow& file_row : table->rows) {
    if (auto count = expectFieldCount(file_row, columns->header_size, "a map row"); !count) return count.error();
    CsvRow row{file_row.file, file_row.line, {}};
    for (const std::size_t index : order) row.fields.push_back(file_row.fields[index]);
    const std::string& type = row[0];
    if (type != "Robot" && type != "KnownLandmark" && type != "UnknownLandmark") {
      return fieldError(row, 0, Error::kMalformedInput, "Type must be Robot, KnownLandmark or UnknownLandmark, got " + type);
    }
    const auto x = parseNumberField<Scalar>(row, 2, "X");
    if (!x) return x.error();
    const auto y = parseNumberField<Scalar>(row, 3, "Y");
    if (!y) return y.error();
    if (type == "Robot") {
      if (row[1].empty()) return fieldError(row, 1, Error::kEmptyInput, "a robot needs a name");
      if (const auto seen = line_of_robot.find(row[1]); seen != line_of_robot.end()) {
        return fieldError(row, 1, Error::kDuplicateId, "robot " + row[1] + " is listed twice (first on line " + std::to_string(seen->second) + ")");
      }
      const auto heading = parseNumberField<Scalar>(row, 4, "Orientation");
      if (!heading) return heading.error();
      MapCsvRobot<Scalar> robot{row[1], Pose2<Scalar>{*x, *y, wrapAngle(*heading)}, std::nullopt};
      if (with_std) {
        auto sigma = detail::parseMapSigmas<Scalar, 3>(row, 5, false);
        if (!sigma) return sigma.error();
        robot.sigma = *sigma;
      }
      line_of_robot.emplace(row[1], row.line);
      map.robots.push_back(std::move(robot));
      continue;
    }
    const auto id = detail::parseLandmarkIdField(row, 1);
    if (!id) return id.error();
    if (const auto seen = line_of_landmark.find(*id); seen != line_of_landmark.end()) {
      return fieldError(row, 1, Error::kDuplicateId,
                        "landmark " + std::to_string(*id) + " is listed twice (first on line " + std::to_string(seen->second) + ")");
    }
    MapCsvLandmark<Scalar> landmark{*id, Vector2<Scalar>(*x, *y), std::nullopt, std::nullopt, std::nullopt};
    if (row[4] != "-") {  // an oriented landmark's yaw
      const auto yaw = parseNumberField<Scalar>(row, 4, "Orientation");
      if (!yaw) return yaw.error();
      landmark.yaw = wrapAngle(*yaw);
    }
    if (with_std) {
      auto sigma = detail::parseMapSigmas<Scalar, 2>(row, 5, true, landmark.yaw.has_value());
      if (!sigma) return sigma.error();
      landmark.sigma = *sigma;
      if (landmark.yaw && row[7] != "-") {
        const auto yaw_sigma = parseNumberField<Scalar>(row, 7, "SigmaOrientation");
        if (!yaw_sigma) return yaw_sigma.error();
        if (*yaw_sigma < Scalar(0)) return fieldError(row, 7, Error::kInvalidCovariance, "SigmaOrientation must be >= 0, got " + row[7]);
        landmark.yaw_sigma = *yaw_sigma;
      }
    }
    line_of_landmark.emplace(*id, row.line);
    (type == "KnownLandmark" ? map.known_landmarks : map.unknown_landmarks).push_back(landmark);
  }
  return map;
}

/// @brief readMapCsv() of the file at @p path (errors name it as given).
/// @return kIoError when it cannot be opened or read, else as readMapCsv()
template <typename Scalar> Result<MapCsv<Scalar>, ParseError> readMapCsvFile(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return ParseError{Error::kIoError, path, 0, 0, "cannot open file for reading"};
  auto map = readMapCsv<Scalar>(file, path);
  if (file.bad()) return ParseError{Error::kIoError, path, 0, 0, "read error"};
  return map;
}

}  // namespace comap::io

#ifdef COMAP_IO_INSTANCE
namespace comap::io {
COMAP_IO_INSTANCE MapCsv<float> mapCsvOf(const SharedMap<float>&);
COMAP_IO_INSTANCE MapCsv<double> mapCsvOf(const SharedMap<double>&);
COMAP_IO_INSTANCE void writeMapCsv(const MapCsv<float>&, std::ostream&, const MapCsvOptions&);
COMAP_IO_INSTANCE void writeMapCsv(const MapCsv<double>&, std::ostream&, const MapCsvOptions&);
COMAP_IO_INSTANCE Result<MapCsv<float>, ParseError> readMapCsv(std::istream&, const std::string&);
COMAP_IO_INSTANCE Result<MapCsv<double>, ParseError> readMapCsv(std::istream&, const std::string&);
}  // namespace comap::io
#endif
