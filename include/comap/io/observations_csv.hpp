/// @file
/// One robot's observation file: `id,x,y` (robot frame) or `id,range,bearing` rows, optional sigma and covariance columns.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/observation.hpp>
#include <comap/core/result.hpp>
#include <comap/io/csv.hpp>
#include <comap/io/csv_columns.hpp>
#include <comap/io/known_landmarks_csv.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <istream>
#include <map>
#include <string>
#include <system_error>
#include <vector>

namespace comap::io {

/// Standard deviations a row gets for the sigma columns its file leaves out.
/// 0.05 m is about the range error of a 0.155 m Naomark seen at 2 m with half a QVGA pixel of
/// error on its apparent size (notes/naoqi); 0.02 rad (1.1 deg) on the bearing also covers the
/// head-joint and camera-calibration errors of a NAO, beyond its half-pixel detection noise.
template <typename Scalar> struct ObservationsCsvOptions {
  Scalar sigma_xy = Scalar(0.05);       ///< default sigma_x and sigma_y [m], for id,x,y files
  Scalar sigma_range = Scalar(0.05);    ///< default sigma_range [m], for id,range,bearing files
  Scalar sigma_bearing = Scalar(0.02);  ///< default sigma_bearing [rad], for id,range,bearing files
};

namespace detail {
/// Field @p index of @p row as a standard deviation: a finite number > 0.
/// @return parseNumberField()'s errors, or kInvalidCovariance (zero or negative) at the field
template <typename Scalar> Result<Scalar, ParseError> parseSigmaField(const CsvRow& row, std::size_t index, const std::string& name) {
  const auto sigma = parseNumberField<Scalar>(row, index, name);
  if (!sigma) return sigma.error();
  if (!(*sigma > Scalar(0))) {
    return fieldError(row, index, Error::kInvalidCovariance, name + " must be positive, got " + row[index]);
  }
  return *sigma;
}

/// @brief Why bearing @p text (= @p bearing, |bearing| > pi) is refused (angleOutOfRangeMessage()).
inline std::string bearingOutOfRangeMessage(const std::string& text, double bearing) {
  return angleOutOfRangeMessage("bearing", text, bearing);
}

/// @brief The covariance entry c of an x, y row from field @p index: the value itself for
/// sigma_xy [m^2], rho sx sy for correlation (rho in (-1, 1)); [sx^2, c; c, sy^2] must be
/// positive definite (checkCovariance).
/// @return parseNumberField()'s errors, or kInvalidCovariance at the field
template <typename Scalar>
Result<Scalar, ParseError> parseCovarianceField(const CsvRow& row, std::size_t index, const std::string& name, Scalar sx,
                                                Scalar sy) {
  const auto value = parseNumberField<Scalar>(row, index, name);
  if (!value) return value.error();
  const bool correlation = name == "correlation";
  if (correlation && !(std::abs(*value) < Scalar(1))) {
    return fieldError(row, index, Error::kInvalidCovariance, "correlation must lie in (-1, 1), got " + row[index]);
  }
  const Scalar off_diagonal = correlation ? *value * sx * sy : *value;
  Matrix2<Scalar> covariance;
  covariance << sx * sx, off_diagonal, off_diagonal, sy * sy;
  if (!checkCovariance(covariance)) {
    const std::string bound = correlation ? "its magnitude too close to 1 for this number type"
                                          : "|sigma_xy| must be below sigma_x sigma_y = " +
                                                sixDigitText(static_cast<double>(sx) * static_cast<double>(sy));
    return fieldError(row, index, Error::kInvalidCovariance,
                      name + " " + row[index] + " makes the covariance not positive definite (" + bound + ")");
  }
  return off_diagonal;
}

/// The column's value in @p row when the file has it, else @p fallback.
template <typename Scalar>
Result<Scalar, ParseError> sigmaOrDefault(const CsvRow& row, const CsvColumns& columns, const std::string& name, Scalar fallback) {
  if (!columns.has(name)) return fallback;
  return parseSigmaField<Scalar>(row, columns[name], name);
}
}  // namespace detail

/// @brief Parse one robot's observations. The header names the columns (any order, any ASCII
/// case, each at most once, no others) and the file is one of two kinds:
///   id,x,y                 the landmark's position in the robot frame [m] (x forward, y left),
///                          the study's per-robot export; optional sigma_x, sigma_y [m] and one of
///                          sigma_xy [m^2] (the covariance entry, may be negative) or correlation
///                          rho in (-1, 1): covariance [sigma_x^2, c; c, sigma_y^2] in the robot
///                          frame, c = sigma_xy or rho sigma_x sigma_y (0 without either column)
///   id,range,bearing       range r [m] > 0 and bearing b [rad, counter-clockwise from x] in
///                          [-pi, pi]; optional sigma_range [m], sigma_bearing [rad]:
///                          Observation::fromRangeBearing
/// A sigma column left out takes its default from @p options (0.05 m; 0.05 m and 0.02 rad); a
/// sigma must be > 0. id is an integer > 0. Each id appears at most once: a file holds what the
/// robot reports after fusing its sweeps (repeats are an error, not averaged, so that a misread
/// or a second mark with the same id does not vanish into a mean; fuse sweeps with sweeps.hpp).
/// An empty file (header only) gives no observations. Observations keep the file's order.
/// @param name the file name in errors
/// @return the observations, or a ParseError at the offending field: kEmptyInput (no header),
/// kMalformedInput (unknown, repeated or missing column, x,y mixed with range,bearing, a sigma
/// or covariance column of the other kind, sigma_xy with correlation, wrong field count,
/// non-numeric field), kNonFiniteInput (inf, nan), kInvalidId (id <= 0), kInvalidDistance (range
/// <= 0), kBearingOutOfRange (|bearing| > pi: degrees?), kInvalidCovariance (sigma <= 0, |rho| >=
/// 1, a sigma_xy or rho that leaves the covariance not positive definite, or a covariance too small
/// for Scalar), kDuplicateId (an id repeated; the message names its first line)
template <typename Scalar>
Result<std::vector<Observation<Scalar>>, ParseError> readObservationsCsv(std::istream& in, const std::string& name,
                                                                          const ObservationsCsvOptions<Scalar>& options = {}) {
  static_assert(comap::detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  auto table = readCsv(in, name);
  if (!table) return table.error();
  const CsvRow& header = table->header;
  const auto found = findCsvColumns(
      header, {"id", "x", "y", "range", "bearing", "sigma_x", "sigma_y", "sigma_range", "sigma_bearing", "sigma_xy",
               "correlation"});
  if (!found) return found.error();
  const CsvColumns& columns = *found;
  if (auto id = requireCsvColumn(columns, header, "id", "every observation file needs id"); !id) return id.error();
  const bool cartesian = columns.has("x") || columns.has("y");
  const bool polar = columns.has("range") || columns.has("bearing");
  if (cartesian && polar) {
    const std::size_t second = std::max(std::min(columns["x"], columns["y"]), std::min(columns["range"], columns["bearing"]));
    return fieldError(header, second, Error::kMalformedInput,
                      "column '" + header[second] + "': a file has either x, y or range, bearing columns, not both");
  }
  if (!cartesian && !polar) {
    return ParseError{Error::kMalformedInput, header.file, header.line, 1,
                      "missing columns: either x, y (robot frame) or range, bearing"};
  }
  const char* const first = cartesian ? "x" : "range";
  const char* const second = cartesian ? "y" : "bearing";
  const std::string pair = std::string(first) + ", " + second;
  if (auto a = requireCsvColumn(columns, header, first, "it goes with " + pair); !a) return a.error();
  if (auto b = requireCsvColumn(columns, header, second, "it goes with " + pair); !b) return b.error();
  const std::vector<const char*> polar_sigmas = {"sigma_range", "sigma_bearing"};
  const std::vector<const char*> cartesian_sigmas = {"sigma_x", "sigma_y", "sigma_xy", "correlation"};
  for (const char* other : cartesian ? polar_sigmas : cartesian_sigmas) {
    if (columns.has(other)) {
      return fieldError(header, columns[other], Error::kMalformedInput,
                        "column '" + header[columns[other]] + "' does not go with " + pair +
                            (cartesian ? " (use sigma_x, sigma_y)" : " (use sigma_range, sigma_bearing)"));
    }
  }
  if (columns.has("sigma_xy") && columns.has("correlation")) {
    const std::size_t later = std::max(columns["sigma_xy"], columns["correlation"]);
    return fieldError(header, later, Error::kMalformedInput,
                      "column '" + header[later] + "': give the covariance as sigma_xy or as correlation, not both");
  }
  const char* const covariance_name = columns.has("sigma_xy") ? "sigma_xy" : "correlation";

  std::vector<Observation<Scalar>> observations;
  std::map<LandmarkId, int> first_line;
  for (const CsvRow& row : table->rows) {
    if (auto count = expectFieldCount(row, columns.header_size, "an observation row"); !count) return count.error();
    const auto id = detail::parseLandmarkIdField(row, columns["id"]);
    if (!id) return id.error();
    const auto a = parseNumberField<Scalar>(row, columns[first], first);
    if (!a) return a.error();
    const auto b = parseNumberField<Scalar>(row, columns[second], second);
    if (!b) return b.error();
    Observation<Scalar> observation;
    std::size_t sigma_column = columns["id"];
    if (cartesian) {
      const auto sx = detail::sigmaOrDefault<Scalar>(row, columns, "sigma_x", options.sigma_xy);
      if (!sx) return sx.error();
      const auto sy = detail::sigmaOrDefault<Scalar>(row, columns, "sigma_y", options.sigma_xy);
      if (!sy) return sy.error();
      if (columns.has("sigma_x")) sigma_column = columns["sigma_x"];
      else if (columns.has("sigma_y")) sigma_column = columns["sigma_y"];
      Matrix2<Scalar> covariance;
      covariance << *sx * *sx, Scalar(0), Scalar(0), *sy * *sy;
      // Sigmas too small for Scalar are reported below, at their column, not as a bad covariance entry.
      if (columns.has(covariance_name) && checkCovariance(covariance)) {
        const auto off_diagonal = detail::parseCovarianceField<Scalar>(row, columns[covariance_name], covariance_name, *sx, *sy);
        if (!off_diagonal) return off_diagonal.error();
        covariance(0, 1) = covariance(1, 0) = *off_diagonal;
      }
      observation = Observation<Scalar>::fromPoint(*id, Vector2<Scalar>(*a, *b), covariance);
    } else {
      if (!(*a > Scalar(0))) {
        return fieldError(row, columns["range"], Error::kInvalidDistance, "range must be positive, got " + row[columns["range"]]);
      }
      if (const Status plausible = checkRangeBearing(*a, *b); !plausible) {  // kBearingOutOfRange: the range is checked
        return fieldError(row, columns["bearing"], plausible.error(),
                          detail::bearingOutOfRangeMessage(row[columns["bearing"]], static_cast<double>(*b)));
      }
      const auto sr = detail::sigmaOrDefault<Scalar>(row, columns, "sigma_range", options.sigma_range);
      if (!sr) return sr.error();
      const auto sb = detail::sigmaOrDefault<Scalar>(row, columns, "sigma_bearing", options.sigma_bearing);
      if (!sb) return sb.error();
      if (columns.has("sigma_range")) sigma_column = columns["sigma_range"];
      else if (columns.has("sigma_bearing")) sigma_column = columns["sigma_bearing"];
      observation = Observation<Scalar>::fromRangeBearing(*id, *a, *b, *sr, *sb);
    }
    if (const Status valid = checkObservation(observation); !valid) {
      return fieldError(row, sigma_column, valid.error(),
                        std::string(toString(valid.error())) + " (sigmas too small for this number type?)");
    }
    if (const auto earlier = first_line.find(*id); earlier != first_line.end()) {
      return fieldError(row, columns["id"], Error::kDuplicateId,
                        "landmark id " + std::to_string(*id) + " is observed twice (first on line " +
                            std::to_string(earlier->second) + "); fuse repeated sightings before writing the file");
    }
    first_line.emplace(*id, row.line);
    observations.push_back(observation);
  }
  return observations;
}

/// @brief readObservationsCsv() of the file at @p path (errors name it as given).
/// @return kIoError when it cannot be opened or read, else as readObservationsCsv()
template <typename Scalar>
Result<std::vector<Observation<Scalar>>, ParseError> readObservationsCsvFile(const std::string& path,
                                                                              const ObservationsCsvOptions<Scalar>& options = {}) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return ParseError{Error::kIoError, path, 0, 0, "cannot open file for reading"};
  auto observations = readObservationsCsv<Scalar>(file, path, options);
  if (file.bad()) return ParseError{Error::kIoError, path, 0, 0, "read error"};
  return observations;
}

}  // namespace comap::io

#ifdef COMAP_IO_INSTANCE
namespace comap::io {
COMAP_IO_INSTANCE Result<std::vector<Observation<float>>, ParseError> readObservationsCsv(std::istream&, const std::string&, const ObservationsCsvOptions<float>&);
COMAP_IO_INSTANCE Result<std::vector<Observation<double>>, ParseError> readObservationsCsv(std::istream&, const std::string&, const ObservationsCsvOptions<double>&);
COMAP_IO_INSTANCE Result<std::vector<Observation<float>>, ParseError> readObservationsCsvFile(const std::string&, const ObservationsCsvOptions<float>&);
COMAP_IO_INSTANCE Result<std::vector<Observation<double>>, ParseError> readObservationsCsvFile(const std::string&, const ObservationsCsvOptions<double>&);
}  // namespace comap::io
#endif
