/// @file
/// Reader of the UTIAS Multi-Robot Cooperative Localization and Mapping dataset (MR.CLAM; Leung,
/// Halpern, Barfoot and Liu, IJRR 30(8), 2011): whitespace-separated `.dat` files with `#` header
/// lines, every error at file:line:column.
#pragma once

#include <comap/core/result.hpp>
#include <comap/io/csv.hpp>

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <functional>
#include <istream>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace comap::io {

/// A landmark's surveyed position: subject number (6 to 20 in MR.CLAM), map position [m] and the
/// survey's standard deviations [m].
struct MrclamLandmark {
  int subject = 0;
  double x = 0.0, y = 0.0;
  double sigma_x = 0.0, sigma_y = 0.0;
};

/// One groundtruth sample of a robot: time [s], position [m], heading [rad].
struct MrclamPose {
  double time = 0.0;
  double x = 0.0, y = 0.0, heading = 0.0;
};

/// One camera measurement: time [s], the barcode read (not a subject number, despite the files'
/// headers), range [m] and bearing [rad, counter-clockwise from the robot's x axis].
struct MrclamMeasurement {
  double time = 0.0;
  int barcode = 0;
  double range = 0.0, bearing = 0.0;
};

/// One odometry command: time [s], forward velocity [m/s], angular velocity [rad/s].
struct MrclamOdometry {
  double time = 0.0;
  double v = 0.0, w = 0.0;
};

/// Everything recorded for robot k (subject k): its files in time order.
struct MrclamRobot {
  int subject = 0;
  std::vector<MrclamPose> groundtruth;
  std::vector<MrclamMeasurement> measurements;
  std::vector<MrclamOdometry> odometry;
  /// false when RobotK_Groundtruth.dat is absent (a recording of one's own, or a dataset as often
  /// distributed): the robot can be tracked and mapped, not scored
  bool has_groundtruth = true;
};

/// One MR.CLAM dataset as published: 5 robots (subjects 1 to 5) and 15 landmarks (6 to 20).
struct MrclamDataset {
  std::string folder;
  std::map<int, int> barcode_of_subject;  ///< Barcodes.dat
  std::map<int, int> subject_of_barcode;  ///< its inverse
  std::vector<MrclamLandmark> landmarks;  ///< Landmark_Groundtruth.dat, in file order
  std::vector<MrclamRobot> robots;        ///< Robot1 to Robot5, in order
};

/// The number of robots in every MR.CLAM dataset.
inline constexpr int kMrclamRobots = 5;

namespace detail {

/// Splits a whitespace-separated line into fields with their 1-based columns.
inline CsvRow splitWhitespace(const std::string& line, const std::string& file, int line_number) {
  CsvRow row;
  row.file = file;
  row.line = line_number;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    if (i >= line.size()) break;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    row.fields.push_back({line.substr(start, i - start), static_cast<int>(start) + 1});
  }
  return row;
}

/// Reads the data lines of one `.dat` file (blank and `#` lines skipped), each with @p count
/// fields, handing each row to @p parse_row (which returns Result<void, ParseError>).
template <typename ParseRow>
Result<void, ParseError> readDatRows(std::istream& in, const std::string& file, std::size_t count, const std::string& what,
                                     ParseRow&& parse_row) {
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const CsvRow row = splitWhitespace(line, file, line_number);
    if (row.size() == 0 || row[0].front() == '#') continue;
    if (auto counted = expectFieldCount(row, count, what); !counted) return counted.error();
    if (auto parsed = parse_row(row); !parsed) return parsed.error();
  }
  if (in.bad()) return ParseError{Error::kIoError, file, line_number, 0, "read error"};
  return {};
}

/// readDatRows() of the stream @p open gives for @p name; kIoError when there is none or it fails.
template <typename Open, typename ParseRow>
Result<void, ParseError> readDatFile(const Open& open, const std::string& name, const std::string& file, std::size_t count,
                                     const std::string& what, ParseRow&& parse_row) {
  const std::unique_ptr<std::istream> in = open(name);
  if (!in || !*in) return ParseError{Error::kIoError, file, 0, 0, "cannot open file for reading"};
  return readDatRows(*in, file, count, what, std::forward<ParseRow>(parse_row));
}

inline Result<int, ParseError> parseSmallInteger(const CsvRow& row, std::size_t index, const std::string& name) {
  auto value = parseIntegerField(row, index, name);
  if (!value) return value.error();
  if (*value < 0 || *value > 1000000) {
    return fieldError(row, index, Error::kInvalidId, name + " must be a whole number from 0 to 1000000, got " + row[index]);
  }
  return static_cast<int>(*value);
}

}  // namespace detail

/// @brief Barcodes.dat: "subject barcode" per line; each subject and each barcode once.
template <typename Stream> Result<void, ParseError> readMrclamBarcodes(Stream& in, const std::string& file, MrclamDataset& dataset) {
  std::map<int, int> line_of_subject, line_of_barcode;
  return detail::readDatRows(in, file, 2, "a barcode line (subject, barcode)", [&](const CsvRow& row) -> Result<void, ParseError> {
    const auto subject = detail::parseSmallInteger(row, 0, "subject");
    if (!subject) return subject.error();
    const auto barcode = detail::parseSmallInteger(row, 1, "barcode");
    if (!barcode) return barcode.error();
    if (const auto seen = line_of_subject.find(*subject); seen != line_of_subject.end()) {
      return fieldError(row, 0, Error::kDuplicateId,
                        "subject " + row[0] + " is listed twice (first on line " + std::to_string(seen->second) + ")");
    }
    if (const auto seen = line_of_barcode.find(*barcode); seen != line_of_barcode.end()) {
      return fieldError(row, 1, Error::kDuplicateId,
                        "barcode " + row[1] + " is listed twice (first on line " + std::to_string(seen->second) + ")");
    }
    line_of_subject[*subject] = row.line;
    line_of_barcode[*barcode] = row.line;
    dataset.barcode_of_subject[*subject] = *barcode;
    dataset.subject_of_barcode[*barcode] = *subject;
    return {};
  });
}

/// Opens the dataset file called @p name (e.g. `Barcodes.dat`): a stream, or nullptr when it cannot.
using MrclamFileOpener = std::function<std::unique_ptr<std::istream>(const std::string& name)>;

/// @brief Reads a dataset from the streams @p open gives for Barcodes.dat, Landmark_Groundtruth.dat
/// and, for k = 1 to 5, RobotK_Groundtruth.dat, RobotK_Measurement.dat and RobotK_Odometry.dat;
/// errors name each file as @p folder / its name. A RobotK_Groundtruth.dat that @p open cannot
/// open is absent (MrclamRobot::has_groundtruth false, no groundtruth): the robot is tracked and
/// mapped but not scored; every other file is required. Assumes only the format: whitespace-separated
/// numbers and `#` lines, each file's records in time order (equal times are one camera frame, in
/// file order); nothing is reordered.
/// @return the dataset, or the first ParseError: kIoError (a file missing or unreadable),
/// kMalformedInput (field count, not a number), kNonFiniteInput, kTimeOrder (a record earlier
/// than the one before it in its file),
/// kInvalidId (a negative subject or barcode), kDuplicateId (a subject or barcode listed twice, a
/// landmark surveyed twice)
inline Result<MrclamDataset, ParseError> readMrclamDataset(const std::string& folder, const MrclamFileOpener& open) {
  MrclamDataset dataset;
  dataset.folder = folder;
  const auto path = [&](const std::string& name) { return (std::filesystem::path(folder) / name).string(); };
  {
    const std::string file = path("Barcodes.dat");
    const std::unique_ptr<std::istream> in = open("Barcodes.dat");
    if (!in || !*in) return ParseError{Error::kIoError, file, 0, 0, "cannot open file for reading"};
    if (auto read = readMrclamBarcodes(*in, file, dataset); !read) return read.error();
  }
  std::map<int, int> line_of_landmark;
  auto landmarks = detail::readDatFile(
      open, "Landmark_Groundtruth.dat", path("Landmark_Groundtruth.dat"), 5,
      "a landmark line (subject, x, y, sigma x, sigma y)", [&](const CsvRow& row) -> Result<void, ParseError> {
        MrclamLandmark landmark;
        const auto subject = detail::parseSmallInteger(row, 0, "subject");
        if (!subject) return subject.error();
        if (const auto seen = line_of_landmark.find(*subject); seen != line_of_landmark.end()) {
          return fieldError(row, 0, Error::kDuplicateId,
                            "landmark " + row[0] + " is surveyed twice (first on line " + std::to_string(seen->second) + ")");
        }
        line_of_landmark[*subject] = row.line;
        landmark.subject = *subject;
        double* values[4] = {&landmark.x, &landmark.y, &landmark.sigma_x, &landmark.sigma_y};
        const char* names[4] = {"x", "y", "x std-dev", "y std-dev"};
        for (std::size_t i = 0; i < 4; ++i) {
          const auto value = parseNumberField<double>(row, i + 1, names[i]);
          if (!value) return value.error();
          *values[i] = *value;
        }
        dataset.landmarks.push_back(landmark);
        return {};
      });
  if (!landmarks) return landmarks.error();
  // A record earlier than the one before it: reported where it is, never sorted into place.
  const auto in_time_order = [](const CsvRow& row, double time, const auto& records) -> Result<void, ParseError> {
    if (records.empty() || !(time < records.back().time)) return {};
    return fieldError(row, 0, Error::kTimeOrder,
                      "time " + row[0] + " is before the previous record's; the records must be in time order");
  };
  for (int k = 1; k <= kMrclamRobots; ++k) {
    MrclamRobot robot;
    robot.subject = k;
    const std::string prefix = "Robot" + std::to_string(k) + "_";
    const auto read = [&](const std::string& suffix, std::size_t count, const std::string& what, auto&& parse_row) {
      return detail::readDatFile(open, prefix + suffix, path(prefix + suffix), count, what, parse_row);
    };
    // The groundtruth alone may be absent (then the robot is unscored); an unreadable one is an error.
    const std::unique_ptr<std::istream> groundtruth_file = open(prefix + "Groundtruth.dat");
    robot.has_groundtruth = groundtruth_file && *groundtruth_file;
    auto groundtruth = !robot.has_groundtruth ? Result<void, ParseError>{} : detail::readDatRows(*groundtruth_file, path(prefix + "Groundtruth.dat"), 4, "a groundtruth line (time, x, y, heading)",
                            [&](const CsvRow& row) -> Result<void, ParseError> {
                              const auto time = parseNumberField<double>(row, 0, "time");
                              if (!time) return time.error();
                              if (auto order = in_time_order(row, *time, robot.groundtruth); !order) return order.error();
                              MrclamPose pose{*time};
                              double* values[3] = {&pose.x, &pose.y, &pose.heading};
                              const char* names[3] = {"x", "y", "heading"};
                              for (std::size_t i = 0; i < 3; ++i) {
                                const auto value = parseNumberField<double>(row, i + 1, names[i]);
                                if (!value) return value.error();
                                *values[i] = *value;
                              }
                              robot.groundtruth.push_back(pose);
                              return {};
                            });
    if (!groundtruth) return groundtruth.error();
    auto measurements = read("Measurement.dat", 4, "a measurement line (time, barcode, range, bearing)",
                             [&](const CsvRow& row) -> Result<void, ParseError> {
                               const auto time = parseNumberField<double>(row, 0, "time");
                               if (!time) return time.error();
                               if (auto order = in_time_order(row, *time, robot.measurements); !order) return order.error();
                               const auto barcode = detail::parseSmallInteger(row, 1, "barcode");
                               if (!barcode) return barcode.error();
                               const auto range = parseNumberField<double>(row, 2, "range");
                               if (!range) return range.error();
                               const auto bearing = parseNumberField<double>(row, 3, "bearing");
                               if (!bearing) return bearing.error();
                               robot.measurements.push_back({*time, *barcode, *range, *bearing});
                               return {};
                             });
    if (!measurements) return measurements.error();
    auto odometry = read("Odometry.dat", 3, "an odometry line (time, v, w)", [&](const CsvRow& row) -> Result<void, ParseError> {
      const auto time = parseNumberField<double>(row, 0, "time");
      if (!time) return time.error();
      if (auto order = in_time_order(row, *time, robot.odometry); !order) return order.error();
      const auto v = parseNumberField<double>(row, 1, "forward velocity");
      if (!v) return v.error();
      const auto w = parseNumberField<double>(row, 2, "angular velocity");
      if (!w) return w.error();
      robot.odometry.push_back({*time, *v, *w});
      return {};
    });
    if (!odometry) return odometry.error();
    dataset.robots.push_back(std::move(robot));
  }
  return dataset;
}

/// @brief readMrclamDataset() of the files in the folder @p folder.
inline Result<MrclamDataset, ParseError> readMrclamDataset(const std::string& folder) {
  return readMrclamDataset(folder, [&](const std::string& name) -> std::unique_ptr<std::istream> {
    return std::make_unique<std::ifstream>(std::filesystem::path(folder) / name, std::ios::binary);
  });
}

/// Which landmarks an evaluation treats as known (partial knowledge): split A treats the subjects divisible
/// by 3 as known and the others as unknown; split B the other way round.
enum class MrclamSplit { kA, kB };

/// @brief Whether landmark @p subject is known in @p split: subject % 3 == 0 for A, != 0 for B.
constexpr bool isKnownInSplit(int subject, MrclamSplit split) {
  return (subject % 3 == 0) == (split == MrclamSplit::kA);
}

}  // namespace comap::io
