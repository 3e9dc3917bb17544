/// @file
/// Known-landmark files: `id,x,y[,yaw]` rows (map frame, metres, radians) under a header, read into KnownLandmarks.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/known_landmarks.hpp>
#include <comap/core/result.hpp>
#include <comap/io/csv.hpp>
#include <comap/io/csv_columns.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <istream>
#include <limits>
#include <map>
#include <string>
#include <system_error>

namespace comap::io {

namespace detail {
/// Field @p index of @p row as a landmark id: an integer in [1, max LandmarkId].
/// @return kMalformedInput (not an integer) or kInvalidId (<= 0) at the field
inline Result<LandmarkId, ParseError> parseLandmarkIdField(const CsvRow& row, std::size_t index) {
  const auto id = parseIntegerField(row, index, "id");
  if (!id) return id.error();
  if (*id <= 0 || *id > static_cast<long long>(std::numeric_limits<LandmarkId>::max())) {
    return fieldError(row, index, Error::kInvalidId, "landmark id must be a positive integer, got " + row[index]);
  }
  return static_cast<LandmarkId>(*id);
}

/// @p value to 6 significant digits, locale-independent (std::to_chars), e.g. 0.785398.
inline std::string sixDigitText(double value) {
  char buffer[32];
  const auto [stop, status] = std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::general, 6);
  COMAP_ASSERT(status == std::errc());
  return std::string(buffer, stop);
}

/// @brief Why angle @p what @p text (= @p angle, |angle| > pi) is refused, with its reading as
/// degrees (deg pi / 180 rad) and, when |angle| <= 2 pi, wrapped to (-pi, pi] (angle -+ 2 pi).
inline std::string angleOutOfRangeMessage(const std::string& what, const std::string& text, double angle) {
  const std::string in_radians = sixDigitText(angle * pi<double> / 180.0);
  std::string message = what + " " + text + " is outside [-pi, pi]: ";
  if (std::abs(angle) <= 2 * pi<double>) {
    const double wrapped = angle > 0 ? angle - 2 * pi<double> : angle + 2 * pi<double>;
    message += "comap takes " + what + "s in (-pi, pi] (" + text + " rad wraps to " + sixDigitText(wrapped) + " rad); ";
  }
  return message + "given in degrees? comap takes radians (" + text + " deg = " + in_radians + " rad)";
}
}  // namespace detail

/// @brief Parse known landmarks: a header naming the columns `id`, `x`, `y` (any order, any ASCII
/// case, all three required) and optionally `yaw`, no others; then one landmark per line: id an
/// integer > 0, x and y its map position [m], yaw (if the column is there, `-` or empty for none)
/// the landmark's orientation in the map [rad, in [-pi, pi], up to 1e-3 beyond as pi rounded;
/// a tag on a wall: its normal's direction], which makes it an oriented landmark, parsed strictly (csv.hpp: `#` comment lines and blank lines skipped,
/// fields trimmed, quotes allowed). Landmarks keep the file's order; they are surveyed (zero
/// covariance). A file without landmarks is an error: nothing could be localized from it.
/// @param name the file name in errors
/// @return the landmarks, or a ParseError at the offending field: kEmptyInput ("no known
/// landmarks in the file": no header (line 0) or a header and no rows (the header's line)),
/// kMalformedInput (unknown or repeated column, missing column, wrong field count, non-numeric
/// field), kNonFiniteInput (inf, nan), kInvalidId (id <= 0), kBearingOutOfRange (|yaw| > pi:
/// degrees?), kDuplicateId (an id used twice; the
/// message names the line of its first use)
template <typename Scalar>
Result<KnownLandmarks<Scalar>, ParseError> readKnownLandmarksCsv(std::istream& in, const std::string& name) {
  static_assert(comap::detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  const std::string empty = "no known landmarks in the file";
  auto table = readCsv(in, name);
  if (!table) {
    if (table.error().error == Error::kEmptyInput) return ParseError{Error::kEmptyInput, name, 0, 0, empty};
    return table.error();
  }
  const auto columns = findCsvColumns(table->header, {"id", "x", "y", "yaw"});
  if (!columns) return columns.error();
  for (const char* required : {"id", "x", "y"}) {
    if (auto present = requireCsvColumn(*columns, table->header, required, "known landmarks need id, x, y"); !present) {
      return present.error();
    }
  }
  KnownLandmarks<Scalar> landmarks;
  std::map<LandmarkId, int> first_line;
  for (const CsvRow& row : table->rows) {
    if (auto count = expectFieldCount(row, columns->header_size, "a known landmark row"); !count) return count.error();
    const auto id = detail::parseLandmarkIdField(row, (*columns)["id"]);
    if (!id) return id.error();
    const auto x = parseNumberField<Scalar>(row, (*columns)["x"], "x");
    if (!x) return x.error();
    const auto y = parseNumberField<Scalar>(row, (*columns)["y"], "y");
    if (!y) return y.error();
    KnownLandmark<Scalar> landmark{*id, Vector2<Scalar>(*x, *y)};
    if (columns->has("yaw") && row[(*columns)["yaw"]] != "-" && !row[(*columns)["yaw"]].empty()) {
      const std::size_t field = (*columns)["yaw"];
      const auto yaw = parseNumberField<Scalar>(row, field, "yaw");
      if (!yaw) return yaw.error();
      // pi written to 3 or 4 decimals (3.142, 3.1416) is pi; degrees are far beyond
      if (!(std::abs(double(*yaw)) <= pi<double> + 1e-3)) {
        return fieldError(row, field, Error::kBearingOutOfRange, detail::angleOutOfRangeMessage("yaw", row[field], double(*yaw)));
      }
      landmark.oriented = true;
      landmark.yaw = wrapAngle(std::clamp(*yaw, -pi<Scalar>, pi<Scalar>));
    }
    if (const auto earlier = first_line.find(*id); earlier != first_line.end()) {
      return fieldError(row, (*columns)["id"], Error::kDuplicateId,
                        "landmark id " + std::to_string(*id) + " is used twice (first on line " +
                            std::to_string(earlier->second) + ")");
    }
    first_line.emplace(*id, row.line);
    if (const Status added = landmarks.add(landmark); !added) {
      return fieldError(row, (*columns)["id"], added.error(), toString(added.error()));
    }
  }
  if (landmarks.empty()) return ParseError{Error::kEmptyInput, name, table->header.line, 0, empty};
  return landmarks;
}

/// @brief readKnownLandmarksCsv() of the file at @p path (errors name it as given).
/// @return kIoError when it cannot be opened or read, else as readKnownLandmarksCsv()
template <typename Scalar>
Result<KnownLandmarks<Scalar>, ParseError> readKnownLandmarksCsvFile(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return ParseError{Error::kIoError, path, 0, 0, "cannot open file for reading"};
  auto landmarks = readKnownLandmarksCsv<Scalar>(file, path);
  if (file.bad()) return ParseError{Error::kIoError, path, 0, 0, "read error"};
  return landmarks;
}

}  // namespace comap::io

#ifdef COMAP_IO_INSTANCE
namespace comap::io {
COMAP_IO_INSTANCE Result<KnownLandmarks<float>, ParseError> readKnownLandmarksCsv(std::istream&, const std::string&);
COMAP_IO_INSTANCE Result<KnownLandmarks<double>, ParseError> readKnownLandmarksCsv(std::istream&, const std::string&);
COMAP_IO_INSTANCE Result<KnownLandmarks<float>, ParseError> readKnownLandmarksCsvFile(const std::string&);
COMAP_IO_INSTANCE Result<KnownLandmarks<double>, ParseError> readKnownLandmarksCsvFile(const std::string&);
}  // namespace comap::io
#endif
