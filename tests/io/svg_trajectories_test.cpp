#include <comap/io/svg_trajectories.hpp>

#include "support/error_checks.hpp"
#include "support/svg_parse.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace io = comap::io;
namespace test = comap::test;

namespace {

using Point = comap::Vector2<double>;
using Pixels = std::vector<std::pair<double, double>>;

const double kNotANumber = std::numeric_limits<double>::quiet_NaN();
const double kInfinity = std::numeric_limits<double>::infinity();

/// @brief Known 1-4 at the corners of a 2 x 1 m rectangle (origin bottom-left); mapped unknown 7
/// at (0.5, 0.8) surveyed at (0.6, 0.8); unknown 8 surveyed at (1.5, 0.2), not mapped. "alpha"
/// drives the diagonal (0, 0) -> (2, 1) (truth 0.1 m higher but for the end); "beta" drives
/// (2, 0) -> (1, 0.5), loses its estimate, then (0.5, 1) -> (0, 1), no truth.
io::TrajectorySvgScene twoRobots() {
  io::TrajectorySvgScene scene;
  scene.known = {{1, Point(0, 0)}, {2, Point(2, 0)}, {3, Point(2, 1)}, {4, Point(0, 1)}};
  scene.mapped = {{7, Point(0.5, 0.8)}};
  scene.true_unknown = {{7, Point(0.6, 0.8)}, {8, Point(1.5, 0.2)}};
  scene.robots.push_back({"alpha", {Point(0, 0), Point(1, 0.5), Point(2, 1)}, {Point(0, 0.1), Point(1, 0.6), Point(2, 1)}});
  scene.robots.push_back({"beta", {Point(2, 0), Point(1, 0.5), Point(kNotANumber, kNotANumber), Point(0.5, 1), Point(0, 1)}, {}});
  return scene;
}

/// @brief 100 px/m, 0.5 m margin, no title: with the scene's bounds [0, 2] x [0, 1], the map point
/// (x, y) is at u = 46 + 100 (x + 0.5), v = 14 + 100 (1.5 - y) (46 px room for the y ticks, 14 px
/// above the plot without a title).
io::TrajectorySvgOptions exactScale() {
  io::TrajectorySvgOptions options;
  options.pixels_per_metre = 100.0;
  options.margin_m = 0.5;
  return options;
}

/// The "points" attribute of a polyline as pixel pairs.
Pixels pointsOf(const test::SvgElement& polyline) {
  Pixels points;
  std::istringstream in(polyline.get("points"));
  std::string pair;
  while (in >> pair) {
    const std::size_t comma = pair.find(',');
    REQUIRE(comma != std::string::npos);
    points.emplace_back(std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1)));
  }
  return points;
}

/// The polylines of @p css_class drawn for robot @p name, in order.
std::vector<Pixels> polylinesOf(const std::string& svg, const std::string& group_class, const std::string& name) {
  std::vector<Pixels> found;
  const std::string opening = "<g class=\"" + group_class + "\" data-robot=\"" + name + "\">";
  const std::size_t at = svg.find(opening);
  if (at == std::string::npos) return found;
  const std::size_t end = svg.find("</g>", at);
  for (const auto& element : test::svgElements(svg.substr(at, end - at))) {
    if (element.name == "polyline") found.push_back(pointsOf(element));
  }
  return found;
}

std::string render(const io::TrajectorySvgScene& scene, const io::TrajectorySvgOptions& options = exactScale()) {
  const auto svg = io::trajectorySvgString(scene, options);
  REQUIRE(svg);
  return *svg;
}

/// A robot that drives from (0, 0.5) to (2, 0.5) in @p count equal steps.
io::TrajectorySvgRobot straightRobot(std::size_t count) {
  io::TrajectorySvgRobot robot{"straight", {}, {}};
  for (std::size_t i = 0; i <= count; ++i) robot.estimated.emplace_back(2.0 * double(i) / double(count), 0.5);
  return robot;
}

}  // namespace

TEST_SUITE("io/svg_trajectories") {
TEST_CASE("trajectorySvgString writes a well-formed SVG with a polyline per stretch in the robot's colour") {
  const std::string svg = render(twoRobots());
  CHECK(svg.rfind("<?xml", 0) == 0);
  CHECK(test::balancedTags(svg));
  const auto elements = test::svgElements(svg);
  const auto estimated = test::ofClass(elements, "estimated-trajectory");
  const auto truth = test::ofClass(elements, "true-trajectory");
  REQUIRE(estimated.size() == 3);  // alpha's one, beta's two
  REQUIRE(truth.size() == 1);
  CHECK(estimated[0].get("stroke") == io::detail::robotColour(0));
  CHECK(estimated[1].get("stroke") == io::detail::robotColour(1));
  CHECK(estimated[2].get("stroke") == io::detail::robotColour(1));
  CHECK(truth[0].get("stroke") == io::detail::robotColour(0));
  CHECK(truth[0].has("stroke-dasharray"));
  CHECK_FALSE(estimated[0].has("stroke-dasharray"));
  CHECK(truth[0].number("stroke-width") < estimated[0].number("stroke-width"));
  CHECK(estimated[0].number("stroke-width") == doctest::Approx(1.2));
}

TEST_CASE("trajectory points land where the map frame puts them") {
  const std::string svg = render(twoRobots());
  const auto alpha = polylinesOf(svg, "estimated-trajectories", "alpha");
  REQUIRE(alpha.size() == 1);
  CHECK(alpha[0] == Pixels{{96, 164}, {196, 114}, {296, 64}});  // (0, 0), (1, 0.5), (2, 1)
  const auto alpha_truth = polylinesOf(svg, "true-trajectories", "alpha");
  REQUIRE(alpha_truth.size() == 1);
  CHECK(alpha_truth[0] == Pixels{{96, 154}, {196, 104}, {296, 64}});
  // The trajectory's first point and known landmark 1 at (0, 0) coincide.
  const auto known = test::ofClass(test::svgElements(svg), "known-landmark");
  REQUIRE(known.size() == 4);
  CHECK(known[0].number("cx") == alpha[0][0].first);
  CHECK(known[0].number("cy") == alpha[0][0].second);
}

TEST_CASE("a NaN point splits a trajectory into two polylines") {
  const std::string svg = render(twoRobots());
  const auto beta = polylinesOf(svg, "estimated-trajectories", "beta");
  REQUIRE(beta.size() == 2);
  CHECK(beta[0] == Pixels{{296, 164}, {196, 114}});  // (2, 0), (1, 0.5)
  CHECK(beta[1] == Pixels{{146, 64}, {96, 64}});     // (0.5, 1), (0, 1)
  CHECK(polylinesOf(svg, "true-trajectories", "beta").empty());
  SUBCASE("a NaN in one coordinate is a gap too, and leading or repeated NaNs make no empty polyline") {
    io::TrajectorySvgScene scene = twoRobots();
    scene.robots[1].estimated = {Point(kNotANumber, 0), Point(2, 0), Point(1, kNotANumber), Point(kNotANumber, kNotANumber), Point(0, 1), Point(kNotANumber, 1)};
    const auto pieces = polylinesOf(render(scene), "estimated-trajectories", "beta");
    REQUIRE(pieces.size() == 2);
    CHECK(pieces[0] == Pixels{{296, 164}, {296, 164}});  // a lone point: a dot (round caps)
    CHECK(pieces[1] == Pixels{{96, 64}, {96, 64}});
  }
}

TEST_CASE("an infinite coordinate is kNonFiniteInput, anywhere") {
  const auto check = [](const io::TrajectorySvgScene& scene) {
    CHECK(test::errorOf(io::trajectorySvgString(scene)) == comap::Error::kNonFiniteInput);
  };
  io::TrajectorySvgScene scene = twoRobots();
  scene.robots[0].estimated[1].x() = kInfinity;
  check(scene);
  scene = twoRobots();
  scene.robots[0].truth[2] = Point(kNotANumber, -kInfinity);
  check(scene);
  scene = twoRobots();
  scene.known[0].second.y() = kInfinity;
  check(scene);
  scene = twoRobots();
  scene.mapped[0].second.x() = kNotANumber;  // a landmark has no gaps
  check(scene);
  scene = twoRobots();
  scene.true_unknown[1].second.y() = -kInfinity;
  check(scene);
}

TEST_CASE("nothing to draw is kEmptyInput") {
  CHECK(test::errorOf(io::trajectorySvgString({})) == comap::Error::kEmptyInput);
  io::TrajectorySvgScene scene;
  scene.robots.push_back({"lost", {Point(kNotANumber, kNotANumber)}, {}});
  scene.robots.push_back({"idle", {}, {}});
  CHECK(test::errorOf(io::trajectorySvgString(scene)) == comap::Error::kEmptyInput);
  scene.known = {{1, Point(0, 0)}};
  CHECK(io::trajectorySvgString(scene));
}

TEST_CASE("landmark ids and robot names appear as text, surveys join their estimates") {
  const std::string svg = render(twoRobots());
  const auto elements = test::svgElements(svg);
  auto labels = test::textsOfClass(elements, "label");
  std::sort(labels.begin(), labels.end());
  CHECK(labels == std::vector<std::string>{"1", "2", "3", "4", "7", "8 not mapped"});
  const auto legend = test::textsOfClass(elements, "legend-text");
  for (const char* text : {"alpha", "beta", "estimated trajectory", "true trajectory", "known landmark",
                           "unknown, mapped", "unknown, surveyed", "survey to estimate"}) {
    CHECK_MESSAGE(std::count(legend.begin(), legend.end(), text) == 1, text);
  }
  const auto joins = test::ofClass(elements, "estimate-error");
  REQUIRE(joins.size() == 1);  // 7 only: 8 is not mapped
  CHECK(joins[0].number("x1") == 156);  // survey (0.6, 0.8)
  CHECK(joins[0].number("y1") == 84);
  CHECK(joins[0].number("x2") == 146);  // estimate (0.5, 0.8)
  CHECK(joins[0].number("y2") == 84);
  CHECK(test::ofClass(elements, "unknown-landmark").size() == 1);
  CHECK(test::ofClass(elements, "true-landmark").size() == 2);
}

TEST_CASE("the ends of each robot's trajectory are marked, the title is drawn") {
  io::TrajectorySvgOptions options = exactScale();
  options.title = "Dataset <7>";
  const std::string svg = render(twoRobots(), options);
  const auto elements = test::svgElements(svg);
  CHECK(test::textsOfClass(elements, "title") == std::vector<std::string>{"Dataset &lt;7&gt;"});
  const auto starts = test::ofClass(elements, "trajectory-start");
  const auto ends = test::ofClass(elements, "trajectory-end");
  REQUIRE(starts.size() == 2);
  REQUIRE(ends.size() == 2);
  // With a title the plot starts 40 px down instead of 14: alpha from (0, 0) to (2, 1).
  CHECK(starts[0].number("cx") == 96);
  CHECK(starts[0].number("cy") == 190);
  CHECK(ends[0].number("cx") == 296);
  CHECK(ends[0].number("cy") == 90);
  CHECK(ends[1].get("fill") == io::detail::robotColour(1));
  options.endpoints = false;
  CHECK(test::ofClass(test::svgElements(render(twoRobots(), options)), "trajectory-end").empty());
}

TEST_CASE("coordinates are written as svgNumber writes them") {
  io::TrajectorySvgScene scene = twoRobots();
  scene.robots[0].estimated = {Point(0.123456, 0.5), Point(1.0, 0.5)};
  const auto alpha = test::ofClass(test::svgElements(render(scene)), "estimated-trajectory");
  // (one condition: cppcheck reads a REQUIRE before an index as a condition the index ignores)
  CHECK((!alpha.empty() && alpha.front().get("points") == "108.35,114 196,114"));
}

TEST_CASE("decimation drops points closer than the spacing to the last kept one and keeps the ends") {
  io::TrajectorySvgScene scene;
  scene.known = {{1, Point(0, 0)}, {2, Point(2, 1)}};
  SUBCASE("0.5 px spacing: of 0.2 px steps every third point is kept, the last one replaces its neighbour") {
    scene.robots.push_back(straightRobot(1000));  // 2 m in 1000 steps: 0.2 px each
    const auto pieces = polylinesOf(render(scene), "estimated-trajectories", "straight");
    REQUIRE(pieces.size() == 1);
    const Pixels& kept = pieces[0];
    CHECK(kept.front() == std::make_pair(96.0, 114.0));
    CHECK(kept.back() == std::make_pair(296.0, 114.0));
    CHECK(kept.size() == 334);  // 0, 0.6, ..., 199.2 px (333 points), then 200 (replacing 199.8)
    for (std::size_t i = 1; i + 1 < kept.size(); ++i) CHECK(kept[i].first - kept[i - 1].first >= 0.5);
  }
  SUBCASE("the point cap grows the spacing") {
    scene.robots.push_back(straightRobot(9000));
    io::TrajectorySvgOptions options = exactScale();
    options.max_points_per_trajectory = 100;
    const auto pieces = polylinesOf(render(scene, options), "estimated-trajectories", "straight");
    REQUIRE(pieces.size() == 1);
    CHECK(pieces[0].size() <= 100);
    CHECK(pieces[0].size() > 50);  // the spacing grows by 25 % a pass, not more
    CHECK(pieces[0].front() == std::make_pair(96.0, 114.0));
    CHECK(pieces[0].back() == std::make_pair(296.0, 114.0));
  }
  SUBCASE("the default cap: 9000 poses become at most 2000 points") {
    scene.robots.push_back(straightRobot(9000));
    scene.robots.back().truth = scene.robots.back().estimated;
    const std::string svg = render(scene);
    for (const char* group : {"estimated-trajectories", "true-trajectories"}) {
      const auto pieces = polylinesOf(svg, group, "straight");
      REQUIRE(pieces.size() == 1);
      CHECK(pieces[0].size() <= 2000);
      CHECK(pieces[0].back() == std::make_pair(296.0, 114.0));
    }
  }
  SUBCASE("a robot standing still leaves its first and last point, and each stretch keeps its ends") {
    io::TrajectorySvgRobot robot{"still", std::vector<Point>(500, Point(1, 0.5)), {}};
    robot.estimated.emplace_back(kNotANumber, kNotANumber);
    for (int i = 0; i <= 10; ++i) robot.estimated.emplace_back(0.0015 * i, 0.0);  // 0.15 px steps
    scene.robots.push_back(robot);
    const auto pieces = polylinesOf(render(scene), "estimated-trajectories", "still");
    REQUIRE(pieces.size() == 2);
    CHECK(pieces[0] == Pixels{{196, 114}, {196, 114}});
    // 0, 0.6 and 1.2 px kept, then the last (1.5 px, too close to 1.2) replaces 1.2.
    CHECK(pieces[1] == Pixels{{96, 164}, {96.6, 164}, {97.5, 164}});
  }
}
}  // TEST_SUITE
