#include <comap/io/observations_csv.hpp>

#include "support/error_checks.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <sstream>
#include <string>

namespace test = comap::test;

namespace {

template <typename Scalar>
comap::Result<std::vector<comap::Observation<Scalar>>, comap::io::ParseError> parseObservations(
    const std::string& text, const comap::io::ObservationsCsvOptions<Scalar>& options = {}) {
  std::istringstream in(text);
  return comap::io::readObservationsCsv<Scalar>(in, "blue.csv", options);
}

template <typename Scalar> bool same(const comap::Matrix2<Scalar>& a, const comap::Matrix2<Scalar>& b) {
  return (a - b).norm() <= Scalar(1e-5) * b.norm();
}

}  // namespace

TEST_SUITE("io/observations_csv") {
TEST_CASE_TEMPLATE("robot-frame points get the default 0.05 m sigma", Scalar, float, double) {
  const auto observations = parseObservations<Scalar>("# bluenao\nid,x,y\n84,1.5,-0.2\n107,0.25,0.75\n");
  REQUIRE(observations);
  REQUIRE(observations->size() == 2);
  const auto& first = (*observations)[0];
  CHECK(first.id == 84);
  CHECK(first.p_robot.x() == Scalar(1.5));
  CHECK(first.p_robot.y() == Scalar(-0.2));
  CHECK(first.covariance(0, 0) == Scalar(0.05) * Scalar(0.05));
  CHECK(first.covariance(1, 1) == Scalar(0.05) * Scalar(0.05));
  CHECK(first.covariance(0, 1) == Scalar(0));
  CHECK((*observations)[1].id == 107);
}

TEST_CASE_TEMPLATE("sigma_x and sigma_y columns give a diagonal covariance in any column order", Scalar, float, double) {
  const auto observations = parseObservations<Scalar>("ID,Sigma_Y,X,Y,sigma_x\n84,0.2,1,2,0.1\n");
  REQUIRE(observations);
  REQUIRE(observations->size() == 1);
  const auto& o = (*observations)[0];
  CHECK(o.p_robot == comap::Vector2<Scalar>(1, 2));
  CHECK(o.covariance(0, 0) == Scalar(0.1) * Scalar(0.1));
  CHECK(o.covariance(1, 1) == Scalar(0.2) * Scalar(0.2));
  CHECK(o.covariance(1, 0) == Scalar(0));
}

TEST_CASE_TEMPLATE("one sigma column given the other takes the default", Scalar, float, double) {
  comap::io::ObservationsCsvOptions<Scalar> options;
  options.sigma_xy = Scalar(0.5);
  const auto observations = parseObservations<Scalar>("id,x,y,sigma_y\n3,1,0,0.1\n", options);
  REQUIRE(observations);
  CHECK((*observations)[0].covariance(0, 0) == Scalar(0.25));
  CHECK((*observations)[0].covariance(1, 1) == Scalar(0.1) * Scalar(0.1));
}

TEST_CASE_TEMPLATE("range and bearing become a point with the propagated covariance", Scalar, float, double) {
  const Scalar half_pi = Scalar(1.5707963267948966);
  const auto observations = parseObservations<Scalar>("id,range,bearing\n7,2,1.5707963267948966\n");
  REQUIRE(observations);
  REQUIRE(observations->size() == 1);
  const auto& o = (*observations)[0];
  CHECK(o.id == 7);
  CHECK(std::abs(o.p_robot.x()) < Scalar(1e-6));
  CHECK(o.p_robot.y() == doctest::Approx(2.0).epsilon(1e-6));
  // At bearing pi/2 the range error lies along y and the bearing error r sigma_b along -x.
  CHECK(o.covariance(0, 0) == doctest::Approx(4.0 * 0.02 * 0.02).epsilon(1e-5));
  CHECK(o.covariance(1, 1) == doctest::Approx(0.05 * 0.05).epsilon(1e-5));
  const auto expected = comap::Observation<Scalar>::fromRangeBearing(7, Scalar(2), half_pi, Scalar(0.05), Scalar(0.02));
  CHECK(same(o.covariance, expected.covariance));
}

TEST_CASE_TEMPLATE("sigma_range and sigma_bearing columns are used", Scalar, float, double) {
  const auto observations = parseObservations<Scalar>("bearing,sigma_bearing,id,range,sigma_range\n0,0.1,9,3,0.2\n");
  REQUIRE(observations);
  const auto& o = (*observations)[0];
  CHECK(o.p_robot.x() == Scalar(3));
  CHECK(o.p_robot.y() == Scalar(0));
  CHECK(o.covariance(0, 0) == doctest::Approx(0.04).epsilon(1e-5));
  CHECK(o.covariance(1, 1) == doctest::Approx(9 * 0.01).epsilon(1e-5));
}

TEST_CASE_TEMPLATE("a sigma_xy column gives the covariance entry exactly, negative or not", Scalar, float, double) {
  const auto observations = parseObservations<Scalar>("id,x,y,sigma_x,sigma_y,sigma_xy\n5,1,2,0.2,0.1,-0.015\n6,1,3,0.2,0.1,0.0125\n");
  REQUIRE(observations);
  REQUIRE(observations->size() == 2);
  const auto& o = (*observations)[0];
  CHECK(o.covariance(0, 0) == Scalar(0.2) * Scalar(0.2));
  CHECK(o.covariance(1, 1) == Scalar(0.1) * Scalar(0.1));
  CHECK(o.covariance(0, 1) == Scalar(-0.015));
  CHECK(o.covariance(1, 0) == Scalar(-0.015));
  CHECK((*observations)[1].covariance(0, 1) == Scalar(0.0125));
  CHECK(comap::checkObservation(o));
}

TEST_CASE_TEMPLATE("a correlation column gives rho sigma_x sigma_y off the diagonal", Scalar, float, double) {
  SUBCASE("with sigma columns") {
    const auto observations = parseObservations<Scalar>("Correlation,id,x,y,sigma_x,sigma_y\n0.5,5,1,2,0.2,0.1\n");
    REQUIRE(observations);
    const auto& o = (*observations)[0];
    CHECK(o.covariance(0, 1) == Scalar(0.5) * Scalar(0.2) * Scalar(0.1));
    CHECK(o.covariance(1, 0) == o.covariance(0, 1));
    CHECK(o.covariance(0, 0) == Scalar(0.2) * Scalar(0.2));
  }
  SUBCASE("with the default sigmas") {
    const auto observations = parseObservations<Scalar>("id,x,y,correlation\n5,1,2,-0.25\n");
    REQUIRE(observations);
    CHECK((*observations)[0].covariance(0, 1) == Scalar(-0.25) * Scalar(0.05) * Scalar(0.05));
  }
}

TEST_CASE_TEMPLATE("bearings of -pi and pi are accepted", Scalar, float, double) {
  const auto observations = parseObservations<Scalar>("id,range,bearing\n1,1,3.141592653589793\n2,1,-3.141592653589793\n3,1,-0\n");
  REQUIRE(observations);
  CHECK(observations->size() == 3);
}

TEST_CASE_TEMPLATE("a header without rows gives no observations", Scalar, float, double) {
  const auto observations = parseObservations<Scalar>("id,range,bearing\n");
  REQUIRE(observations);
  CHECK(observations->empty());
}

TEST_CASE_TEMPLATE("bad observation files name file line and column", Scalar, float, double) {
  SUBCASE("missing file") {
    const auto r = comap::io::readObservationsCsvFile<Scalar>("no/such/blue.csv");
    CHECK(test::errorOf(r) == comap::Error::kIoError);
    CHECK(test::messageOf(r) == "no/such/blue.csv: cannot open file for reading");
  }
  SUBCASE("empty file") {
    const auto r = parseObservations<Scalar>("");
    CHECK(test::errorOf(r) == comap::Error::kEmptyInput);
    CHECK(test::messageOf(r) == "blue.csv: no header line");
  }
  SUBCASE("unknown column") {
    const auto r = parseObservations<Scalar>("id,x,y,z\n");
    CHECK(test::errorOf(r) == comap::Error::kMalformedInput);
    CHECK(test::messageOf(r) ==
          "blue.csv:1:8: unknown column 'z' (known columns: id, x, y, range, bearing, sigma_x, sigma_y, sigma_range, "
          "sigma_bearing, sigma_xy, correlation)");
  }
  SUBCASE("missing id column") {
    const auto r = parseObservations<Scalar>("x,y\n1,2\n");
    CHECK(test::errorOf(r) == comap::Error::kMalformedInput);
    CHECK(test::messageOf(r) == "blue.csv:1:1: missing column 'id' (every observation file needs id)");
  }
  SUBCASE("no position columns") {
    const auto r = parseObservations<Scalar>("id,sigma_x\n");
    CHECK(test::errorOf(r) == comap::Error::kMalformedInput);
    CHECK(test::messageOf(r) == "blue.csv:1:1: missing columns: either x, y (robot frame) or range, bearing");
  }
  SUBCASE("x without y") {
    const auto r = parseObservations<Scalar>("id,x\n");
    CHECK(test::errorOf(r) == comap::Error::kMalformedInput);
    CHECK(test::messageOf(r) == "blue.csv:1:1: missing column 'y' (it goes with x, y)");
  }
  SUBCASE("bearing without range") {
    const auto r = parseObservations<Scalar>("bearing,id\n");
    CHECK(test::errorOf(r) == comap::Error::kMalformedInput);
    CHECK(test::messageOf(r) == "blue.csv:1:1: missing column 'range' (it goes with range, bearing)");
  }
  SUBCASE("x y mixed with range bearing") {
    const auto r = parseObservations<Scalar>("id,x,y,range,bearing\n");
    CHECK(test::errorOf(r) == comap::Error::kMalformedInput);
    CHECK(test::messageOf(r) == "blue.csv:1:8: column 'range': a file has either x, y or range, bearing columns, not both");
  }
  SUBCASE("sigma of the other kind") {
    const auto r = parseObservations<Scalar>("id,range,bearing,sigma_x\n");
    CHECK(test::errorOf(r) == comap::Error::kMalformedInput);
    CHECK(test::messageOf(r) == "blue.csv:1:18: column 'sigma_x' does not go with range, bearing (use sigma_range, sigma_bearing)");
  }
  SUBCASE("covariance of the other kind") {
    const auto r = parseObservations<Scalar>("id,range,bearing,correlation\n");
    CHECK(test::errorOf(r) == comap::Error::kMalformedInput);
    CHECK(test::messageOf(r) ==
          "blue.csv:1:18: column 'correlation' does not go with range, bearing (use sigma_range, sigma_bearing)");
  }
  SUBCASE("sigma_xy and correlation both") {
    const auto r = parseObservations<Scalar>("id,x,y,correlation,sigma_xy\n");
    CHECK(test::errorOf(r) == comap::Error::kMalformedInput);
    CHECK(test::messageOf(r) == "blue.csv:1:20: column 'sigma_xy': give the covariance as sigma_xy or as correlation, not both");
  }
  SUBCASE("correlation of 1") {
    const auto r = parseObservations<Scalar>("id,x,y,sigma_x,sigma_y,correlation\n5,1,2,0.1,0.2,1\n");
    CHECK(test::errorOf(r) == comap::Error::kInvalidCovariance);
    CHECK(test::messageOf(r) == "blue.csv:2:15: correlation must lie in (-1, 1), got 1");
  }
  SUBCASE("correlation beyond -1") {
    const auto r = parseObservations<Scalar>("id,x,y,correlation\n5,1,2, -1.5\n");
    CHECK(test::errorOf(r) == comap::Error::kInvalidCovariance);
    CHECK(test::messageOf(r) == "blue.csv:2:8: correlation must lie in (-1, 1), got -1.5");
  }
  SUBCASE("correlation too close to 1 for the number type") {
    const std::string rho = sizeof(Scalar) == 4 ? "0.9999999" : "0.999999999999999";
    const auto r = parseObservations<Scalar>("id,x,y,correlation\n5,1,2," + rho + "\n");
    CHECK(test::errorOf(r) == comap::Error::kInvalidCovariance);
    CHECK(test::messageOf(r) == "blue.csv:2:7: correlation " + rho +
                            " makes the covariance not positive definite (its magnitude too close to 1 for this number type)");
  }
  SUBCASE("sigma_xy too large for the sigmas") {
    const auto r = parseObservations<Scalar>("id,x,y,sigma_x,sigma_y,sigma_xy\n5,1,2,0.1,0.1,-0.02\n");
    CHECK(test::errorOf(r) == comap::Error::kInvalidCovariance);
    CHECK(test::messageOf(r) ==
          "blue.csv:2:15: sigma_xy -0.02 makes the covariance not positive definite (|sigma_xy| must be below sigma_x "
          "sigma_y = 0.01)");
  }
  SUBCASE("sigma_xy not a number") {
    const auto r = parseObservations<Scalar>("id,x,y,sigma_xy\n5,1,2,-\n");
    CHECK(test::errorOf(r) == comap::Error::kMalformedInput);
    CHECK(test::messageOf(r) == "blue.csv:2:7: sigma_xy is not a number: '-'");
  }
  SUBCASE("bearing in degrees") {
    const auto r = parseObservations<Scalar>("id,range,bearing\n84,2,0.5\n85,2,45\n");
    CHECK(test::errorOf(r) == comap::Error::kBearingOutOfRange);
    CHECK(test::messageOf(r) ==
          "blue.csv:3:6: bearing 45 is outside [-pi, pi]: given in degrees? comap takes radians (45 deg = 0.785398 rad)");
  }
  SUBCASE("bearing in [0, 2 pi)") {
    const auto r = parseObservations<Scalar>("bearing,range,id\n4,2,84\n");
    CHECK(test::errorOf(r) == comap::Error::kBearingOutOfRange);
    CHECK(test::messageOf(r) ==
          "blue.csv:2:1: bearing 4 is outside [-pi, pi]: comap takes bearings in (-pi, pi] (4 rad wraps to -2.28319 "
          "rad); given in degrees? comap takes radians (4 deg = 0.0698132 rad)");
  }
  SUBCASE("negative bearing in degrees") {
    const auto r = parseObservations<Scalar>("id,range,bearing\n84,2,-90\n");
    CHECK(test::errorOf(r) == comap::Error::kBearingOutOfRange);
    CHECK(test::messageOf(r) ==
          "blue.csv:2:6: bearing -90 is outside [-pi, pi]: given in degrees? comap takes radians (-90 deg = -1.5708 rad)");
  }
  SUBCASE("wrong field count") {
    const auto r = parseObservations<Scalar>("id,x,y\n84,1\n");
    CHECK(test::errorOf(r) == comap::Error::kMalformedInput);
    CHECK(test::messageOf(r) == "blue.csv:2:1: an observation row needs 3 fields, found 2");
  }
  SUBCASE("non-numeric field") {
    const auto r = parseObservations<Scalar>("id,x,y\n84,1.0,one\n");
    CHECK(test::errorOf(r) == comap::Error::kMalformedInput);
    CHECK(test::messageOf(r) == "blue.csv:2:8: y is not a number: 'one'");
  }
  SUBCASE("non-finite field") {
    const auto r = parseObservations<Scalar>("id,range,bearing\n84,nan,1\n");
    CHECK(test::errorOf(r) == comap::Error::kNonFiniteInput);
    CHECK(test::messageOf(r) == "blue.csv:2:4: range is not finite: 'nan'");
  }
  SUBCASE("id zero") {
    const auto r = parseObservations<Scalar>("x,y,id\n1,2,0\n");
    CHECK(test::errorOf(r) == comap::Error::kInvalidId);
    CHECK(test::messageOf(r) == "blue.csv:2:5: landmark id must be a positive integer, got 0");
  }
  SUBCASE("range not positive") {
    const auto r = parseObservations<Scalar>("id,range,bearing\n84,0,1\n");
    CHECK(test::errorOf(r) == comap::Error::kInvalidDistance);
    CHECK(test::messageOf(r) == "blue.csv:2:4: range must be positive, got 0");
  }
  SUBCASE("negative sigma") {
    const auto r = parseObservations<Scalar>("id,x,y,sigma_x\n84,1,2,-0.1\n");
    CHECK(test::errorOf(r) == comap::Error::kInvalidCovariance);
    CHECK(test::messageOf(r) == "blue.csv:2:8: sigma_x must be positive, got -0.1");
  }
  SUBCASE("zero sigma") {
    const auto r = parseObservations<Scalar>("id,range,bearing,sigma_bearing\n84,1,2,0\n");
    CHECK(test::errorOf(r) == comap::Error::kInvalidCovariance);
    CHECK(test::messageOf(r) == "blue.csv:2:8: sigma_bearing must be positive, got 0");
  }
  SUBCASE("sigma too small for the number type") {
    const std::string tiny = sizeof(Scalar) == 4 ? "1e-30" : "1e-200";
    const auto r = parseObservations<Scalar>("id,x,y,sigma_y\n84,1,2," + tiny + "\n");
    CHECK(test::errorOf(r) == comap::Error::kInvalidCovariance);
    CHECK(test::messageOf(r) ==
          "blue.csv:2:8: covariance is not symmetric positive definite (sigmas too small for this number type?)");
  }
  SUBCASE("one id observed twice") {
    const auto r = parseObservations<Scalar>("id,x,y\n84,1,2\n107,1,1\n\n84,1.1,2\n");
    CHECK(test::errorOf(r) == comap::Error::kDuplicateId);
    CHECK(test::messageOf(r) ==
          "blue.csv:5:1: landmark id 84 is observed twice (first on line 2); fuse repeated sightings before writing "
          "the file");
  }
}
}
