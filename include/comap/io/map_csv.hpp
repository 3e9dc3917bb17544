/// @file
/// The study's map CSV (header Type,ID,X,Y,Orientation): to a stream, a string or a file written whole.
#pragma once

#include <comap/io/file_output.hpp>
#include <comap/result.hpp>
#include <comap/shared_map.hpp>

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
};

/// @brief A CSV field as RFC 4180 wants it: quoted, with quotes doubled, if it holds , " or a newline.
inline std::string csvField(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char ch : text) {
    if (ch == '"') quoted += '"';
    quoted += ch;
  }
  return quoted + '"';
}

namespace detail {
/// @p value with -0 after rounding to @p precision digits turned into 0, so no "-0.000" is written.
inline double withoutNegativeZero(double value, int precision) {
  return std::abs(value) < 0.5 * std::pow(10.0, -precision) ? 0.0 : value;
}
}  // namespace detail

/// @brief Write the map: the header, then `Robot,name,x,y,heading` for each localized robot (in
/// the order added; heading in (-pi, pi]), `KnownLandmark,id,x,y,-` (order added) and
/// `UnknownLandmark,id,x,y,-` (by id, fused). Robots without a pose are left out.
template <typename Scalar>
void writeMapCsv(const SharedMap<Scalar>& map, std::ostream& out, const MapCsvOptions& options = {}) {
  std::ostringstream text;
  text.imbue(std::locale::classic());
  text << std::fixed << std::setprecision(options.precision);
  text << "Type,ID,X,Y,Orientation\n";
  const auto number = [&](Scalar value) { return detail::withoutNegativeZero(static_cast<double>(value), options.precision); };
  for (const auto& robot : map.robots()) {
    if (!robot.estimate) continue;
    const Pose2<Scalar>& pose = robot.estimate->T_map_robot;
    text << "Robot," << csvField(robot.name) << ',' << number(pose.x) << ',' << number(pose.y) << ','
         << number(pose.heading) << '\n';
  }
  for (const auto& landmark : map.knownLandmarks().all()) {
    text << "KnownLandmark," << landmark.id << ',' << number(landmark.p_map.x()) << ',' << number(landmark.p_map.y())
         << ",-\n";
  }
  for (const auto& landmark : map.unknownLandmarks()) {
    text << "UnknownLandmark," << landmark.id << ',' << number(landmark.p_map.x()) << ','
         << number(landmark.p_map.y()) << ",-\n";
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
