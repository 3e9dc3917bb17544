// The error catalogue (docs/errors.md) against the code: it lists every comap::Error enumerator of
// result.hpp and no other, and each one comes out of a public entry point as the table says.
#include <comap/adapters/tag_pose.hpp>
#include <comap/core/angles.hpp>
#include <comap/core/angular_size.hpp>
#include <comap/core/area.hpp>
#include <comap/core/known_landmarks.hpp>
#include <comap/core/ml_pose_solver.hpp>
#include <comap/core/observation.hpp>
#include <comap/core/odometry.hpp>
#include <comap/core/pose_solver.hpp>
#include <comap/core/result.hpp>
#include <comap/core/robust_pose_solver.hpp>
#include <comap/core/transform_chain.hpp>
#include <comap/io/known_landmarks_csv.hpp>
#include <comap/io/svg_heat_map.hpp>
#include <comap/map/fixed_lag_smoother.hpp>
#include <comap/map/map_solver.hpp>
#include <comap/map/route_planner.hpp>

#include "support/error_checks.hpp"
#include "support/map_fixtures.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cstddef>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace test = comap::test;

namespace {

constexpr const char* kNameCharacters = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE_MESSAGE(in, "cannot open " << path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The enumerators of `enum class Error { ... };` in result.hpp, in declaration order.
std::vector<std::string> enumeratorsInSource() {
  const std::string source = readText(COMAP_SOURCE_DIR "/include/comap/core/result.hpp");
  const std::size_t begin = source.find("enum class Error {");
  REQUIRE(begin != std::string::npos);
  const std::size_t end = source.find("};", begin);
  REQUIRE(end != std::string::npos);
  const std::string body = source.substr(begin, end - begin);
  std::vector<std::string> names;
  std::istringstream lines(body);
  for (std::string line; std::getline(lines, line);) {
    const std::size_t start = line.find_first_not_of(' ');
    if (start == std::string::npos || line[start] != 'k') continue;
    const std::size_t end_of_name = line.find_first_not_of(kNameCharacters, start);
    if (end_of_name != std::string::npos && line[end_of_name] == ',') names.push_back(line.substr(start, end_of_name - start));
  }
  return names;
}

/// The first column of the table in docs/errors.md, the catalogue the README links to.
std::vector<std::string> catalogueRows() {
  const std::string section = readText(COMAP_SOURCE_DIR "/docs/errors.md");
  std::vector<std::string> names;
  std::istringstream lines(section);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("| `k", 0) != 0) continue;
    const std::size_t end_of_name = line.find_first_not_of(kNameCharacters, 3);
    if (end_of_name != std::string::npos && line.compare(end_of_name, 3, "` |") == 0) names.push_back(line.substr(3, end_of_name - 3));
  }
  return names;
}

/// How many Error values there are: toString() names each and says "unknown error" past the last.
int errorCount() {
  int count = 0;
  while (std::string(comap::toString(static_cast<comap::Error>(count))) != "unknown error") ++count;
  return count;
}

template <typename Scalar> std::vector<comap::Correspondence<Scalar>> seenFrom(const comap::Pose2<Scalar>& T_map_robot,
                                                                            const std::vector<comap::Vector2<Scalar>>& points) {
  std::vector<comap::Correspondence<Scalar>> correspondences;
  for (std::size_t k = 0; k < points.size(); ++k) {
    comap::Correspondence<Scalar> c;
    c.id = static_cast<comap::LandmarkId>(k + 1);
    c.p_map = points[k];
    c.p_robot = T_map_robot.inverse() * points[k];
    c.cov_robot = Scalar(0.0025) * comap::Matrix2<Scalar>::Identity();
    correspondences.push_back(c);
  }
  return correspondences;
}

/// For each Error, one call into the public API that the README's row says gives it.
template <typename Scalar> std::map<comap::Error, std::function<test::ErrorOf()>> triggers() {
  using comap::Error;
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  const comap::Pose2<Scalar> robot = test::pose<Scalar>(0.5, 0.2, 0.7);
  const std::vector<comap::Vector2<Scalar>> corners = {test::point<Scalar>(0, 0), test::point<Scalar>(2, 0),
                                                       test::point<Scalar>(2, 1), test::point<Scalar>(0, 1)};
  std::map<Error, std::function<test::ErrorOf()>> t;
  t[Error::kNonFiniteInput] = [=] { return test::errorOf(comap::distanceFromAngularSize(Scalar(0.155), nan)); };
  t[Error::kInvalidSize] = [] { return test::errorOf(comap::distanceFromAngularSize(Scalar(-0.155), Scalar(0.1))); };
  t[Error::kAngleOutOfRange] = [] { return test::errorOf(comap::distanceFromAngularSize(Scalar(0.155), Scalar(4))); };
  t[Error::kInvalidDistance] = [] { return test::errorOf(comap::angularSizeFromDistance(Scalar(0.155), Scalar(0))); };
  t[Error::kInvalidCovariance] = [=] {
    auto correspondences = seenFrom(robot, corners);
    correspondences[1].cov_robot = -correspondences[1].cov_robot;
    return test::errorOf(comap::solvePoseMaximumLikelihood(correspondences));
  };
  t[Error::kInvalidTransform] = [] {
    std::vector<double> values = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 2};
    return test::errorOf(comap::transformFromRowMajor<Scalar>(values));
  };
  t[Error::kTooFewLandmarks] = [=] { return test::errorOf(comap::solvePose2(seenFrom(robot, {corners[0]}))); };
  t[Error::kCoincidentLandmarks] = [=] { return test::errorOf(comap::solvePose2(seenFrom(robot, {corners[1], corners[1]}))); };
  t[Error::kDegenerateGeometry] = [=] {
    comap::SharedMap<Scalar> map;
    (void)map.addKnownLandmark(1, test::point<Scalar>(1, 1));
    (void)map.addKnownLandmark(2, test::point<Scalar>(1.01, 1));
    (void)map.addRobot("r", {test::observePoint(robot, 1, test::point<Scalar>(1, 1), Scalar(0.05)),
                             test::observePoint(robot, 2, test::point<Scalar>(1.01, 1), Scalar(0.05))});
    map.solve();
    return test::errorOf(map.robotPose("r"));
  };
  t[Error::kNoConvergence] = [=] {
    comap::RefineOptions<Scalar> options;
    options.max_iterations = 1;
    const comap::Pose2<Scalar> far = test::pose<Scalar>(1.0, 0.7, 1.2);
    return test::errorOf(comap::refinePose(seenFrom(robot, corners), far, options));
  };
  t[Error::kInconsistentObservations] = [=] {
    auto correspondences = seenFrom(robot, {corners[0], corners[1], corners[2]});
    correspondences[2].p_map = test::point<Scalar>(-1.5, 2.5);  // a misread id: another mark's position
    return test::errorOf(comap::solvePoseRobust(correspondences));
  };
  t[Error::kDuplicateId] = [=] {
    comap::KnownLandmarks<Scalar> known;
    (void)known.add(3, corners[0]);
    return test::errorOf(known.add(3, corners[1]));
  };
  t[Error::kInvalidId] = [=] {
    comap::SharedMap<Scalar> map;
    return test::errorOf(map.addKnownLandmark(0, corners[0]));
  };
  t[Error::kEmptyInput] = [] { return test::errorOf(comap::circularMean<Scalar>({})); };
  t[Error::kInvalidWeight] = [] {
    return test::errorOf(comap::circularMean<Scalar>({Scalar(0.1), Scalar(0.2)}, {Scalar(1), Scalar(-1)}));
  };
  t[Error::kAmbiguousMean] = [] { return test::errorOf(comap::circularMean<Scalar>({Scalar(0), comap::pi<Scalar>})); };
  t[Error::kUnknownRobot] = [] { return test::errorOf(comap::SharedMap<Scalar>().robotPose("nobody")); };
  t[Error::kRobotNotLocalized] = [=] {
    comap::SharedMap<Scalar> map;
    (void)map.addKnownLandmark(1, corners[0]);
    (void)map.addRobot("lost", {test::observePoint(robot, 1, corners[0], Scalar(0.05))});
    map.solve();
    return test::errorOf(map.whereIs("lost", corners[2]));
  };
  t[Error::kIoError] = [] {
    return test::errorOf(comap::io::readKnownLandmarksCsvFile<Scalar>("no-such-folder/no-such-file.csv"));
  };
  t[Error::kMalformedInput] = [] {
    std::istringstream in("id,x,y\n1,2\n");
    return test::errorOf(comap::io::readKnownLandmarksCsv<Scalar>(in, "known.csv"));
  };
  t[Error::kInvalidGrid] = [] {
    comap::Grid2<Scalar> grid;
    grid.columns = 2;
    grid.rows = 2;
    grid.values = {Scalar(1), Scalar(2), Scalar(3)};
    return test::errorOf(comap::io::heatMapSvgString(grid));
  };
  t[Error::kInvalidPolygon] = [=] { return test::errorOf(comap::makeArea(comap::Polygon2<Scalar>{corners[0], corners[1]})); };
  t[Error::kBearingOutOfRange] = [=] { return test::errorOf(comap::checkRangeBearing(Scalar(2), Scalar(45))); };
  t[Error::kTimeOrder] = [] {
    return test::errorOf(comap::checkVelocityCommands({{1.0, Scalar(0.1), Scalar(0)}, {0.5, Scalar(0.1), Scalar(0)}}));
  };
  t[Error::kTooOld] = [] {
    auto smoother = *comap::FixedLagSmoother<Scalar>::make(comap::KnownLandmarks<Scalar>{}, {"a"});
    comap::Odometry<Scalar> step{0.0, 5.0, comap::Pose2<Scalar>{}, comap::Matrix3<Scalar>::Identity()};
    (void)smoother.addOdometry("a", step);
    return test::errorOf(smoother.addFrame("a", comap::ObservationFrame<Scalar>{1.0, {}}));
  };
  // A 0.16 m tag ahead of a 500 px camera at 0.5 m, turned 80 deg (its edges 28 px and 160 px),
  // or at 9 m square on (9 px).
  const auto tagCorners = [](double distance, double turn) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::AngleAxisd(M_PI + turn, Eigen::Vector3d::UnitY()).toRotationMatrix();
    pose.translation() = Eigen::Vector3d(0.0, 0.0, distance);
    std::array<Eigen::Vector2d, 4> pixels;
    const auto square = comap::detail::squareCorners(0.16);
    for (std::size_t k = 0; k < 4; ++k) {
      const Eigen::Vector3d c = pose * square[k];
      pixels[k] = Eigen::Vector2d(320.0 + 500.0 * c.x() / c.z(), 240.0 + 500.0 * c.y() / c.z());
    }
    return pixels;
  };
  t[Error::kTooOblique] = [=] {
    comap::TagObservationOptions options;
    options.tag_size = 0.16;
    return test::errorOf(comap::observeTagCorners(1, tagCorners(0.5, 80.0 * M_PI / 180.0), {500.0, 500.0, 320.0, 240.0, {}}, options));
  };
  t[Error::kTooSmall] = [=] {
    comap::TagObservationOptions options;
    options.tag_size = 0.16;
    return test::errorOf(comap::observeTagCorners(1, tagCorners(9.0, 0.0), {500.0, 500.0, 320.0, 240.0, {}}, options));
  };
  t[Error::kNoRoute] = [] {  // a goal 0.1 m from a wall, inside a NAO's 0.26 m clearance
    const std::vector<comap::Segment2<Scalar>> walls = {{{Scalar(0), Scalar(0)}, {Scalar(0), Scalar(2)}}};
    return test::errorOf(comap::planRoute(walls, comap::Polygon2<Scalar>{}, comap::Pose2<Scalar>{Scalar(1), Scalar(1), Scalar(0)},
                                          comap::pointGoal<Scalar>({Scalar(0.1), Scalar(1)})));
  };
  return t;
}

}  // namespace

TEST_SUITE("error catalogue") {
TEST_CASE("docs/errors.md lists every Error enumerator of result.hpp once and no other") {
  const std::vector<std::string> enumerators = enumeratorsInSource();
  CHECK(static_cast<int>(enumerators.size()) == errorCount());
  const std::vector<std::string> rows = catalogueRows();
  for (const std::string& name : enumerators) {
    CAPTURE(name);
    CHECK(std::count(rows.begin(), rows.end(), name) == 1);
  }
  for (const std::string& name : rows) {
    CAPTURE(name);
    CHECK(std::count(enumerators.begin(), enumerators.end(), name) == 1);
  }
}

TEST_CASE_TEMPLATE("every Error comes out of a public entry point as its catalogue row says", Scalar, float, double) {
  const auto all = triggers<Scalar>();
  CHECK(static_cast<int>(all.size()) == errorCount());
  for (int k = 0; k < errorCount(); ++k) {
    const auto error = static_cast<comap::Error>(k);
    CAPTURE(comap::toString(error));
    const auto trigger = all.find(error);
    REQUIRE(trigger != all.end());
    CHECK(trigger->second() == error);
  }
}
}
