#include <comap/io/svg_map.hpp>
#include <comap/map/map_solver.hpp>

#include "support/error_checks.hpp"
#include "support/map_fixtures.hpp"
#include "support/svg_parse.hpp"
#include "support/temporary_folder.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>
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

/// @brief Known 1-4 at the corners of the 2 x 1 m rectangle; robots "a@1" and "a@2" (group "a")
/// and "b@1" (group "b") at three poses see them all, noise-free; "b@2" sees known 1 only.
template <typename Scalar> comap::SharedMap<Scalar> groupedMap() {
  comap::SharedMap<Scalar> map;
  const std::vector<comap::Vector2<Scalar>> corners = {test::point<Scalar>(0, 0), test::point<Scalar>(2, 0), test::point<Scalar>(2, 1),
                                                       test::point<Scalar>(0, 1)};
  for (std::size_t i = 0; i < corners.size(); ++i) REQUIRE(map.addKnownLandmark(comap::LandmarkId(i + 1), corners[i]));
  const std::vector<std::pair<const char*, comap::Pose2<Scalar>>> robots = {
      {"a@1", test::pose<Scalar>(0.5, 0.5, 0.0)}, {"a@2", test::pose<Scalar>(1.0, 0.5, 1.0)}, {"b@1", test::pose<Scalar>(1.5, 0.5, 2.0)}};
  for (const auto& [name, where] : robots) {
    std::vector<comap::Observation<Scalar>> seen;
    for (std::size_t i = 0; i < corners.size(); ++i) seen.push_back(test::observePoint(where, comap::LandmarkId(i + 1), corners[i], Scalar(0.02)));
    REQUIRE(map.addRobot(name, seen));
  }
  REQUIRE(map.addRobot("b@2", {test::observePoint(robots[2].second, 1, corners[0], Scalar(0.02))}));
  map.solve();
  return map;
}

/// The colour of the legend symbol drawn just before the legend text @p text ("" when none).
std::string legendColourOf(const std::vector<test::SvgElement>& legend, const std::string& text) {
  std::string colour;
  for (const auto& element : legend) {
    if (element.hasClass("legend-symbol") && element.name == "circle") colour = element.get("stroke");
    if (element.name == "text" && element.text == text) return colour;
    if (element.name == "text") colour.clear();
  }
  return "";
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
  // Plot 3 m x 2 m at 100 px/m right of 46 px for the axis, then 22 px gap and the legend, as wide
  // as its longest row needs ("map frame: x right, y up": 38 + 0.62 12 24 + 8 px), and 12 px.
  const auto legend = test::ofClass(elements, "legend-box");
  REQUIRE(legend.size() == 1);
  CHECK(legend[0].number("x") == doctest::Approx(46.0 + 300.0 + 22.0));
  CHECK(legend[0].number("width") == doctest::Approx(38.0 + 0.62 * 12.0 * 24.0 + 8.0));
  CHECK(root.number("width") == doctest::Approx(46.0 + 300.0 + 22.0 + legend[0].number("width") + 12.0));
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

TEST_CASE_TEMPLATE("an oriented landmark's yaw is a tick off its symbol, pointing along the yaw", Scalar, float, double) {
  // Known 1 at (0, 0) facing +y, known 2 at (2, 0) without a yaw; the robot at (1, -1) facing +y
  // sees both and the unknown tag 9 at (1, 1), which faces it (yaw -pi/2 in the map, pi in its frame).
  comap::SharedMap<Scalar> map;
  REQUIRE(map.addOrientedKnownLandmark(1, comap::Vector2<Scalar>(0, 0), comap::pi<Scalar> / 2));
  REQUIRE(map.addKnownLandmark(2, comap::Vector2<Scalar>(2, 0)));
  using Obs = comap::Observation<Scalar>;
  REQUIRE(map.addRobot("tagbot", {Obs::fromPoint(1, comap::Vector2<Scalar>(1, 1), Scalar(0.01)).withYaw(Scalar(0), Scalar(1e-4)),
                                  Obs::fromPoint(2, comap::Vector2<Scalar>(1, -1), Scalar(0.01)),
                                  Obs::fromPoint(9, comap::Vector2<Scalar>(2, 0), Scalar(0.01)).withYaw(comap::pi<Scalar>, Scalar(1e-4))}));
  map.solve();
  REQUIRE(map.unknownLandmarks().size() == 1);
  REQUIRE(map.unknownLandmarks().front().oriented);
  const auto svg = io::mapSvgString(map, io::MapSvgScene<Scalar>{}, fixedOptions());
  REQUIRE(svg);
  const auto elements = test::svgElements(*svg);
  const auto ticks = test::ofClass(elements, "landmark-yaw");
  REQUIRE(ticks.size() == 2);  // landmark 2 has none
  const auto known = test::ofClass(elements, "known-landmark");
  REQUIRE(known.size() == 2);
  // Known 1 faces +y: its tick goes straight up from the disc's edge, kYawTick px long.
  CHECK(ticks[0].number("x1") == doctest::Approx(known[0].number("cx")));
  CHECK(ticks[0].number("x2") == doctest::Approx(known[0].number("cx")));
  CHECK(ticks[0].number("y1") == doctest::Approx(known[0].number("cy") - io::detail::kKnownRadius));
  CHECK(ticks[0].number("y2") == doctest::Approx(known[0].number("cy") - io::detail::kKnownRadius - io::detail::kYawTick));
  // The unknown tag faces -y: down in the picture.
  CHECK(ticks[1].number("y2") - ticks[1].number("y1") == doctest::Approx(io::detail::kYawTick).epsilon(1e-3));
  CHECK(std::abs(ticks[1].number("x2") - ticks[1].number("x1")) <= 0.05);
  CHECK(svg->find("facing (a tag") != std::string::npos);
  // Without oriented landmarks, neither ticks nor their legend.
  const auto plain = io::mapSvgString(pictureMap<Scalar>(), io::MapSvgScene<Scalar>{}, fixedOptions());
  REQUIRE(plain);
  CHECK(test::ofClass(test::svgElements(*plain), "landmark-yaw").empty());
  CHECK(plain->find("facing (a tag") == std::string::npos);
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

TEST_CASE_TEMPLATE("robots of one group share one colour and one legend row in that colour", Scalar, float, double) {
  const comap::SharedMap<Scalar> map = groupedMap<Scalar>();
  io::MapSvgScene<Scalar> scene;
  scene.robot_groups = {"a", "a", "b", "b"};
  const auto svg = io::mapSvgString(map, scene, fixedOptions());
  REQUIRE(svg);
  CHECK(test::balancedTags(*svg));
  const auto robots = test::ofClass(test::svgElements(*svg), "robot");
  REQUIRE(robots.size() == 3);  // b@2 is not localized
  CHECK(robots[0].get("stroke") == robots[1].get("stroke"));
  CHECK(robots[0].get("stroke") != robots[2].get("stroke"));
  const auto legend = test::elementsInGroup(*svg, "legend");
  CHECK(legendColourOf(legend, "a: 2 of 2 localized") == robots[0].get("stroke"));
  CHECK(legendColourOf(legend, "b: 1 of 2 localized") == robots[2].get("stroke"));
  // The legend names the groups; the map labels landmarks only, not the grouped robots.
  for (const auto& label : test::textsOfClass(test::svgElements(*svg), "label")) CHECK(label.find('@') == std::string::npos);
  // Without groups every robot is its own, in its own colour, named on the map and in the legend.
  const auto ungrouped = io::mapSvgString(map, io::MapSvgScene<Scalar>{}, fixedOptions());
  REQUIRE(ungrouped);
  const auto each = test::ofClass(test::svgElements(*ungrouped), "robot");
  REQUIRE(each.size() == 3);
  CHECK(each[0].get("stroke") != each[1].get("stroke"));
  const auto each_legend = test::elementsInGroup(*ungrouped, "legend");
  CHECK(legendColourOf(each_legend, "a@2, estimated") == each[1].get("stroke"));
  CHECK(test::textsOfClass(test::svgElements(*ungrouped), "legend-text").back() == "map frame: x right, y up");
  CHECK(ungrouped->find(">b@2: not localized</text>") != std::string::npos);
  CHECK(ungrouped->find(">a@1</text>") != std::string::npos);
}

TEST_CASE_TEMPLATE("every landmark's id is written beside it, in its colour", Scalar, float, double) {
  const auto svg = io::mapSvgString(pictureMap<Scalar>(), io::MapSvgScene<Scalar>{}, fixedOptions());
  REQUIRE(svg);
  const auto elements = test::svgElements(*svg);
  const auto known = test::ofClass(elements, "known-landmark");
  std::vector<test::SvgElement> labels;
  for (const auto& element : test::ofClass(elements, "label")) labels.push_back(element);
  for (const auto& entry : std::vector<std::pair<std::string, std::string>>{
           {"1", "#1b1b1b"}, {"2", "#1b1b1b"}, {"3", "#1b1b1b"}, {"4", "#1b1b1b"}, {"5", "#1b1b1b"}, {"7", "#7b3fa0"}}) {
    const std::string& id = entry.first;  // not a structured binding: CAPTURE takes it into a lambda
    const std::string& colour = entry.second;
    CAPTURE(id);
    int found = 0;
    for (const auto& label : labels) {
      if (label.text != id) continue;
      ++found;
      CHECK(label.get("fill") == colour);
    }
    CHECK(found == 1);
  }
  // Beside: within 30 px of its landmark (the label's baseline start, 12 px font).
  for (const auto& label : labels) {
    if (label.text != "2") continue;
    CHECK(std::abs(label.number("x") - known[1].number("cx")) < 30.0);
    CHECK(std::abs(label.number("y") - known[1].number("cy")) < 30.0);
  }
  io::MapSvgOptions options = fixedOptions();
  options.labels = false;
  const auto unlabelled = io::mapSvgString(pictureMap<Scalar>(), io::MapSvgScene<Scalar>{}, options);
  REQUIRE(unlabelled);
  CHECK(test::ofClass(test::svgElements(*unlabelled), "label").empty());
}

TEST_CASE_TEMPLATE("a line joins every true position to its estimate", Scalar, float, double) {
  const comap::SharedMap<Scalar> map = pictureMap<Scalar>();
  io::MapSvgScene<Scalar> scene;
  scene.true_unknown = {{7, test::point<Scalar>(0.6, 0.9)}};
  scene.true_robots = {{"bluenao", test::pose<Scalar>(1.1, 0.4, 1.5)}, {"ghost", test::pose<Scalar>(0.2, 0.2, 0.0)}};
  const auto svg = io::mapSvgString(map, scene, fixedOptions());
  REQUIRE(svg);
  const auto elements = test::svgElements(*svg);
  // u = 46 + (x + 0.5) 100, v = 14 + (1.5 - y) 100
  const auto landmark = test::ofClass(elements, "estimate-error");
  REQUIRE(landmark.size() == 1);
  CHECK(landmark[0].number("x1") == doctest::Approx(156.0));  // truth (0.6, 0.9)
  CHECK(landmark[0].number("y1") == doctest::Approx(74.0));
  CHECK(landmark[0].number("x2") == doctest::Approx(146.0).epsilon(1e-3));  // estimate (0.5, 0.8)
  CHECK(landmark[0].number("y2") == doctest::Approx(84.0).epsilon(1e-3));
  const auto pose = test::ofClass(elements, "pose-error");
  REQUIRE(pose.size() == 1);  // ghost has no estimate to join
  CHECK(pose[0].number("x1") == doctest::Approx(206.0));  // truth (1.1, 0.4)
  CHECK(pose[0].number("y1") == doctest::Approx(124.0));
  CHECK(pose[0].number("x2") == doctest::Approx(196.0).epsilon(1e-3));  // estimate (1, 0.5)
  CHECK(pose[0].number("y2") == doctest::Approx(114.0).epsilon(1e-3));
  CHECK(test::ofClass(elements, "true-robot").size() == 2);
  const auto legend = test::textsOfClass(elements, "legend-text");
  for (const char* row : {"unknown, true position", "truth to estimate", "robot, true pose"}) {
    CAPTURE(row);
    CHECK(std::find(legend.begin(), legend.end(), row) != legend.end());
  }
}

TEST_CASE_TEMPLATE("ellipses are drawn with options.ellipses only", Scalar, float, double) {
  io::MapSvgOptions options = fixedOptions();
  const auto with = io::mapSvgString(pictureMap<Scalar>(), io::MapSvgScene<Scalar>{}, options);
  REQUIRE(with);
  CHECK(test::ofClass(test::svgElements(*with), "covariance").size() == 3);
  options.ellipses = false;
  const auto without = io::mapSvgString(pictureMap<Scalar>(), io::MapSvgScene<Scalar>{}, options);
  REQUIRE(without);
  CHECK(test::ofClass(test::svgElements(*without), "covariance").empty());
  CHECK(without->find("% ellipse") == std::string::npos);  // no legend row for what is not drawn
  CHECK(with->find("95 % ellipse") != std::string::npos);
}

TEST_CASE_TEMPLATE("the error panel draws each mapped landmark's error magnified, with its scale", Scalar, float, double) {
  io::MapSvgScene<Scalar> scene;
  scene.true_unknown = {{7, test::point<Scalar>(0.5, 0.9)}, {8, test::point<Scalar>(1.0, 1.0)}};  // 8 is not mapped
  const auto svg = io::mapSvgString(pictureMap<Scalar>(), scene, fixedOptions());
  REQUIRE(svg);
  CHECK(test::balancedTags(*svg));
  const auto elements = test::svgElements(*svg);
  const auto cells = test::ofClass(elements, "error-cell");
  REQUIRE(cells.size() == 1);
  // A 10 cm error at 100 px/m: 34 / (0.1 * 100) = 3.4, so drawn x3, 30 px long, down (estimate below truth).
  const auto vectors = test::ofClass(elements, "error-vector");
  REQUIRE(vectors.size() == 1);
  CHECK(vectors[0].number("x2") - vectors[0].number("x1") == doctest::Approx(0.0).epsilon(1e-3).scale(1.0));
  CHECK(vectors[0].number("y2") - vectors[0].number("y1") == doctest::Approx(30.0).epsilon(1e-3));
  CHECK(test::textsOfClass(elements, "error-panel-title") == std::vector<std::string>{"Landmark errors, drawn x3"});
  CHECK(test::textsOfClass(elements, "error-id") == std::vector<std::string>{"7"});
  CHECK(test::textsOfClass(elements, "error-size") == std::vector<std::string>{"10 cm"});
  // The bar and the rings: niceStep(36 px / 300 px/m) = 0.1 m, 30 px.
  CHECK(test::ofClass(elements, "error-scale-bar")[0].number("width") == doctest::Approx(30.0));
  CHECK(test::ofClass(elements, "error-ring")[0].number("r") == doctest::Approx(30.0));
  CHECK(test::textsOfClass(elements, "error-scale-text") == std::vector<std::string>{"bar, dashed rings: 10 cm (errors drawn x3)"});
  // Beside the plot and below the legend, inside the picture.
  const auto& root = elements.front();
  const auto border = test::ofClass(elements, "plot-border");
  const auto legend = test::ofClass(elements, "legend-box");
  REQUIRE(border.size() == 1);
  REQUIRE(legend.size() == 1);
  CHECK(legend[0].number("x") > border[0].number("x") + border[0].number("width"));
  CHECK(cells[0].number("x") >= legend[0].number("x"));
  CHECK(cells[0].number("y") > legend[0].number("y") + legend[0].number("height"));
  CHECK(cells[0].number("x") + cells[0].number("width") <= root.number("width"));
  CHECK(cells[0].number("y") + cells[0].number("height") <= root.number("height"));
  io::MapSvgOptions options = fixedOptions();
  options.error_panel = false;
  const auto without = io::mapSvgString(pictureMap<Scalar>(), scene, options);
  REQUIRE(without);
  CHECK(test::ofClass(test::svgElements(*without), "error-cell").empty());
}

TEST_CASE("planErrorPanel magnifies the largest error to at most 34 px by a one-digit factor") {
  std::vector<io::detail::LandmarkErrorCell> cells(4);
  cells[0].dx = 0.035;                 // 3.5 cm at 57 px/m: 34 / 1.995 = 17.04 -> x10
  cells[1].dy = -0.02;
  const auto panel = io::detail::planErrorPanel(cells, 57.0);
  CHECK(panel.magnification == doctest::Approx(10.0));
  CHECK(panel.columns == 3);
  CHECK(panel.rows == 2);
  CHECK(panel.ring_m == doctest::Approx(0.05));  // niceStep(36 / 570) = 0.05 m
  cells[0].dx = 0.0035;                // 34 / 0.1995 = 170.4 -> x100
  cells[1].dy = -0.002;
  CHECK(io::detail::planErrorPanel(cells, 57.0).magnification == doctest::Approx(100.0));
  cells[0].dx = 0.4;                   // 34 / 22.8 = 1.49 -> x1
  CHECK(io::detail::planErrorPanel(cells, 57.0).magnification == doctest::Approx(1.0));
  cells[0].dx = 0.08;                  // 34 / 4.56 = 7.46 -> x7
  CHECK(io::detail::planErrorPanel(cells, 57.0).magnification == doctest::Approx(7.0));
}
}
