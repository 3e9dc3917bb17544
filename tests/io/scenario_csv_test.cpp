#include <comap/io/scenario_csv.hpp>

#include <comap/sim/scenario.hpp>

#include "support/error_checks.hpp"

#include <doctest/doctest.h>

#include <sstream>
#include <string>

namespace test = comap::test;

namespace {

template <typename Scalar>
comap::Result<comap::Scenario<Scalar>, comap::io::ParseError> parseScenario(const std::string& text) {
  std::istringstream in(text);
  return comap::io::readScenarioCsv<Scalar>(in, "s.csv");
}

template <typename Scalar> void checkSame(const comap::Scenario<Scalar>& a, const comap::Scenario<Scalar>& b) {
  REQUIRE(a.walls.size() == b.walls.size());
  for (std::size_t i = 0; i < a.walls.size(); ++i) {
    CHECK(a.walls[i].a == b.walls[i].a);
    CHECK(a.walls[i].b == b.walls[i].b);
  }
  const auto checkMarks = [](const auto& marks_a, const auto& marks_b) {
    REQUIRE(marks_a.size() == marks_b.size());
    for (std::size_t i = 0; i < marks_a.size(); ++i) {
      CHECK(marks_a[i].id == marks_b[i].id);
      CHECK(marks_a[i].p_map == marks_b[i].p_map);
      CHECK(marks_a[i].height == marks_b[i].height);
    }
  };
  checkMarks(a.known, b.known);
  checkMarks(a.unknown, b.unknown);
  REQUIRE(a.robots.size() == b.robots.size());
  for (std::size_t i = 0; i < a.robots.size(); ++i) {
    CHECK(a.robots[i].name == b.robots[i].name);
    CHECK(a.robots[i].T_map_robot.x == b.robots[i].T_map_robot.x);
    CHECK(a.robots[i].T_map_robot.y == b.robots[i].T_map_robot.y);
    CHECK(a.robots[i].T_map_robot.heading == b.robots[i].T_map_robot.heading);
  }
  REQUIRE(a.area.size() == b.area.size());
  for (std::size_t i = 0; i < a.area.size(); ++i) CHECK(a.area[i] == b.area[i]);
}

}  // namespace

TEST_SUITE("io/scenario_csv") {
TEST_CASE_TEMPLATE("a scenario file is read row by row", Scalar, float, double) {
  const auto scenario = parseScenario<Scalar>(
      "# a room\nType,ID,X,Y,Heading\n"
      "Wall, 0,0, 2,0\nWall,2,0,2,2\nWall,2,2,0,2\nWall,0,2,0,0\n\n"
      "KnownLandmark,68,1.11,2.0\nUnknownLandmark,7,0,0.5\nKnownLandmark,+9,1,1\n"
      "Robot,\"blue, nao\",0.75,0.6,4.0\n");
  REQUIRE(scenario);
  CHECK(scenario->name == "s.csv");
  REQUIRE(scenario->walls.size() == 4);
  CHECK(scenario->walls[0].b.x() == Scalar(2));
  REQUIRE(scenario->known.size() == 2);
  CHECK(scenario->known[0].id == 68);
  CHECK(scenario->known[0].p_map.x() == Scalar(1.11));
  CHECK(scenario->known[0].height == comap::kStudyMarkHeight<Scalar>);
  CHECK(scenario->known[1].id == 9);
  REQUIRE(scenario->unknown.size() == 1);
  CHECK(scenario->unknown[0].p_map.y() == Scalar(0.5));
  REQUIRE(scenario->robots.size() == 1);
  CHECK(scenario->robots[0].name == "blue, nao");
  CHECK(scenario->robots[0].T_map_robot.heading == doctest::Approx(4.0 - 2 * 3.14159265358979).epsilon(1e-5));
  CHECK(scenario->area.size() == 4);
  CHECK(comap::signedArea(scenario->area) == doctest::Approx(4.0));
}

TEST_CASE_TEMPLATE("writing then reading gives the same scenario", Scalar, float, double) {
  for (auto scenario : {comap::sim::studyExperiment1<Scalar>(), comap::sim::studyExperiment4<Scalar>()}) {
    CAPTURE(scenario.name);
    scenario.robots.push_back({" odd \"name\", too ", {Scalar(0.1) / Scalar(3), Scalar(-1e-7), Scalar(-3.1)}});
    scenario.unknown.push_back({123456, {Scalar(2.0) / Scalar(3), Scalar(1e6)}, comap::kStudyMarkHeight<Scalar>});
    const std::string text = comap::io::scenarioCsvString(scenario);
    const auto read = parseScenario<Scalar>(text);
    REQUIRE(read);
    checkSame(scenario, *read);
    CHECK(comap::io::scenarioCsvString(*read) != "");
  }
}

TEST_CASE_TEMPLATE("bad scenario rows are reported at their file line and column", Scalar, float, double) {
  const std::string header = "Type,ID,X,Y,Heading\n";
  const auto errorFor = [&](const std::string& rows) {
    const auto scenario = parseScenario<Scalar>(header + rows);
    REQUIRE_FALSE(scenario);
    return scenario.error();
  };
  const auto is = [](const comap::io::ParseError& error, comap::Error expected) { return error.error == expected; };
  SUBCASE("unknown row type") {
    const auto error = errorFor("Wall,0,0,1,0\n  Door,1,2,3,4\n");
    CHECK(is(error, comap::Error::kMalformedInput));
    CHECK(comap::io::toString(error) ==
          "s.csv:3:3: unknown row type 'Door' (expected Wall, KnownLandmark, UnknownLandmark or Robot)");
  }
  SUBCASE("wrong field count") {
    CHECK(comap::io::toString(errorFor("KnownLandmark,68,1.11,2.40,-\n")) ==
          "s.csv:2:28: KnownLandmark,id,x,y needs 4 fields, found 5");
    CHECK(is(errorFor("Wall,0,0,1\n"), comap::Error::kMalformedInput));
    CHECK(is(errorFor("Robot,bluenao,1,2\n"), comap::Error::kMalformedInput));
  }
  SUBCASE("non-numeric field") {
    CHECK(comap::io::toString(errorFor("Robot,bluenao,0.75,zero,1.57\n")) ==
          "s.csv:2:20: y is not a number: 'zero'");
    CHECK(is(errorFor("UnknownLandmark,6.5,1,1\n"), comap::Error::kMalformedInput));
    CHECK(is(errorFor("Wall,0,0,1,\n"), comap::Error::kMalformedInput));
  }
  SUBCASE("non-finite field") {
    const auto error = errorFor("Wall,0,0,inf,0\n");
    CHECK(is(error, comap::Error::kNonFiniteInput));
    CHECK(error.column == 10);
    CHECK(is(errorFor("KnownLandmark,1,nan,0\n"), comap::Error::kNonFiniteInput));
  }
  SUBCASE("duplicate landmark id, known or unknown") {
    const auto error = errorFor("KnownLandmark,68,1,1\nUnknownLandmark,68,0,0\n");
    CHECK(is(error, comap::Error::kDuplicateId));
    CHECK(error.line == 3);
    CHECK(error.column == 17);
  }
  SUBCASE("duplicate robot name") {
    const auto error = errorFor("Robot,bluenao,0,0,0\nRobot, bluenao ,1,1,0\n");
    CHECK(is(error, comap::Error::kDuplicateId));
    CHECK(error.line == 3);
  }
  SUBCASE("id zero or negative") {
    CHECK(is(errorFor("KnownLandmark,0,1,1\n"), comap::Error::kInvalidId));
    CHECK(comap::io::toString(errorFor("UnknownLandmark,-4,1,1\n")) ==
          "s.csv:2:17: landmark id must be a positive integer, got -4");
  }
  SUBCASE("empty robot name") { CHECK(is(errorFor("Robot,,0,0,0\n"), comap::Error::kMalformedInput)); }
  SUBCASE("no header or a wrong one") {
    CHECK(test::errorOf(parseScenario<Scalar>("# only a comment\n")) == comap::Error::kEmptyInput);
    CHECK(test::errorOf(parseScenario<Scalar>("Wall,0,0,1,0\n")) == comap::Error::kMalformedInput);
  }
  SUBCASE("a missing file") {
    const auto missing = comap::io::readScenarioCsvFile<Scalar>("no/such/scenario.csv");
    CHECK(test::errorOf(missing) == comap::Error::kIoError);
    CHECK(comap::io::toString(missing.error()) == "no/such/scenario.csv: cannot open file for reading");
  }
}

TEST_CASE_TEMPLATE("the shipped study scenario files hold exactly the study scenarios", Scalar, float, double) {
  const comap::Scenario<Scalar> expected[] = {
      comap::sim::studyExperiment1<Scalar>(), comap::sim::studyExperiment2<Scalar>(),
      comap::sim::studyExperiment3<Scalar>(), comap::sim::studyExperiment4<Scalar>()};
  for (int number = 1; number <= 4; ++number) {
    CAPTURE(number);
    const std::string path = std::string(COMAP_EXAMPLES_DIR) + "/scenarios/study_exp" + std::to_string(number) + ".csv";
    const auto read = comap::io::readScenarioCsvFile<Scalar>(path);
    if (!read) FAIL(comap::io::toString(read.error()));
    CHECK(read->name == "study_exp" + std::to_string(number));
    checkSame(expected[number - 1], *read);
  }
}
}
