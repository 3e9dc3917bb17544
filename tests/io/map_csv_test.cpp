#include <comap/io/map_csv.hpp>
#include <comap/map/map_solver.hpp>

#include "support/error_checks.hpp"
#include "support/map_fixtures.hpp"
#include "support/temporary_folder.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

namespace test = comap::test;

namespace {

/// @brief Known landmarks 1-4 at the corners of a 1.5 x 1.2 m rectangle; "bluenao" at
/// (0.75, 0.6, 1.57) sees 1, 2, 3 and unknown 7 at (0.25, 1.0); "ghost" sees landmark 4 only
/// (not localized); `red,nao "2"` at (1.2, 0.3, -2.5) sees 2, 3, 4, unknown 7 and unknown 5 at
/// (1.0, 0.9). All observations noise-free.
template <typename Scalar> comap::SharedMap<Scalar> smallMap() {
  comap::SharedMap<Scalar> map;
  const std::vector<comap::Vector2<Scalar>> corners = {test::point<Scalar>(0, 0), test::point<Scalar>(1.5, 0),
                                                       test::point<Scalar>(1.5, 1.2), test::point<Scalar>(0, 1.2)};
  for (std::size_t i = 0; i < corners.size(); ++i) REQUIRE(map.addKnownLandmark(comap::LandmarkId(i + 1), corners[i]));
  const Scalar sigma = Scalar(0.05);
  const comap::Pose2<Scalar> blue{Scalar(0.75), Scalar(0.6), Scalar(1.57)};
  const comap::Pose2<Scalar> red{Scalar(1.2), Scalar(0.3), Scalar(-2.5)};
  REQUIRE(map.addRobot("bluenao", {test::observePoint(blue, 1, corners[0], sigma),
                                   test::observePoint(blue, 2, corners[1], sigma),
                                   test::observePoint(blue, 3, corners[2], sigma),
                                   test::observePoint(blue, 7, test::point<Scalar>(0.25, 1.0), sigma)}));
  REQUIRE(map.addRobot("ghost", {test::observePoint(blue, 4, corners[3], sigma)}));
  REQUIRE(map.addRobot("red,nao \"2\"", {test::observePoint(red, 2, corners[1], sigma),
                                          test::observePoint(red, 3, corners[2], sigma),
                                          test::observePoint(red, 4, corners[3], sigma),
                                          test::observePoint(red, 7, test::point<Scalar>(0.25, 1.0), sigma),
                                          test::observePoint(red, 5, test::point<Scalar>(1.0, 0.9), sigma)}));
  map.solve();
  return map;
}

const char* const kSmallMapCsv =
    "Type,ID,X,Y,Orientation\n"
    "Robot,bluenao,0.750,0.600,1.570\n"
    "Robot,\"red,nao \"\"2\"\"\",1.200,0.300,-2.500\n"
    "KnownLandmark,1,0.000,0.000,-\n"
    "KnownLandmark,2,1.500,0.000,-\n"
    "KnownLandmark,3,1.500,1.200,-\n"
    "KnownLandmark,4,0.000,1.200,-\n"
    "UnknownLandmark,5,1.000,0.900,-\n"
    "UnknownLandmark,7,0.250,1.000,-\n";

}  // namespace

TEST_SUITE("io/map_csv") {
TEST_CASE("quoteCsvField quotes fields with a comma, a quote, a line break or outer blanks") {
  CHECK(comap::io::quoteCsvField("bluenao") == "bluenao");
  CHECK(comap::io::quoteCsvField("") == "");
  CHECK(comap::io::quoteCsvField("red,nao") == "\"red,nao\"");
  CHECK(comap::io::quoteCsvField("say \"hi\"") == "\"say \"\"hi\"\"\"");
  CHECK(comap::io::quoteCsvField("red,nao \"2\"") == "\"red,nao \"\"2\"\"\"");
  CHECK(comap::io::quoteCsvField("two\nlines") == "\"two\nlines\"");
  CHECK(comap::io::quoteCsvField("carriage\rreturn") == "\"carriage\rreturn\"");
  CHECK(comap::io::quoteCsvField(" nao") == "\" nao\"");  // read back untrimmed
}

TEST_CASE_TEMPLATE("mapCsvString writes a small noise-free map byte for byte", Scalar, float, double) {
  const comap::SharedMap<Scalar> map = smallMap<Scalar>();
  REQUIRE(map.robotPose("bluenao"));
  REQUIRE(map.robotPose("red,nao \"2\""));
  CHECK(test::errorOf(map.robotPose("ghost")) == comap::Error::kTooFewLandmarks);
  CHECK(comap::io::mapCsvString(map) == kSmallMapCsv);
  std::ostringstream stream;
  comap::io::writeMapCsv(map, stream);
  CHECK(stream.str() == kSmallMapCsv);
}

TEST_CASE_TEMPLATE("mapCsvString never writes a negative zero", Scalar, float, double) {
  comap::SharedMap<Scalar> map;
  REQUIRE(map.addKnownLandmark(5, test::point<Scalar>(-0.0001, -0.0)));
  CHECK(comap::io::mapCsvString(map) == "Type,ID,X,Y,Orientation\nKnownLandmark,5,0.000,0.000,-\n");
}

TEST_CASE_TEMPLATE("mapCsvString honours the precision option and leaves out unlocalized robots", Scalar, float,
                   double) {
  comap::SharedMap<Scalar> map;
  REQUIRE(map.addKnownLandmark(12, test::point<Scalar>(1.25, -0.5)));
  REQUIRE(map.addKnownLandmark(3, test::point<Scalar>(-2, 0.125)));
  REQUIRE(map.addRobot("lonely", {comap::Observation<Scalar>::fromPoint(12, test::point<Scalar>(1, 0), Scalar(0.05))}));
  map.solve();
  comap::io::MapCsvOptions options;
  options.precision = 4;
  CHECK(comap::io::mapCsvString(map, options) ==
        "Type,ID,X,Y,Orientation\n"
        "KnownLandmark,12,1.2500,-0.5000,-\n"
        "KnownLandmark,3,-2.0000,0.1250,-\n");
}

TEST_CASE_TEMPLATE("with_std adds the standard deviations of a hand-worked map", Scalar, float, double) {
  // Robot at the origin, heading 0, sees known marks (1, 0) and (-1, 0) with sigma s = 0.1: the
  // Fisher information is diag(2, 2, 2) / s^2, so x, y and heading each have std s / sqrt(2) = 0.0707.
  // Unknown mark 9 at (0, 1): covariance s^2 I + J cov_pose J^T, J = [I | (-1, 0)], = s^2 diag(2, 1.5),
  // stds 0.1414 and 0.1225.
  comap::SharedMap<Scalar> map;
  REQUIRE(map.addKnownLandmark(1, test::point<Scalar>(1, 0)));
  REQUIRE(map.addKnownLandmark(2, test::point<Scalar>(-1, 0)));
  const Scalar sigma = Scalar(0.1);
  REQUIRE(map.addRobot("solo", {comap::Observation<Scalar>::fromPoint(1, test::point<Scalar>(1, 0), sigma),
                                comap::Observation<Scalar>::fromPoint(2, test::point<Scalar>(-1, 0), sigma),
                                comap::Observation<Scalar>::fromPoint(9, test::point<Scalar>(0, 1), sigma)}));
  REQUIRE(map.addRobot("blind", {}));
  map.solve();
  comap::io::MapCsvOptions options;
  options.with_std = true;
  options.precision = 4;
  CHECK(comap::io::mapCsvString(map, options) ==
        "Type,ID,X,Y,Orientation,SigmaX,SigmaY,SigmaOrientation\n"
        "Robot,solo,0.0000,0.0000,0.0000,0.0707,0.0707,0.0707\n"
        "KnownLandmark,1,1.0000,0.0000,-,0.0000,0.0000,-\n"
        "KnownLandmark,2,-1.0000,0.0000,-,0.0000,0.0000,-\n"
        "UnknownLandmark,9,0.0000,1.0000,-,0.1414,0.1225,-\n");
  options.with_std = false;
  CHECK(comap::io::mapCsvString(map, options).rfind("Type,ID,X,Y,Orientation\nRobot,solo,", 0) == 0);
}

TEST_CASE_TEMPLATE("writeMapCsvFile writes the file whole and leaves no temporary behind", Scalar, float, double) {
  const test::TemporaryFolder folder;
  const comap::SharedMap<Scalar> map = smallMap<Scalar>();
  const std::filesystem::path path = folder.path() / "map.csv";
  const std::filesystem::path temporary = folder.path() / "map.csv.tmp";

  SUBCASE("a new file") {
    REQUIRE(comap::io::writeMapCsvFile(map, path.string()));
    CHECK(test::readFile(path) == comap::io::mapCsvString(map));
    CHECK(test::readFile(path) == kSmallMapCsv);
    CHECK_FALSE(std::filesystem::exists(temporary));
  }
  SUBCASE("over an existing file") {
    {
      std::ofstream old(path, std::ios::binary);
      old << "stale content that is longer than nothing\n";
    }
    REQUIRE(comap::io::writeMapCsvFile(map, path.string()));
    CHECK(test::readFile(path) == kSmallMapCsv);
    CHECK_FALSE(std::filesystem::exists(temporary));
  }
  SUBCASE("kIoError") {
    SUBCASE("in a folder that does not exist") {
      const std::filesystem::path missing = folder.path() / "missing" / "map.csv";
      CHECK(test::errorOf(comap::io::writeMapCsvFile(map, missing.string())) == comap::Error::kIoError);
      CHECK_FALSE(std::filesystem::exists(missing));
      CHECK_FALSE(std::filesystem::exists(folder.path() / "missing"));
    }
    SUBCASE("the path is a folder, so the rename fails") {
      std::filesystem::create_directory(path);
      std::filesystem::create_directory(path / "keep");  // a non-empty folder cannot be renamed over
      CHECK(test::errorOf(comap::io::writeMapCsvFile(map, path.string())) == comap::Error::kIoError);
      CHECK(std::filesystem::is_directory(path));
      CHECK_FALSE(std::filesystem::exists(temporary));
    }
  }
}

template <typename Scalar> comap::Result<comap::io::MapCsv<Scalar>, comap::io::ParseError> readMapText(const std::string& text) {
  std::istringstream in(text);
  return comap::io::readMapCsv<Scalar>(in, "map.csv");
}

TEST_CASE_TEMPLATE("readMapCsv reads the small map as written, sigmas absent", Scalar, float, double) {
  const auto map = readMapText<Scalar>(kSmallMapCsv);
  REQUIRE(map);
  REQUIRE(map->robots.size() == 2);
  CHECK(map->robots[0].name == "bluenao");
  CHECK(map->robots[1].name == "red,nao \"2\"");
  CHECK(map->robots[1].T_map_robot.x == Scalar(1.2));
  CHECK(map->robots[1].T_map_robot.y == Scalar(0.3));
  CHECK(map->robots[1].T_map_robot.heading == Scalar(-2.5));
  CHECK_FALSE(map->robots[0].sigma);
  REQUIRE(map->known_landmarks.size() == 4);
  CHECK(map->known_landmarks[2].id == 3);
  CHECK(map->known_landmarks[2].p_map == test::point<Scalar>(1.5, 1.2));
  REQUIRE(map->unknown_landmarks.size() == 2);
  CHECK(map->unknown_landmarks[0].id == 5);
  CHECK(map->unknown_landmarks[1].p_map == test::point<Scalar>(0.25, 1.0));
  CHECK_FALSE(map->unknown_landmarks[1].sigma);
}

TEST_CASE_TEMPLATE("a map written with the shortest exact numbers reads back as the same rows", Scalar, float, double) {
  const comap::SharedMap<Scalar> map = smallMap<Scalar>();
  const comap::io::MapCsv<Scalar> rows = comap::io::mapCsvOf(map);
  for (const bool with_std : {false, true}) {
    CAPTURE(with_std);
    comap::io::MapCsvOptions options;
    options.precision = -1;
    options.with_std = with_std;
    const auto read = readMapText<Scalar>(comap::io::mapCsvString(map, options));
    REQUIRE(read);
    REQUIRE(read->robots.size() == rows.robots.size());
    for (std::size_t k = 0; k < rows.robots.size(); ++k) {
      CHECK(read->robots[k].name == rows.robots[k].name);
      CHECK(read->robots[k].T_map_robot.x == rows.robots[k].T_map_robot.x);
      CHECK(read->robots[k].T_map_robot.y == rows.robots[k].T_map_robot.y);
      CHECK(read->robots[k].T_map_robot.heading == rows.robots[k].T_map_robot.heading);
      CHECK(read->robots[k].sigma.has_value() == with_std);
      if (with_std) CHECK(*read->robots[k].sigma == *rows.robots[k].sigma);
    }
    REQUIRE(read->known_landmarks.size() == rows.known_landmarks.size());
    REQUIRE(read->unknown_landmarks.size() == rows.unknown_landmarks.size());
    for (std::size_t k = 0; k < rows.unknown_landmarks.size(); ++k) {
      CHECK(read->unknown_landmarks[k].id == rows.unknown_landmarks[k].id);
      CHECK(read->unknown_landmarks[k].p_map == rows.unknown_landmarks[k].p_map);
      if (with_std) CHECK(*read->unknown_landmarks[k].sigma == *rows.unknown_landmarks[k].sigma);
    }
    // Written again from what was read, the text is the same.
    std::ostringstream again;
    comap::io::writeMapCsv(*read, again, options);
    CHECK(again.str() == comap::io::mapCsvString(map, options));
  }
}

TEST_CASE_TEMPLATE("readMapCsv takes the columns in any order and any case and wraps headings", Scalar, float, double) {
  const auto map = readMapText<Scalar>(
      "sigmaorientation,Id,TYPE,y,x,orientation,SigmaY,sigmax\n"
      "0.03,alpha,Robot,2,1,4.0,0.02,0.01\n"
      "-,9,UnknownLandmark,0.5,-0.5,-,0.2,0.1\n"
      "-,10,KnownLandmark,0,0,-,-,-\n");
  REQUIRE(map);
  REQUIRE(map->robots.size() == 1);
  CHECK(map->robots[0].T_map_robot.x == Scalar(1));
  CHECK(map->robots[0].T_map_robot.heading == doctest::Approx(4.0 - 2.0 * comap::pi<double>).epsilon(1e-6));
  CHECK(*map->robots[0].sigma == comap::Vector3<Scalar>(Scalar(0.01), Scalar(0.02), Scalar(0.03)));
  CHECK(*map->unknown_landmarks[0].sigma == test::point<Scalar>(0.1, 0.2));
  CHECK(map->unknown_landmarks[0].p_map == test::point<Scalar>(-0.5, 0.5));
  CHECK_FALSE(map->known_landmarks[0].sigma);
}

TEST_CASE_TEMPLATE("readMapCsv names the file, line and column of each error", Scalar, float, double) {
  struct Case {
    const char* text;
    comap::Error error;
    int line;
    int column;
  };
  const char* header = "Type,ID,X,Y,Orientation\n";
  const std::vector<Case> cases = {
      {"", comap::Error::kEmptyInput, 0, 0},
      {"Type,ID,X,Y\n", comap::Error::kMalformedInput, 1, 1},
      {"Type,ID,X,Y,Orientation,SigmaX\n", comap::Error::kMalformedInput, 1, 1},
      {"Type,ID,X,Y,Orientation,Colour\n", comap::Error::kMalformedInput, 1, 25},
      {"Robot,a,1,2\n", comap::Error::kMalformedInput, 2, 1},
      {"Beacon,4,1,2,-\n", comap::Error::kMalformedInput, 2, 1},
      {"Robot,a,1,nan,0\n", comap::Error::kNonFiniteInput, 2, 11},
      {"Robot,a,1,2,north\n", comap::Error::kMalformedInput, 2, 13},
      {"Robot,,1,2,0\n", comap::Error::kEmptyInput, 2, 7},
      {"Robot,a,1,2,0\nRobot,a,3,4,0\n", comap::Error::kDuplicateId, 3, 7},
      {"KnownLandmark,0,1,2,-\n", comap::Error::kInvalidId, 2, 15},
      {"KnownLandmark,4,1,2,-\nUnknownLandmark,4,1,2,-\n", comap::Error::kDuplicateId, 3, 17},
      {"UnknownLandmark,4,1,2,north\n", comap::Error::kMalformedInput, 2, 23},
  };
  for (const Case& c : cases) {
    CAPTURE(c.text);
    const std::string text = std::string(c.text).rfind("Type", 0) == 0 || c.text[0] == '\0' ? c.text : header + std::string(c.text);
    const auto map = readMapText<Scalar>(text);
    REQUIRE_FALSE(map);
    CHECK(test::errorOf(map) == c.error);
    CHECK(map.error().file == "map.csv");
    CHECK(map.error().line == c.line);
    CHECK(map.error().column == c.column);
  }
  const char* with_std = "Type,ID,X,Y,Orientation,SigmaX,SigmaY,SigmaOrientation\n";
  const auto negative = readMapText<Scalar>(std::string(with_std) + "Robot,a,1,2,0,0.1,-0.1,0.1\n");
  REQUIRE_FALSE(negative);
  CHECK(test::errorOf(negative) == comap::Error::kInvalidCovariance);
  CHECK(negative.error().column == 19);
  const auto orientation = readMapText<Scalar>(std::string(with_std) + "KnownLandmark,3,1,2,-,0.1,0.1,0.1\n");
  REQUIRE_FALSE(orientation);
  CHECK(test::errorOf(orientation) == comap::Error::kMalformedInput);
  CHECK(orientation.error().column == 31);
}

TEST_CASE_TEMPLATE("readMapCsvFile reads what writeMapCsvFile wrote and names a missing file", Scalar, float, double) {
  const test::TemporaryFolder folder;
  const std::string path = (folder.path() / "map.csv").string();
  REQUIRE(comap::io::writeMapCsvFile(smallMap<Scalar>(), path));
  const auto map = comap::io::readMapCsvFile<Scalar>(path);
  REQUIRE(map);
  CHECK(map->robots.size() == 2);
  const auto missing = comap::io::readMapCsvFile<Scalar>((folder.path() / "none.csv").string());
  REQUIRE_FALSE(missing);
  CHECK(test::errorOf(missing) == comap::Error::kIoError);
  CHECK(missing.error().file == (folder.path() / "none.csv").string());
}
}
