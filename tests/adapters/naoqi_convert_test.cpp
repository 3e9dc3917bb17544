#include <comap/adapters/naoqi_convert.hpp>

#include "support/error_checks.hpp"
#include "support/fake_naoqi_value.hpp"
#include "support/geometry_oracles.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace {

using comap::Error;
using comap::test::FakeValue;
using comap::test::landmarkValue;
using comap::test::markInfo;
using comap::test::realShapeInfo;

constexpr double kMarkDiameter = 0.155;  // the study's Naomarks [m]
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

/// Rz(wz) Ry(wy) Rx(wx) written out entry by entry (ALMath's from3DRotation), independent of Eigen.
Eigen::Matrix3d rotationByHand(double wx, double wy, double wz) {
  const double cx = std::cos(wx), sx = std::sin(wx), cy = std::cos(wy), sy = std::sin(wy);
  const double cz = std::cos(wz), sz = std::sin(wz);
  Eigen::Matrix3d r;
  r << cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx,  //
      sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx,   //
      -sy, cy * sx, cy * cx;
  return r;
}

/// A malformed value, the error it must give and the exact message.
struct BadValue {
  const char* what;
  FakeValue value;
  Error error;
  std::string message;
};

std::vector<BadValue> badValues() {
  FakeValue shallow_marks = {FakeValue{1507108853, 407227}, FakeValue{realShapeInfo(), FakeValue{64}}};
  return {
      {"a number, not a list", FakeValue(3), Error::kMalformedInput, "LandmarkDetected: expected a list, got a number"},
      {"one element", FakeValue::list({FakeValue{1507108853, 407227}}), Error::kMalformedInput,
       "LandmarkDetected: expected 0, 2 or 5 elements, got 1"},
      {"four elements", {FakeValue{1, 2}, FakeValue{}, comap::test::realTorsoPose(), comap::test::realRobotPose()},
       Error::kMalformedInput, "LandmarkDetected: expected 0, 2 or 5 elements, got 4"},
      {"ShapeInfo of 4 numbers", landmarkValue({markInfo({1, -0.0563, 0.1054, 0.1262}, 64)}), Error::kMalformedInput,
       "LandmarkDetected[1][0][0]: expected 6 numbers, got 4"},
      {"a string for alpha", landmarkValue({markInfo({1, "left", 0.1054, 0.1262, 0.1262, 6}, 64)}),
       Error::kMalformedInput, "LandmarkDetected[1][0][0][1]: expected a number, got a string"},
      {"MarkInfos one level too shallow", shallow_marks, Error::kMalformedInput,
       "LandmarkDetected[1][0]: expected 2 elements [ShapeInfo, ExtraInfo], got 6"},
      {"MarkInfos a flat list of numbers", FakeValue{FakeValue{1507108853, 407227}, realShapeInfo()},
       Error::kMalformedInput, "LandmarkDetected[1][0]: expected a list, got a number"},
      {"ShapeInfo a number", landmarkValue({FakeValue{FakeValue(0.1), FakeValue{64}}}), Error::kMalformedInput,
       "LandmarkDetected[1][0][0]: expected 6 numbers, got a number"},
      {"NaN beta", landmarkValue({markInfo({1, -0.0563, kNaN, 0.1262, 0.1262, 6}, 64)}), Error::kNonFiniteInput,
       "LandmarkDetected[1][0][0][2]: not finite (nan)"},
      {"infinite camera z", landmarkValue({markInfo(realShapeInfo(), 64)}, {0.0062, 0.0046, kInf, 0.0, 0.0, 0.0}),
       Error::kNonFiniteInput, "LandmarkDetected[3][2]: not finite (inf)"},
      {"negative sizeX", landmarkValue({markInfo({1, -0.0563, 0.1054, -0.1262, 0.1262, 6}, 64)}),
       Error::kAngleOutOfRange, "LandmarkDetected[1][0][0][3]: sizeX must lie in (0, pi), got -0.1262"},
      {"zero sizeY", landmarkValue({markInfo({1, -0.0563, 0.1054, 0.1262, 0, 6}, 64)}), Error::kAngleOutOfRange,
       "LandmarkDetected[1][0][0][4]: sizeY must lie in (0, pi), got 0"},
      {"alpha behind the camera", landmarkValue({markInfo({1, 2, 0.1054, 0.1262, 0.1262, 6}, 64)}),
       Error::kMalformedInput, "LandmarkDetected[1][0][0][1]: alpha must lie in [-pi/2, pi/2], got 2"},
      {"empty ExtraInfo", landmarkValue({FakeValue{realShapeInfo(), FakeValue{}}}), Error::kMalformedInput,
       "LandmarkDetected[1][0][1]: expected 1 number, got 0"},
      {"negative mark id", landmarkValue({markInfo(realShapeInfo(), -3)}), Error::kMalformedInput,
       "LandmarkDetected[1][0][1][0]: expected a mark id, an integer >= 0, got -3"},
      {"fractional mark id", landmarkValue({FakeValue{realShapeInfo(), FakeValue{64.5}}}), Error::kMalformedInput,
       "LandmarkDetected[1][0][1][0]: expected a mark id, an integer >= 0, got 64.5"},
      {"second mark broken", landmarkValue({markInfo(realShapeInfo(), 64), markInfo({1, 0.1}, 85)}),
       Error::kMalformedInput, "LandmarkDetected[1][1][0]: expected 6 numbers, got 2"},
      {"robot pose of 5 numbers",
       landmarkValue({markInfo(realShapeInfo(), 64)}, {0.0062, 0.0046, 0.5384, -0.0020, -0.3776}),
       Error::kMalformedInput, "LandmarkDetected[3]: expected 6 numbers, got 5"},
      {"camera name a number",
       {FakeValue{1507108853, 407227}, FakeValue::list({}), comap::test::realTorsoPose(), comap::test::realRobotPose(),
        7},
       Error::kMalformedInput, "LandmarkDetected[4]: expected a string, got a number"},
      {"timestamp a string", FakeValue{"now", FakeValue::list({})}, Error::kMalformedInput,
       "LandmarkDetected[0]: expected 2 numbers, got a string"},
      {"a million microseconds", FakeValue{FakeValue{1507108853, 1000000}, FakeValue::list({})}, Error::kMalformedInput,
       "LandmarkDetected[0][1]: expected whole microseconds in [0, 999999], got 1000000"},
      {"negative seconds", FakeValue{FakeValue{-1, 0}, FakeValue::list({})}, Error::kMalformedInput,
       "LandmarkDetected[0][0]: expected whole seconds >= 0, got -1"},
      {"ShapeInfo[0] neither 0 nor 1", landmarkValue({markInfo({2, -0.0563, 0.1054, 0.1262, 0.1262, 6}, 64)}),
       Error::kMalformedInput, "LandmarkDetected[1][0][0][0]: expected 0 (NAOqi 1.x) or 1 (2.x), got 2"},
      {"an accessor that throws", FakeValue{FakeValue{1507108853, 407227}, FakeValue(FakeValue::Throwing{})},
       Error::kMalformedInput, "LandmarkDetected: the value's accessor threw: fake accessor failure"},
  };
}

}  // namespace

TEST_SUITE("adapters/naoqi_convert") {
TEST_CASE_TEMPLATE("parseLandmarkDetected reads every number of the real robot value", Scalar, float, double) {
  const Scalar tol = comap::test::pick<Scalar>(1e-6, 1e-15);
  const auto image = comap::naoqi::parseLandmarkDetected<Scalar>(comap::test::realRobotValue());
  REQUIRE(image);
  CHECK(image->timestamp.seconds == 1507108853);
  CHECK(image->timestamp.microseconds == 407227);
  CHECK(image->camera_name == "CameraTop");
  CHECK(image->has_camera_pose);
  REQUIRE(image->marks.size() == 1);
  const auto& mark = image->marks[0];
  CHECK(mark.id == 64);
  CHECK(mark.alpha == doctest::Approx(-0.0563).epsilon(tol));
  CHECK(mark.beta == doctest::Approx(0.1054).epsilon(tol));
  CHECK(mark.size_x == doctest::Approx(0.1262).epsilon(tol));
  CHECK(mark.size_y == doctest::Approx(0.1262).epsilon(tol));
  CHECK(mark.heading == Scalar(6));  // the int 6 the real robot sent

  const Eigen::Vector3d t_torso(0.0333, 0.0123, 0.2055);
  CHECK(image->T_torso_camera.translation().template cast<double>().isApprox(t_torso, tol));
  CHECK(image->T_torso_camera.linear().template cast<double>().isApprox(rotationByHand(7.5e-09, -0.3012, 0.3528), tol));
  const Eigen::Vector3d t_robot(0.0062, 0.0046, 0.5384);
  const Eigen::Matrix3d r_robot = rotationByHand(-0.0020, -0.3776, 0.3570);
  CHECK(image->T_robot_camera.translation().template cast<double>().isApprox(t_robot, tol));
  CHECK(image->T_robot_camera.linear().template cast<double>().isApprox(r_robot, tol));
  CHECK(mark.T_robot_camera.matrix() == image->T_robot_camera.matrix());
}

TEST_CASE_TEMPLATE("The real robot value lands where the chain worked by hand puts it", Scalar, float, double) {
  // d = 0.155 / (2 tan(0.1262 / 2)) = 1.2265786755712305 m
  // p_camera = d (cos b cos a, cos b sin a, -sin b) = (1.2178392124518675, -0.0686368822029459, -0.1290421573833432)
  // p_robot = Rz(0.3570) Ry(-0.3776) Rx(-0.0020) p_camera + (0.0062, 0.0046, 0.5384)
  //         = (1.1354747149388489, 0.3522677656903851, 0.8675823055173388)   (the camera looked up)
  const Scalar tol = comap::test::pick<Scalar>(2e-6, 1e-13);
  const auto image = comap::naoqi::parseLandmarkDetected<Scalar>(comap::test::realRobotValue());
  REQUIRE(image);
  const auto& mark = image->marks[0];
  const auto distance = comap::distanceFromAngularSize(Scalar(kMarkDiameter), mark.size_x);
  REQUIRE(distance);
  CHECK(*distance == doctest::Approx(1.2265786755712305).epsilon(tol));
  const auto p_robot = comap::landmarkInRobot(mark.T_robot_camera, *distance, mark.alpha, mark.beta);
  CHECK(p_robot.x() == doctest::Approx(1.1354747149388489).epsilon(tol));
  CHECK(p_robot.y() == doctest::Approx(0.3522677656903851).epsilon(tol));
  CHECK(p_robot.z() == doctest::Approx(0.8675823055173388).epsilon(tol));
  const auto observation = comap::observeNaomark(mark, Scalar(kMarkDiameter));
  REQUIRE(observation);
  CHECK(observation->id == 64);
  CHECK(observation->p_robot.x() == doctest::Approx(1.1354747149388489).epsilon(tol));
  CHECK(observation->p_robot.y() == doctest::Approx(0.3522677656903851).epsilon(tol));
}

TEST_CASE_TEMPLATE("parseLandmarkDetected reads the NAOqi 1.x two element layout", Scalar, float, double) {
  const Scalar tol = comap::test::pick<Scalar>(1e-6, 1e-15);
  const FakeValue value = {FakeValue{1507108853, 5},
                           FakeValue{markInfo({0, 0.1, -0.05, 0.2, 0.19, 0}, 85), markInfo({0, -0.3, 0, 0.05, 0.05, 1.5}, 107)}};
  const auto image = comap::naoqi::parseLandmarkDetected<Scalar>(value);
  REQUIRE(image);
  CHECK(image->timestamp.seconds == 1507108853);
  CHECK(image->timestamp.microseconds == 5);
  CHECK_FALSE(image->has_camera_pose);
  CHECK(image->camera_name.empty());
  REQUIRE(image->marks.size() == 2);
  CHECK(image->marks[0].id == 85);
  CHECK(image->marks[0].alpha == doctest::Approx(0.1).epsilon(tol));
  CHECK(image->marks[0].beta == doctest::Approx(-0.05).epsilon(tol));
  CHECK(image->marks[0].size_x == doctest::Approx(0.2).epsilon(tol));
  CHECK(image->marks[0].size_y == doctest::Approx(0.19).epsilon(tol));
  CHECK(image->marks[0].heading == Scalar(0));
  CHECK(image->marks[1].id == 107);
  CHECK(image->marks[1].heading == doctest::Approx(1.5).epsilon(tol));
  CHECK(image->marks[1].T_robot_camera.matrix().isIdentity());

  SUBCASE("withCameraTransform gives every mark the getTransform pose") {
    // getTransform("CameraTop", 2, true): camera turned 90 deg left, 0.05 m ahead, 0.5 m up
    const std::vector<float> row_major = {0, -1, 0, 0.05f, 1, 0, 0, 0, 0, 0, 1, 0.5f, 0, 0, 0, 1};
    const Scalar float_tol = Scalar(1e-6);  // the data are floats
    const auto posed = comap::naoqi::withCameraTransform(*image, row_major);
    REQUIRE(posed);
    CHECK(posed->has_camera_pose);
    Eigen::Matrix4d expected;
    expected << 0, -1, 0, 0.05, 1, 0, 0, 0, 0, 0, 1, 0.5, 0, 0, 0, 1;
    for (const auto& mark : posed->marks) CHECK(mark.T_robot_camera.matrix().template cast<double>().isApprox(expected, float_tol));
    // a mark straight ahead of the camera (alpha = beta = 0) is to the robot's left
    auto ahead = posed->marks[0];
    ahead.alpha = ahead.beta = Scalar(0);
    const auto p = comap::landmarkInRobot(ahead.T_robot_camera, Scalar(1), ahead.alpha, ahead.beta);
    CHECK(p.x() == doctest::Approx(0.05).epsilon(float_tol));
    CHECK(p.y() == doctest::Approx(1.0).epsilon(float_tol));
  }
  SUBCASE("withCameraTransform rejects 12 numbers") {
    const std::vector<float> twelve(12, 0.0f);
    const auto posed = comap::naoqi::withCameraTransform(*image, twelve);
    CHECK(comap::test::errorOf(posed) == Error::kInvalidTransform);
    CHECK(posed.error().message == "getTransform: expected 16 numbers, got 12");
  }
  SUBCASE("withCameraTransform rejects a matrix that is not a rigid motion") {
    const std::vector<double> scaled = {2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    const auto posed = comap::naoqi::withCameraTransform(*image, scaled);
    CHECK(comap::test::errorOf(posed) == Error::kInvalidTransform);
    CHECK(posed.error().message == "getTransform: transform is not a rigid motion");
  }
  SUBCASE("withCameraTransform rejects NaN") {
    std::vector<double> with_nan = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    with_nan[3] = kNaN;
    const auto posed = comap::naoqi::withCameraTransform(*image, with_nan);
    CHECK(comap::test::errorOf(posed) == Error::kNonFiniteInput);
    CHECK(posed.error().message == "getTransform: non-finite input (NaN or Inf)");
  }
}

TEST_CASE_TEMPLATE("parseLandmarkDetected reads an empty value and a 2.x value without marks", Scalar, float, double) {
  const auto empty = comap::naoqi::parseLandmarkDetected<Scalar>(FakeValue::list({}));
  REQUIRE(empty);
  CHECK(empty->marks.empty());
  CHECK_FALSE(empty->has_camera_pose);
  CHECK(empty->timestamp.seconds == 0);

  const auto no_marks = comap::naoqi::parseLandmarkDetected<Scalar>(landmarkValue({}));
  REQUIRE(no_marks);
  CHECK(no_marks->marks.empty());
  CHECK(no_marks->has_camera_pose);
  CHECK(no_marks->timestamp.microseconds == 407227);
}

TEST_CASE_TEMPLATE("parseLandmarkDetected keeps marks in order and accepts id 0 for the sweep rules", Scalar, float, double) {
  const auto image = comap::naoqi::parseLandmarkDetected<Scalar>(
      landmarkValue({markInfo(realShapeInfo(), 114), markInfo({1, 0.2, -0.1, 0.05, 0.05, 0.0}, 0)}));
  REQUIRE(image);
  REQUIRE(image->marks.size() == 2);
  CHECK(image->marks[0].id == 114);
  CHECK(image->marks[1].id == 0);
  CHECK(image->marks[1].alpha == doctest::Approx(0.2).epsilon(comap::test::pick<Scalar>(1e-6, 1e-15)));
}

TEST_CASE_TEMPLATE("parseLandmarkDetected names the path and the problem of each malformed value", Scalar, float, double) {
  for (const auto& bad : badValues()) {
    CAPTURE(bad.what);
    const auto image = comap::naoqi::parseLandmarkDetected<Scalar>(bad.value);
    REQUIRE_FALSE(image);
    CHECK(comap::test::errorOf(image) == bad.error);
    CHECK(image.error().message == bad.message);
  }
}

TEST_CASE("parseLandmarkDetected refuses numbers a float cannot hold instead of returning inf") {
  const auto huge_heading = landmarkValue({markInfo({1, -0.0563, 0.1054, 0.1262, 0.1262, 1e39}, 64)});
  const auto as_float = comap::naoqi::parseLandmarkDetected<float>(huge_heading);
  REQUIRE_FALSE(as_float);
  CHECK(comap::test::errorOf(as_float) == Error::kNonFiniteInput);
  CHECK(as_float.error().message == "LandmarkDetected[1][0][0][5]: 1e+39 does not fit the scalar type");
  CHECK(comap::naoqi::parseLandmarkDetected<double>(huge_heading));
  const auto huge_camera = landmarkValue({markInfo(realShapeInfo(), 64)}, {0.0062, 1e40, 0.5384, 0.0, 0.0, 0.0});
  const auto camera = comap::naoqi::parseLandmarkDetected<float>(huge_camera);
  REQUIRE_FALSE(camera);
  CHECK(camera.error().message == "LandmarkDetected[3][1]: 1e+40 does not fit the scalar type");
}

TEST_CASE("fuzz finding: a sizeX of 2.2e-308 became 0 in float and passed the (0, pi) check made in double") {
  for (const double size : {2.2250738585072014e-308, 1e-50, 3.14159265}) {
    CAPTURE(size);
    const auto value = landmarkValue({markInfo({1, -0.0563, 0.1054, size, 0.1262, 6}, 64)});
    const auto as_float = comap::naoqi::parseLandmarkDetected<float>(value);
    CHECK(comap::test::errorOf(as_float) == Error::kAngleOutOfRange);
    // In double each is inside (0, pi): the detection is kept, the size as given.
    const auto as_double = comap::naoqi::parseLandmarkDetected<double>(value);
    REQUIRE(as_double);
    CHECK(as_double->marks[0].size_x == size);
  }
}

TEST_CASE("parseLandmarkDetected uses the given key in its messages") {
  const auto image = comap::naoqi::parseLandmarkDetected<double>(FakeValue("x"), "Robot1/LandmarkDetected");
  REQUIRE_FALSE(image);
  CHECK(image.error().message == "Robot1/LandmarkDetected: expected a list, got a string");
}
}
