/// @file
/// Plane geometry of the mapped area: wall segments, the area's boundary polygon, and the tests
/// the simulator and the map need (segment crossing for occlusion, point in polygon, distances).
#pragma once

#include <comap/core/types.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace comap {

/// A straight wall or boundary piece from @p a to @p b in the map frame [m].
template <typename Scalar> struct Segment2 {
  Vector2<Scalar> a = Vector2<Scalar>::Zero();
  Vector2<Scalar> b = Vector2<Scalar>::Zero();
};

/// A simple polygon given by its vertices in order (either orientation), not repeating the first.
template <typename Scalar> using Polygon2 = std::vector<Vector2<Scalar>>;

/// @brief z of the 3-D cross product of plane vectors: u x v = u_x v_y - u_y v_x
/// (> 0 when v turns counter-clockwise from u).
template <typename Scalar> Scalar cross2(const Vector2<Scalar>& u, const Vector2<Scalar>& v) {
  return u.x() * v.y() - u.y() * v.x();
}

/// @brief The point of @p segment closest to @p point: a + clamp(t, 0, 1) (b - a),
/// t = (p - a).(b - a) / |b - a|^2 (a degenerate segment gives a).
template <typename Scalar>
Vector2<Scalar> closestPointOnSegment(const Vector2<Scalar>& point, const Segment2<Scalar>& segment) {
  const Vector2<Scalar> direction = segment.b - segment.a;
  const Scalar length_squared = direction.squaredNorm();
  if (!(length_squared > Scalar(0))) return segment.a;
  const Scalar t = std::clamp((point - segment.a).dot(direction) / length_squared, Scalar(0), Scalar(1));
  return segment.a + t * direction;
}

/// @brief Euclidean distance [m] from @p point to the nearest point of @p segment.
template <typename Scalar> Scalar distanceToSegment(const Vector2<Scalar>& point, const Segment2<Scalar>& segment) {
  return (point - closestPointOnSegment(point, segment)).norm();
}

/// @brief Whether two closed segments share a point: the orientation test (Cormen et al.,
/// "Introduction to Algorithms", 3rd ed., section 33.1): each segment's endpoints lie on opposite
/// sides of the other's line, or an endpoint lies on the other segment (touching and collinear
/// overlap count as crossing).
template <typename Scalar> bool segmentsIntersect(const Segment2<Scalar>& s, const Segment2<Scalar>& t) {
  const auto onSegment = [](const Vector2<Scalar>& p, const Vector2<Scalar>& a, const Vector2<Scalar>& b) {
    return std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) && std::min(a.y(), b.y()) <= p.y() &&
           p.y() <= std::max(a.y(), b.y());
  };
  const Scalar d1 = cross2<Scalar>(t.b - t.a, s.a - t.a);
  const Scalar d2 = cross2<Scalar>(t.b - t.a, s.b - t.a);
  const Scalar d3 = cross2<Scalar>(s.b - s.a, t.a - s.a);
  const Scalar d4 = cross2<Scalar>(s.b - s.a, t.b - s.a);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  if (d1 == Scalar(0) && onSegment(s.a, t.a, t.b)) return true;
  if (d2 == Scalar(0) && onSegment(s.b, t.a, t.b)) return true;
  if (d3 == Scalar(0) && onSegment(t.a, s.a, s.b)) return true;
  if (d4 == Scalar(0) && onSegment(t.b, s.a, s.b)) return true;
  return false;
}

/// @brief Signed area of a polygon by the shoelace formula: A = 1/2 sum_i (p_i x p_{i+1});
/// > 0 for counter-clockwise vertices, 0 for fewer than 3.
template <typename Scalar> Scalar signedArea(const Polygon2<Scalar>& polygon) {
  const std::size_t n = polygon.size();
  if (n < 3) return Scalar(0);
  Scalar twice_area = Scalar(0);
  for (std::size_t i = 0; i < n; ++i) twice_area += cross2<Scalar>(polygon[i], polygon[(i + 1) % n]);
  return twice_area / Scalar(2);
}

/// @brief The polygon's edges as segments, p_i -> p_{i+1}, the last closing on the first.
template <typename Scalar> std::vector<Segment2<Scalar>> edgesOf(const Polygon2<Scalar>& polygon) {
  std::vector<Segment2<Scalar>> edges;
  if (polygon.size() < 2) return edges;
  for (std::size_t i = 0; i < polygon.size(); ++i) edges.push_back({polygon[i], polygon[(i + 1) % polygon.size()]});
  return edges;
}

/// @brief Distance [m] from @p point to the polygon's boundary (the nearest edge), inside or out;
/// +infinity for an empty polygon.
template <typename Scalar> Scalar distanceToBoundary(const Vector2<Scalar>& point, const Polygon2<Scalar>& polygon) {
  if (polygon.size() == 1) return (point - polygon[0]).norm();
  Scalar nearest = std::numeric_limits<Scalar>::infinity();
  for (const auto& edge : edgesOf(polygon)) nearest = std::min(nearest, distanceToSegment(point, edge));
  return nearest;
}

/// @brief Whether @p point lies inside the simple polygon or on its boundary: on an edge (within
/// @p boundary_tolerance [m]) counts as inside; otherwise the even-odd rule (a ray towards +x
/// crosses the boundary an odd number of times; Shimrat 1962, Algorithm 112). False for fewer than
/// 3 vertices.
template <typename Scalar>
bool pointInPolygon(const Vector2<Scalar>& point, const Polygon2<Scalar>& polygon, Scalar boundary_tolerance = Scalar(0)) {
  const std::size_t n = polygon.size();
  if (n < 3) return false;
  bool inside = false;
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vector2<Scalar>& pi = polygon[i];
    const Vector2<Scalar>& pj = polygon[j];
    if (distanceToSegment(point, Segment2<Scalar>{pj, pi}) <= boundary_tolerance) return true;
    if ((pi.y() > point.y()) != (pj.y() > point.y())) {
      const Scalar x_cross = pj.x() + (point.y() - pj.y()) * (pi.x() - pj.x()) / (pi.y() - pj.y());
      if (point.x() < x_cross) inside = !inside;
    }
  }
  return inside;
}

/// @brief The area enclosed by walls: the largest closed loop (by |signedArea|) of walls joined end
/// to end, an end meeting the next wall's end within @p join_tolerance [m]. From each wall, in each
/// direction, the loop follows the first unused wall (in the given order) that starts where the
/// last one ended; walls whose ends touch no other wall's end (a dividing wall against the middle
/// of an outer wall) are never part of it. Vertices in loop order.
/// @return the loop's vertices, or an empty polygon when no loop of 3 or more walls closes
template <typename Scalar>
Polygon2<Scalar> areaFromWalls(const std::vector<Segment2<Scalar>>& walls, Scalar join_tolerance = Scalar(0.01)) {
  Polygon2<Scalar> best;
  Scalar best_area = Scalar(0);
  const std::size_t n = walls.size();
  for (std::size_t start = 0; start < n; ++start) {
    for (const bool forward : {true, false}) {
      std::vector<bool> used(n, false);
      used[start] = true;
      const Vector2<Scalar> origin = forward ? walls[start].a : walls[start].b;
      Vector2<Scalar> end = forward ? walls[start].b : walls[start].a;
      Polygon2<Scalar> loop = {origin};
      bool closed = false;
      for (;;) {
        if (loop.size() >= 3 && (end - origin).norm() <= join_tolerance) {
          closed = true;
          break;
        }
        std::size_t next = n;
        bool next_forward = true;
        for (std::size_t k = 0; k < n && next == n; ++k) {
          if (used[k]) continue;
          if ((walls[k].a - end).norm() <= join_tolerance) {
            next = k;
            next_forward = true;
          } else if ((walls[k].b - end).norm() <= join_tolerance) {
            next = k;
            next_forward = false;
          }
        }
        if (next == n) break;
        used[next] = true;
        loop.push_back(end);
        end = next_forward ? walls[next].b : walls[next].a;
      }
      if (!closed) continue;
      const Scalar area = std::abs(signedArea(loop));
      if (area > best_area) {
        best_area = area;
        best = loop;
      }
    }
  }
  return best;
}

}  // namespace comap
