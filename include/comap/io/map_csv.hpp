/// @file
/// The study's map CSV (Type,ID,X,Y,Orientation; optional sigma columns): to a stream, a string or a file written whole.
#pragma once

#include <comap/io/csv.hpp>
#include <comap/io/file_output.hpp>
#include <comap/result.hpp>
#include <comap/shared_map.hpp>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <locale>
#include <ostream>
#include <sstream>
#include <string>

namespace comap::io {

/// Options of writeMapCsv().
struct MapCsvOptions {
  int precision = 3;  ///< digits after the decimal point for X, Y [m] and Orientation [rad]
  /// Add the columns SigmaX, SigmaY [m] and SigmaOrientation [rad]: square roots of the diagonal of
  /// the robot's cov_pose or the landmark's covariance (0 for a surveyed known landmark; `-` for a
  /// landmark's orientation).
  bool with_std = false;
};

namespace detail {
/// @p value with -0 after rounding to @p precision digits turned into 0, so no "-0.000" is written.
inline double withoutNegativeZero(double value, int precision) {
  return std::abs(value) < 0.5 * std::pow(10.0, -precision) ? 0.0 : value;
}
}  // namespace detail

/// @brief Write the map: the header, then `Robot,name,x,y,heading` for each localized robot (in
/// the order added; heading in (-pi, pi]), `KnownLandmark,id,x,y,-` (order added) and
/// `UnknownLandmark,id,x,y,-` (by id, fused). Robots without a pose are left out. With
/// options.with_std each row goes on with `,sx,sy,sheading` (robots) or `,sx,sy,-` (landmarks).
template <typename Scalar>
void writeMapCsv(const SharedMap<Scalar>& map, std::ostream& out, const MapCsvOptions& options = {}) {
  std::ostringstream text;
  text.imbue(std::locale::classic());
  text << std::fixed << std::setprecision(options.precision);
  text << (options.with_std ? "Type,ID,X,Y,Orientation,SigmaX,SigmaY,SigmaOrientation\n" : "Type,ID,X,Y,Orientation\n");
  const auto number = [&](Scalar value) { return detail::withoutNegativeZero(static_cast<double>(value), options.precision); };
  const auto sigma = [&](Scalar variance) { return number(std::sqrt(std::max(Scalar(0), variance))); };
  const auto landmarkSigmas = [&](const Matrix2<Scalar>& covariance) {
    if (options.with_std) text << ',' << sigma(covariance(0, 0)) << ',' << sigma(covariance(1, 1)) << ",-";
  };
  for (const auto& robot : map.robots()) {
    if (!robot.estimate) continue;
    const Pose2<Scalar>& pose = robot.estimate->T_map_robot;
    text << "Robot," << quoteCsvField(robot.name) << ',' << number(pose.x) << ',' << number(pose.y) << ','
         << number(pose.heading);
    if (options.with_std) {
      const Matrix3<Scalar>& covariance = robot.estimate->cov_pose;
      text << ',' << sigma(covariance(0, 0)) << ',' << sigma(covariance(1, 1)) << ',' << sigma(covariance(2, 2));
    }
    text << '\n';
  }
  for (const auto& landmark : map.knownLandmarks().all()) {
    text << "KnownLandmark," << landmark.id << ',' << number(landmark.p_map.x()) << ',' << number(landmark.p_map.y())
         << ",-";
    landmarkSigmas(landmark.covariance);
    text << '\n';
  }
  for (const auto& landmark : map.unknownLandmarks()) {
    text << "UnknownLandmark," << landmark.id << ',' << number(landmark.p_map.x()) << ','
         << number(landmark.p_map.y()) << ",-";
    landmarkSigmas(landmark.covariance);
    text << '\n';
  }
  out << text.str();
}

/// @brief writeMapCsv() into a string.
template <typename Scalar> std::string mapCsvString(const SharedMap<Scalar>& map, const MapCsvOptions& options = {}) {
  std::ostringstream out;
  writeMapCsv(map, out, options);
  return out.str();
}

/// @brief Write the map CSV to @p path whole or not at all (writeFileWhole: `path.tmp`, then rename).
/// @return kIoError when the temporary file cannot be written or renamed (it is then removed)
template <typename Scalar>
Status writeMapCsvFile(const SharedMap<Scalar>& map, const std::string& path, const MapCsvOptions& options = {}) {
  return writeFileWhole(path, mapCsvString(map, options));
}

}  // namespace comap::io
