/// @file
/// Oracles for the route planner's tests, written apart from it: a route's clearance by the
/// intersection of its arcs with each wall's stadium (not by the planner's distance minimization),
/// and any-angle A* (Theta*, Nash et al. 2007) on a fine grid, whose path keeps the clearance by
/// exact segment distances: an upper bound on the shortest route (route_grid_oracle.cpp, compiled
/// optimized and without the sanitizers: on a 2 cm grid it is most of the route tests' time).
#pragma once

#include <comap/core/geometry.hpp>
#include <comap/map/route_planner.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <queue>
#include <utility>
#include <vector>

namespace comap::test {

/// Distance between two closed segments: 0 when they cross, else the least end-to-segment distance.
inline double segmentDistance(const Segment2<double>& s, const Segment2<double>& t) {
  if (segmentsIntersect(s, t)) return 0.0;
  return std::min({distanceToSegment(s.a, t), distanceToSegment(s.b, t), distanceToSegment(t.a, s), distanceToSegment(t.b, s)});
}

/// Whether angle @p a lies on the arc from @p begin turning by @p sweep (signed).
inline bool angleOnArc(double a, double begin, double sweep) {
  double d = sweep >= 0.0 ? a - begin : begin - a;
  d = std::fmod(d, 2.0 * M_PI);
  if (d < 0.0) d += 2.0 * M_PI;
  return d <= std::abs(sweep);
}

/// @brief Whether the arc (centre, radius, begin, signed sweep) enters the open stadium of
/// @p wall (the points closer than @p clearance to it): an arc end inside it, or the arc's circle
/// crossing the stadium's boundary (its two sides and two end caps) on the arc at a point that is
/// not a tangency.
inline bool arcEntersStadium(const Eigen::Vector2d& centre, double radius, double begin, double sweep, const Segment2<double>& wall,
                             double clearance) {
  const auto at = [&](double a) { return Eigen::Vector2d(centre + radius * Eigen::Vector2d(std::cos(a), std::sin(a))); };
  if (distanceToSegment(at(begin), wall) < clearance || distanceToSegment(at(begin + sweep), wall) < clearance) return true;
  std::vector<double> crossings;
  // The caps: circles of radius `clearance` round the wall's ends.
  for (const Eigen::Vector2d& end : {wall.a, wall.b}) {
    const Eigen::Vector2d w = end - centre;
    const double d = w.norm();
    if (d >= radius + clearance || d <= std::abs(radius - clearance) || d == 0.0) continue;
    const double half = std::acos((d * d + radius * radius - clearance * clearance) / (2.0 * d * radius));
    for (const double sign : {-1.0, 1.0}) crossings.push_back(std::atan2(w.y(), w.x()) + sign * half);
  }
  // The sides: the wall moved by +-clearance along its normal.
  const Eigen::Vector2d axis = wall.b - wall.a;
  if (axis.norm() > 0.0) {
    const Eigen::Vector2d normal = Eigen::Vector2d(-axis.y(), axis.x()).normalized();
    for (const double side : {-1.0, 1.0}) {
      const Eigen::Vector2d a = wall.a + side * clearance * normal - centre;
      const double qa = axis.squaredNorm(), qb = a.dot(axis), qc = a.squaredNorm() - radius * radius;
      const double disc = qb * qb - qa * qc;
      if (disc <= 0.0) continue;  // none, or a tangency
      for (const double sign : {-1.0, 1.0}) {
        const double t = (-qb + sign * std::sqrt(disc)) / qa;
        if (t > 0.0 && t < 1.0) {
          const Eigen::Vector2d p = a + t * axis;
          crossings.push_back(std::atan2(p.y(), p.x()));
        }
      }
    }
  }
  for (const double a : crossings) {
    if (!angleOnArc(a, begin, sweep)) continue;
    // a crossing, not a touch: a point just beside it on the arc is inside
    for (const double step : {-1e-7, 1e-7}) {
      const double b = a + step;
      if (angleOnArc(b, begin, sweep) && distanceToSegment(at(b), wall) < clearance) return true;
    }
  }
  return false;
}

/// The least distance from @p route's legs to the walls, and whether an arc enters a wall's
/// stadium of radius @p clearance.
struct RouteClearanceCheck {
  double leg_distance = std::numeric_limits<double>::infinity();
  bool arc_enters = false;
};

template <typename Scalar>
RouteClearanceCheck checkRouteClearance(const Route<Scalar>& route, const std::vector<Segment2<double>>& walls, double clearance) {
  RouteClearanceCheck check;
  for (const auto& piece : route.pieces) {
    const Eigen::Vector2d from = piece.from.template cast<double>(), to = piece.to.template cast<double>();
    if (!piece.is_arc) {
      for (const auto& wall : walls) check.leg_distance = std::min(check.leg_distance, segmentDistance({from, to}, wall));
      continue;
    }
    const Eigen::Vector2d centre = piece.centre.template cast<double>();
    const double radius = static_cast<double>(piece.radius);
    const double begin = std::atan2(from.y() - centre.y(), from.x() - centre.x());
    const double sweep = (piece.counter_clockwise ? 1.0 : -1.0) * static_cast<double>(piece.length) / radius;
    for (const auto& wall : walls) check.arc_enters = check.arc_enters || arcEntersStadium(centre, radius, begin, sweep, wall, clearance);
  }
  return check;
}

/// @brief Theta* on a grid of @p cell [m] over @p low..@p high: a node is free when its point is
/// at least @p clearance from every wall, a move (to a neighbour of 8, or straight from the
/// parent's parent when that segment is free) when the segment is; start and goal join the
/// nearest free nodes they see; the path found is then shortened by joining each of its vertices
/// to the farthest later one in free sight. @return the path length, or none.
std::optional<double> thetaStarLength(const std::vector<Segment2<double>>& walls, const Eigen::Vector2d& low,
                                             const Eigen::Vector2d& high, double cell, double clearance,
                                             const Eigen::Vector2d& start, const Eigen::Vector2d& goal);

}  // namespace comap::test
