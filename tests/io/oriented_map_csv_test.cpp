// Oriented landmarks through the shared map: one known oriented tag localizes a robot with every
// solver that takes a single landmark, an oriented unknown tag gets its yaw in the map, and the
// map CSV's Orientation column carries landmark yaws both ways.
#include <comap/io/map_csv.hpp>
#include <comap/map/map_solver.hpp>

#include "support/error_checks.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace {

/// What robot @p T sees of a tag at @p p_map facing @p yaw_map, noise-free, with sigmas 0.01 m and 0.02 rad.
template <typename Scalar>
comap::Observation<Scalar> seeTag(const comap::Pose2<double>& T, comap::LandmarkId id, const Eigen::Vector2d& p_map, double yaw_map) {
  const Eigen::Vector2d p = T.inverse() * p_map;
  return comap::Observation<Scalar>::fromPoint(id, p.cast<Scalar>(), Scalar(0.01))
      .withYaw(Scalar(comap::wrapAngle(yaw_map - T.heading)), Scalar(0.0004));
}

/// Robot "a" sees only known tag 1 (facing -pi/2, on the wall y = 3) and unknown tag 20; robot
/// "b" sees known tag 2 (facing pi, on the wall x = 4) and tag 20 too.
template <typename Scalar> comap::SharedMap<Scalar> tagRoom() {
  comap::SharedMap<Scalar> map;
  REQUIRE(map.addOrientedKnownLandmark(1, comap::Vector2<Scalar>(Scalar(1), Scalar(3)), Scalar(-M_PI / 2)));
  REQUIRE(map.addOrientedKnownLandmark(2, comap::Vector2<Scalar>(Scalar(4), Scalar(1)), Scalar(M_PI)));
  const comap::Pose2<double> a{1.0, 1.0, 1.2}, b{2.5, 1.5, -0.3};
  const Eigen::Vector2d tag20(2.0, 3.0);
  REQUIRE(map.addRobot("a", {seeTag<Scalar>(a, 1, {1.0, 3.0}, -M_PI / 2), seeTag<Scalar>(a, 20, tag20, -M_PI / 2)}));
  REQUIRE(map.addRobot("b", {seeTag<Scalar>(b, 2, {4.0, 1.0}, M_PI), seeTag<Scalar>(b, 20, tag20, -M_PI / 2)}));
  return map;
}

}  // namespace

TEST_SUITE("oriented map") {
TEST_CASE_TEMPLATE("one known oriented tag localizes each robot, and the unknown tag gets its yaw", Scalar, float, double) {
  const double tolerance = sizeof(Scalar) >= 8 ? 1e-7 : 1e-4;
  for (const comap::PoseSolver solver : {comap::PoseSolver::kClosedForm, comap::PoseSolver::kMaximumLikelihood,
                                         comap::PoseSolver::kRobust, comap::PoseSolver::kJoint, comap::PoseSolver::kAuto}) {
    CAPTURE(comap::toString(solver));
    auto map = tagRoom<Scalar>();
    comap::SharedMapOptions<Scalar> options;
    options.solver = solver;
    map.solve(options);
    const auto a = map.robotPose("a");
    const auto b = map.robotPose("b");
    REQUIRE(a);
    REQUIRE(b);
    CHECK(double(a->T_map_robot.x) == doctest::Approx(1.0).epsilon(tolerance));
    CHECK(double(a->T_map_robot.heading) == doctest::Approx(1.2).epsilon(tolerance));
    CHECK(double(b->T_map_robot.y) == doctest::Approx(1.5).epsilon(tolerance));
    CHECK(double(b->T_map_robot.heading) == doctest::Approx(-0.3).epsilon(tolerance));
    REQUIRE(map.unknownLandmarks().size() == 1);
    const auto& tag = map.unknownLandmarks().front();
    CHECK(tag.id == 20);
    CHECK(double(tag.p_map.x()) == doctest::Approx(2.0).epsilon(tolerance));
    CHECK(double(tag.p_map.y()) == doctest::Approx(3.0).epsilon(tolerance));
    REQUIRE(tag.oriented);
    CHECK(double(tag.yaw) == doctest::Approx(-M_PI / 2).epsilon(tolerance));
    // Each robot's placement: 0.0004 measured + 0.0004 of its heading (from one tag); fused over 2.
    CHECK(double(tag.yaw_variance) == doctest::Approx(0.0004).epsilon(solver == comap::PoseSolver::kJoint ? 0.05 : 1e-3));
  }
  // The study's pairwise solver needs two landmarks: one tag is not enough for it.
  auto map = tagRoom<Scalar>();
  comap::SharedMapOptions<Scalar> study;
  study.solver = comap::PoseSolver::kStudyPairwise;
  map.solve(study);
  CHECK(comap::test::errorOf(map.robotPose("a")) == comap::Error::kTooFewLandmarks);
}

TEST_CASE_TEMPLATE("the map CSV writes and reads landmark yaws in its Orientation column", Scalar, float, double) {
  auto map = tagRoom<Scalar>();
  map.solve();
  comap::io::MapCsvOptions options;
  options.with_std = true;
  std::ostringstream out;
  comap::io::writeMapCsv(comap::io::mapCsvOf(map), out, options);
  const std::string text = out.str();
  CHECK(text.find("KnownLandmark,1,1.000,3.000,-1.571,0.000,0.000,0.000\n") != std::string::npos);
  CHECK(text.find("KnownLandmark,2,4.000,1.000,3.142,") != std::string::npos);
  CHECK(text.find("UnknownLandmark,20,2.000,3.000,-1.571,") != std::string::npos);
  std::istringstream in(text);
  const auto read = comap::io::readMapCsv<Scalar>(in, "map.csv");
  REQUIRE(read);
  REQUIRE(read->known_landmarks.size() == 2);
  REQUIRE(read->known_landmarks[0].yaw);
  CHECK(double(*read->known_landmarks[0].yaw) == doctest::Approx(-1.571).epsilon(1e-6));
  REQUIRE(read->unknown_landmarks.size() == 1);
  REQUIRE(read->unknown_landmarks[0].yaw_sigma);
  CHECK(double(*read->unknown_landmarks[0].yaw_sigma) == doctest::Approx(0.02).epsilon(0.05));

  // A yaw of a landmark without sigmas, wrapped; a SigmaOrientation needs an orientation.
  std::istringstream plain("Type,ID,X,Y,Orientation\nKnownLandmark,4,1,2,4.0\nUnknownLandmark,5,1,2,-\n");
  const auto wrapped = comap::io::readMapCsv<Scalar>(plain, "map.csv");
  REQUIRE(wrapped);
  CHECK(double(*wrapped->known_landmarks[0].yaw) == doctest::Approx(4.0 - 2.0 * M_PI).epsilon(1e-6));
  CHECK_FALSE(wrapped->unknown_landmarks[0].yaw);
  std::istringstream negative("Type,ID,X,Y,Orientation,SigmaX,SigmaY,SigmaOrientation\nKnownLandmark,4,1,2,0.5,0.1,0.1,-0.1\n");
  const auto bad = comap::io::readMapCsv<Scalar>(negative, "map.csv");
  REQUIRE_FALSE(bad);
  CHECK(comap::test::errorOf(bad) == comap::Error::kInvalidCovariance);
  CHECK(bad.error().line == 2);
  CHECK(bad.error().column == 33);
}
}
