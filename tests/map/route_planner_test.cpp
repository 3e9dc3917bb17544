#include <comap/core/robot_moves.hpp>
#include <comap/map/route_planner.hpp>

#include "support/error_checks.hpp"
#include "support/route_oracles.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace test = comap::test;

namespace {

/// The study's room (Romero Salas 2017): a 2.40 m square and the dividing wall x 1.16 to 1.23,
/// y 0 to 1.0, drawn by its three faces; @p offset moves it all.
template <typename Scalar> std::vector<comap::Segment2<Scalar>> routeStudyWalls(double ox = 0.0, double oy = 0.0) {
  const auto p = [&](double x, double y) { return comap::Vector2<Scalar>(Scalar(x + ox), Scalar(y + oy)); };
  return {{p(0, 0), p(2.4, 0)},       {p(2.4, 0), p(2.4, 2.4)},    {p(2.4, 2.4), p(0, 2.4)},     {p(0, 2.4), p(0, 0)},
          {p(1.16, 0), p(1.16, 1.0)}, {p(1.16, 1.0), p(1.23, 1.0)}, {p(1.23, 1.0), p(1.23, 0)}};
}

std::vector<comap::Segment2<double>> routeWallsInDouble(const std::vector<comap::Segment2<double>>& walls) { return walls; }

/// Length of the route over the dividing wall's top from @p p (left of it) to @p q (right of it),
/// worked by hand: the tangent from p to the circle of radius r round (1.16, 1.0), the arc over
/// it clockwise to the top (angle pi/2), the 0.07 m along the top, the arc round (1.23, 1.0) down
/// to the tangent to q, that tangent. A tangent from a point at distance d has length
/// sqrt(d^2 - r^2) and touches at the angle of (point - centre) -+ acos(r / d).
double routeOverTheWall(const Eigen::Vector2d& p, const Eigen::Vector2d& q, double r) {
  const Eigen::Vector2d a(1.16, 1.0), c(1.23, 1.0);
  const double dp = (p - a).norm(), dq = (q - c).norm();
  const double touch_p = std::atan2(p.y() - a.y(), p.x() - a.x()) - std::acos(r / dp) + 2.0 * M_PI;  // left of a
  const double touch_q = std::atan2(q.y() - c.y(), q.x() - c.x()) + std::acos(r / dq);               // right of c
  return std::sqrt(dp * dp - r * r) + r * (touch_p - M_PI / 2.0) + 0.07 + r * (M_PI / 2.0 - touch_q) + std::sqrt(dq * dq - r * r);
}

const Eigen::Vector2d kBlue(0.75, 0.60), kOrange(1.80, 0.40);

/// A random room: a 4 m square and @p count walls of 0.3 to 1.5 m inside it.
std::vector<comap::Segment2<double>> routeRandomRoom(std::mt19937& rng, int count) {
  std::uniform_real_distribution<double> where(0.4, 3.6), length(0.3, 1.5), turn(-M_PI, M_PI);
  std::vector<comap::Segment2<double>> walls = routeStudyWalls<double>();
  walls.resize(4);
  for (auto& wall : walls) wall = {wall.a * (4.0 / 2.4), wall.b * (4.0 / 2.4)};
  for (int k = 0; k < count; ++k) {
    const Eigen::Vector2d centre(where(rng), where(rng));
    const double a = turn(rng), half = length(rng) / 2.0;
    const Eigen::Vector2d along(std::cos(a), std::sin(a));
    walls.push_back({(centre - half * along).cwiseMax(0.05).cwiseMin(3.95), (centre + half * along).cwiseMax(0.05).cwiseMin(3.95)});
  }
  return walls;
}

Eigen::Vector2d routeRandomFreePoint(std::mt19937& rng, const std::vector<comap::Segment2<double>>& walls, double clearance) {
  std::uniform_real_distribution<double> where(0.0, 4.0);
  for (;;) {
    const Eigen::Vector2d p(where(rng), where(rng));
    bool free = true;
    for (const auto& wall : walls) free = free && comap::distanceToSegment(p, wall) > clearance + 0.01;
    if (free) return p;
  }
}

}  // namespace

TEST_SUITE("route_planner") {
TEST_CASE("round the study's dividing wall, both ways: the hand-worked length, legs tangent to two clockwise arcs") {
  const auto walls = routeStudyWalls<double>();
  const auto area = comap::areaFromWalls(walls);
  const double r = 0.26;  // a NAO: 0.21 m radius + 0.05 m margin
  const double expected = routeOverTheWall(kBlue, kOrange, r);
  CHECK(expected == doctest::Approx(1.983528).epsilon(1e-6));

  const auto there = comap::planRoute(walls, area, comap::Pose2<double>{0.75, 0.60, 1.57}, comap::pointGoal<double>(kOrange));
  REQUIRE(there);
  CHECK(there->clearance == doctest::Approx(r));
  CHECK(there->length == doctest::Approx(expected).epsilon(1e-12));
  REQUIRE(there->pieces.size() == 5);
  CHECK_FALSE(there->pieces[0].is_arc);
  CHECK(there->pieces[1].is_arc);
  CHECK_FALSE(there->pieces[1].counter_clockwise);
  CHECK(there->pieces[1].centre.isApprox(Eigen::Vector2d(1.16, 1.0)));
  CHECK(there->pieces[2].from.isApprox(Eigen::Vector2d(1.16, 1.0 + r)));  // along the top, r above it
  CHECK(there->pieces[2].to.isApprox(Eigen::Vector2d(1.23, 1.0 + r)));
  CHECK(there->pieces[3].centre.isApprox(Eigen::Vector2d(1.23, 1.0)));
  CHECK(there->end.translation().isApprox(kOrange));

  // Back: the same path reversed, its arcs counter-clockwise.
  const auto back = comap::planRoute(walls, area, comap::Pose2<double>{1.80, 0.40, 1.57}, comap::pointGoal<double>(kBlue));
  REQUIRE(back);
  CHECK(back->length == doctest::Approx(expected).epsilon(1e-12));
  REQUIRE(back->pieces.size() == 5);
  CHECK(back->pieces[1].counter_clockwise);
  CHECK(back->pieces[1].centre.isApprox(Eigen::Vector2d(1.23, 1.0)));
}

TEST_CASE("to each robot: the route stops 2 radius + margin short of it, in sight, facing it") {
  const auto walls = routeStudyWalls<double>();
  const auto area = comap::areaFromWalls(walls);
  const comap::RouteOptions<double> options;
  const double stop = 2.0 * 0.21 + 0.05;
  // The last leg points at the other robot, and no arc comes within `stop` of it (the arcs are
  // 0.83 m from it less 0.26), so the route is the point route less the stop distance.
  const double expected = routeOverTheWall(kBlue, kOrange, 0.26) - stop;
  for (const bool blue_goes : {true, false}) {
    CAPTURE(blue_goes);
    const Eigen::Vector2d from = blue_goes ? kBlue : kOrange, to = blue_goes ? kOrange : kBlue;
    const auto route = comap::planRoute(walls, area, comap::Pose2<double>{from.x(), from.y(), 1.57}, comap::robotGoal<double>(to, options));
    REQUIRE(route);
    CHECK(route->length == doctest::Approx(expected).epsilon(1e-12));
    CHECK((route->end.translation() - to).norm() == doctest::Approx(stop).epsilon(1e-10));
    const Eigen::Vector2d look = to - route->end.translation();
    CHECK(route->end.heading == doctest::Approx(std::atan2(look.y(), look.x())).epsilon(1e-12));
    // the moves walk it there: each composed in the frame it starts from
    const comap::Pose2<double> walked = comap::poseAfterMoves(route->start, route->moves);
    CHECK(walked.x == doctest::Approx(route->end.x).epsilon(1e-12));
    CHECK(walked.y == doctest::Approx(route->end.y).epsilon(1e-12));
    CHECK(std::abs(comap::wrapAngle(walked.heading - route->end.heading)) < 1e-12);
  }
}

TEST_CASE("to a landmark on a wall: in front of its face, on the side that sees it, facing it") {
  const auto walls = routeStudyWalls<double>();
  const auto area = comap::areaFromWalls(walls);
  const comap::Pose2<double> blue{0.75, 0.60, 1.57};
  SUBCASE("108 on the dividing wall's right face: 0.5 m right of it, behind the wall from bluenao") {
    const auto goals = comap::landmarkGoals<double>(walls, area, {1.23, 0.40});
    REQUIRE(goals.size() == 1);  // the left side's point is behind the wall's other face
    CHECK(goals[0].point.isApprox(Eigen::Vector2d(1.73, 0.40)));
    const auto route = comap::planRoute(walls, area, blue, goals);
    REQUIRE(route);
    CHECK(route->length == doctest::Approx(routeOverTheWall(kBlue, {1.73, 0.40}, 0.26)).epsilon(1e-12));
    CHECK(route->end.heading == doctest::Approx(M_PI).epsilon(1e-12));
  }
  SUBCASE("84 on the left face: straight there, 0.5 m left of it") {
    const auto route = comap::planRoute(walls, area, blue, comap::landmarkGoals<double>(walls, area, {1.16, 0.84}));
    REQUIRE(route);
    REQUIRE(route->pieces.size() == 1);
    CHECK(route->length == doctest::Approx((Eigen::Vector2d(0.66, 0.84) - kBlue).norm()).epsilon(1e-12));
    CHECK(route->end.heading == doctest::Approx(0.0).epsilon(1e-12));
  }
  SUBCASE("a mark on no wall: a goal 0.5 m short of it") {
    const auto goals = comap::landmarkGoals<double>(walls, area, {0.6, 1.8});
    REQUIRE(goals.size() == 1);
    CHECK(goals[0].stop_distance == doctest::Approx(0.5));
  }
}

TEST_CASE("in sight: straight when nothing is in the way; the moves turn, walk and turn to the heading") {
  const auto walls = routeStudyWalls<double>();
  const auto route = comap::planRoute(walls, comap::areaFromWalls(walls), comap::Pose2<double>{0.75, 0.60, 0.0},
                                      comap::pointGoal<double>({0.75, 1.60}, M_PI));
  REQUIRE(route);
  CHECK(route->length == doctest::Approx(1.0).epsilon(1e-12));
  REQUIRE(route->moves.size() == 3);
  CHECK(route->moves[0].theta == doctest::Approx(M_PI / 2.0).epsilon(1e-12));  // turn left
  CHECK(route->moves[1].x == doctest::Approx(1.0).epsilon(1e-12));              // walk 1 m
  CHECK(route->moves[2].theta == doctest::Approx(M_PI / 2.0).epsilon(1e-12));  // and face -x
}

TEST_CASE("round a pillar (a wall of no length): two tangents and the arc between them, by hand") {
  // From (0, 0) to (2, 0) past a pillar at (1, 0): tangents of length sqrt(1 - r^2) touching at
  // angles pi - acos(r) and acos(r), the arc between them clockwise over the top, pi - 2 acos(r).
  const double r = 0.26;
  const std::vector<comap::Segment2<double>> walls = {{{1.0, 0.0}, {1.0, 0.0}}};
  const auto route = comap::planRoute(walls, {}, comap::Pose2<double>{0.0, 0.0, 0.0}, comap::pointGoal<double>({2.0, 0.0}));
  REQUIRE(route);
  CHECK(route->length == doctest::Approx(2.0 * std::sqrt(1.0 - r * r) + r * (M_PI - 2.0 * std::acos(r))).epsilon(1e-12));
  REQUIRE(route->pieces.size() == 3);
  CHECK(route->pieces[1].is_arc);
}

TEST_CASE("a robot near its goal but behind a wall goes round the wall's end into sight") {
  // Wall x = 1 from y = -5 to 5; from (0.5, 0) to within 1 m of (1.5, 0), seeing it. Round either
  // end (the same length): the tangent from the start to the circle round (1, 5), the arc over it,
  // the tangent from it towards the goal cut 1 m short; both tangents from points at distance
  // d = |(0.5, -5)|, touching at angles -95.71 deg -+ acos(r / d).
  const double r = 0.26, d = std::hypot(0.5, 5.0);
  const std::vector<comap::Segment2<double>> walls = {{{1.0, -5.0}, {1.0, 5.0}}};
  const auto route = comap::planRoute(walls, {}, comap::Pose2<double>{0.5, 0.0, 0.0},
                                      comap::RouteGoal<double>{{1.5, 0.0}, 1.0, std::nullopt});
  REQUIRE(route);
  const double touch_start = std::atan2(-5.0, -0.5) - std::acos(r / d) + 2.0 * M_PI;  // left of the end
  const double touch_goal = std::atan2(-5.0, 0.5) + std::acos(r / d);                // right of it
  const double tangent = std::sqrt(d * d - r * r);
  CHECK(route->length == doctest::Approx(tangent + r * (touch_start - touch_goal) + tangent - 1.0).epsilon(1e-12));
  CHECK((route->end.translation() - Eigen::Vector2d(1.5, 0.0)).norm() == doctest::Approx(1.0).epsilon(1e-10));
}

TEST_CASE("a goal just inside the clearance of a wall's end, seen from behind it, is reached by stepping into sight") {
  // A landmark 3 cm off the dividing wall's right face: its stop circle of 0.5 m reaches over the
  // wall to bluenao's side, where it is hidden; the route goes over the wall and comes down.
  const auto walls = routeStudyWalls<double>();
  const auto route = comap::planRoute(walls, comap::areaFromWalls(walls), comap::Pose2<double>{0.75, 0.60, 1.57},
                                      comap::RouteGoal<double>{{1.26, 0.75}, 0.5, std::nullopt});
  REQUIRE(route);
  CHECK(route->pieces.size() >= 3);
  CHECK((route->end.translation() - Eigen::Vector2d(1.26, 0.75)).norm() <= 0.5 + 1e-9);
  CHECK(route->end.x > 1.23);  // on the goal's side of the wall
  const auto check = test::checkRouteClearance(*route, walls, 0.26 - 1e-9);
  CHECK(check.leg_distance >= 0.26 - 1e-9);
  CHECK_FALSE(check.arc_enters);
}

TEST_CASE("start and goal exactly at the clearance of a wall's end") {
  const double r = 0.26;
  const std::vector<comap::Segment2<double>> walls = {{{0.0, 0.0}, {0.0, 2.0}}};
  const Eigen::Vector2d goal = r * Eigen::Vector2d(std::cos(-M_PI / 4.0), std::sin(-M_PI / 4.0));
  const auto route = comap::planRoute(walls, {}, comap::Pose2<double>{0.6, 1.0, 0.0}, comap::pointGoal<double>(goal));
  REQUIRE(route);
  CHECK(route->length >= (goal - Eigen::Vector2d(0.6, 1.0)).norm() - 1e-12);
  const auto back = comap::planRoute(walls, {}, comap::Pose2<double>{goal.x(), goal.y(), 0.0}, comap::pointGoal<double>({-0.6, 1.0}));
  REQUIRE(back);  // from the circle round (0, 0), round the wall's end to its other side
  CHECK(back->pieces.front().is_arc);
}

TEST_CASE("another robot as an obstacle: the route keeps the clearance from its footprint") {
  const auto footprint = comap::robotFootprint<double>({1.0, 0.0, 0.3}, 0.21);
  REQUIRE(footprint.size() == 4);
  for (const auto& side : footprint) CHECK(comap::distanceToSegment(Eigen::Vector2d(1.0, 0.0), side) == doctest::Approx(0.21));
  const auto route = comap::planRoute(footprint, {}, comap::Pose2<double>{0.0, 0.0, 0.0}, comap::pointGoal<double>({2.0, 0.0}));
  REQUIRE(route);
  CHECK(route->length > 2.0 + 0.1);
  const auto check = test::checkRouteClearance(*route, footprint, 0.26 - 1e-9);
  CHECK(check.leg_distance >= 0.26 - 1e-9);
  CHECK_FALSE(check.arc_enters);
}

TEST_CASE("a poorly localized robot keeps k sigma farther from the walls, and a gap it no longer fits is closed") {
  // A corridor 0.70 m wide between two walls from y = 0 to 2, x = 1.0 and x = 1.7, open at both ends.
  const std::vector<comap::Segment2<double>> walls = {{{1.0, 0.0}, {1.0, 2.0}}, {{1.7, 0.0}, {1.7, 2.0}}};
  const comap::Pose2<double> inside{1.34, 0.2, M_PI / 2.0}, below{1.34, -0.6, M_PI / 2.0};
  const auto goal = comap::pointGoal<double>({1.34, 2.6});
  const auto sure = comap::planRoute(walls, {}, below, goal);
  REQUIRE(sure);
  CHECK(sure->length == doctest::Approx(3.2).epsilon(1e-12));  // straight through
  comap::Matrix2<double> covariance;
  covariance << 0.0004, 0.0, 0.0, 0.0009;  // sigma 0.02 m and 0.03 m: the larger counts
  const auto unsure = comap::planRoute(walls, {}, inside, goal, {}, covariance);
  REQUIRE(unsure);
  CHECK(unsure->clearance == doctest::Approx(0.26 + 2.0 * 0.03).epsilon(1e-12));
  CHECK(unsure->length == doctest::Approx(2.4).epsilon(1e-12));
  covariance << 0.0025, 0.0, 0.0, 0.0025;  // 0.26 + 2 x 0.05 = 0.36 > 0.34: too near a wall already
  const auto lost = comap::planRoute(walls, {}, inside, goal, {}, covariance);
  CHECK(test::errorOf(lost) == comap::Error::kNoRoute);
  CHECK(lost.error().reason == "the robot is 0.340 m from the wall (1.000, 0.000)-(1.000, 2.000), within the clearance 0.360 m");
  // From below the corridor, 0.70 m < 2 x 0.36: round it instead of through it, 0.36 m clear.
  const auto around = comap::planRoute(walls, {}, below, goal, {}, covariance);
  REQUIRE(around);
  CHECK(around->length > 3.2 + 0.3);
  const auto check = test::checkRouteClearance(*around, walls, 0.36 - 1e-9);
  CHECK(check.leg_distance >= 0.36 - 1e-9);
  CHECK_FALSE(check.arc_enters);
}

TEST_CASE("random rooms: never shorter than the line, clear of every wall, within 1 % of any-angle A* on a 2 cm grid") {
  std::mt19937 rng(20261221);
  const double r = 0.26;
  int compared = 0, around_walls = 0;
  for (int room = 0; room < 12; ++room) {
    const auto walls = routeRandomRoom(rng, 10);
    const auto area = comap::areaFromWalls(walls);
    const Eigen::Vector2d start = routeRandomFreePoint(rng, walls, r), goal = routeRandomFreePoint(rng, walls, r);
    CAPTURE(room);
    const auto route = comap::planRoute(walls, area, comap::Pose2<double>{start.x(), start.y(), 0.0}, comap::pointGoal<double>(goal));
    const auto grid = test::thetaStarLength(routeWallsInDouble(walls), {0.0, 0.0}, {4.0, 4.0}, 0.02, r, start, goal);
    if (!route) {
      CHECK(test::errorOf(route) == comap::Error::kNoRoute);
      CHECK_FALSE(grid);  // the grid found no way either
      continue;
    }
    CHECK(route->length >= (goal - start).norm() * (1.0 - 1e-12));
    const auto check = test::checkRouteClearance(*route, walls, r - 1e-9);
    CHECK(check.leg_distance >= r - 1e-9);
    CHECK_FALSE(check.arc_enters);
    // the walked polyline leaves the arcs by at most the tolerance
    Eigen::Vector2d at = start;
    for (const Eigen::Vector2d& next : route->waypoints) {
      for (const auto& wall : walls) CHECK(test::segmentDistance({at, next}, wall) >= r - 0.01 - 1e-9);
      at = next;
    }
    CHECK((at - goal).norm() < 1e-12);
    if (grid) {
      ++compared;
      around_walls += route->pieces.size() > 1;
      CHECK(route->length <= *grid * (1.0 + 1e-9));  // the grid's path is one the planner could take
      CHECK(route->length >= *grid * 0.99);
    }
  }
  CHECK(compared >= 9);
  CHECK(around_walls >= 6);  // most of them go round walls
}

TEST_CASE("random rooms, goals beside another robot and starts at the clearance: the route ends within the stop, in sight, clear") {
  std::mt19937 rng(20261222);
  const double r = 0.26, stop = 0.47;
  std::uniform_real_distribution<double> turn(-M_PI, M_PI);
  int routes = 0;
  for (int room = 0; room < 12; ++room) {
    const auto walls = routeRandomRoom(rng, 10);
    const auto area = comap::areaFromWalls(walls);
    CAPTURE(room);
    // the start on the clearance's edge round a wall's end, where it is free
    Eigen::Vector2d start;
    for (;;) {
      const auto& wall = walls[4 + rng() % (walls.size() - 4)];
      const double a = turn(rng);
      start = wall.a + r * Eigen::Vector2d(std::cos(a), std::sin(a));
      double nearest = 1e9;
      for (const auto& w : walls) nearest = std::min(nearest, comap::distanceToSegment(start, w));
      if (nearest >= r - 1e-12 && comap::pointInPolygon(start, area)) break;
    }
    const Eigen::Vector2d goal = routeRandomFreePoint(rng, walls, r);
    const auto route = comap::planRoute(walls, area, comap::Pose2<double>{start.x(), start.y(), 0.0},
                                        comap::RouteGoal<double>{goal, stop, std::nullopt});
    const auto grid = test::thetaStarLength(routeWallsInDouble(walls), {0.0, 0.0}, {4.0, 4.0}, 0.02, r, start, goal);
    if (!route) {
      CHECK(test::errorOf(route) == comap::Error::kNoRoute);
      CHECK_FALSE(grid);  // the goal walled off: the grid finds no way to it either
      continue;
    }
    ++routes;
    const Eigen::Vector2d end = route->end.translation();
    CHECK((end - goal).norm() <= stop + 1e-9);
    for (const auto& wall : walls) CHECK_FALSE(comap::segmentsIntersect(comap::Segment2<double>{end, goal}, wall));
    const auto check = test::checkRouteClearance(*route, walls, r - 1e-9);
    CHECK(check.leg_distance >= r - 1e-9);
    CHECK_FALSE(check.arc_enters);
    if (grid) CHECK(route->length <= *grid);  // the grid's path to the goal passes the stop in sight of it, or later
  }
  CHECK(routes >= 9);
}

TEST_CASE("no route: named, with the reason") {
  const auto walls = routeStudyWalls<double>();
  const auto area = comap::areaFromWalls(walls);
  const comap::Pose2<double> blue{0.75, 0.60, 1.57};
  SUBCASE("the goal inside the dividing wall's clearance") {
    const auto route = comap::planRoute(walls, area, blue, comap::pointGoal<double>({1.2, 0.5}));
    CHECK(test::errorOf(route) == comap::Error::kNoRoute);
    CHECK(route.error().reason == "the goal is 0.030 m from the wall (1.230, 1.000)-(1.230, 0.000), within the clearance 0.260 m");
  }
  SUBCASE("the goal outside the area") {
    CHECK(test::errorOf(comap::planRoute(walls, area, blue, comap::pointGoal<double>({3.0, 1.0}))) == comap::Error::kNoRoute);
  }
  SUBCASE("the robot within the clearance of a wall") {
    const auto route = comap::planRoute(walls, area, comap::Pose2<double>{1.0, 0.5, 0.0}, comap::pointGoal<double>({0.5, 2.0}));
    CHECK(test::errorOf(route) == comap::Error::kNoRoute);
    CHECK(route.error().reason.rfind("the robot is 0.160 m from the wall", 0) == 0);
  }
  SUBCASE("boxed in: a closed box round the goal") {
    auto boxed = walls;
    for (const auto& side : std::vector<comap::Segment2<double>>{{{0.3, 1.5}, {1.1, 1.5}}, {{1.1, 1.5}, {1.1, 2.2}},
                                                                {{1.1, 2.2}, {0.3, 2.2}}, {{0.3, 2.2}, {0.3, 1.5}}}) {
      boxed.push_back(side);
    }
    const auto route = comap::planRoute(boxed, area, blue, comap::pointGoal<double>({0.7, 1.85}));
    CHECK(test::errorOf(route) == comap::Error::kNoRoute);
    CHECK(route.error().reason == "the goal is walled off for the clearance 0.260 m");
  }
  SUBCASE("a gap narrower than twice the clearance") {
    // The dividing wall grown to y = 1.9: 0.5 m left above it, under 2 x 0.26.
    auto narrow = walls;
    narrow[4] = {{1.16, 0.0}, {1.16, 1.9}};
    narrow[5] = {{1.16, 1.9}, {1.23, 1.9}};
    narrow[6] = {{1.23, 1.9}, {1.23, 0.0}};
    CHECK(test::errorOf(comap::planRoute(narrow, area, blue, comap::pointGoal<double>(kOrange))) == comap::Error::kNoRoute);
    comap::RouteOptions<double> slim;
    slim.robot_radius = 0.2;
    slim.margin = 0.0;  // 0.40 < 0.50: it fits
    CHECK(comap::planRoute(narrow, area, blue, comap::pointGoal<double>(kOrange), slim));
  }
  SUBCASE("bad input") {
    CHECK(test::errorOf(comap::planRoute(walls, area, comap::Pose2<double>{NAN, 0.6, 0.0}, comap::pointGoal<double>(kOrange))) ==
          comap::Error::kNonFiniteInput);
    comap::RouteOptions<double> zero;
    zero.robot_radius = 0.0;
    CHECK(test::errorOf(comap::planRoute(walls, area, blue, comap::pointGoal<double>(kOrange), zero)) == comap::Error::kInvalidDistance);
    comap::Matrix2<double> skew;
    skew << 0.01, 0.005, 0.0, 0.01;
    CHECK(test::errorOf(comap::planRoute(walls, area, blue, comap::pointGoal<double>(kOrange), {}, skew)) == comap::Error::kInvalidCovariance);
    CHECK(test::errorOf(comap::planRoute(walls, area, blue, std::vector<comap::RouteGoal<double>>{})) == comap::Error::kEmptyInput);
  }
}

TEST_CASE_TEMPLATE("float far from the origin: the study's route 5 km out as in double at the origin", Scalar, float, double) {
  const double ox = 5000.0, oy = -3000.0;
  const auto walls = routeStudyWalls<Scalar>(ox, oy);
  const auto route = comap::planRoute(walls, comap::areaFromWalls(walls), comap::Pose2<Scalar>{Scalar(0.75 + ox), Scalar(0.60 + oy), Scalar(1.57)},
                                      comap::pointGoal<Scalar>({Scalar(1.80 + ox), Scalar(0.40 + oy)}));
  REQUIRE(route);
  // float holds 5000 m to 0.5 mm: the walls and robots move by that much, the length by about as much
  const double tol = sizeof(Scalar) == 4 ? 2e-3 : 1e-9;
  CHECK(static_cast<double>(route->length) == doctest::Approx(routeOverTheWall(kBlue, kOrange, 0.26)).epsilon(tol));
  REQUIRE(route->pieces.size() == 5);
  CHECK(std::abs(static_cast<double>(route->pieces[2].from.y()) - (oy + 1.26)) < (sizeof(Scalar) == 4 ? 1e-3 : 1e-9));
}
}
