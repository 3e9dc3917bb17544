#include <comap/map/relative_position.hpp>

#include "support/checks.hpp"
#include "support/random.hpp"
#include "support/tolerance.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <string>

namespace test = comap::test;

TEST_SUITE("relative_position") {
TEST_CASE_TEMPLATE("relativePosition puts a map point ahead/left in the robot frame on hand cases", Scalar, float,
                   double) {
  const Scalar tol = Scalar(8) * test::Tolerance<Scalar>::kTight;
  SUBCASE("robot facing +y: map offset (-0.42, 1.05) is 1.05 ahead and 0.42 to the left") {
    const comap::Pose2<Scalar> robot{Scalar(1), Scalar(2), comap::pi<Scalar> / Scalar(2)};
    const auto relative = comap::relativePosition(robot, comap::Vector2<Scalar>(Scalar(0.58), Scalar(3.05)));
    CHECK(test::near(relative.p_robot, comap::Vector2<Scalar>(Scalar(1.05), Scalar(0.42)), tol));
    CHECK(test::near(relative.map_offset, comap::Vector2<Scalar>(Scalar(-0.42), Scalar(1.05)), tol));
    CHECK(relative.distance == doctest::Approx(std::hypot(1.05, 0.42)).epsilon(1e-6));
    CHECK(relative.bearing == doctest::Approx(std::atan(0.4)).epsilon(1e-5));
  }
  SUBCASE("robot facing -x: a point west of it is ahead, a point north of it is to its right") {
    const comap::Pose2<Scalar> robot{Scalar(2), Scalar(0), comap::pi<Scalar>};
    const auto west = comap::relativePosition(robot, comap::Vector2<Scalar>(Scalar(-1), Scalar(0)));
    CHECK(test::near(west.p_robot, comap::Vector2<Scalar>(Scalar(3), Scalar(0)), tol));
    CHECK(west.distance == doctest::Approx(3.0).epsilon(1e-6));
    const auto north = comap::relativePosition(robot, comap::Vector2<Scalar>(Scalar(2), Scalar(1.5)));
    CHECK(test::near(north.p_robot, comap::Vector2<Scalar>(Scalar(0), Scalar(-1.5)), tol));
    CHECK(north.bearing == doctest::Approx(-comap::pi<double> / 2).epsilon(1e-6));
  }
  SUBCASE("the robot's own position: distance 0 and bearing 0") {
    const comap::Pose2<Scalar> robot{Scalar(0.5), Scalar(-0.5), Scalar(1)};
    const auto here = comap::relativePosition(robot, robot.translation());
    CHECK(here.distance <= tol);
    CHECK(std::abs(here.bearing) <= Scalar(1e-3));
  }
}

TEST_CASE_TEMPLATE("relativePosition bearing is positive to the left and negative to the right", Scalar, float,
                   double) {
  const comap::Pose2<Scalar> robot{Scalar(0), Scalar(0), Scalar(0)};
  const auto left = comap::relativePosition(robot, comap::Vector2<Scalar>(Scalar(2), Scalar(1)));
  const auto right = comap::relativePosition(robot, comap::Vector2<Scalar>(Scalar(2), Scalar(-1)));
  const auto abeam = comap::relativePosition(robot, comap::Vector2<Scalar>(Scalar(0), Scalar(3)));
  const auto behind = comap::relativePosition(robot, comap::Vector2<Scalar>(Scalar(-1), Scalar(0)));
  CHECK(left.bearing == doctest::Approx(std::atan2(1.0, 2.0)).epsilon(1e-6));
  CHECK(right.bearing == doctest::Approx(-std::atan2(1.0, 2.0)).epsilon(1e-6));
  CHECK(abeam.bearing == doctest::Approx(comap::pi<double> / 2).epsilon(1e-6));
  CHECK(behind.bearing == doctest::Approx(comap::pi<double>).epsilon(1e-6));
}

TEST_CASE_TEMPLATE("relativePosition agrees with the robot's inverse pose on random cases", Scalar, float, double) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 100; ++trial) {
    CAPTURE(trial);
    const auto robot = test::randomPose2<Scalar>(rng);
    const comap::Vector2<Scalar> p_map = test::randomPoint<Scalar>(rng);
    const auto relative = comap::relativePosition(robot, p_map);
    // Back to the map: R p_robot + t = p_map; rotation keeps distances.
    CHECK(test::near((robot * relative.p_robot).eval(), p_map, test::Tolerance<Scalar>::kPose));
    CHECK(std::abs(relative.distance - (p_map - robot.translation()).norm()) <= test::Tolerance<Scalar>::kPose);
    // The map offset is the robot-frame point rotated back into the map.
    CHECK(test::near(relative.map_offset, (robot.rotation() * relative.p_robot).eval(), test::Tolerance<Scalar>::kPose));
    // The point lies along the robot's heading + bearing.
    const Scalar direction = std::atan2(relative.map_offset.y(), relative.map_offset.x());
    CHECK(std::abs(comap::wrapAngle(robot.heading + relative.bearing - direction)) <= test::Tolerance<Scalar>::kPose);
  }
}

TEST_CASE_TEMPLATE("studyPhrase reads the offset along the map axes", Scalar, float, double) {
  // The study's robots face +y, so map x is their right and map y their front.
  const comap::Pose2<Scalar> robot{Scalar(1), Scalar(1), comap::pi<Scalar> / Scalar(2)};
  SUBCASE("right and front") {
    const auto relative = comap::relativePosition(robot, comap::Vector2<Scalar>(Scalar(1.42), Scalar(2.05)));
    CHECK(comap::studyPhrase(relative) == "0.42 metres on my right, and 1.05 metres on my front");
  }
  SUBCASE("left and front") {
    const auto relative = comap::relativePosition(robot, comap::Vector2<Scalar>(Scalar(0.25), Scalar(1.5)));
    CHECK(comap::studyPhrase(relative) == "0.75 metres on my left, and 0.50 metres on my front");
  }
  SUBCASE("right and back") {
    const auto relative = comap::relativePosition(robot, comap::Vector2<Scalar>(Scalar(3), Scalar(-0.25)));
    CHECK(comap::studyPhrase(relative) == "2.00 metres on my right, and 1.25 metres on my back");
  }
  SUBCASE("left and back") {
    const auto relative = comap::relativePosition(robot, comap::Vector2<Scalar>(Scalar(-0.5), Scalar(0.75)));
    CHECK(comap::studyPhrase(relative) == "1.50 metres on my left, and 0.25 metres on my back");
  }
  SUBCASE("map axes, not the robot's: a robot facing -y sees (1, -2) ahead-left, the phrase says right-back") {
    const comap::Pose2<Scalar> facing_south{Scalar(0), Scalar(0), -comap::pi<Scalar> / Scalar(2)};
    const auto relative = comap::relativePosition(facing_south, comap::Vector2<Scalar>(Scalar(1), Scalar(-2)));
    CHECK(test::near(relative.p_robot, comap::Vector2<Scalar>(Scalar(2), Scalar(1)),
                     Scalar(8) * test::Tolerance<Scalar>::kTight));
    CHECK(comap::studyPhrase(relative) == "1.00 metres on my right, and 2.00 metres on my back");
  }
}

TEST_CASE_TEMPLATE("describeRelativePosition phrases the robot-frame position", Scalar, float, double) {
  SUBCASE("ahead and to the left") {
    const comap::Pose2<Scalar> robot{Scalar(1), Scalar(2), comap::pi<Scalar> / Scalar(2)};
    const auto relative = comap::relativePosition(robot, comap::Vector2<Scalar>(Scalar(0.58), Scalar(3.05)));
    CHECK(comap::describeRelativePosition(relative) ==
          "1.05 m ahead and 0.42 m to my left (1.13 m away, bearing 21.8 deg)");
  }
  SUBCASE("behind and to the right") {
    // atan2(-0.25, -1.5) = -170.54 deg, |(-1.5, -0.25)| = 1.5207.
    const comap::Pose2<Scalar> robot{Scalar(0), Scalar(0), Scalar(0)};
    const auto relative = comap::relativePosition(robot, comap::Vector2<Scalar>(Scalar(-1.5), Scalar(-0.25)));
    CHECK(comap::describeRelativePosition(relative) ==
          "1.50 m behind and 0.25 m to my right (1.52 m away, bearing -170.5 deg)");
  }
}
}
