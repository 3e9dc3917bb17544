#include <comap/io/mrclam.hpp>

#include "support/error_checks.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <istream>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

/// A scratch dataset folder: two landmarks, five robots with one line per file; removed at the end.
struct ScratchDataset {
  fs::path folder = fs::temp_directory_path() / ("comap_mrclam_" + std::to_string(std::random_device{}()));

  ScratchDataset() {
    fs::create_directories(folder);
    write("Barcodes.dat", "# Barcode Data Fomat:\n# Subject #    Barcode #\n  1 \t   5\n  2 \t  14\n  3 \t  41\n  4 \t  32\n"
                          "  5 \t  23\n  6 \t  72\n  7 \t  27\n");
    write("Landmark_Groundtruth.dat", "# Subject #    x [m]    y [m]    x std-dev [m]    y std-dev [m]\n"
                                      "  6 \t 0.58842660 \t -4.28209684 \t 0.00003949 \t 0.00059654\n"
                                      "  7 \t 0.68229930 \t -4.44548076 \t 0.00004113 \t 0.00059348\n");
    for (int k = 1; k <= 5; ++k) {
      const std::string prefix = "Robot" + std::to_string(k) + "_";
      write(prefix + "Groundtruth.dat", "# Time [s]    x [m]    y [m]    orientation [rad]\n"
                                        "1248446182.116 \t 2.21390910 \t 4.22886590 \t -1.76340000\n"
                                        "1248446182.132 \t 2.21386730 \t 4.22891460 \t -1.76340000\n");
      write(prefix + "Measurement.dat", "# Time [s]    Subject #    range [m]    bearing [rad]\n"
                                        "1248446189.249 \t  72 \t  1.682 \t  0.032\n1248446189.249 \t  27 \t  2.5 \t  -0.1\n");
      write(prefix + "Odometry.dat", "# Time [s]    forward velocity [m/s]    angular velocity[rad/s]\n"
                                     "1248446188.323 \t  0.086 \t -0.398\n");
    }
  }
  ~ScratchDataset() {
    std::error_code ignored;
    fs::remove_all(folder, ignored);
  }
  void write(const std::string& name, const std::string& text) const {
    std::ofstream(folder / name, std::ios::binary) << text;
  }
  std::string file(const std::string& name) const { return (folder / name).string(); }
};

}  // namespace

TEST_SUITE("io/mrclam") {
TEST_CASE("readMrclamDataset reads every file of a dataset folder") {
  const ScratchDataset scratch;
  const auto dataset = comap::io::readMrclamDataset(scratch.folder.string());
  REQUIRE(dataset);
  CHECK(dataset->barcode_of_subject.size() == 7);
  CHECK(dataset->barcode_of_subject.at(6) == 72);
  CHECK(dataset->subject_of_barcode.at(27) == 7);
  REQUIRE(dataset->landmarks.size() == 2);
  CHECK(dataset->landmarks[0].subject == 6);
  CHECK(dataset->landmarks[0].x == 0.58842660);
  CHECK(dataset->landmarks[1].sigma_y == 0.00059348);
  REQUIRE(dataset->robots.size() == 5);
  const auto& robot = dataset->robots[4];
  CHECK(robot.subject == 5);
  REQUIRE(robot.groundtruth.size() == 2);
  CHECK(robot.groundtruth[0].time == 1248446182.116);
  CHECK(robot.groundtruth[0].heading == -1.7634);
  REQUIRE(robot.measurements.size() == 2);
  CHECK(robot.measurements[0].barcode == 72);  // one camera frame: file order kept
  CHECK(robot.measurements[1].barcode == 27);
  CHECK(robot.measurements[1].bearing == -0.1);
  REQUIRE(robot.odometry.size() == 1);
  CHECK(robot.odometry[0].w == -0.398);
}

TEST_CASE("readMrclamDataset names the file line and column of each problem") {
  const ScratchDataset scratch;
  const auto errorFor = [&](const std::string& name, const std::string& text) {
    scratch.write(name, text);
    const auto dataset = comap::io::readMrclamDataset(scratch.folder.string());
    REQUIRE_FALSE(dataset);
    return dataset.error();
  };
  SUBCASE("a missing file") {
    fs::remove(scratch.folder / "Robot3_Odometry.dat");
    const auto dataset = comap::io::readMrclamDataset(scratch.folder.string());
    REQUIRE_FALSE(dataset);
    CHECK(comap::test::errorOf(dataset) == comap::Error::kIoError);
    CHECK(comap::io::toString(dataset.error()) == scratch.file("Robot3_Odometry.dat") + ": cannot open file for reading");
  }
  SUBCASE("a field that is not a number") {
    const auto error = errorFor("Robot2_Measurement.dat", "# header\n1248446189.249 \t  72 \t  1.6x2 \t  0.032\n");
    CHECK((error.error == comap::Error::kMalformedInput));
    CHECK(comap::io::toString(error) == scratch.file("Robot2_Measurement.dat") + ":2:25: range is not a number: '1.6x2'");
  }
  SUBCASE("a missing field") {
    const auto error = errorFor("Robot1_Groundtruth.dat", "1248446182.132 2.2 4.2\n");
    CHECK((error.error == comap::Error::kMalformedInput));
    CHECK(comap::io::toString(error) ==
          scratch.file("Robot1_Groundtruth.dat") + ":1:1: a groundtruth line (time, x, y, heading) needs 4 fields, found 3");
  }
  SUBCASE("a record earlier than the one before it: reported, not sorted into place") {
    const auto error = errorFor("Robot4_Odometry.dat", "# header\n1248446188.323 0.1 0\n1248446188.300 0.1 0\n");
    CHECK((error.error == comap::Error::kTimeOrder));
    CHECK(comap::io::toString(error) == scratch.file("Robot4_Odometry.dat") +
                                            ":3:1: time 1248446188.300 is before the previous record's; the records must "
                                            "be in time order");
    // Equal times are one camera frame, in file order.
    scratch.write("Robot4_Odometry.dat", "1248446188.323 0.1 0\n");
    const auto same_time = errorFor("Robot4_Measurement.dat", "1248446189.249 72 1.6 0.03\n1248446189.249 27 2.5 -0.1\n"
                                                              "1248446189.2 27 2.5 -0.1\n");
    CHECK((same_time.error == comap::Error::kTimeOrder));
    CHECK(same_time.line == 3);
  }
  SUBCASE("a non-finite number") {
    const auto error = errorFor("Landmark_Groundtruth.dat", "6 nan 1 0 0\n");
    CHECK((error.error == comap::Error::kNonFiniteInput));
    CHECK(error.line == 1);
    CHECK(error.column == 3);
  }
  SUBCASE("a subject listed twice") {
    const auto error = errorFor("Barcodes.dat", "1 5\n2 14\n1 41\n");
    CHECK((error.error == comap::Error::kDuplicateId));
    CHECK(comap::io::toString(error) == scratch.file("Barcodes.dat") + ":3:1: subject 1 is listed twice (first on line 1)");
  }
  SUBCASE("a barcode listed twice") {
    const auto error = errorFor("Barcodes.dat", "1 5\n2 5\n");
    CHECK((error.error == comap::Error::kDuplicateId));
    CHECK(error.column == 3);
  }
  SUBCASE("a landmark surveyed twice") {
    const auto error = errorFor("Landmark_Groundtruth.dat", "6 0 0 0 0\n6 1 1 0 0\n");
    CHECK((error.error == comap::Error::kDuplicateId));
    CHECK(error.line == 2);
  }
  SUBCASE("a negative barcode") {
    const auto error = errorFor("Robot4_Measurement.dat", "1248446189.249 -72 1.682 0.032\n");
    CHECK((error.error == comap::Error::kInvalidId));
    CHECK(error.column == 16);
  }
}

TEST_CASE("readMrclamDataset reads files handed over as streams as it reads them from a folder") {
  const ScratchDataset scratch;
  std::vector<std::string> opened;
  const auto fromStreams = comap::io::readMrclamDataset("memory", [&](const std::string& name) -> std::unique_ptr<std::istream> {
    opened.push_back(name);
    std::ifstream file(scratch.folder / name, std::ios::binary);
    std::ostringstream text;
    text << file.rdbuf();
    return std::make_unique<std::istringstream>(text.str());
  });
  const auto fromFolder = comap::io::readMrclamDataset(scratch.folder.string());
  REQUIRE(fromStreams);
  REQUIRE(fromFolder);
  CHECK(opened.size() == 17);
  CHECK(fromStreams->folder == "memory");
  CHECK(fromStreams->barcode_of_subject == fromFolder->barcode_of_subject);
  REQUIRE(fromStreams->robots.size() == fromFolder->robots.size());
  for (std::size_t k = 0; k < fromFolder->robots.size(); ++k) {
    CHECK(fromStreams->robots[k].measurements.size() == fromFolder->robots[k].measurements.size());
    CHECK(fromStreams->robots[k].groundtruth[0].x == fromFolder->robots[k].groundtruth[0].x);
  }
  const auto missing = comap::io::readMrclamDataset("memory", [&](const std::string& name) -> std::unique_ptr<std::istream> {
    if (name == "Robot3_Odometry.dat") return nullptr;
    std::ifstream file(scratch.folder / name, std::ios::binary);
    std::ostringstream text;
    text << file.rdbuf();
    return std::make_unique<std::istringstream>(text.str());
  });
  REQUIRE_FALSE(missing);
  CHECK(comap::test::errorOf(missing) == comap::Error::kIoError);
  CHECK(missing.error().file == (fs::path("memory") / "Robot3_Odometry.dat").string());
}

TEST_CASE("the two splits are complementary and A knows the subjects divisible by 3") {
  int known_a = 0;
  for (int subject = 6; subject <= 20; ++subject) {
    CHECK(comap::io::isKnownInSplit(subject, comap::io::MrclamSplit::kA) != comap::io::isKnownInSplit(subject, comap::io::MrclamSplit::kB));
    known_a += comap::io::isKnownInSplit(subject, comap::io::MrclamSplit::kA) ? 1 : 0;
  }
  CHECK(known_a == 5);  // 6, 9, 12, 15, 18: 5 known and 10 unknown, as issue 6 says
  CHECK(comap::io::isKnownInSplit(9, comap::io::MrclamSplit::kA));
  CHECK_FALSE(comap::io::isKnownInSplit(10, comap::io::MrclamSplit::kA));
  CHECK(comap::io::isKnownInSplit(10, comap::io::MrclamSplit::kB));
}

TEST_CASE("readMrclamDataset reads Dataset 7 as published" * doctest::skip(!fs::exists(fs::path(COMAP_SHARED_DATA_DIR) / "mrclam" / "Dataset7"))) {
  const auto dataset = comap::io::readMrclamDataset((fs::path(COMAP_SHARED_DATA_DIR) / "mrclam" / "Dataset7").string());
  REQUIRE(dataset);
  CHECK(dataset->barcode_of_subject.size() == 20);
  CHECK(dataset->landmarks.size() == 15);
  REQUIRE(dataset->robots.size() == 5);
  // Data lines per file (all lines minus the 4 header lines).
  CHECK(dataset->robots[0].groundtruth.size() == 58389);
  CHECK(dataset->robots[0].measurements.size() == 3228);
  CHECK(dataset->robots[0].odometry.size() == 58598);
  CHECK(dataset->robots[3].measurements.size() == 2377);
  CHECK(dataset->robots[4].groundtruth.size() == 58414);
  CHECK(dataset->robots[0].measurements.front().barcode == 61);
  CHECK(dataset->robots[0].measurements.front().range == 1.682);
}
}  // TEST_SUITE
