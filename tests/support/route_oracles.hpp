/// @file
/// Oracles for the route planner's tests, written apart from it: a route's clearance by the
/// intersection of its arcs with each wall's stadium (not by the planner's distance minimization),
/// and any-angle A* (Theta*, Nash et al. 2007) on a fine grid, whose path keeps the clearance by
/// exact segment distances: an upper bound on the shortest route.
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
/// nearest free nodes they see. @return the path length, or none.
inline std::optional<double> thetaStarLength(const std::vector<Segment2<double>>& walls, const Eigen::Vector2d& low,
                                             const Eigen::Vector2d& high, double cell, double clearance,
                                             const Eigen::Vector2d& start, const Eigen::Vector2d& goal) {
  const auto freeSegment = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    for (const auto& wall : walls) {
      if (segmentDistance({a, b}, wall) < clearance) return false;
    }
    return true;
  };
  const int nx = static_cast<int>(std::floor((high.x() - low.x()) / cell)) + 1;
  const int ny = static_cast<int>(std::floor((high.y() - low.y()) / cell)) + 1;
  const int count = nx * ny;
  const int s = count, g = count + 1;  // the start and goal nodes
  const auto point = [&](int k) -> Eigen::Vector2d {
    if (k == s) return start;
    if (k == g) return goal;
    return low + cell * Eigen::Vector2d(k % nx, k / nx);
  };
  std::vector<char> node_free(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) {
    const Eigen::Vector2d p = point(k);
    bool ok = true;
    for (const auto& wall : walls) ok = ok && distanceToSegment(p, wall) >= clearance;
    node_free[static_cast<std::size_t>(k)] = ok;
  }
  if (freeSegment(start, goal)) return (goal - start).norm();
  std::vector<double> cost(static_cast<std::size_t>(count + 2), std::numeric_limits<double>::infinity());
  std::vector<int> parent(static_cast<std::size_t>(count + 2), -1);
  std::vector<char> closed(static_cast<std::size_t>(count + 2), 0);
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  const auto h = [&](int k) { return (point(k) - goal).norm(); };
  cost[static_cast<std::size_t>(s)] = 0.0;
  parent[static_cast<std::size_t>(s)] = s;
  open.push({h(s), s});
  // The grid nodes that join the start and goal: those within 3 cells they see.
  const auto near = [&](const Eigen::Vector2d& p) {
    std::vector<int> nodes;
    const int cx = static_cast<int>(std::lround((p.x() - low.x()) / cell)), cy = static_cast<int>(std::lround((p.y() - low.y()) / cell));
    for (int dy = -3; dy <= 3; ++dy) {
      for (int dx = -3; dx <= 3; ++dx) {
        const int x = cx + dx, y = cy + dy;
        if (x < 0 || y < 0 || x >= nx || y >= ny || !node_free[static_cast<std::size_t>(y * nx + x)]) continue;
        if (freeSegment(p, point(y * nx + x))) nodes.push_back(y * nx + x);
      }
    }
    return nodes;
  };
  const std::vector<int> start_nodes = near(start), goal_nodes = near(goal);
  while (!open.empty()) {
    const int k = open.top().second;
    open.pop();
    if (closed[static_cast<std::size_t>(k)]) continue;
    closed[static_cast<std::size_t>(k)] = 1;
    if (k == g) return cost[static_cast<std::size_t>(g)];
    std::vector<int> next;
    if (k == s) {
      next = start_nodes;
    } else {
      const int x = k % nx, y = k / nx;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int u = x + dx, v = y + dy;
          if ((dx || dy) && u >= 0 && v >= 0 && u < nx && v < ny && node_free[static_cast<std::size_t>(v * nx + u)]) next.push_back(v * nx + u);
        }
      }
      if (std::find(goal_nodes.begin(), goal_nodes.end(), k) != goal_nodes.end()) next.push_back(g);
    }
    for (const int m : next) {
      if (closed[static_cast<std::size_t>(m)]) continue;
      const int grand = parent[static_cast<std::size_t>(k)];
      double c = 0.0;
      int via = -1;
      if (grand != k && freeSegment(point(grand), point(m))) {
        c = cost[static_cast<std::size_t>(grand)] + (point(m) - point(grand)).norm();
        via = grand;
      } else if (freeSegment(point(k), point(m))) {
        c = cost[static_cast<std::size_t>(k)] + (point(m) - point(k)).norm();
        via = k;
      } else {
        continue;
      }
      if (c < cost[static_cast<std::size_t>(m)]) {
        cost[static_cast<std::size_t>(m)] = c;
        parent[static_cast<std::size_t>(m)] = via;
        open.push({c + h(m), m});
      }
    }
  }
  return std::nullopt;
}

}  // namespace comap::test
