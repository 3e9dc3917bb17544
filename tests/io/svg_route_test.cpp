#include <comap/io/svg_route.hpp>

#include <comap/core/geometry.hpp>
#include <comap/map/route_planner.hpp>
#include <comap/map/scenario.hpp>

#include "support/error_checks.hpp"
#include "support/svg_parse.hpp"
#include "support/temporary_folder.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace io = comap::io;
namespace test = comap::test;

namespace {

/// @brief The study room: a 2.40 m square and a dividing wall drawn by its three faces (from
/// (1.16, 0) up to 1.0 m and back down at 1.23), area from the walls; bluenao at (0.75, 0.60)
/// facing +y, rednao at (1.9, 1.9); known marks 1-3 and unknown 11 on walls, unknown 12 on the
/// east wall: everything inside [0, 2.4] x [0, 2.4].
comap::Scenario<double> routeSvgStudyScenario() {
  using P = comap::Vector2<double>;
  comap::Scenario<double> scenario;
  scenario.name = "study";
  scenario.walls = {{P(0, 0), P(2.4, 0)},        {P(2.4, 0), P(2.4, 2.4)},     {P(2.4, 2.4), P(0, 2.4)},
                    {P(0, 2.4), P(0, 0)},        {P(1.16, 0), P(1.16, 1.0)},   {P(1.16, 1.0), P(1.23, 1.0)},
                    {P(1.23, 1.0), P(1.23, 0)}};
  scenario.area = comap::areaFromWalls(scenario.walls);
  scenario.known = {{1, P(0, 1.2), 0.35}, {2, P(2.4, 1.8), 0.35}, {3, P(1.2, 2.4), 0.35}};
  scenario.unknown = {{11, P(1.16, 0.5), 0.35}, {12, P(2.4, 0.6), 0.35}};
  scenario.robots = {{"bluenao", {0.75, 0.60, 1.57}}, {"rednao", {1.9, 1.9, -2.0}}};
  return scenario;
}

/// bluenao's route to (1.80, 0.40) with the default options (clearance 0.26 m).
comap::Route<double> routeSvgStudyRoute() {
  const comap::Scenario<double> scenario = routeSvgStudyScenario();
  const auto route = comap::planRoute(scenario.walls, scenario.area, scenario.robots[0].T_map_robot,
                                      comap::pointGoal<double>({1.80, 0.40}));
  REQUIRE(route);
  return *route;
}

io::RouteSvgScene routeSvgStudyScene() { return io::routeSvgScene(routeSvgStudyScenario(), "bluenao", routeSvgStudyRoute()); }

/// @brief 200 px/m, 0.3 m margin, no title: the content is the room [0, 2.4] x [0, 2.4] (the band
/// is clipped to the area), so the map point (x, y) is at u = 46 + 200 (x + 0.3) = 106 + 200 x,
/// v = 14 + 200 (2.7 - y) = 554 - 200 y (46 px for the y ticks, 14 px above a plot without title).
io::RouteSvgOptions routeSvgExactScale() {
  io::RouteSvgOptions options;
  options.pixels_per_metre = 200.0;
  options.margin_m = 0.3;
  return options;
}
double routeSvgU(double x) { return 106.0 + 200.0 * x; }
double routeSvgV(double y) { return 554.0 - 200.0 * y; }

/// Whether a coordinate written with 3 decimals (the route's pieces) is @p expected [px].
bool routeSvgNear(double written, double expected) { return std::abs(written - expected) <= 5.01e-3; }  // 2 decimals written

std::string routeSvgRender(const io::RouteSvgScene& scene, const io::RouteSvgOptions& options = routeSvgExactScale()) {
  const auto svg = io::routeSvgString(scene, options);
  REQUIRE(svg);
  return *svg;
}

/// An SVG path "M u0 v0 A rx ry rotation large sweep u1 v1", read back.
struct RouteSvgArcPath {
  double u0 = 0, v0 = 0, rx = 0, ry = 0, rotation = 0;
  int large = -1, sweep = -1;
  double u1 = 0, v1 = 0;
};

RouteSvgArcPath routeSvgParseArc(const test::SvgElement& path) {
  std::istringstream in(path.get("d"));
  std::string move, arc;
  RouteSvgArcPath parsed;
  in >> move >> parsed.u0 >> parsed.v0 >> arc >> parsed.rx >> parsed.ry >> parsed.rotation >> parsed.large >> parsed.sweep >>
      parsed.u1 >> parsed.v1;
  REQUIRE(in);
  CHECK(move == "M");
  CHECK(arc == "A");
  std::string rest;
  in >> rest;
  CHECK(rest.empty());  // one arc, nothing after it
  return parsed;
}

/// @brief The centre [px] a renderer gives the arc (SVG 1.1, appendix F.6.5, rotation 0 and
/// rx = ry): x' = (p0 - p1) / 2, c' = +-sqrt((r^2 - |x'|^2) / |x'|^2) (y', -x'), + when
/// large != sweep, centre = c' + (p0 + p1) / 2.
std::pair<double, double> routeSvgArcCentre(const RouteSvgArcPath& arc) {
  const double x = (arc.u0 - arc.u1) / 2.0, y = (arc.v0 - arc.v1) / 2.0;
  const double half = x * x + y * y;
  const double root = std::sqrt(std::max(0.0, (arc.rx * arc.rx - half) / half));
  const double sign = arc.large != arc.sweep ? 1.0 : -1.0;
  return {sign * root * y + (arc.u0 + arc.u1) / 2.0, sign * root * -x + (arc.v0 + arc.v1) / 2.0};
}

/// The "points" of a polyline as pixel pairs.
std::vector<std::pair<double, double>> routeSvgPoints(const test::SvgElement& polyline) {
  std::vector<std::pair<double, double>> points;
  std::istringstream in(polyline.get("points"));
  std::string pair;
  while (in >> pair) {
    const std::size_t comma = pair.find(',');
    REQUIRE(comma != std::string::npos);
    points.emplace_back(std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1)));
  }
  return points;
}

}  // namespace

TEST_SUITE("io/svg_route") {
TEST_CASE("the study route goes over the dividing wall: leg, clockwise arc, short leg, clockwise arc, leg") {
  const comap::Route<double> route = routeSvgStudyRoute();
  CHECK(route.clearance == doctest::Approx(0.26));
  CHECK(route.length == doctest::Approx(1.983528).epsilon(1e-6));
  REQUIRE(route.pieces.size() == 5);
  const bool arcs[] = {false, true, false, true, false};
  for (std::size_t k = 0; k < 5; ++k) CHECK(route.pieces[k].is_arc == arcs[k]);
  CHECK_FALSE(route.pieces[1].counter_clockwise);
  CHECK_FALSE(route.pieces[3].counter_clockwise);
  CHECK(route.pieces[1].centre.isApprox(comap::Vector2<double>(1.16, 1.0)));
  CHECK(route.pieces[3].centre.isApprox(comap::Vector2<double>(1.23, 1.0)));
}

TEST_CASE("routeSvgString draws the study route's legs and arcs in order, bold, in the walker's colour") {
  const std::string svg = routeSvgRender(routeSvgStudyScene());
  CHECK(svg.rfind("<?xml", 0) == 0);
  CHECK(test::balancedTags(svg));
  const auto elements = test::svgElements(svg);
  CHECK(test::ofClass(elements, "route-leg").size() == 3);
  CHECK(test::ofClass(elements, "route-arc").size() == 2);
  const auto pieces = test::elementsInGroup(svg, "route");
  REQUIRE(pieces.size() == 5);
  const char* const names[] = {"line", "path", "line", "path", "line"};
  const char* const classes[] = {"route-leg", "route-arc", "route-leg", "route-arc", "route-leg"};
  for (std::size_t k = 0; k < 5; ++k) {
    CHECK(pieces[k].name == names[k]);
    CHECK(pieces[k].hasClass(classes[k]));
    CHECK(pieces[k].get("stroke") == io::detail::robotColour(0));  // bluenao is robot 0
    CHECK(pieces[k].get("fill") == "none");
    CHECK(pieces[k].number("stroke-width") == doctest::Approx(io::RouteSvgOptions{}.route_width_px));
  }
  // The legs end where the map frame puts the pieces' ends.
  const comap::Route<double> route = routeSvgStudyRoute();
  for (const std::size_t k : {0u, 2u, 4u}) {
    const comap::RoutePiece<double>& leg = route.pieces[k];
    CHECK(routeSvgNear(pieces[k].number("x1"), routeSvgU(leg.from.x())));
    CHECK(routeSvgNear(pieces[k].number("y1"), routeSvgV(leg.from.y())));
    CHECK(routeSvgNear(pieces[k].number("x2"), routeSvgU(leg.to.x())));
    CHECK(routeSvgNear(pieces[k].number("y2"), routeSvgV(leg.to.y())));
  }
  // The walked polyline: thin, dashed, from the start through every waypoint.
  const auto walked = test::ofClass(elements, "route-walked");
  REQUIRE(walked.size() == 1);
  CHECK(walked[0].has("stroke-dasharray"));
  CHECK(walked[0].number("stroke-width") < pieces[0].number("stroke-width"));
  const auto points = routeSvgPoints(walked[0]);
  REQUIRE(points.size() == route.waypoints.size() + 1);
  CHECK(points[0].first == doctest::Approx(routeSvgU(0.75)));
  CHECK(points[0].second == doctest::Approx(routeSvgV(0.60)));
  for (std::size_t k = 0; k < route.waypoints.size(); ++k) {
    CHECK(std::abs(points[k + 1].first - routeSvgU(route.waypoints[k].x())) <= 0.005);
    CHECK(std::abs(points[k + 1].second - routeSvgV(route.waypoints[k].y())) <= 0.005);
  }
}

TEST_CASE("an arc's path ends at its piece's end and turns the right way") {
  const comap::Route<double> route = routeSvgStudyRoute();
  const auto arcs = test::ofClass(test::svgElements(routeSvgRender(routeSvgStudyScene())), "route-arc");
  REQUIRE(arcs.size() == 2);
  for (std::size_t k = 0; k < 2; ++k) {
    const comap::RoutePiece<double>& piece = route.pieces[2 * k + 1];
    const RouteSvgArcPath arc = routeSvgParseArc(arcs[k]);
    CHECK(routeSvgNear(arc.u0, routeSvgU(piece.from.x())));
    CHECK(routeSvgNear(arc.v0, routeSvgV(piece.from.y())));
    CHECK(routeSvgNear(arc.u1, routeSvgU(piece.to.x())));
    CHECK(routeSvgNear(arc.v1, routeSvgV(piece.to.y())));
    CHECK(arc.rx == doctest::Approx(0.26 * 200.0));
    CHECK(arc.ry == arc.rx);
    CHECK(arc.rotation == 0.0);
    CHECK(arc.large == 0);  // 71 and 65 degrees
    // By hand, the first arc: from (0.914, 1.083), up-left of the wall end (1.16, 1.0), to
    // (1.16, 1.26) straight above it: over the top from left to right, clockwise in the map. On
    // the picture (v = 554 - 200 y) the angle about the centre is minus the map's, so it grows:
    // SVG's positive-angle direction, sweep-flag 1.
    CHECK(arc.sweep == 1);
    const auto centre = routeSvgArcCentre(arc);
    CHECK(std::abs(centre.first - routeSvgU(piece.centre.x())) <= 0.01);
    CHECK(std::abs(centre.second - routeSvgV(piece.centre.y())) <= 0.01);
  }
  SUBCASE("a counter-clockwise quarter: sweep-flag 0") {
    // Round (1, 1), radius 0.5, from (1.5, 1) to (1, 1.5): from the centre's right to above it.
    // Without walls and area the content is the arc's box [1, 1.5] x [1, 1.5]; with a 0.5 m
    // margin at 200 px/m, u = 46 + 200 (x - 0.5), v = 14 + 200 (2 - y): the centre at (146, 214),
    // from (246, 214) to (146, 114). With large-arc 0 the two candidate centres are (146, 214) and
    // (246, 114); F.6.5 with sweep 0 (= large: minus sign): x' = (50, 50), root =
    // sqrt((100^2 - 5000) / 5000) = 1, centre = -(50, -50) + (196, 164) = (146, 214), the true one;
    // sweep 1 would give (246, 114), the arc bulging the other way.
    io::RouteSvgScene scene;
    scene.route.emplace();
    comap::RoutePiece<double> quarter;
    quarter.from = {1.5, 1.0};
    quarter.to = {1.0, 1.5};
    quarter.is_arc = true;
    quarter.centre = {1.0, 1.0};
    quarter.radius = 0.5;
    quarter.counter_clockwise = true;
    quarter.length = 0.25 * comap::pi<double>;
    scene.route->pieces = {quarter};
    scene.route->start = {1.5, 1.0, 1.5708};
    scene.route->end = {1.0, 1.5, 3.1416};
    scene.route->clearance = 0.5;
    io::RouteSvgOptions options;
    options.pixels_per_metre = 200.0;
    options.margin_m = 0.5;
    const auto paths = test::ofClass(test::svgElements(routeSvgRender(scene, options)), "route-arc");
    REQUIRE(paths.size() == 1);
    const RouteSvgArcPath arc = routeSvgParseArc(paths[0]);
    CHECK(arc.u0 == 246.0);
    CHECK(arc.v0 == 214.0);
    CHECK(arc.u1 == 146.0);
    CHECK(arc.v1 == 114.0);
    CHECK(arc.rx == 100.0);
    CHECK(arc.large == 0);
    CHECK(arc.sweep == 0);
    const auto centre = routeSvgArcCentre(arc);
    CHECK(centre.first == doctest::Approx(146.0));
    CHECK(centre.second == doctest::Approx(214.0));
    // Three quarters the same way round, from the centre's left (down, right, up): the large
    // arc, still sweep 0.
    scene.route->pieces[0].from = {0.5, 1.0};
    scene.route->pieces[0].length = 0.75 * comap::pi<double>;
    const auto large = test::ofClass(test::svgElements(routeSvgRender(scene, options)), "route-arc");
    REQUIRE(large.size() == 1);
    const RouteSvgArcPath long_arc = routeSvgParseArc(large[0]);
    CHECK(long_arc.large == 1);
    CHECK(long_arc.sweep == 0);
  }
}

TEST_CASE("the clearance band strokes every wall 2 clearance wide, round-capped, translucent, under the walls") {
  const std::string svg = routeSvgRender(routeSvgStudyScene());
  const auto elements = test::svgElements(svg);
  const auto band = test::ofClass(elements, "clearance");
  REQUIRE(band.size() == 7);  // the 7 walls; the area's edges are the outer walls, drawn once
  for (const auto& line : band) {
    CHECK(line.name == "line");
    CHECK(line.number("stroke-width") == doctest::Approx(2.0 * 0.26 * 200.0));  // 104 px
  }
  // The dividing wall's top face, (1.16, 1) to (1.23, 1).
  CHECK(band[5].number("x1") == doctest::Approx(routeSvgU(1.16)));
  CHECK(band[5].number("y1") == doctest::Approx(routeSvgV(1.0)));
  CHECK(band[5].number("x2") == doctest::Approx(routeSvgU(1.23)));
  const auto group = test::ofClass(elements, "clearance-band");
  REQUIRE(group.size() == 1);
  CHECK(group[0].name == "g");
  CHECK(group[0].get("stroke-linecap") == "round");
  CHECK(group[0].number("opacity") < 1.0);
  CHECK(group[0].get("clip-path") == "url(#route-area)");  // inside the room only
  // Bottom to top: band, walls, route, walked polyline.
  const std::size_t at_band = svg.find("class=\"clearance\""), at_wall = svg.find("class=\"wall\"");
  const std::size_t at_route = svg.find("class=\"route-leg\""), at_walked = svg.find("class=\"route-walked\"");
  CHECK(at_band < at_wall);
  CHECK(at_wall < at_route);
  CHECK(at_route < at_walked);
  SUBCASE("without an area the band is whole and the bounds hold it") {
    io::RouteSvgScene scene = routeSvgStudyScene();
    scene.area.clear();
    const auto without = test::svgElements(routeSvgRender(scene));
    CHECK(test::ofClass(without, "clearance").size() == 7);
    CHECK(test::ofClass(without, "clearance-band")[0].get("clip-path") == "url(#plot-area)");
    const auto border = test::ofClass(without, "plot-border");
    REQUIRE(border.size() == 1);
    CHECK(border[0].number("width") == doctest::Approx(200.0 * (2.4 + 2 * 0.26 + 2 * 0.3)));
  }
  SUBCASE("no band when it is turned off") {
    io::RouteSvgOptions options = routeSvgExactScale();
    options.clearance_band = false;
    CHECK(test::ofClass(test::svgElements(routeSvgRender(routeSvgStudyScene(), options)), "clearance").empty());
  }
}

TEST_CASE("start, end, the other robot, landmarks, labels and legend") {
  io::RouteSvgOptions options = routeSvgExactScale();
  options.title = "bluenao <to> the desk";
  const std::string svg = routeSvgRender(routeSvgStudyScene(), options);
  const auto elements = test::svgElements(svg);
  CHECK(test::textsOfClass(elements, "title") == std::vector<std::string>{"bluenao &lt;to&gt; the desk"});
  // With a title the plot starts 40 px down, not 14.
  const auto circleOf = [&](const char* css_class) {
    for (const auto& element : test::ofClass(elements, css_class)) {
      if (element.name == "circle") return element;
    }
    FAIL("no circle of class " << css_class);
    return test::SvgElement{};
  };
  const auto start = circleOf("route-start");
  CHECK(start.number("cx") == doctest::Approx(routeSvgU(0.75)));
  CHECK(start.number("cy") == doctest::Approx(routeSvgV(0.60) + 26.0));
  CHECK(start.get("stroke") == io::detail::robotColour(0));
  const comap::Route<double> route = routeSvgStudyRoute();
  const auto end = circleOf("route-end");
  CHECK(end.number("cx") == doctest::Approx(routeSvgU(route.end.x)));
  CHECK(end.number("cy") == doctest::Approx(routeSvgV(route.end.y) + 26.0));
  CHECK(end.has("stroke-dasharray"));
  // The end's heading arrow points along the last leg, down and to the right on the picture.
  for (const auto& element : test::ofClass(elements, "route-end")) {
    if (element.name != "line") continue;
    CHECK(element.number("x2") > element.number("x1"));
    CHECK(element.number("y2") > element.number("y1"));
  }
  // bluenao is drawn once, at the start; rednao at its pose.
  const auto robots = test::ofClass(elements, "robot");
  REQUIRE(robots.size() == 1);
  CHECK(robots[0].number("cx") == doctest::Approx(routeSvgU(1.9)));
  CHECK(robots[0].get("stroke") == io::detail::robotColour(1));
  CHECK(test::ofClass(elements, "known-landmark").size() == 3);
  CHECK(test::ofClass(elements, "unknown-landmark").size() == 2);
  auto labels = test::textsOfClass(elements, "label");
  std::sort(labels.begin(), labels.end());
  CHECK(labels == std::vector<std::string>{"1", "11", "12", "2", "3", "bluenao", "rednao"});
  const auto legend = test::textsOfClass(elements, "legend-text");
  for (const char* text : {"route, 1.98 m", "walked: 7 waypoints", "clearance band: 0.26 m", "start: bluenao",
                           "end, final heading", "rednao", "known landmark", "unknown landmark", "wall"}) {
    CHECK_MESSAGE(std::count(legend.begin(), legend.end(), text) == 1, text);
  }
  // The legend stands beside the plot, not on it.
  const auto border = test::ofClass(elements, "plot-border");
  const auto box = test::ofClass(elements, "legend-box");
  REQUIRE(border.size() == 1);
  REQUIRE(box.size() == 1);
  CHECK(box[0].number("x") > border[0].number("x") + border[0].number("width"));
}

TEST_CASE("a route planned in float draws as in double") {
  const comap::Scenario<double> scenario = routeSvgStudyScenario();
  comap::Scenario<float> single;
  for (const auto& wall : scenario.walls) single.walls.push_back({wall.a.cast<float>(), wall.b.cast<float>()});
  single.area = comap::areaFromWalls(single.walls);
  single.robots = {{"bluenao", {0.75f, 0.60f, 1.57f}}};
  const auto route = comap::planRoute(single.walls, single.area, single.robots[0].T_map_robot, comap::pointGoal<float>({1.80f, 0.40f}));
  REQUIRE(route);
  const io::RouteSvgScene scene = io::routeSvgScene(single, "bluenao", *route);
  REQUIRE(scene.route);
  CHECK(scene.route->length == doctest::Approx(1.983528).epsilon(1e-5));
  CHECK(scene.route->moves.size() == route->moves.size());
  const auto elements = test::svgElements(routeSvgRender(scene));
  CHECK(test::ofClass(elements, "route-leg").size() == 3);
  CHECK(test::ofClass(elements, "route-arc").size() == 2);
  CHECK(test::ofClass(elements, "robot").empty());  // the walker alone, at the start
}

TEST_CASE("non-finite input is kNonFiniteInput, nothing to draw kEmptyInput, a negative clearance kInvalidDistance") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const io::RouteSvgScene study = routeSvgStudyScene();
  const auto check = [](const io::RouteSvgScene& scene) {
    CHECK(test::errorOf(io::routeSvgString(scene)) == comap::Error::kNonFiniteInput);
  };
  io::RouteSvgScene scene = study;
  scene.walls[4].b.y() = nan;
  check(scene);
  scene = study;
  scene.area[0].x() = inf;
  check(scene);
  scene = study;
  scene.known[0].second.y() = nan;
  check(scene);
  scene = study;
  scene.unknown[1].second.x() = -inf;
  check(scene);
  scene = study;
  scene.robots[1].T_map_robot.heading = nan;
  check(scene);
  scene = study;
  scene.route->pieces[1].to.x() = inf;
  check(scene);
  scene = study;
  scene.route->pieces[3].centre.y() = nan;
  check(scene);
  scene = study;
  scene.route->pieces[3].radius = inf;
  check(scene);
  scene = study;
  scene.route->waypoints[2].x() = nan;
  check(scene);
  scene = study;
  scene.route->start.heading = nan;
  check(scene);
  scene = study;
  scene.route->end.y = inf;
  check(scene);
  scene = study;
  scene.route->clearance = nan;
  check(scene);

  scene = study;
  scene.route->clearance = -0.1;
  CHECK(test::errorOf(io::routeSvgString(scene)) == comap::Error::kInvalidDistance);
  scene = study;
  scene.route->pieces[1].radius = 0.0;
  CHECK(test::errorOf(io::routeSvgString(scene)) == comap::Error::kInvalidDistance);

  CHECK(test::errorOf(io::routeSvgString({})) == comap::Error::kEmptyInput);
  scene = {};
  scene.walls = study.walls;  // the room alone draws
  CHECK(io::routeSvgString(scene));
}

TEST_CASE("writeRouteSvgFile writes routeSvgString's document, and nothing on error") {
  test::TemporaryFolder folder;
  const io::RouteSvgScene scene = routeSvgStudyScene();
  const std::filesystem::path path = folder.path() / "route.svg";
  REQUIRE(io::writeRouteSvgFile(scene, path.string()));
  const auto svg = io::routeSvgString(scene);
  REQUIRE(svg);
  CHECK(test::readFile(path) == *svg);

  io::RouteSvgScene broken = scene;
  broken.route->waypoints.back().y() = std::numeric_limits<double>::quiet_NaN();
  const std::filesystem::path other = folder.path() / "broken.svg";
  CHECK(test::errorOf(io::writeRouteSvgFile(broken, other.string())) == comap::Error::kNonFiniteInput);
  CHECK_FALSE(std::filesystem::exists(other));
  // An existing file is left as it was.
  CHECK(test::errorOf(io::writeRouteSvgFile(broken, path.string())) == comap::Error::kNonFiniteInput);
  CHECK(test::readFile(path) == *svg);
}
}  // TEST_SUITE
