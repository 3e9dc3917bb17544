#include <comap/core/geometry.hpp>

#include "support/map_fixtures.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace test = comap::test;

namespace {

template <typename Scalar> comap::Segment2<Scalar> segment(double x1, double y1, double x2, double y2) {
  return comap::Segment2<Scalar>{test::point<Scalar>(x1, y1), test::point<Scalar>(x2, y2)};
}

template <typename Scalar> comap::Polygon2<Scalar> unitSquarePolygon() {
  return {test::point<Scalar>(0, 0), test::point<Scalar>(1, 0), test::point<Scalar>(1, 1), test::point<Scalar>(0, 1)};
}

}  // namespace

TEST_SUITE("geometry") {
TEST_CASE_TEMPLATE("cross2 is positive for a counter-clockwise turn", Scalar, float, double) {
  CHECK(comap::cross2<Scalar>(test::point<Scalar>(1, 0), test::point<Scalar>(0, 1)) == Scalar(1));
  CHECK(comap::cross2<Scalar>(test::point<Scalar>(0, 1), test::point<Scalar>(1, 0)) == Scalar(-1));
  CHECK(comap::cross2<Scalar>(test::point<Scalar>(2, 3), test::point<Scalar>(4, 6)) == Scalar(0));
}

TEST_CASE_TEMPLATE("distanceToSegment measures to the interior or to the nearer end", Scalar, float, double) {
  const auto wall = segment<Scalar>(0, 0, 2, 0);
  CHECK(comap::distanceToSegment(test::point<Scalar>(1, 0.5), wall) == doctest::Approx(0.5));
  CHECK(comap::distanceToSegment(test::point<Scalar>(3, 0), wall) == doctest::Approx(1.0));
  CHECK(comap::distanceToSegment(test::point<Scalar>(-3, 4), wall) == doctest::Approx(5.0));
  CHECK(comap::distanceToSegment(test::point<Scalar>(1, 0), wall) == Scalar(0));
  // A degenerate segment is a point.
  CHECK(comap::distanceToSegment(test::point<Scalar>(3, 4), segment<Scalar>(0, 0, 0, 0)) == doctest::Approx(5.0));
  const auto closest = comap::closestPointOnSegment(test::point<Scalar>(0.5, -2), wall);
  CHECK(closest.x() == doctest::Approx(0.5));
  CHECK(closest.y() == Scalar(0));
}

TEST_CASE_TEMPLATE("segmentsIntersect finds crossings touchings and overlaps only", Scalar, float, double) {
  const auto wall = segment<Scalar>(1.16, 0, 1.16, 1);
  CHECK(comap::segmentsIntersect(segment<Scalar>(0.75, 0.6, 1.8, 0.4), wall));    // through it
  CHECK_FALSE(comap::segmentsIntersect(segment<Scalar>(0.75, 1.2, 1.8, 1.1), wall));  // above its end
  CHECK_FALSE(comap::segmentsIntersect(segment<Scalar>(0.0, 0.5, 1.0, 0.5), wall));   // stops short
  CHECK(comap::segmentsIntersect(segment<Scalar>(0.0, 1.0, 2.0, 1.0), wall));     // touches its end
  CHECK(comap::segmentsIntersect(segment<Scalar>(0.0, 0.5, 1.16, 0.5), wall));    // ends on it
  CHECK(comap::segmentsIntersect(segment<Scalar>(1.16, 0.5, 1.16, 2.0), wall));   // collinear overlap
  CHECK_FALSE(comap::segmentsIntersect(segment<Scalar>(1.16, 1.5, 1.16, 2.0), wall));  // collinear apart
  CHECK_FALSE(comap::segmentsIntersect(segment<Scalar>(0, 0, 1, 1), segment<Scalar>(0, 1, 0.4, 0.7)));
  CHECK(comap::segmentsIntersect(segment<Scalar>(0, 0, 1, 1), segment<Scalar>(0, 1, 1, 0)));
}

TEST_CASE_TEMPLATE("segmentsIntersect agrees with a parametric oracle on random segments", Scalar, float, double) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> coordinate(-1.0, 1.0);
  int crossings = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const comap::Segment2<double> s{{coordinate(rng), coordinate(rng)}, {coordinate(rng), coordinate(rng)}};
    const comap::Segment2<double> t{{coordinate(rng), coordinate(rng)}, {coordinate(rng), coordinate(rng)}};
    // Solve a + u (b - a) = c + v (d - c); general position, so no parallel pairs in practice.
    const comap::Vector2<double> r = s.b - s.a, q = t.b - t.a, w = t.a - s.a;
    const double denominator = comap::cross2<double>(r, q);
    REQUIRE(std::abs(denominator) > 1e-9);
    const double u = comap::cross2<double>(w, q) / denominator;
    const double v = comap::cross2<double>(w, r) / denominator;
    if (std::min({u, 1 - u, v, 1 - v}) > -1e-4 && std::min({u, 1 - u, v, 1 - v}) < 1e-4) continue;  // too close to call in float
    const bool expected = u >= 0 && u <= 1 && v >= 0 && v <= 1;
    const comap::Segment2<Scalar> s_scalar{s.a.cast<Scalar>(), s.b.cast<Scalar>()};
    const comap::Segment2<Scalar> t_scalar{t.a.cast<Scalar>(), t.b.cast<Scalar>()};
    CAPTURE(trial);
    CHECK(comap::segmentsIntersect(s_scalar, t_scalar) == expected);
    crossings += expected ? 1 : 0;
  }
  CHECK(crossings > 200);  // the oracle saw both outcomes
}

TEST_CASE_TEMPLATE("signedArea is the shoelace area with the orientation as its sign", Scalar, float, double) {
  auto square = unitSquarePolygon<Scalar>();
  CHECK(comap::signedArea(square) == Scalar(1));
  std::reverse(square.begin(), square.end());
  CHECK(comap::signedArea(square) == Scalar(-1));
  const comap::Polygon2<Scalar> triangle = {test::point<Scalar>(0, 0), test::point<Scalar>(4, 0), test::point<Scalar>(0, 3)};
  CHECK(comap::signedArea(triangle) == Scalar(6));
  CHECK(comap::signedArea(comap::Polygon2<Scalar>{test::point<Scalar>(0, 0), test::point<Scalar>(1, 1)}) == Scalar(0));
}

TEST_CASE_TEMPLATE("pointInPolygon follows the even-odd rule and counts the boundary as inside", Scalar, float,
                   double) {
  const auto square = unitSquarePolygon<Scalar>();
  CHECK(comap::pointInPolygon(test::point<Scalar>(0.5, 0.5), square));
  CHECK_FALSE(comap::pointInPolygon(test::point<Scalar>(1.5, 0.5), square));
  CHECK_FALSE(comap::pointInPolygon(test::point<Scalar>(-0.17, 0.5), square));  // the study's landmark 107
  CHECK(comap::pointInPolygon(test::point<Scalar>(1.0, 0.5), square));           // on an edge
  CHECK(comap::pointInPolygon(test::point<Scalar>(0.0, 0.0), square));           // on a vertex
  CHECK_FALSE(comap::pointInPolygon(test::point<Scalar>(1.01, 0.5), square));
  CHECK(comap::pointInPolygon(test::point<Scalar>(1.01, 0.5), square, Scalar(0.02)));
  // A concave U: the notch is outside.
  const comap::Polygon2<Scalar> u_shape = {test::point<Scalar>(0, 0), test::point<Scalar>(3, 0), test::point<Scalar>(3, 3),
                                           test::point<Scalar>(2, 3), test::point<Scalar>(2, 1), test::point<Scalar>(1, 1),
                                           test::point<Scalar>(1, 3), test::point<Scalar>(0, 3)};
  CHECK_FALSE(comap::pointInPolygon(test::point<Scalar>(1.5, 2.0), u_shape));
  CHECK(comap::pointInPolygon(test::point<Scalar>(0.5, 2.0), u_shape));
  CHECK(comap::pointInPolygon(test::point<Scalar>(1.5, 0.5), u_shape));
  CHECK_FALSE(comap::pointInPolygon(test::point<Scalar>(0.5, 0.5), comap::Polygon2<Scalar>{test::point<Scalar>(0, 0),
                                                                                        test::point<Scalar>(1, 1)}));
}

TEST_CASE_TEMPLATE("distanceToBoundary is the distance to the nearest edge inside or out", Scalar, float, double) {
  const auto square = unitSquarePolygon<Scalar>();
  CHECK(comap::distanceToBoundary(test::point<Scalar>(0.5, 0.5), square) == doctest::Approx(0.5));
  CHECK(comap::distanceToBoundary(test::point<Scalar>(0.5, 0.9), square) == doctest::Approx(0.1).epsilon(1e-5));
  CHECK(comap::distanceToBoundary(test::point<Scalar>(-0.17, 0.5), square) == doctest::Approx(0.17).epsilon(1e-5));
  CHECK(comap::distanceToBoundary(test::point<Scalar>(2, 2), square) == doctest::Approx(std::sqrt(2.0)));
  CHECK(std::isinf(comap::distanceToBoundary(test::point<Scalar>(0, 0), comap::Polygon2<Scalar>{})));
  CHECK(comap::edgesOf(square).size() == 4);
}

TEST_CASE_TEMPLATE("areaFromWalls finds the outer loop and ignores a wall against its middle", Scalar, float,
                   double) {
  // The study's room: outer square in mixed directions and order, plus a dividing wall's faces.
  const std::vector<comap::Segment2<Scalar>> walls = {
      segment<Scalar>(1.16, 0, 1.16, 1),   segment<Scalar>(0, 0, 2.4, 0),       segment<Scalar>(2.4, 2.4, 2.4, 0),
      segment<Scalar>(1.16, 1, 1.23, 1),   segment<Scalar>(2.4, 2.4, 0, 2.4),   segment<Scalar>(0, 0, 0, 2.4),
      segment<Scalar>(1.23, 1, 1.23, 0)};
  const auto area = comap::areaFromWalls(walls);
  REQUIRE(area.size() == 4);
  CHECK(std::abs(comap::signedArea(area)) == doctest::Approx(2.4 * 2.4).epsilon(1e-5));
  CHECK(comap::pointInPolygon(test::point<Scalar>(1.2, 1.2), area));
  CHECK_FALSE(comap::pointInPolygon(test::point<Scalar>(2.5, 1.2), area));
  // Ends that miss by less than the tolerance still join; a gap does not.
  const std::vector<comap::Segment2<Scalar>> nearly = {segment<Scalar>(0, 0, 1, 0), segment<Scalar>(1.005, 0, 1, 1),
                                                       segment<Scalar>(1, 1, 0, 0.004)};
  CHECK(comap::areaFromWalls(nearly).size() == 3);
  const std::vector<comap::Segment2<Scalar>> open = {segment<Scalar>(0, 0, 1, 0), segment<Scalar>(1, 0, 1, 1),
                                                     segment<Scalar>(1, 1, 0, 0.5)};
  CHECK(comap::areaFromWalls(open).empty());
  CHECK(comap::areaFromWalls(std::vector<comap::Segment2<Scalar>>{}).empty());
}
}
