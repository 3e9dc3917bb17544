#include <comap/io/known_landmarks_csv.hpp>

#include "support/error_checks.hpp"

#include <doctest/doctest.h>

#include <sstream>
#include <string>

namespace test = comap::test;

namespace {

template <typename Scalar>
comap::Result<comap::KnownLandmarks<Scalar>, comap::io::ParseError> parseKnown(const std::string& text) {
  std::istringstream in(text);
  return comap::io::readKnownLandmarksCsv<Scalar>(in, "known.csv");
}

}  // namespace

TEST_SUITE("io/known_landmarks_csv") {
TEST_CASE_TEMPLATE("known landmarks are read in file order with exact values", Scalar, float, double) {
  const auto landmarks = parseKnown<Scalar>("# surveyed marks\nid,x,y\n68,1.11,2.40\n\n119, 1.60 ,1.89\n85,+0.75,-2.15\n");
  REQUIRE(landmarks);
  REQUIRE(landmarks->size() == 3);
  const auto& all = landmarks->all();
  CHECK(all[0].id == 68);
  CHECK(all[0].p_map.x() == Scalar(1.11));
  CHECK(all[0].p_map.y() == Scalar(2.40));
  CHECK(all[1].id == 119);
  CHECK(all[1].p_map.x() == Scalar(1.60));
  CHECK(all[2].id == 85);
  CHECK(all[2].p_map.y() == Scalar(-2.15));
  CHECK(all[2].covariance.isZero(Scalar(0)));
  REQUIRE(landmarks->find(119) != nullptr);
  CHECK(landmarks->find(119)->p_map.y() == Scalar(1.89));
}

TEST_CASE_TEMPLATE("known landmark columns may come in any order and any case", Scalar, float, double) {
  const auto landmarks = parseKnown<Scalar>("Y,ID,X\r\n2.5,7,1.25\r\n");
  REQUIRE(landmarks);
  REQUIRE(landmarks->size() == 1);
  CHECK(landmarks->all()[0].id == 7);
  CHECK(landmarks->all()[0].p_map.x() == Scalar(1.25));
  CHECK(landmarks->all()[0].p_map.y() == Scalar(2.5));
}

TEST_CASE_TEMPLATE("a yaw column makes oriented landmarks; '-' or an empty field leaves one a point", Scalar, float, double) {
  const auto landmarks = parseKnown<Scalar>("id,x,y,yaw\n68,1.11,2.40,-1.5708\n119,1.60,1.89,-\n85,0.75,2.15,\n3,0,0,-3.141592653589793\n");
  REQUIRE_MESSAGE(landmarks, test::messageOf(landmarks));
  const auto& all = landmarks->all();
  REQUIRE(all.size() == 4);
  CHECK(all[0].oriented);
  CHECK(all[0].yaw == Scalar(-1.5708));
  CHECK(all[0].yaw_variance == Scalar(0));  // surveyed
  CHECK_FALSE(all[1].oriented);
  CHECK_FALSE(all[2].oriented);
  CHECK(all[3].oriented);
  CHECK(all[3].yaw == doctest::Approx(3.141592653589793).epsilon(1e-6));  // -pi is the heading pi: kept in (-pi, pi]
  // Degrees are refused at the field, with their reading in radians.
  const auto degrees = parseKnown<Scalar>("id,x,y,yaw\n68,1.11,2.40,-90\n");
  CHECK(test::errorOf(degrees) == comap::Error::kBearingOutOfRange);
  CHECK(test::messageOf(degrees) ==
        "known.csv:2:14: yaw -90 is outside [-pi, pi]: given in degrees? comap takes radians (-90 deg = -1.5708 rad)");
  const auto wrapped = parseKnown<Scalar>("id,x,y,yaw\n68,1.11,2.40,4\n");
  CHECK(test::messageOf(wrapped) == "known.csv:2:14: yaw 4 is outside [-pi, pi]: comap takes yaws in (-pi, pi] (4 rad wraps to "
                                    "-2.28319 rad); given in degrees? comap takes radians (4 deg = 0.0698132 rad)");
  CHECK(test::errorOf(parseKnown<Scalar>("id,x,y,yaw\n68,1.11,2.40,nan\n")) == comap::Error::kNonFiniteInput);
  // pi rounded to 3 or 4 decimals, as comap's map CSV and most tables write it, is pi.
  const auto rounded = parseKnown<Scalar>("id,x,y,yaw\n1,0,0,3.142\n2,0,1,-3.1416\n");
  REQUIRE_MESSAGE(rounded, test::messageOf(rounded));
  CHECK(rounded->all()[0].yaw == comap::pi<Scalar>);
  CHECK(rounded->all()[1].yaw == comap::pi<Scalar>);
  CHECK(test::errorOf(parseKnown<Scalar>("id,x,y,yaw\n1,0,0,3.143\n")) == comap::Error::kBearingOutOfRange);
  CHECK(test::errorOf(parseKnown<Scalar>("id,x,y,yaw\n68,1.11,2.40,east\n")) == comap::Error::kMalformedInput);
}

TEST_CASE_TEMPLATE("a file without known landmarks is one error at its header", Scalar, float, double) {
  const auto header_only = parseKnown<Scalar>("# surveyed marks\nid,x,y\n# nothing yet\n\n");
  CHECK(test::errorOf(header_only) == comap::Error::kEmptyInput);
  CHECK(test::messageOf(header_only) == "known.csv:2: no known landmarks in the file");
  const auto nothing = parseKnown<Scalar>("");
  CHECK(test::errorOf(nothing) == comap::Error::kEmptyInput);
  CHECK(test::messageOf(nothing) == "known.csv: no known landmarks in the file");
}

TEST_CASE_TEMPLATE("bad known landmark files name file line and column", Scalar, float, double) {
  SUBCASE("missing file") {
    const auto r = comap::io::readKnownLandmarksCsvFile<Scalar>("no/such/known.csv");
    CHECK(test::errorOf(r) == comap::Error::kIoError);
    CHECK(test::messageOf(r) == "no/such/known.csv: cannot open file for reading");
  }
  SUBCASE("empty file") {
    const auto r = parseKnown<Scalar>("# only a comment\n");
    CHECK(test::errorOf(r) == comap::Error::kEmptyInput);
    CHECK(test::messageOf(r) == "known.csv: no known landmarks in the file");
  }
  SUBCASE("unknown column") {
    const auto r = parseKnown<Scalar>("# c\nid,x,y,z\n1,2,3,4\n");
    CHECK(test::errorOf(r) == comap::Error::kMalformedInput);
    CHECK(test::messageOf(r) == "known.csv:2:8: unknown column 'z' (known columns: id, x, y, yaw)");
  }
  SUBCASE("column given twice") {
    const auto r = parseKnown<Scalar>("id,x, X,y\n");
    CHECK(test::errorOf(r) == comap::Error::kMalformedInput);
    CHECK(test::messageOf(r) == "known.csv:1:7: column 'X' appears twice");
  }
  SUBCASE("missing column") {
    const auto r = parseKnown<Scalar>("id,x\n1,2\n");
    CHECK(test::errorOf(r) == comap::Error::kMalformedInput);
    CHECK(test::messageOf(r) == "known.csv:1:1: missing column 'y' (known landmarks need id, x, y)");
  }
  SUBCASE("too few fields") {
    const auto r = parseKnown<Scalar>("id,x,y\n68,1.0\n");
    CHECK(test::errorOf(r) == comap::Error::kMalformedInput);
    CHECK(test::messageOf(r) == "known.csv:2:1: a known landmark row needs 3 fields, found 2");
  }
  SUBCASE("too many fields") {
    const auto r = parseKnown<Scalar>("id,x,y\n68,1.0,2.0,3.0\n");
    CHECK(test::errorOf(r) == comap::Error::kMalformedInput);
    CHECK(test::messageOf(r) == "known.csv:2:12: a known landmark row needs 3 fields, found 4");
  }
  SUBCASE("non-numeric field") {
    const auto r = parseKnown<Scalar>("id,x,y\n68,1.11,two\n");
    CHECK(test::errorOf(r) == comap::Error::kMalformedInput);
    CHECK(test::messageOf(r) == "known.csv:2:9: y is not a number: 'two'");
  }
  SUBCASE("id that is not an integer") {
    const auto r = parseKnown<Scalar>("id,x,y\n6.8,1,2\n");
    CHECK(test::errorOf(r) == comap::Error::kMalformedInput);
    CHECK(test::messageOf(r) == "known.csv:2:1: id is not an integer: '6.8'");
  }
  SUBCASE("non-finite field") {
    const auto r = parseKnown<Scalar>("id,x,y\n68,inf,2\n");
    CHECK(test::errorOf(r) == comap::Error::kNonFiniteInput);
    CHECK(test::messageOf(r) == "known.csv:2:4: x is not finite: 'inf'");
  }
  SUBCASE("id zero") {
    const auto r = parseKnown<Scalar>("id,x,y\n0,1,2\n");
    CHECK(test::errorOf(r) == comap::Error::kInvalidId);
    CHECK(test::messageOf(r) == "known.csv:2:1: landmark id must be a positive integer, got 0");
  }
  SUBCASE("negative id") {
    const auto r = parseKnown<Scalar>("x,y,id\n1,2, -3\n");
    CHECK(test::errorOf(r) == comap::Error::kInvalidId);
    CHECK(test::messageOf(r) == "known.csv:2:6: landmark id must be a positive integer, got -3");
  }
  SUBCASE("duplicate id") {
    const auto r = parseKnown<Scalar>("id,x,y\n68,1,2\n# again\n119,1,1\n68,3,4\n");
    CHECK(test::errorOf(r) == comap::Error::kDuplicateId);
    CHECK(test::messageOf(r) == "known.csv:5:1: landmark id 68 is used twice (first on line 2)");
  }
  SUBCASE("unterminated quote") {
    const auto r = parseKnown<Scalar>("id,x,y\n68,\"1,2\n");
    CHECK(test::errorOf(r) == comap::Error::kMalformedInput);
    CHECK(test::messageOf(r) == "known.csv:2:4: unterminated quoted field");
  }
}
}
