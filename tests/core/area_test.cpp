#include <comap/core/area.hpp>
#include <comap/map/map_solver.hpp>

#include "support/checks.hpp"
#include "support/error_checks.hpp"
#include "support/map_fixtures.hpp"

#include <doctest/doctest.h>

#include <Eigen/LU>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace test = comap::test;

namespace {

template <typename Scalar> comap::Matrix2<Scalar> matrix(double xx, double xy, double yy) {
  comap::Matrix2<Scalar> m;
  m << static_cast<Scalar>(xx), static_cast<Scalar>(xy), static_cast<Scalar>(xy), static_cast<Scalar>(yy);
  return m;
}

/// The unit square (0, 0)-(1, 1), counter-clockwise.
template <typename Scalar> comap::Area<Scalar> unitSquareArea() {
  auto area = comap::makeArea<Scalar>({test::point<Scalar>(0, 0), test::point<Scalar>(1, 0), test::point<Scalar>(1, 1), test::point<Scalar>(0, 1)});
  REQUIRE(area);
  return *area;
}

/// An L: the 2 m square (0, 0)-(2, 2) without its top right quarter; reflex vertex at (1, 1).
template <typename Scalar> comap::Area<Scalar> lShape() {
  auto area = comap::makeArea<Scalar>({test::point<Scalar>(0, 0), test::point<Scalar>(2, 0), test::point<Scalar>(2, 1),
                                       test::point<Scalar>(1, 1), test::point<Scalar>(1, 2), test::point<Scalar>(0, 2)});
  REQUIRE(area);
  return *area;
}

template <typename Scalar> double tolerance() { return sizeof(Scalar) >= 8 ? 1e-9 : 2e-5; }

double standardNormalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

/// Is @p p in the L of lShape(), by its coordinates (independent of Area::contains)?
bool inLShape(double x, double y) { return x >= 0 && x <= 2 && y >= 0 && y <= 2 && !(x > 1 && y > 1); }

/// Monte Carlo oracle: the fraction of @p samples draws from N(mean, covariance) outside the L.
double sampledProbabilityOutsideL(const Eigen::Vector2d& mean, const Eigen::Matrix2d& covariance, int samples) {
  std::mt19937 rng(42);
  std::normal_distribution<double> normal;
  const double l11 = std::sqrt(covariance(0, 0));
  const double l21 = covariance(1, 0) / l11;
  const double l22 = std::sqrt(covariance(1, 1) - l21 * l21);
  int outside = 0;
  for (int i = 0; i < samples; ++i) {
    const double z1 = normal(rng);
    const double z2 = normal(rng);
    if (!inLShape(mean.x() + l11 * z1, mean.y() + l21 * z1 + l22 * z2)) ++outside;
  }
  return static_cast<double>(outside) / samples;
}

/// The study's experiment 1 (Table 4) as the robots computed it: known 68, 119, 85 seen without
/// noise (sigma 0.05 m) from the poses the study calculated, bluenao (0.58, 0.73, 1.50) and
/// orangenao (1.85, 0.50, 1.65); unknown 107 seen by bluenao where the study placed it,
/// (-0.17, 0.94), and 84 at (1.08, 0.92); 114 seen by orangenao at (2.49, 0.46).
template <typename Scalar> comap::SharedMap<Scalar> studyExperiment1() {
  comap::SharedMap<Scalar> map;
  const std::vector<std::pair<comap::LandmarkId, comap::Vector2<Scalar>>> known = {
      {68, test::point<Scalar>(1.11, 2.40)}, {119, test::point<Scalar>(1.60, 1.89)}, {85, test::point<Scalar>(0.75, 2.15)}};
  for (const auto& [id, p] : known) REQUIRE(map.addKnownLandmark(id, p));
  const Scalar sigma = Scalar(0.05);
  const auto observe = [&](const comap::Pose2<Scalar>& pose,
                           const std::vector<std::pair<comap::LandmarkId, comap::Vector2<Scalar>>>& unknown) {
    std::vector<comap::Observation<Scalar>> seen;
    seen.reserve(known.size() + unknown.size());
    for (const auto& [id, p] : known) seen.push_back(test::observePoint(pose, id, p, sigma));
    for (const auto& [id, p] : unknown) seen.push_back(test::observePoint(pose, id, p, sigma));
    return seen;
  };
  const comap::Pose2<Scalar> bluenao{Scalar(0.58), Scalar(0.73), Scalar(1.50)};
  const comap::Pose2<Scalar> orangenao{Scalar(1.85), Scalar(0.50), Scalar(1.65)};
  REQUIRE(map.addRobot("bluenao", observe(bluenao, {{107, test::point<Scalar>(-0.17, 0.94)}, {84, test::point<Scalar>(1.08, 0.92)}})));
  REQUIRE(map.addRobot("orangenao", observe(orangenao, {{114, test::point<Scalar>(2.49, 0.46)}})));
  return map;
}

template <typename Scalar>
const comap::UnknownLandmarkEstimate<Scalar>& unknownById(const comap::SharedMap<Scalar>& map, comap::LandmarkId id) {
  for (const auto& landmark : map.unknownLandmarks()) {
    if (landmark.id == id) return landmark;
  }
  FAIL("unknown landmark missing");
  return map.unknownLandmarks().front();
}

}  // namespace

TEST_SUITE("area") {
TEST_CASE_TEMPLATE("Area of the unit square: contains with its boundary and signed distances", Scalar, float, double) {
  const comap::Area<Scalar> square = unitSquareArea<Scalar>();
  CHECK(square.edgeCount() == 4);
  CHECK(square.surface() == Scalar(1));
  CHECK(square.contains(test::point<Scalar>(0.5, 0.5)));
  CHECK(square.contains(test::point<Scalar>(1, 0.5)));   // on an edge
  CHECK(square.contains(test::point<Scalar>(0, 0)));     // a vertex
  CHECK(square.contains(test::point<Scalar>(1, 1)));
  CHECK_FALSE(square.contains(test::point<Scalar>(1.25, 0.5)));
  CHECK_FALSE(square.contains(test::point<Scalar>(0.5, -0.25)));
  CHECK_FALSE(square.contains(test::point<Scalar>(2, 1)));  // on the line of the top edge, beyond it

  CHECK(*square.signedDistance(test::point<Scalar>(0.5, 0.5)) == Scalar(-0.5));
  CHECK(*square.signedDistance(test::point<Scalar>(0.25, 0.5)) == Scalar(-0.25));
  CHECK(*square.signedDistance(test::point<Scalar>(1, 0.5)) == Scalar(0));
  CHECK(*square.signedDistance(test::point<Scalar>(1.25, 0.5)) == Scalar(0.25));
  // Beyond the corner (1, 1) the nearest point is the vertex: distance sqrt(0.75^2 + 1^2) = 1.25.
  const auto corner = square.nearestBoundaryPoint(test::point<Scalar>(1.75, 2));
  REQUIRE(corner);
  CHECK(corner->distance == doctest::Approx(1.25).epsilon(tolerance<Scalar>()));
  CHECK(corner->point == test::point<Scalar>(1, 1));
  const auto side = square.nearestBoundaryPoint(test::point<Scalar>(0.25, -0.5));
  REQUIRE(side);
  CHECK(side->edge == 0);  // (0, 0) -> (1, 0)
  CHECK(side->t == Scalar(0.25));
  CHECK(side->point == test::point<Scalar>(0.25, 0));
  CHECK(side->distance == Scalar(0.5));
}

TEST_CASE_TEMPLATE("Area keeps vertices counter-clockwise and answers alike for a clockwise input", Scalar, float,
                   double) {
  auto clockwise = comap::makeArea<Scalar>(
      {test::point<Scalar>(0, 0), test::point<Scalar>(0, 1), test::point<Scalar>(1, 1), test::point<Scalar>(1, 0)});
  REQUIRE(clockwise);
  CHECK(clockwise->surface() == Scalar(1));
  CHECK(clockwise->vertices()[0] == test::point<Scalar>(1, 0));  // reversed
  CHECK(clockwise->vertices()[3] == test::point<Scalar>(0, 0));
  const comap::Area<Scalar> square = unitSquareArea<Scalar>();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coordinate(-0.5, 1.5);
  for (int trial = 0; trial < 200; ++trial) {
    CAPTURE(trial);
    const comap::Vector2<Scalar> p = test::point<Scalar>(coordinate(rng), coordinate(rng));
    CHECK(clockwise->contains(p) == square.contains(p));
    CHECK(*clockwise->signedDistance(p) == *square.signedDistance(p));
    const bool inside_by_coordinates = p.x() >= 0 && p.x() <= 1 && p.y() >= 0 && p.y() <= 1;
    CHECK(square.contains(p) == inside_by_coordinates);
  }
}

TEST_CASE_TEMPLATE("Area Mahalanobis distance with an isotropic covariance is Euclidean over sigma", Scalar, float,
                   double) {
  const comap::Area<Scalar> square = unitSquareArea<Scalar>();
  const comap::Matrix2<Scalar> covariance = matrix<Scalar>(0.01, 0, 0.01);  // sigma = 0.1 m
  const std::vector<comap::Vector2<Scalar>> means = {test::point<Scalar>(1.3, 0.5), test::point<Scalar>(0.5, -0.2),
                                                     test::point<Scalar>(1.3, 1.4), test::point<Scalar>(0.5, 0.4)};
  for (const auto& mean : means) {
    CAPTURE(mean.transpose());
    const auto mahalanobis = square.nearestBoundaryPointMahalanobis(mean, covariance);
    const auto euclidean = square.nearestBoundaryPoint(mean);
    REQUIRE(mahalanobis);
    REQUIRE(euclidean);
    CHECK(mahalanobis->distance == doctest::Approx(euclidean->distance / 0.1).epsilon(tolerance<Scalar>()));
    CHECK(test::near(mahalanobis->point, euclidean->point, Scalar(tolerance<Scalar>())));
  }
  const auto report = square.check(test::point<Scalar>(1.3, 0.5), covariance);
  REQUIRE(report);
  CHECK(report->outside);
  CHECK(report->signed_distance == doctest::Approx(0.3).epsilon(tolerance<Scalar>()));
  CHECK(report->signed_mahalanobis == doctest::Approx(3.0).epsilon(tolerance<Scalar>()));
  const auto inside = square.check(test::point<Scalar>(0.5, 0.4), covariance);
  REQUIRE(inside);
  CHECK_FALSE(inside->outside);
  CHECK(inside->signed_distance == doctest::Approx(-0.4).epsilon(tolerance<Scalar>()));
  CHECK(inside->signed_mahalanobis == doctest::Approx(-4.0).epsilon(tolerance<Scalar>()));
}

TEST_CASE_TEMPLATE("Area Mahalanobis distance and constrained estimate with an anisotropic covariance by hand", Scalar,
                   float, double) {
  // Mean (1.5, 0.5) right of the unit square, C = [[0.04, 0.02], [0.02, 0.04]].
  // Edge x = 1: nearest point m + C n (1 - n^T m) / (n^T C n), n = (1, 0): (1, 0.5 - 0.02 * 0.5 / 0.04)
  // = (1, 0.25), inside the edge; distance |1 - 1.5| / sqrt(0.04) = 2.5.
  // Edge y = 0: the line's nearest point (1.25, 0) is off the edge; its vertex (1, 0) has
  // d = (0.5, 0.5), C^-1 = (1 / 0.06) [[2, -1], [-1, 2]], d^T C^-1 d = 0.5 / 0.06, distance 2.89 > 2.5.
  // Constrained covariance C - C n n^T C / (n^T C n) = C - [[0.04, 0.02], [0.02, 0.01]] = diag(0, 0.03).
  const comap::Area<Scalar> square = unitSquareArea<Scalar>();
  const comap::Vector2<Scalar> mean = test::point<Scalar>(1.5, 0.5);
  const comap::Matrix2<Scalar> covariance = matrix<Scalar>(0.04, 0.02, 0.04);
  const auto nearest = square.nearestBoundaryPointMahalanobis(mean, covariance);
  REQUIRE(nearest);
  CHECK(nearest->edge == 1);  // (1, 0) -> (1, 1)
  CHECK(nearest->t == doctest::Approx(0.25).epsilon(tolerance<Scalar>()));
  CHECK(test::near(nearest->point, test::point<Scalar>(1, 0.25), Scalar(tolerance<Scalar>())));
  CHECK(nearest->distance == doctest::Approx(2.5).epsilon(tolerance<Scalar>()));

  const auto constrained = square.constrain(mean, covariance);
  REQUIRE(constrained);
  CHECK(constrained->constrained);
  CHECK(constrained->edge == 1);
  CHECK(test::near(constrained->p_map, test::point<Scalar>(1, 0.25), Scalar(tolerance<Scalar>())));
  CHECK(test::near(constrained->covariance, matrix<Scalar>(0, 0, 0.03), Scalar(tolerance<Scalar>())));

  // The brute force minimum over a fine sampling of the boundary agrees (and is never below).
  double sampled_minimum = std::numeric_limits<double>::infinity();
  const Eigen::Matrix2d information = covariance.template cast<double>().inverse();
  for (std::size_t i = 0; i < square.edgeCount(); ++i) {
    const auto e = square.edge(i);
    for (int k = 0; k <= 10000; ++k) {
      const Eigen::Vector2d p = (e.a + (e.b - e.a) * Scalar(k / 10000.0)).template cast<double>();
      const Eigen::Vector2d d = p - mean.template cast<double>();
      sampled_minimum = std::min(sampled_minimum, std::sqrt(d.dot(information * d)));
    }
  }
  CHECK(sampled_minimum >= nearest->distance - 1e-5);
  CHECK(sampled_minimum == doctest::Approx(nearest->distance).epsilon(1e-5));
}

TEST_CASE_TEMPLATE("Area constrains a mean beyond a corner to the vertex and collapses the covariance along the way out",
                   Scalar, float, double) {
  // Mean (1.3, -0.4), C = 0.01 I: nearest is vertex (1, 0), d = m - p* = (0.3, -0.4), |d| = 0.5,
  // Mahalanobis 5. C' = C - d d^T / (d^T C^-1 d) = 0.01 (I - u u^T), u = (0.6, -0.8):
  // 0.01 [[0.64, 0.48], [0.48, 0.36]].
  const comap::Area<Scalar> square = unitSquareArea<Scalar>();
  const auto constrained = square.constrain(test::point<Scalar>(1.3, -0.4), matrix<Scalar>(0.01, 0, 0.01));
  REQUIRE(constrained);
  CHECK(constrained->constrained);
  CHECK(test::near(constrained->p_map, test::point<Scalar>(1, 0), Scalar(tolerance<Scalar>())));
  CHECK(test::near(constrained->covariance, matrix<Scalar>(0.0064, 0.0048, 0.0036), Scalar(tolerance<Scalar>())));
  CHECK(std::abs(constrained->covariance.determinant()) <= Scalar(tolerance<Scalar>()));
  const auto report = square.check(test::point<Scalar>(1.3, -0.4), matrix<Scalar>(0.01, 0, 0.01));
  REQUIRE(report);
  CHECK(report->signed_mahalanobis == doctest::Approx(5.0).epsilon(tolerance<Scalar>()));
}

TEST_CASE_TEMPLATE("Area leaves a mean inside unconstrained", Scalar, float, double) {
  const comap::Area<Scalar> square = unitSquareArea<Scalar>();
  const comap::Matrix2<Scalar> covariance = matrix<Scalar>(0.04, 0.01, 0.02);
  for (const auto& mean : {test::point<Scalar>(0.5, 0.5), test::point<Scalar>(1, 0.5), test::point<Scalar>(0, 0)}) {
    CAPTURE(mean.transpose());
    const auto constrained = square.constrain(mean, covariance);
    REQUIRE(constrained);
    CHECK_FALSE(constrained->constrained);
    CHECK(constrained->p_map == mean);
    CHECK(constrained->covariance == covariance);
  }
}

TEST_CASE_TEMPLATE("Area probability outside is exact for half planes and quadrants", Scalar, float, double) {
  // A 200 sigma square around the mean's edge behaves as a half plane (or a quadrant at a corner).
  auto big = comap::makeArea<Scalar>({test::point<Scalar>(0, 0), test::point<Scalar>(20, 0), test::point<Scalar>(20, 20),
                                      test::point<Scalar>(0, 20)});
  REQUIRE(big);
  const comap::Matrix2<Scalar> covariance = matrix<Scalar>(0.01, 0, 0.01);  // sigma 0.1
  const double tol = sizeof(Scalar) >= 8 ? 1e-9 : 1e-5;
  SUBCASE("on an edge: half the mass is outside, and the mean counts as inside") {
    const auto report = big->check(test::point<Scalar>(10, 0), covariance);
    REQUIRE(report);
    CHECK(report->probability_outside == doctest::Approx(0.5).epsilon(tol));
    CHECK_FALSE(report->outside);
    CHECK(report->signed_distance == Scalar(0));
    CHECK_FALSE(std::signbit(report->signed_distance));
    CHECK(report->signed_mahalanobis == Scalar(0));
  }
  SUBCASE("on a corner: three quarters") {
    CHECK(big->check(test::point<Scalar>(0, 0), covariance)->probability_outside == doctest::Approx(0.75).epsilon(tol));
  }
  SUBCASE("d sigma outside an edge gives Phi(d) and d sigma inside 1 - Phi(d)") {
    for (const double d : {0.5, 1.0, 2.0, 3.0}) {
      CAPTURE(d);
      const auto outside = big->check(test::point<Scalar>(10, -0.1 * d), covariance);
      const auto inside = big->check(test::point<Scalar>(10, 0.1 * d), covariance);
      REQUIRE(outside);
      REQUIRE(inside);
      CHECK(outside->probability_outside == doctest::Approx(standardNormalCdf(d)).epsilon(tol));
      CHECK(inside->probability_outside == doctest::Approx(1.0 - standardNormalCdf(d)).epsilon(tol));
      CHECK(outside->signed_mahalanobis == doctest::Approx(d).epsilon(tol));
    }
  }
  SUBCASE("anisotropic: the sigma along the edge normal counts") {
    // sigma_y = 0.2, mean 0.3 below the edge y = 0: Phi(1.5).
    const auto report = big->check(test::point<Scalar>(10, -0.3), matrix<Scalar>(0.01, 0.005, 0.04));
    REQUIRE(report);
    CHECK(report->probability_outside == doctest::Approx(standardNormalCdf(1.5)).epsilon(tol));
    CHECK(report->signed_mahalanobis == doctest::Approx(1.5).epsilon(tol));
  }
  SUBCASE("far inside nothing is outside and far outside everything") {
    CHECK(big->check(test::point<Scalar>(10, 10), covariance)->probability_outside == Scalar(0));
    CHECK(big->check(test::point<Scalar>(-10, 10), covariance)->probability_outside == Scalar(1));
  }
}

TEST_CASE_TEMPLATE("Area of an L shape: contains and distances near the reflex vertex and the Mahalanobis choice of edge", Scalar,
                   float, double) {
  const comap::Area<Scalar> shape = lShape<Scalar>();
  CHECK(shape.surface() == Scalar(3));
  CHECK(shape.contains(test::point<Scalar>(0.5, 1.5)));
  CHECK(shape.contains(test::point<Scalar>(1.5, 0.5)));
  CHECK(shape.contains(test::point<Scalar>(1, 1)));        // the reflex vertex
  CHECK(shape.contains(test::point<Scalar>(1.5, 1)));      // on the notch's lower edge
  CHECK_FALSE(shape.contains(test::point<Scalar>(1.5, 1.5)));  // in the notch, inside the convex hull
  // In the notch: (1.6, 1.5) is 0.5 above edge y = 1 and 0.6 right of edge x = 1.
  CHECK(*shape.signedDistance(test::point<Scalar>(1.6, 1.5)) == doctest::Approx(0.5).epsilon(tolerance<Scalar>()));
  CHECK(*shape.signedDistance(test::point<Scalar>(1.3, 1.4)) == doctest::Approx(0.3).epsilon(tolerance<Scalar>()));
  CHECK(*shape.signedDistance(test::point<Scalar>(0.4, 1.5)) == doctest::Approx(-0.4).epsilon(tolerance<Scalar>()));
  // Inside near the reflex vertex: (0.8, 0.9) is 0.2 from the vertex's x and 0.1 from its y;
  // the nearest boundary point is the vertex at distance sqrt(0.05).
  CHECK(*shape.signedDistance(test::point<Scalar>(0.8, 0.9)) == doctest::Approx(-std::sqrt(0.05)).epsilon(tolerance<Scalar>()));

  // The covariance decides which notch edge is nearer: C = diag(0.01, 0.04) makes y = 1 (0.5 / 0.2 = 2.5)
  // nearer than x = 1 (0.5 / 0.1 = 5); C = diag(0.04, 0.01) the other way round.
  const comap::Vector2<Scalar> notch = test::point<Scalar>(1.5, 1.5);
  const auto wide_x = shape.constrain(notch, matrix<Scalar>(0.01, 0, 0.04));
  REQUIRE(wide_x);
  CHECK(test::near(wide_x->p_map, test::point<Scalar>(1.5, 1), Scalar(tolerance<Scalar>())));
  CHECK(test::near(wide_x->covariance, matrix<Scalar>(0.01, 0, 0), Scalar(tolerance<Scalar>())));
  CHECK(wide_x->edge == 2);  // (2, 1) -> (1, 1)
  const auto wide_y = shape.constrain(notch, matrix<Scalar>(0.04, 0, 0.01));
  REQUIRE(wide_y);
  CHECK(test::near(wide_y->p_map, test::point<Scalar>(1, 1.5), Scalar(tolerance<Scalar>())));
  CHECK(test::near(wide_y->covariance, matrix<Scalar>(0, 0, 0.01), Scalar(tolerance<Scalar>())));
  CHECK(wide_y->edge == 3);  // (1, 1) -> (1, 2)
  const auto report = shape.check(notch, matrix<Scalar>(0.01, 0, 0.04));
  REQUIRE(report);
  CHECK(report->outside);
  CHECK(report->signed_mahalanobis == doctest::Approx(2.5).epsilon(tolerance<Scalar>()));
}

TEST_CASE_TEMPLATE("Area probability outside of an L shape matches a seeded Monte Carlo oracle", Scalar, float, double) {
  const comap::Area<Scalar> shape = lShape<Scalar>();
  const int samples = 200000;
  struct Case {
    double x, y, xx, xy, yy;
  };
  for (const Case& c : {Case{1.2, 1.2, 0.04, 0.01, 0.09}, Case{0.9, 0.9, 0.09, -0.03, 0.04},
                        Case{1.5, 1.5, 0.25, 0, 0.25}, Case{0.3, 0.2, 0.02, 0.01, 0.03}}) {
    CAPTURE(c.x);
    CAPTURE(c.y);
    const comap::Vector2<Scalar> mean = test::point<Scalar>(c.x, c.y);
    const comap::Matrix2<Scalar> covariance = matrix<Scalar>(c.xx, c.xy, c.yy);
    const auto report = shape.check(mean, covariance);
    REQUIRE(report);
    const double sampled =
        sampledProbabilityOutsideL(mean.template cast<double>(), covariance.template cast<double>(), samples);
    const double standard_error = std::sqrt(sampled * (1.0 - sampled) / samples);
    CHECK(std::abs(report->probability_outside - sampled) <= 5.0 * standard_error + 1e-4);
  }
}

TEST_CASE_TEMPLATE("makeArea rejects invalid polygons", Scalar, float, double) {
  using Polygon = comap::Polygon2<Scalar>;
  SUBCASE("kInvalidPolygon: fewer than 3 vertices") {
    CHECK(test::errorOf(comap::makeArea(Polygon{})) == comap::Error::kInvalidPolygon);
    CHECK(test::errorOf(comap::makeArea(Polygon{test::point<Scalar>(0, 0), test::point<Scalar>(1, 0)})) ==
          comap::Error::kInvalidPolygon);
  }
  SUBCASE("kInvalidPolygon: collinear vertices, zero area") {
    CHECK(test::errorOf(comap::makeArea(Polygon{test::point<Scalar>(0, 0), test::point<Scalar>(1, 0), test::point<Scalar>(2, 0)})) ==
          comap::Error::kInvalidPolygon);
  }
  SUBCASE("kInvalidPolygon: a repeated vertex") {
    CHECK(test::errorOf(comap::makeArea(Polygon{test::point<Scalar>(0, 0), test::point<Scalar>(1, 0), test::point<Scalar>(1, 0),
                                                test::point<Scalar>(0, 1)})) == comap::Error::kInvalidPolygon);
  }
  SUBCASE("kInvalidPolygon: a bow tie crosses itself") {
    CHECK(test::errorOf(comap::makeArea(Polygon{test::point<Scalar>(0, 0), test::point<Scalar>(1, 1), test::point<Scalar>(1, 0),
                                                test::point<Scalar>(0, 1)})) == comap::Error::kInvalidPolygon);
  }
  SUBCASE("kInvalidPolygon: a vertex touching a non-adjacent edge") {
    CHECK(test::errorOf(comap::makeArea(Polygon{test::point<Scalar>(0, 0), test::point<Scalar>(2, 0), test::point<Scalar>(2, 2),
                                                test::point<Scalar>(1, 0.0), test::point<Scalar>(0, 2)})) ==
          comap::Error::kInvalidPolygon);
  }
  SUBCASE("kInvalidPolygon: an edge folding back along the previous one") {
    CHECK(test::errorOf(comap::makeArea(Polygon{test::point<Scalar>(0, 0), test::point<Scalar>(2, 0), test::point<Scalar>(1, 0),
                                                test::point<Scalar>(1, 1)})) == comap::Error::kInvalidPolygon);
  }
  SUBCASE("kNonFiniteInput: a NaN or Inf vertex") {
    const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
    const Scalar inf = std::numeric_limits<Scalar>::infinity();
    CHECK(test::errorOf(comap::makeArea(Polygon{test::point<Scalar>(0, 0), test::point<Scalar>(1, 0),
                                                comap::Vector2<Scalar>(nan, Scalar(1))})) ==
          comap::Error::kNonFiniteInput);
    CHECK(test::errorOf(comap::makeArea(Polygon{test::point<Scalar>(0, 0), test::point<Scalar>(1, 0),
                                                comap::Vector2<Scalar>(Scalar(1), inf)})) ==
          comap::Error::kNonFiniteInput);
  }
  SUBCASE("collinear consecutive vertices that do not fold back are accepted") {
    const auto area = comap::makeArea(Polygon{test::point<Scalar>(0, 0), test::point<Scalar>(1, 0), test::point<Scalar>(2, 0),
                                              test::point<Scalar>(2, 2), test::point<Scalar>(0, 2)});
    REQUIRE(area);
    CHECK(area->surface() == Scalar(4));
  }
}

TEST_CASE_TEMPLATE("Area reports NaN inputs and invalid covariances", Scalar, float, double) {
  const comap::Area<Scalar> square = unitSquareArea<Scalar>();
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  const comap::Vector2<Scalar> bad_point(nan, Scalar(0.5));
  const comap::Matrix2<Scalar> covariance = matrix<Scalar>(0.01, 0, 0.01);
  CHECK_FALSE(square.contains(bad_point));
  CHECK(test::errorOf(square.signedDistance(bad_point)) == comap::Error::kNonFiniteInput);
  CHECK(test::errorOf(square.nearestBoundaryPoint(bad_point)) == comap::Error::kNonFiniteInput);
  CHECK(test::errorOf(square.nearestBoundaryPointMahalanobis(bad_point, covariance)) == comap::Error::kNonFiniteInput);
  CHECK(test::errorOf(square.check(bad_point, covariance)) == comap::Error::kNonFiniteInput);
  CHECK(test::errorOf(square.constrain(bad_point, covariance)) == comap::Error::kNonFiniteInput);
  const comap::Vector2<Scalar> good = test::point<Scalar>(1.5, 0.5);
  CHECK(test::errorOf(square.check(good, matrix<Scalar>(0.01, nan, 0.01))) == comap::Error::kNonFiniteInput);
  CHECK(test::errorOf(square.check(good, matrix<Scalar>(0, 0, 0))) == comap::Error::kInvalidCovariance);
  CHECK(test::errorOf(square.check(good, matrix<Scalar>(0.01, 0, -0.01))) == comap::Error::kInvalidCovariance);
  CHECK(test::errorOf(square.constrain(good, matrix<Scalar>(0.01, 0.01, 0.01))) == comap::Error::kInvalidCovariance);
  CHECK(test::errorOf(square.nearestBoundaryPointMahalanobis(good, -covariance)) == comap::Error::kInvalidCovariance);
}

TEST_CASE_TEMPLATE("Area handles tiny covariances without underflow", Scalar, float, double) {
  // sigma 1e-9 m: Mahalanobis distances of 1e8 and a constrained estimate exactly on the edge.
  const comap::Area<Scalar> square = unitSquareArea<Scalar>();
  const comap::Matrix2<Scalar> covariance = matrix<Scalar>(1e-18, 0, 1e-18);
  const auto report = square.check(test::point<Scalar>(1.1, 0.5), covariance);
  REQUIRE(report);
  CHECK(report->signed_mahalanobis == doctest::Approx(1e8).epsilon(1e-4));
  CHECK(report->probability_outside == Scalar(1));
  const auto constrained = square.constrain(test::point<Scalar>(1.1, 0.5), covariance);
  REQUIRE(constrained);
  CHECK(test::near(constrained->p_map, test::point<Scalar>(1, 0.5), Scalar(1e-6)));
}

TEST_CASE_TEMPLATE("SharedMap reports the study landmark 107 outside its 2.40 m square and constrains it on request",
                   Scalar, float, double) {
  const double tol = sizeof(Scalar) >= 8 ? 1e-6 : 1e-3;
  comap::SharedMap<Scalar> map = studyExperiment1<Scalar>();
  comap::SharedMapOptions<Scalar> options;

  SUBCASE("no area: nothing checked, nothing changed") {
    map.solve(options);
    const auto& landmark = unknownById(map, 107);
    CHECK(test::errorOf(landmark.area_check) == comap::Error::kEmptyInput);
    CHECK_FALSE(landmark.constrained);
    CHECK(landmark.p_map.x() == doctest::Approx(-0.17).epsilon(tol));
    CHECK(landmark.unconstrained_p_map == landmark.p_map);
    CHECK(landmark.unconstrained_covariance == landmark.covariance);
  }

  auto square = comap::makeArea<Scalar>({test::point<Scalar>(0, 0), test::point<Scalar>(2.4, 0), test::point<Scalar>(2.4, 2.4),
                                         test::point<Scalar>(0, 2.4)});
  REQUIRE(square);
  options.area = *square;
  map.solve(options);
  const auto reported = unknownById(map, 107);
  const comap::Matrix2<Scalar> c = reported.covariance;
  REQUIRE(reported.area_check);
  const double expected_mahalanobis = 0.17 / std::sqrt(double(c(0, 0)));  // nearest: edge x = 0
  CAPTURE(expected_mahalanobis);

  SUBCASE("kReport: 107 is outside by 0.17 m, with its Mahalanobis distance and probability") {
    CHECK(reported.area_check->outside);
    CHECK(reported.area_check->signed_distance == doctest::Approx(0.17).epsilon(tol));
    CHECK(reported.area_check->signed_mahalanobis == doctest::Approx(expected_mahalanobis).epsilon(tol));
    CHECK(reported.area_check->probability_outside ==
          doctest::Approx(standardNormalCdf(expected_mahalanobis)).epsilon(tol));
    CHECK(reported.area_check->probability_outside > Scalar(0.5));
    CHECK_FALSE(reported.constrained);
    CHECK(reported.p_map.x() == doctest::Approx(-0.17).epsilon(tol));
    CHECK(reported.p_map.y() == doctest::Approx(0.94).epsilon(tol));
    // 114 is outside too, 0.09 m beyond x = 2.40; 84 at (1.08, 0.92) is inside, 0.92 from y = 0.
    const auto& landmark_114 = unknownById(map, 114);
    REQUIRE(landmark_114.area_check);
    CHECK(landmark_114.area_check->outside);
    CHECK(landmark_114.area_check->signed_distance == doctest::Approx(0.09).epsilon(tol));
    const auto& landmark_84 = unknownById(map, 84);
    REQUIRE(landmark_84.area_check);
    CHECK_FALSE(landmark_84.area_check->outside);
    CHECK(landmark_84.area_check->signed_distance == doctest::Approx(-0.92).epsilon(tol));
  }

  SUBCASE("kConstrain: 107 lands on x = 0, its x variance collapsed, the original kept") {
    options.area_policy = comap::AreaPolicy::kConstrain;
    map.solve(options);
    const auto& landmark = unknownById(map, 107);
    CHECK(landmark.constrained);
    REQUIRE(landmark.area_check);
    CHECK(landmark.area_check->outside);  // the check describes the original estimate
    CHECK(landmark.area_check->signed_distance == doctest::Approx(0.17).epsilon(tol));
    CHECK(std::abs(landmark.p_map.x()) <= Scalar(tol));
    // On x = 0: y = m_y + C_xy / C_xx * 0.17 (the conditional mean), C' = C - C e_x e_x^T C / C_xx.
    CHECK(landmark.p_map.y() == doctest::Approx(0.94 + 0.17 * double(c(0, 1)) / double(c(0, 0))).epsilon(tol));
    CHECK(landmark.covariance(0, 0) < c(0, 0));
    CHECK(std::abs(landmark.covariance(0, 0)) <= Scalar(tol) * c(0, 0));
    CHECK(landmark.covariance(1, 1) ==
          doctest::Approx(double(c(1, 1)) - double(c(0, 1)) * double(c(0, 1)) / double(c(0, 0))).epsilon(tol));
    CHECK(landmark.unconstrained_p_map == reported.p_map);
    CHECK(landmark.unconstrained_covariance == reported.covariance);
    CHECK(unknownById(map, 114).constrained);
    CHECK(std::abs(unknownById(map, 114).p_map.x() - Scalar(2.4)) <= Scalar(tol));
    CHECK_FALSE(unknownById(map, 84).constrained);
    CHECK(unknownById(map, 84).p_map == unknownById(map, 84).unconstrained_p_map);
  }
}
}
