#include <comap/io/svg_map.hpp>
#include <comap/map/map_solver.hpp>

#include "support/error_checks.hpp"
#include "support/map_fixtures.hpp"
#include "support/svg_parse.hpp"
#include "support/temporary_folder.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

namespace io = comap::io;
namespace test = comap::test;

namespace {

constexpr double kHalfPi = 1.57079632679489661923;
constexpr double kChiSquare95 = 5.991464547107979;  // -2 ln(0.05)

/// @brief Known 1-4 at the corners of a 2 x 1 m rectangle (origin bottom-left) and known 5 at
/// (1.5, 0.2) with covariance diag(0.04, 0.01); "bluenao" at (1, 0.5, pi/2) sees them all and
/// unknown 7 at (0.5, 0.8), noise-free; "ghost" sees known 1 only (not localized).
template <typename Scalar> comap::SharedMap<Scalar> pictureMap() {
  comap::SharedMap<Scalar> map;
  const std::vector<comap::Vector2<Scalar>> corners = {test::point<Scalar>(0, 0), test::point<Scalar>(2, 0), test::point<Scalar>(2, 1),
                                                       test::point<Scalar>(0, 1)};
  for (std::size_t i = 0; i < corners.size(); ++i) REQUIRE(map.addKnownLandmark(comap::LandmarkId(i + 1), corners[i]));
  comap::Matrix2<Scalar> covariance;
  covariance << Scalar(0.04), Scalar(0), Scalar(0), Scalar(0.01);
  REQUIRE(map.addKnownLandmark(5, test::point<Scalar>(1.5, 0.2), covariance));
  const Scalar sigma = Scalar(0.05);
  const auto blue = test::pose<Scalar>(1.0, 0.5, kHalfPi);
  std::vector<comap::Observation<Scalar>> seen;
  for (std::size_t i = 0; i < corners.size(); ++i) seen.push_back(test::observePoint(blue, comap::LandmarkId(i + 1), corners[i], sigma));
  seen.push_back(test::observePoint(blue, 5, test::point<Scalar>(1.5, 0.2), sigma));
  seen.push_back(test::observePoint(blue, 7, test::point<Scalar>(0.5, 0.8), sigma));
  REQUIRE(map.addRobot("bluenao", seen));
  REQUIRE(map.addRobot("ghost", {test::observePoint(blue, 1, corners[0], sigma)}));
  map.solve();
  return map;
}

/// Picture options with a fixed scale and margin, so positions can be worked by hand.
io::MapSvgOptions fixedOptions() {
  io::MapSvgOptions options;
  options.pixels_per_metre = 100.0;
  options.margin_m = 0.5;
  return options;
}

}  // namespace

TEST_SUITE("io/svg_map") {
TEST_CASE_TEMPLATE("confidenceEllipse of a diagonal covariance has axes sqrt(5.991 sigma^2)", Scalar, float, double) {
  comap::Matrix2<Scalar> covariance;
  covariance << Scalar(0.04), Scalar(0), Scalar(0), Scalar(0.01);
  const auto axes = io::confidenceEllipse(covariance, 0.95);
  REQUIRE(axes);
  CHECK(axes->major == doctest::Approx(std::sqrt(kChiSquare95 * 0.04)).epsilon(1e-6));  // 0.48955 m
  CHECK(axes->minor == doctest::Approx(std::sqrt(kChiSquare95 * 0.01)).epsilon(1e-6));  // 0.24477 m
  CHECK(axes->angle == doctest::Approx(0.0));
  covariance << Scalar(0.01), Scalar(0), Scalar(0), Scalar(0.04);
  const auto tall = io::confidenceEllipse(covariance, 0.95);
  REQUIRE(tall);
  CHECK(tall->major == doctest::Approx(std::sqrt(kChiSquare95 * 0.04)).epsilon(1e-6));
  CHECK(std::abs(tall->angle) == doctest::Approx(kHalfPi));
}

TEST_CASE_TEMPLATE("confidenceEllipse follows a rotated covariance", Scalar, float, double) {
  const double angle = 0.5;  // R diag(0.09, 0.01) R^T
  const double c = std::cos(angle), s = std::sin(angle);
  comap::Matrix2<Scalar> covariance;
  covariance << Scalar(0.09 * c * c + 0.01 * s * s), Scalar((0.09 - 0.01) * c * s), Scalar((0.09 - 0.01) * c * s),
      Scalar(0.09 * s * s + 0.01 * c * c);
  const auto axes = io::confidenceEllipse(covariance, 0.99);
  REQUIRE(axes);
  const double k = -2.0 * std::log(0.01);  // 9.21
  CHECK(axes->major == doctest::Approx(std::sqrt(k * 0.09)).epsilon(1e-5));
  CHECK(axes->minor == doctest::Approx(std::sqrt(k * 0.01)).epsilon(1e-5));
  CHECK(axes->angle == doctest::Approx(angle).epsilon(1e-5));
}

TEST_CASE_TEMPLATE("confidenceEllipse reports a covariance that is not one", Scalar, float, double) {
  comap::Matrix2<Scalar> covariance;
  SUBCASE("not symmetric") {
    covariance << Scalar(1), Scalar(0.5), Scalar(0), Scalar(1);
    CHECK(test::errorOf(io::confidenceEllipse(covariance, 0.95)) == comap::Error::kInvalidCovariance);
  }
  SUBCASE("negative eigenvalue") {
    covariance << Scalar(1), Scalar(2), Scalar(2), Scalar(1);
    CHECK(test::errorOf(io::confidenceEllipse(covariance, 0.95)) == comap::Error::kInvalidCovariance);
  }
  SUBCASE("non-finite") {
    covariance << std::numeric_limits<Scalar>::quiet_NaN(), Scalar(0), Scalar(0), Scalar(1);
    CHECK(test::errorOf(io::confidenceEllipse(covariance, 0.95)) == comap::Error::kNonFiniteInput);
  }
}

TEST_CASE_TEMPLATE("mapSvgString writes a well-formed SVG document", Scalar, float, double) {
  const auto svg = io::mapSvgString(pictureMap<Scalar>(), io::MapSvgScene<Scalar>{}, fixedOptions());
  REQUIRE(svg);
  CHECK(svg->rfind("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\"", 0) == 0);
  CHECK(test::balancedTags(*svg));
  const auto elements = test::svgElements(*svg);
  REQUIRE_FALSE(elements.empty());
  const auto& root = elements.front();
  CHECK(root.name == "svg");
  CHECK(root.get("viewBox") == "0 0 " + root.get("width") + " " + root.get("height"));
  // Plot 3 m x 2 m at 100 px/m right of 46 px for the axis, then 22 px gap and a 200 px legend.
  CHECK(root.number("width") == doctest::Approx(46.0 + 300.0 + 22.0 + 200.0 + 12.0));
  CHECK(svg->find("\"-0\"") == std::string::npos);
  CHECK(svg->find(" -0 ") == std::string::npos);
  CHECK(svg->find("(-0 ") == std::string::npos);
  CHECK(svg->find("nan") == std::string::npos);
  CHECK(svg->find("inf") == std::string::npos);
}

TEST_CASE_TEMPLATE("mapSvgString draws one circle per known landmark where the map frame puts it", Scalar, float, double) {
  const auto svg = io::mapSvgString(pictureMap<Scalar>(), io::MapSvgScene<Scalar>{}, fixedOptions());
  REQUIRE(svg);
  const auto known = test::ofClass(test::svgElements(*svg), "known-landmark");
  REQUIRE(known.size() == 5);
  for (const auto& circle : known) CHECK(circle.name == "circle");
  // Bounds [-0.5, 2.5] x [-0.5, 1.5]; u = 46 + (x + 0.5) 100, v = 14 + (1.5 - y) 100.
  CHECK(known[0].number("cx") == doctest::Approx(96.0));   // (0, 0)
  CHECK(known[0].number("cy") == doctest::Approx(164.0));
  CHECK(known[2].number("cx") == doctest::Approx(296.0));  // (2, 1)
  CHECK(known[2].number("cy") == doctest::Approx(64.0));
  CHECK(known[4].number("cx") == doctest::Approx(246.0));  // (1.5, 0.2)
  CHECK(known[4].number("cy") == doctest::Approx(144.0));
}

TEST_CASE_TEMPLATE("mapSvgString draws a 95 percent ellipse per covariance with hand-worked axes", Scalar, float, double) {
  const auto svg = io::mapSvgString(pictureMap<Scalar>(), io::MapSvgScene<Scalar>{}, fixedOptions());
  REQUIRE(svg);
  const auto ellipses = test::ofClass(test::svgElements(*svg), "covariance");
  REQUIRE(ellipses.size() == 3);  // known 5, bluenao, unknown 7; surveyed marks have none
  const auto& known = ellipses[0];
  CHECK(known.number("cx") == doctest::Approx(246.0));
  CHECK(known.number("cy") == doctest::Approx(144.0));
  CHECK(known.number("rx") == doctest::Approx(std::sqrt(kChiSquare95 * 0.04) * 100.0).epsilon(1e-3));  // 48.95 px
  CHECK(known.number("ry") == doctest::Approx(std::sqrt(kChiSquare95 * 0.01) * 100.0).epsilon(1e-3));  // 24.48 px
  CHECK_FALSE(known.has("transform"));
  CHECK(svg->find("95 % ellipse") != std::string::npos);
}

TEST_CASE_TEMPLATE("a robot heading pi/2 points up in the picture and heading 0 to the right", Scalar, float, double) {
  io::MapSvgScene<Scalar> scene;
  scene.true_robots.push_back({"bluenao", test::pose<Scalar>(1.0, 0.5, 0.0)});
  const auto svg = io::mapSvgString(pictureMap<Scalar>(), scene, fixedOptions());
  REQUIRE(svg);
  const auto elements = test::svgElements(*svg);
  const auto robots = test::ofClass(elements, "robot");
  REQUIRE(robots.size() == 1);  // ghost is not localized
  CHECK(robots[0].number("cx") == doctest::Approx(196.0).epsilon(1e-3));
  CHECK(robots[0].number("cy") == doctest::Approx(114.0).epsilon(1e-3));
  const auto arrows = test::ofClass(elements, "robot-heading");
  REQUIRE(arrows.size() == 1);
  CHECK(arrows[0].number("x2") == doctest::Approx(arrows[0].number("x1")).epsilon(1e-3));
  CHECK(arrows[0].number("y1") - arrows[0].number("y2") == doctest::Approx(25.0).epsilon(1e-3));  // up
  const auto truth = test::ofClass(elements, "true-robot-heading");
  REQUIRE(truth.size() == 1);
  CHECK(truth[0].number("x2") - truth[0].number("x1") == doctest::Approx(25.0));
  CHECK(truth[0].number("y2") == doctest::Approx(truth[0].number("y1")));
  CHECK(test::ofClass(elements, "true-robot").size() == 1);
  CHECK(svg->find(">bluenao</text>") != std::string::npos);
  CHECK(svg->find("ghost: not localized") != std::string::npos);
}

TEST_CASE_TEMPLATE("true unknown landmarks are joined to their estimates", Scalar, float, double) {
  io::MapSvgScene<Scalar> scene;
  scene.true_unknown = {{7, test::point<Scalar>(0.5, 0.9)}, {8, test::point<Scalar>(1.0, 1.0)}};
  const auto svg = io::mapSvgString(pictureMap<Scalar>(), scene, fixedOptions());
  REQUIRE(svg);
  const auto elements = test::svgElements(*svg);
  const auto unknown = test::ofClass(elements, "unknown-landmark");
  REQUIRE(unknown.size() == 1);
  CHECK(unknown[0].get("points") == "146,77 153,84 146,91 139,84");  // diamond around (0.5, 0.8) -> (146, 84)
  CHECK(test::ofClass(elements, "true-landmark").size() == 2);
  const auto errors = test::ofClass(elements, "estimate-error");
  REQUIRE(errors.size() == 1);  // 8 has no estimate
  CHECK(errors[0].number("x1") == doctest::Approx(146.0));
  CHECK(errors[0].number("y1") == doctest::Approx(74.0));  // truth (0.5, 0.9)
  CHECK(errors[0].number("y2") == doctest::Approx(84.0).epsilon(1e-3));
  CHECK(svg->find(">8 not mapped</text>") != std::string::npos);
}

TEST_CASE_TEMPLATE("conflicting unknown landmarks are drawn apart from fused ones", Scalar, float, double) {
  comap::SharedMap<Scalar> map;
  const std::vector<comap::Vector2<Scalar>> corners = {test::point<Scalar>(0, 0), test::point<Scalar>(2, 0), test::point<Scalar>(2, 1)};
  for (std::size_t i = 0; i < corners.size(); ++i) REQUIRE(map.addKnownLandmark(comap::LandmarkId(i + 1), corners[i]));
  const Scalar sigma = Scalar(0.02);
  for (const auto& [name, where] : {std::pair<const char*, double>{"a", 0.5}, {"b", 1.8}}) {
    const auto robot = test::pose<Scalar>(1.0, 0.5, kHalfPi);
    std::vector<comap::Observation<Scalar>> seen;
    for (std::size_t i = 0; i < corners.size(); ++i) seen.push_back(test::observePoint(robot, comap::LandmarkId(i + 1), corners[i], sigma));
    seen.push_back(test::observePoint(robot, 9, test::point<Scalar>(where, 0.8), sigma));  // two marks with id 9
    REQUIRE(map.addRobot(name, seen));
  }
  map.solve();
  REQUIRE(map.unknownLandmarks().size() == 1);
  REQUIRE(map.unknownLandmarks()[0].conflict);
  const auto svg = io::mapSvgString(map);
  REQUIRE(svg);
  const auto elements = test::svgElements(*svg);
  CHECK(test::ofClass(elements, "conflict").size() == 1);
  CHECK(svg->find(">9 conflict</text>") != std::string::npos);
  CHECK(svg->find("unknown, conflicting") != std::string::npos);
  CHECK(svg->find("stroke=\"#d62728\" stroke-width=\"1.2\" stroke-dasharray=\"4 3\"") != std::string::npos);
}

TEST_CASE_TEMPLATE("walls, area, labels and the scale bar are drawn and names escaped", Scalar, float, double) {
  comap::SharedMap<Scalar> map = pictureMap<Scalar>();
  REQUIRE(map.addRobot("r<&\"2\"", {}));
  io::MapSvgScene<Scalar> scene;
  scene.area = {test::point<Scalar>(0, 0), test::point<Scalar>(2, 0), test::point<Scalar>(2, 1), test::point<Scalar>(0, 1)};
  scene.walls = {{test::point<Scalar>(0, 0), test::point<Scalar>(2, 0)}, {test::point<Scalar>(1, 0), test::point<Scalar>(1, 0.4)}};
  io::MapSvgOptions options = fixedOptions();
  options.title = "Map & more";
  const auto svg = io::mapSvgString(map, scene, options);
  REQUIRE(svg);
  CHECK(test::balancedTags(*svg));
  const auto elements = test::svgElements(*svg);
  const auto walls = test::ofClass(elements, "wall");
  REQUIRE(walls.size() == 2);
  CHECK(walls[1].number("x1") == doctest::Approx(196.0));
  CHECK(walls[1].number("y1") == doctest::Approx(190.0));  // a title moves the plot down to top = 40
  CHECK(walls[1].number("y2") == doctest::Approx(150.0));
  CHECK(test::ofClass(elements, "area").size() == 1);
  CHECK(test::ofClass(elements, "scale-bar").size() == 1);
  CHECK(svg->find(">1 m</text>") != std::string::npos);  // 3 m wide plot: a 1 m bar
  CHECK(svg->find(">Map &amp; more</text>") != std::string::npos);
  CHECK(svg->find("r&lt;&amp;&quot;2&quot;: not localized") != std::string::npos);
  // Labels: the five known ids, unknown 7 and the robot's name.
  CHECK(test::ofClass(elements, "label").size() == 7);
}

TEST_CASE_TEMPLATE("an empty map gives an empty but valid picture", Scalar, float, double) {
  const auto svg = io::mapSvgString(comap::SharedMap<Scalar>{});
  REQUIRE(svg);
  CHECK(test::balancedTags(*svg));
  CHECK(test::ofClass(test::svgElements(*svg), "known-landmark").empty());
}

TEST_CASE_TEMPLATE("non-finite scene values are reported and nothing is written", Scalar, float, double) {
  const comap::SharedMap<Scalar> map = pictureMap<Scalar>();
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  io::MapSvgScene<Scalar> scene;
  SUBCASE("wall") { scene.walls = {{test::point<Scalar>(0, 0), comap::Vector2<Scalar>(nan, Scalar(1))}}; }
  SUBCASE("area") { scene.area = {test::point<Scalar>(0, 0), comap::Vector2<Scalar>(Scalar(1), inf), test::point<Scalar>(1, 1)}; }
  SUBCASE("true robot") { scene.true_robots = {{"bluenao", comap::Pose2<Scalar>{Scalar(0), Scalar(0), nan}}}; }
  SUBCASE("true landmark") { scene.true_unknown = {{7, comap::Vector2<Scalar>(-inf, Scalar(0))}}; }
  CHECK(test::errorOf(io::mapSvgString(map, scene)) == comap::Error::kNonFiniteInput);
  std::ostringstream stream;
  CHECK(test::errorOf(io::writeMapSvg(map, stream, scene)) == comap::Error::kNonFiniteInput);
  CHECK(stream.str().empty());
  test::TemporaryFolder folder;
  const auto path = folder.path() / "map.svg";
  CHECK(test::errorOf(io::writeMapSvgFile(map, path.string(), scene)) == comap::Error::kNonFiniteInput);
  CHECK_FALSE(std::filesystem::exists(path));
  CHECK_FALSE(std::filesystem::exists(path.string() + ".tmp"));
}

TEST_CASE_TEMPLATE("writeMapSvgFile writes the string whole and reports an unwritable path", Scalar, float, double) {
  const comap::SharedMap<Scalar> map = pictureMap<Scalar>();
  test::TemporaryFolder folder;
  const auto path = folder.path() / "map.svg";
  {
    std::ofstream old(path);
    old << "old";
  }
  REQUIRE(io::writeMapSvgFile(map, path.string()));
  const auto expected = io::mapSvgString(map);
  REQUIRE(expected);
  CHECK(test::readFile(path) == *expected);
  CHECK_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  std::ostringstream stream;
  REQUIRE(io::writeMapSvg(map, stream));
  CHECK(stream.str() == *expected);
  const auto missing = folder.path() / "no such folder" / "map.svg";
  CHECK(test::errorOf(io::writeMapSvgFile(map, missing.string())) == comap::Error::kIoError);
}
}
