/// @file
/// Route planning among the known walls: the shortest path that keeps a clearance from every wall
/// (a robot's radius plus a margin, grown with its position sigma), exact (straight legs tangent
/// to arcs round the wall ends), as map-frame waypoints and as the robot-frame moves of a walk.
#pragma once

#include <comap/core/geometry.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/result.hpp>
#include <comap/core/robot_moves.hpp>
#include <comap/core/types.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <optional>
#include <queue>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace comap {

/// Options of planRoute(); the defaults are a NAO's (0.31 m deep, 0.28 m wide: a 0.21 m circle).
template <typename Scalar> struct RouteOptions {
  Scalar robot_radius = Scalar(0.21);     ///< the circle round the robot's footprint [m], > 0
  Scalar margin = Scalar(0.05);           ///< kept beyond the radius [m], >= 0
  Scalar sigma_multiplier = Scalar(2);    ///< k: the clearance grows by k sigma of the position, >= 0
  /// The walked polyline (Route::waypoints) replaces each arc by tangents to it, at most this far
  /// outside it [m], > 0.
  Scalar arc_tolerance = Scalar(0.01);
  Scalar landmark_distance = Scalar(0.5);  ///< landmarkGoals() stands this far from a landmark [m]
};

/// Why planRoute() gave no route: the error (kNoRoute, or the input's) and a sentence naming the
/// cause (which wall, how far, which clearance).
struct RouteError {
  Error error = Error::kNoRoute;
  std::string reason;
};

/// The reason, or the error's description when there is none.
inline std::string toString(const RouteError& error) { return error.reason.empty() ? toString(error.error) : error.reason; }

/// Where a route goes: the first point within stop_distance of `point` that sees it (no wall
/// between), and the heading to end at.
template <typename Scalar> struct RouteGoal {
  Vector2<Scalar> point = Vector2<Scalar>::Zero();  ///< map frame [m]
  Scalar stop_distance = Scalar(0);  ///< stop this far from point [m], >= 0; 0: at the point itself
  /// The final heading [rad, map]; empty: facing `point` when the route stops short of it,
  /// otherwise the heading of the last leg (the start's when there is none).
  std::optional<Scalar> heading;
};

/// @brief A goal at @p point itself, with an optional final heading.
template <typename Scalar> RouteGoal<Scalar> pointGoal(const Vector2<Scalar>& point, std::optional<Scalar> heading = {}) {
  return {point, Scalar(0), heading};
}

/// @brief A goal beside another robot at @p point, facing it: stopping at 2 robot_radius + margin
/// (the two footprints and the margin between them), where it is in sight.
template <typename Scalar> RouteGoal<Scalar> robotGoal(const Vector2<Scalar>& point, const RouteOptions<Scalar>& options = {}) {
  return {point, Scalar(2) * options.robot_radius + options.margin, std::nullopt};
}

/// @brief Where to stand to look at a landmark at @p mark: on a wall it is stuck on (within
/// @p on_wall [m]; the nearest first, and of walls as near one it lies along rather than at the
/// end of, as a mark at a partition's foot on the floor wall), the points
/// options.landmark_distance out along that wall's normal on each side, facing the mark, that are
/// inside @p area (when not empty) and see the mark (no other wall between); the next wall's when
/// the first gives none. A mark on no wall: a goal options.landmark_distance short of it, facing it.
/// planRoute() of several goals takes the shortest route to any.
/// @return the goals; none when every wall the mark is on leaves no such point
template <typename Scalar>
std::vector<RouteGoal<Scalar>> landmarkGoals(const std::vector<Segment2<Scalar>>& walls, const Polygon2<Scalar>& area,
                                             const Vector2<Scalar>& mark, const RouteOptions<Scalar>& options = {},
                                             Scalar on_wall = Scalar(0.02)) {
  struct Candidate {
    const Segment2<Scalar>* wall;
    Scalar distance;
    bool at_end;
  };
  std::vector<Candidate> candidates;
  for (const auto& wall : walls) {
    const Scalar d = distanceToSegment(mark, wall);
    if (d > on_wall || !((wall.b - wall.a).norm() > Scalar(0))) continue;
    const Vector2<Scalar> foot = closestPointOnSegment(mark, wall);
    candidates.push_back({&wall, d, (foot - wall.a).norm() <= on_wall || (foot - wall.b).norm() <= on_wall});
  }
  if (candidates.empty()) return {{mark, options.landmark_distance, std::nullopt}};
  std::stable_sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) {
    return x.distance < y.distance - Scalar(1e-6) || (std::abs(x.distance - y.distance) <= Scalar(1e-6) && !x.at_end && y.at_end);
  });
  for (const Candidate& candidate : candidates) {
    const Segment2<Scalar>& on = *candidate.wall;
    const Vector2<Scalar> axis = (on.b - on.a).normalized();
    const Vector2<Scalar> normal(-axis.y(), axis.x());
    const Vector2<Scalar> on_face = closestPointOnSegment(mark, on);
    std::vector<RouteGoal<Scalar>> goals;
    for (const Scalar side : {Scalar(1), Scalar(-1)}) {
      const Vector2<Scalar> stand = on_face + side * options.landmark_distance * normal;
      if (!area.empty() && !pointInPolygon(stand, area)) continue;
      bool seen = true;
      for (const auto& wall : walls) {
        if (distanceToSegment(on_face, wall) <= on_wall) continue;  // the walls the mark is on
        if (segmentsIntersect(Segment2<Scalar>{stand, on_face}, wall)) seen = false;
      }
      if (!seen) continue;
      const Vector2<Scalar> look = on_face - stand;
      goals.push_back({stand, Scalar(0), std::atan2(look.y(), look.x())});
    }
    if (!goals.empty()) return goals;
  }
  return {};
}

/// @brief The square of walls round a robot of radius @p radius at @p pose (its sides along the
/// robot's axes, radius from its centre): another robot as an obstacle, the route keeping its
/// clearance from the square, so at least clearance from the robot's circle.
template <typename Scalar> std::vector<Segment2<Scalar>> robotFootprint(const Pose2<Scalar>& pose, Scalar radius) {
  std::vector<Vector2<Scalar>> corners;
  for (const auto& corner : {Vector2<Scalar>(radius, radius), Vector2<Scalar>(-radius, radius), Vector2<Scalar>(-radius, -radius),
                             Vector2<Scalar>(radius, -radius)}) {
    corners.push_back(pose * corner);
  }
  return {{corners[0], corners[1]}, {corners[1], corners[2]}, {corners[2], corners[3]}, {corners[3], corners[0]}};
}

/// One piece of a route: a straight leg, or an arc of `radius` round `centre` (a wall's end).
template <typename Scalar> struct RoutePiece {
  Vector2<Scalar> from = Vector2<Scalar>::Zero();
  Vector2<Scalar> to = Vector2<Scalar>::Zero();
  bool is_arc = false;
  Vector2<Scalar> centre = Vector2<Scalar>::Zero();  ///< arc only
  Scalar radius = Scalar(0);                          ///< arc only: the clearance
  bool counter_clockwise = true;                      ///< arc only: the way it turns
  Scalar length = Scalar(0);                          ///< [m]; an arc's is radius * its angle
};

/// A planned route, map frame.
template <typename Scalar> struct Route {
  Pose2<Scalar> start;        ///< where the robot is
  Pose2<Scalar> end;          ///< where the route leaves it, at the goal's heading
  Scalar clearance = Scalar(0);  ///< kept from every wall [m]: radius + margin + k sigma
  Scalar length = Scalar(0);  ///< of the exact path (the pieces) [m]
  std::vector<RoutePiece<Scalar>> pieces;  ///< the exact path: legs tangent to arcs
  /// The path to walk, after `start`: the legs' corners, each arc replaced by segments tangent to
  /// it (at most arc_tolerance outside it), ending at end's position.
  std::vector<Vector2<Scalar>> waypoints;
  std::vector<RobotMove<Scalar>> moves;  ///< movesAlong(start, waypoints, end.heading): ALMotion.moveTo's
};

namespace detail {
/// The larger eigenvalue of a symmetric 2x2 matrix [[a, b], [b, c]]: (a + c) / 2 +
/// sqrt(((a - c) / 2)^2 + b^2), and at least 0.
template <typename Scalar> Scalar largestEigenvalue(const Matrix2<Scalar>& m) {
  const Scalar half_sum = (m(0, 0) + m(1, 1)) / Scalar(2), half_difference = (m(0, 0) - m(1, 1)) / Scalar(2);
  return std::max(Scalar(0), half_sum + std::hypot(half_difference, m(0, 1)));
}
/// The smaller one: (a + c) / 2 - sqrt(((a - c) / 2)^2 + b^2).
template <typename Scalar> Scalar smallestEigenvalue(const Matrix2<Scalar>& m) {
  const Scalar half_sum = (m(0, 0) + m(1, 1)) / Scalar(2), half_difference = (m(0, 0) - m(1, 1)) / Scalar(2);
  return half_sum - std::hypot(half_difference, m(0, 1));
}
}  // namespace detail

/// @brief The clearance [m] planRoute() keeps: robot_radius + margin + k sqrt(lambda_max(Sigma)),
/// Sigma the 2x2 position covariance (its largest standard deviation, in the worst direction).
template <typename Scalar>
Scalar routeClearance(const RouteOptions<Scalar>& options, const Matrix2<Scalar>& position_covariance = Matrix2<Scalar>::Zero()) {
  return options.robot_radius + options.margin + options.sigma_multiplier * std::sqrt(detail::largestEigenvalue(position_covariance));
}

namespace detail {

/// The walls, recentred on the start, and the clearance tests of planRoute() (in double).
struct RouteWorld {
  struct Box {
    double min_x, min_y, max_x, max_y;
  };
  std::vector<Segment2<double>> walls;
  std::vector<Box> boxes;
  double r = 0.0;    ///< clearance
  double eps = 0.0;  ///< tolerance of the clearance tests (rounding)

  void add(const Segment2<double>& wall) {
    for (const auto& w : walls) {
      if ((w.a == wall.a && w.b == wall.b) || (w.a == wall.b && w.b == wall.a)) return;
    }
    walls.push_back(wall);
    boxes.push_back({std::min(wall.a.x(), wall.b.x()), std::min(wall.a.y(), wall.b.y()), std::max(wall.a.x(), wall.b.x()),
                     std::max(wall.a.y(), wall.b.y())});
  }

  /// The nearest wall to @p p: its index and distance (-1, +inf without walls).
  std::pair<int, double> nearest(const Eigen::Vector2d& p) const {
    std::pair<int, double> best{-1, std::numeric_limits<double>::infinity()};
    for (std::size_t k = 0; k < walls.size(); ++k) {
      const double d = distanceToSegment(p, walls[k]);
      if (d < best.second) best = {static_cast<int>(k), d};
    }
    return best;
  }

  bool freePoint(const Eigen::Vector2d& p) const { return nearest(p).second >= r - eps; }

  /// Whether no wall stands between @p p and @p goal (walls through the goal itself excepted).
  bool sees(const Eigen::Vector2d& p, const Eigen::Vector2d& goal) const {
    for (const Segment2<double>& wall : walls) {
      if (distanceToSegment(goal, wall) <= eps) continue;
      if (segmentsIntersect(Segment2<double>{p, goal}, wall)) return false;
    }
    return true;
  }

  /// Whether the segment p-q keeps the clearance from every wall: the segment-to-segment distance,
  /// 0 when they cross, else the least of the four end-to-segment distances.
  bool freeSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& q) const {
    const double limit = r - eps;
    const Box box{std::min(p.x(), q.x()) - r, std::min(p.y(), q.y()) - r, std::max(p.x(), q.x()) + r, std::max(p.y(), q.y()) + r};
    const Segment2<double> leg{p, q};
    for (std::size_t k = 0; k < walls.size(); ++k) {
      const Box& w = boxes[k];
      if (w.max_x < box.min_x || w.min_x > box.max_x || w.max_y < box.min_y || w.min_y > box.max_y) continue;
      const Segment2<double>& wall = walls[k];
      if (segmentsIntersect(leg, wall)) return false;
      if (distanceToSegment(p, wall) < limit || distanceToSegment(q, wall) < limit || distanceToSegment(wall.a, leg) < limit ||
          distanceToSegment(wall.b, leg) < limit) {
        return false;
      }
    }
    return true;
  }

  /// Whether the arc round @p centre of radius r from angle @p begin, turning by @p sweep (signed,
  /// > 0 counter-clockwise), keeps the clearance from the walls @p nearby (the indices of those
  /// nearer the centre than 2 r; the others cannot come within r of it): per wall, the distance is least at an arc end,
  /// where the arc meets the wall, or where it points at the wall's ends or at the foot of the
  /// centre on the wall's line (the stationary points of the distance), so those are tested.
  bool freeArc(const Eigen::Vector2d& centre, double begin, double sweep, const std::vector<int>& nearby) const {
    const double limit = r - eps;
    const double span = std::abs(sweep);
    const auto onArc = [&](double angle) {
      double d = sweep >= 0.0 ? angle - begin : begin - angle;
      d = std::fmod(d, 2.0 * M_PI);
      if (d < 0.0) d += 2.0 * M_PI;
      return d <= span + 1e-12;
    };
    const auto point = [&](double angle) { return Eigen::Vector2d(centre + r * Eigen::Vector2d(std::cos(angle), std::sin(angle))); };
    const Eigen::Vector2d first = point(begin), last = point(begin + sweep);
    for (const int k : nearby) {
      const Segment2<double>& wall = walls[static_cast<std::size_t>(k)];
      if (distanceToSegment(first, wall) < limit || distanceToSegment(last, wall) < limit) return false;
      const auto test = [&](const Eigen::Vector2d& direction) {
        if (!(direction.squaredNorm() > 0.0)) return true;
        const double angle = std::atan2(direction.y(), direction.x());
        return !onArc(angle) || distanceToSegment(point(angle), wall) >= limit;
      };
      if (!test(wall.a - centre) || !test(wall.b - centre)) return false;
      const Eigen::Vector2d axis = wall.b - wall.a;
      const Eigen::Vector2d foot = closestPointOnSegment(centre, Segment2<double>{wall.a, wall.b});
      Eigen::Vector2d normal = foot - centre;
      if (!(normal.squaredNorm() > 1e-24 * r * r)) normal = Eigen::Vector2d(-axis.y(), axis.x());
      if (!test(normal) || !test(-normal)) return false;
      // Where the circle crosses the wall: |a + t (b - a) - centre| = r.
      const double aa = axis.squaredNorm();
      if (aa > 0.0) {
        const Eigen::Vector2d m = wall.a - centre;
        const double bb = m.dot(axis), cc = m.squaredNorm() - r * r;
        const double disc = bb * bb - aa * cc;
        if (disc >= 0.0) {
          for (const double sign : {-1.0, 1.0}) {
            const double t = (-bb + sign * std::sqrt(disc)) / aa;
            if (t < 0.0 || t > 1.0) continue;
            const Eigen::Vector2d hit = wall.a + t * axis - centre;
            if (onArc(std::atan2(hit.y(), hit.x()))) return false;
          }
        }
      }
    }
    return true;
  }
};

/// Flags per key of planRoute()'s search: an array for up to 4 Mi keys, a hash map beyond (the
/// keys grow with the square of the wall ends; the search touches few of them).
class RouteKeyFlags {
 public:
  explicit RouteKeyFlags(std::int64_t count) {
    if (count <= (std::int64_t(1) << 22)) flat_.assign(static_cast<std::size_t>(std::max<std::int64_t>(count, 0)), 0);
    else sparse_.reserve(1 << 14);
    use_flat_ = count <= (std::int64_t(1) << 22);
  }
  std::uint8_t get(std::int64_t key) const {
    if (use_flat_) return flat_[static_cast<std::size_t>(key)];
    const auto at = sparse_.find(key);
    return at == sparse_.end() ? std::uint8_t(0) : at->second;
  }
  void set(std::int64_t key, std::uint8_t value) {
    if (use_flat_) flat_[static_cast<std::size_t>(key)] = value;
    else sparse_[key] = value;
  }

 private:
  bool use_flat_ = true;
  std::vector<std::uint8_t> flat_;
  std::unordered_map<std::int64_t, std::uint8_t> sparse_;
};

/// @brief The line tangent to two circles (centre, signed radius s: > 0 passes it turning
/// counter-clockwise, < 0 clockwise, 0 a point), leaving the first towards the second:
/// p_i = c_i + s_i n with n . (c2 - c1) = s1 - s2 and the direction (-n_y, n_x) along c2 - c1.
inline bool routeTangent(const Eigen::Vector2d& c1, double s1, const Eigen::Vector2d& c2, double s2, Eigen::Vector2d& p1,
                         Eigen::Vector2d& p2) {
  const Eigen::Vector2d w = c2 - c1;
  const double length = w.norm();
  if (!(length > 0.0)) return false;
  // |k| = 1 is a point on the circle (a start or goal at the clearance): rounding may push it past
  const double k = std::clamp((s1 - s2) / length, -1.0, 1.0);
  if (std::abs(s1 - s2) > length * (1.0 + 1e-9)) return false;
  const Eigen::Vector2d u = w / length, v(-u.y(), u.x());
  const double h = std::sqrt(std::max(0.0, 1.0 - k * k));
  // The direction (-n_y, n_x) must point along w: with n = k u - h v it is k v + h u.
  const Eigen::Vector2d n = k * u - h * v;
  p1 = c1 + s1 * n;
  p2 = c2 + s2 * n;
  return true;
}

/// Angle of @p p about @p centre.
inline double angleAbout(const Eigen::Vector2d& centre, const Eigen::Vector2d& p) {
  return std::atan2(p.y() - centre.y(), p.x() - centre.x());
}

/// The signed turn from @p from to @p to going the @p orientation way (> 0 counter-clockwise), in
/// [0, 2 pi) times the orientation's sign; a turn within 1e-9 of a full circle is none.
inline double arcSweep(double from, double to, int orientation) {
  double d = orientation > 0 ? to - from : from - to;
  d = std::fmod(d, 2.0 * M_PI);
  if (d < 0.0) d += 2.0 * M_PI;
  if (d > 2.0 * M_PI - 1e-9) d = 0.0;
  return orientation > 0 ? d : -d;
}

/// The parameters [t_in, t_out] of the part of the segment p-q inside the disc (g, radius), or none.
inline std::optional<std::pair<double, double>> segmentInDisc(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& g,
                                                              double radius) {
  if (!(radius > 0.0)) return std::nullopt;
  const Eigen::Vector2d d = q - p, m = p - g;
  const double a = d.squaredNorm(), b = m.dot(d), c = m.squaredNorm() - radius * radius;
  if (!(a > 0.0)) {
    if (c <= 0.0) return std::make_pair(0.0, 0.0);
    return std::nullopt;
  }
  const double disc = b * b - a * c;
  if (disc < 0.0) return std::nullopt;
  const double root = std::sqrt(disc);
  const double t_in = std::max(0.0, (-b - root) / a), t_out = std::min(1.0, (-b + root) / a);
  if (t_in > t_out) return std::nullopt;
  return std::make_pair(t_in, t_out);
}

/// The first angle of the arc (centre, r, begin, signed sweep) inside the disc (g, radius), as the
/// signed sweep to it, or none.
inline std::optional<double> arcEntersDisc(const Eigen::Vector2d& centre, double r, double begin, double sweep, const Eigen::Vector2d& g,
                                           double radius) {
  if (!(radius > 0.0) || sweep == 0.0) return std::nullopt;
  const Eigen::Vector2d w = g - centre;
  const double d = w.norm();
  if (!(d > 0.0) || d > r + radius || d < std::abs(r - radius)) return std::nullopt;
  const double along = (d * d + r * r - radius * radius) / (2.0 * d * r);
  const double half = std::acos(std::clamp(along, -1.0, 1.0));
  const double base = std::atan2(w.y(), w.x());
  std::optional<double> first;
  for (const double angle : {base - half, base + half}) {
    const double to = arcSweep(begin, angle, sweep > 0.0 ? 1 : -1);
    if (std::abs(to) <= std::abs(sweep) && (!first || std::abs(to) < std::abs(*first))) first = to;
  }
  return first;
}

inline std::string routeNumber(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.3f", value);
  return text;
}

inline std::string routeWallText(const Segment2<double>& wall, const Eigen::Vector2d& origin) {
  return "(" + routeNumber(wall.a.x() + origin.x()) + ", " + routeNumber(wall.a.y() + origin.y()) + ")-(" +
         routeNumber(wall.b.x() + origin.x()) + ", " + routeNumber(wall.b.y() + origin.y()) + ")";
}

}  // namespace detail

/// @brief The shortest route from @p start to @p goal that keeps routeClearance(options,
/// position_covariance) from every wall and from the edges of @p area (when not empty), and stays
/// inside it: A* (Euclidean heuristic, edges checked when taken) over the tangent graph of the
/// circles of that radius round the wall ends (legs tangent to two circles or from the start,
/// arcs along a circle; Latombe 1991, "Robot Motion Planning", ch. 4; the shortest path among
/// discs is made of such pieces). The path is exact: every leg and arc is checked against every
/// wall by its exact distance (no sampling). A goal with stop_distance > 0 is reached at the first
/// point of a leg within that distance of its point that sees it (no wall between): where the leg
/// enters the goal's circle, or crosses the edge of a wall's shadow inside it (the ray from the goal
/// through a wall's end, beyond it), and the same on an arc. That is the shortest route unless the
/// best way into sight is a leg that meets a shadow's edge across open floor (not along the tangent
/// graph): then a route is found, not always the shortest. Computed in double about the start (float far from
/// the origin keeps its precision). Walls are segments of no thickness: draw a thick wall by its
/// faces (as the study's dividing wall), a polygon by its edges.
/// @return the route, or a RouteError: kNonFiniteInput, kInvalidDistance (radius <= 0, margin,
/// stop distance or arc tolerance < 0 or 0), kInvalidCovariance (not symmetric positive
/// semi-definite), kNoRoute (the robot or the goal within the clearance of a wall, either outside
/// the area, or the goal walled off), each with a reason naming the wall. Other robots are not
/// obstacles unless given as walls (robotFootprint()).
template <typename Scalar>
Result<Route<Scalar>, RouteError> planRoute(const std::vector<Segment2<Scalar>>& walls, const Polygon2<Scalar>& area,
                                            const Pose2<Scalar>& start, const RouteGoal<Scalar>& goal,
                                            const RouteOptions<Scalar>& options = {},
                                            const Matrix2<Scalar>& position_covariance = Matrix2<Scalar>::Zero()) {
  static_assert(comap::detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  using V = Eigen::Vector2d;
  const auto finite = [](double value) { return std::isfinite(value); };
  const auto fail = [](Error error, std::string reason) { return RouteError{error, std::move(reason)}; };
  // -- input checks
  for (const auto& wall : walls) {
    if (!wall.a.allFinite() || !wall.b.allFinite()) return fail(Error::kNonFiniteInput, "a wall end is not finite");
  }
  for (const auto& vertex : area) {
    if (!vertex.allFinite()) return fail(Error::kNonFiniteInput, "an area vertex is not finite");
  }
  if (!finite(start.x) || !finite(start.y) || !finite(start.heading)) return fail(Error::kNonFiniteInput, "the start pose is not finite");
  if (!goal.point.allFinite() || !finite(goal.stop_distance) || (goal.heading && !finite(*goal.heading))) {
    return fail(Error::kNonFiniteInput, "the goal is not finite");
  }
  if (!finite(options.robot_radius) || !finite(options.margin) || !finite(options.sigma_multiplier) || !finite(options.arc_tolerance)) {
    return fail(Error::kNonFiniteInput, "a route option is not finite");
  }
  if (!(options.robot_radius > Scalar(0))) return fail(Error::kInvalidDistance, "the robot radius must be > 0");
  if (!(options.margin >= Scalar(0)) || !(options.sigma_multiplier >= Scalar(0))) {
    return fail(Error::kInvalidDistance, "the margin and the sigma multiplier must be >= 0");
  }
  if (!(options.arc_tolerance > Scalar(0))) return fail(Error::kInvalidDistance, "the arc tolerance must be > 0");
  if (!(goal.stop_distance >= Scalar(0))) return fail(Error::kInvalidDistance, "the goal's stop distance must be >= 0");
  if (!position_covariance.allFinite()) return fail(Error::kNonFiniteInput, "the position covariance is not finite");
  {
    const Eigen::Matrix2d& sigma = position_covariance.template cast<double>();  // a copy for float only
    const double asymmetry = std::abs(sigma(0, 1) - sigma(1, 0));
    if (asymmetry > 1e-9 * (std::abs(sigma(0, 0)) + std::abs(sigma(1, 1)) + 1e-300) ||
        detail::smallestEigenvalue(sigma) < -1e-12 * (sigma.norm() + 1e-300)) {
      return fail(Error::kInvalidCovariance, "the position covariance is not symmetric positive semi-definite");
    }
  }

  // -- the world about the start, in double
  const V origin(static_cast<double>(start.x), static_cast<double>(start.y));
  const auto local = [&](const Vector2<Scalar>& p) { return V(p.template cast<double>() - origin); };
  detail::RouteWorld world;
  world.r = static_cast<double>(routeClearance(options, position_covariance));
  double extent = 1.0;
  for (const auto& wall : walls) {
    world.add({local(wall.a), local(wall.b)});
    extent = std::max({extent, world.walls.back().a.cwiseAbs().maxCoeff(), world.walls.back().b.cwiseAbs().maxCoeff()});
  }
  Polygon2<double> local_area;
  for (const auto& vertex : area) local_area.push_back(local(vertex));
  for (const auto& edge : edgesOf(local_area)) world.add(edge);
  world.eps = 1e-9 * (extent + world.r);
  const double r = world.r;
  const V goal_point = local(goal.point);
  const double stop = static_cast<double>(goal.stop_distance);
  const V start_point = V::Zero();
  const std::string clearance_text = detail::routeNumber(r) + " m";

  if (!local_area.empty() && !pointInPolygon(start_point, local_area, world.eps)) {
    return fail(Error::kNoRoute, "the robot is outside the area");
  }
  if (const auto near = world.nearest(start_point); near.second < r - world.eps) {
    return fail(Error::kNoRoute, "the robot is " + detail::routeNumber(near.second) + " m from the wall " +
                                     detail::routeWallText(world.walls[near.first], origin) + ", within the clearance " + clearance_text);
  }
  if (stop == 0.0) {
    if (!local_area.empty() && !pointInPolygon(goal_point, local_area, world.eps)) {
      return fail(Error::kNoRoute, "the goal is outside the area");
    }
    if (const auto near = world.nearest(goal_point); near.second < r - world.eps) {
      return fail(Error::kNoRoute, "the goal is " + detail::routeNumber(near.second) + " m from the wall " +
                                       detail::routeWallText(world.walls[near.first], origin) + ", within the clearance " + clearance_text);
    }
  }

  // -- the circles (distinct wall ends) and the points a route may end at
  // A circle's tangent points must lie on the far side of the walls that end at its centre
  // ((x - c) . (q - c) <= 0 for each such wall's other end q): elsewhere the wall itself is nearer
  // than r. That side spans at most pi, so an arc along it turns by at most pi.
  std::vector<V> circles;
  std::vector<std::vector<V>> incident;   // per circle: unit vectors along the walls that end there
  for (const auto& wall : world.walls) {
    for (const bool first_end : {true, false}) {
      const V& end = first_end ? wall.a : wall.b;
      const V& other = first_end ? wall.b : wall.a;
      auto at = std::find(circles.begin(), circles.end(), end);
      if (at == circles.end()) {
        circles.push_back(end);
        incident.emplace_back();
        at = circles.end() - 1;
      }
      if ((other - end).norm() > 0.0) incident[static_cast<std::size_t>(at - circles.begin())].push_back((other - end).normalized());
    }
  }
  // Per circle, found when an arc on it is first checked: the walls nearer its centre than 2 r
  // (no other comes within r of the arc).
  std::vector<std::vector<int>> nearby(circles.size());
  std::vector<std::uint8_t> nearby_found(circles.size(), 0);
  const auto nearbyWalls = [&](int circle) -> const std::vector<int>& {
    const std::size_t c = static_cast<std::size_t>(circle);
    if (!nearby_found[c]) {
      for (std::size_t k = 0; k < world.walls.size(); ++k) {
        if (distanceToSegment(circles[c], world.walls[k]) < 2.0 * r) nearby[c].push_back(static_cast<int>(k));
      }
      nearby_found[c] = 1;
    }
    return nearby[c];
  };
  const auto farSide = [&](int circle, const V& point) {
    const V offset = point - circles[static_cast<std::size_t>(circle)];
    for (const V& along : incident[static_cast<std::size_t>(circle)]) {
      if (offset.dot(along) > 1e-9 * r) return false;
    }
    return true;
  };
  const int n = static_cast<int>(circles.size());
  std::vector<V> targets = {goal_point};
  if (stop > 0.0) {
    // Where the goal's circle meets the edge of the free space (the circles and the walls' sides,
    // offset by the clearance): a route may have to end at one of them.
    const auto keep = [&](const V& p) {
      if (world.freePoint(p) && (local_area.empty() || pointInPolygon(p, local_area, world.eps))) targets.push_back(p);
    };
    for (const V& c : circles) {
      const V w = c - goal_point;
      const double d = w.norm();
      if (!(d > 0.0) || d > r + stop || d < std::abs(r - stop)) continue;
      const double along = std::clamp((d * d + stop * stop - r * r) / (2.0 * d * stop), -1.0, 1.0);
      const double base = std::atan2(w.y(), w.x()), half = std::acos(along);
      for (const double angle : {base - half, base + half}) keep(goal_point + stop * V(std::cos(angle), std::sin(angle)));
    }
    for (const auto& wall : world.walls) {
      const V axis = wall.b - wall.a;
      if (!(axis.norm() > 0.0)) continue;
      const V normal = V(-axis.y(), axis.x()).normalized();
      for (const double side : {-1.0, 1.0}) {
        const V a = wall.a + side * r * normal;
        const V m = a - goal_point;
        const double aa = axis.squaredNorm(), bb = m.dot(axis), cc = m.squaredNorm() - stop * stop;
        const double disc = bb * bb - aa * cc;
        if (disc < 0.0) continue;
        for (const double sign : {-1.0, 1.0}) {
          const double t = (-bb + sign * std::sqrt(disc)) / aa;
          if (t >= 0.0 && t <= 1.0) keep(a + t * axis);
        }
      }
    }
  }

  // -- A* over the tangent graph. A node is a leg arriving on circle j turning one way (or at the
  // end); its key (from circle i or the start, turning, to circle j, turning) fixes the leg, so
  // the leg's check is shared by every way of reaching it; the arc before it depends on the node
  // it comes from and is checked with it.
  struct Node {
    int parent = -1;     ///< the node the arc starts from; -1: the leg starts at the start
    int circle = -1;     ///< arrival circle; -1: a route end
    int orientation = 0;
    V departure = V::Zero();
    V arrival = V::Zero();
    double sweep = 0.0;  ///< the arc on the parent's circle, from its arrival to the departure
    bool ends_on_arc = false;  ///< an end reached on the arc: `arrival` is on it, no leg
    double g = 0.0;
    std::int64_t key = -1;
  };
  std::vector<Node> nodes;
  nodes.reserve(4096);
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  // Per leg key: whether its leg was checked (1), found free (2), its node closed (4); in an array
  // while there are at most 4 Mi keys (some 500 walls), in a hash map beyond.
  const std::int64_t key_count = static_cast<std::int64_t>(n + 1) * 2 * n * 2;
  detail::RouteKeyFlags flags(key_count);
  std::vector<std::vector<int>> expanded_on(static_cast<std::size_t>(2 * n));  // per circle and turn
  const auto heuristic = [&](const V& p) { return std::max(0.0, (p - goal_point).norm() - stop); };

  // The first point of the leg p-q within `stop` of the goal that sees it, as its parameter: where
  // the leg enters the goal's circle, or later where it crosses the shadow's edge of a wall end
  // (the ray from the goal through that end, beyond it).
  const auto firstInSight = [&](const V& p, const V& q) -> std::optional<double> {
    if (!(stop > 0.0)) return std::nullopt;  // a point goal: reached at the leg's end
    const auto inside = detail::segmentInDisc(p, q, goal_point, stop * (1.0 + 1e-12) + 1e-12);  // a target on the circle is in
    if (!inside) return std::nullopt;
    const double epsilon = 1e-9;
    if (world.sees(p + inside->first * (q - p), goal_point)) return inside->first;
    std::vector<double> crossings;
    const V d = q - p;
    for (const V& end : circles) {
      const V away = end - goal_point;  // the shadow's edge: end + s away, s >= 0
      const double denominator = d.x() * away.y() - d.y() * away.x();
      if (std::abs(denominator) < 1e-300) continue;
      const V w = end - p;
      const double t = (w.x() * away.y() - w.y() * away.x()) / denominator;
      const double along = (w.x() * d.y() - w.y() * d.x()) / denominator;
      if (t > inside->first && t <= inside->second && along >= 0.0) crossings.push_back(t);
    }
    std::sort(crossings.begin(), crossings.end());
    for (const double t : crossings) {
      const double after = std::min(inside->second, t + epsilon);
      if (world.sees(p + after * d, goal_point)) return after;
    }
    return std::nullopt;
  };

  // The same on an arc (centre, begin angle, signed sweep), as the signed turn to that point: where
  // it enters the goal's circle, or crosses a shadow's edge inside it.
  const auto firstInSightOnArc = [&](const V& centre, double begin, double sweep) -> std::optional<double> {
    if (!(stop > 0.0) || sweep == 0.0 || (centre - goal_point).norm() > stop + r) return std::nullopt;
    const int turning = sweep > 0.0 ? 1 : -1;
    const auto at = [&](double turn) { return V(centre + r * V(std::cos(begin + turn), std::sin(begin + turn))); };
    const auto inDisc = [&](double turn) { return (at(turn) - goal_point).norm() <= stop * (1.0 + 1e-12) + 1e-12; };
    std::vector<double> turns;
    if (inDisc(0.0)) turns.push_back(0.0);
    if (const auto entry = detail::arcEntersDisc(centre, r, begin, sweep, goal_point, stop)) turns.push_back(*entry);
    for (const V& end : circles) {  // the ray end + s (end - goal), s >= 0, meets the circle
      const V away = end - goal_point;
      const double aa = away.squaredNorm();
      if (!(aa > 0.0)) continue;
      const V m = end - centre;
      const double bb = m.dot(away), cc = m.squaredNorm() - r * r, disc = bb * bb - aa * cc;
      if (disc < 0.0) continue;
      for (const double sign : {-1.0, 1.0}) {
        const double along = (-bb + sign * std::sqrt(disc)) / aa;
        if (along < 0.0) continue;
        const V hit = m + along * away;
        const double turn = detail::arcSweep(begin, std::atan2(hit.y(), hit.x()), turning);
        if (std::abs(turn) <= std::abs(sweep)) turns.push_back(turn);
      }
    }
    std::sort(turns.begin(), turns.end(), [](double x, double y) { return std::abs(x) < std::abs(y); });
    for (const double turn : turns) {
      const double after = turning * std::min(std::abs(sweep), std::abs(turn) + 1e-9);
      if (inDisc(after) && world.sees(at(after), goal_point)) return after;
    }
    return std::nullopt;
  };

  // Push the node: the arc on the parent's circle to `departure`, then the leg to `arrival`,
  // cut short where it first comes within `stop` of the goal.
  const auto push = [&](int parent, const V& departure, const V& arrival, int circle, int orientation, std::int64_t key, bool to_target) {
    Node node;
    node.parent = parent;
    node.circle = circle;
    node.orientation = orientation;
    node.departure = departure;
    node.arrival = arrival;
    node.key = key;
    double g = 0.0;
    if (parent >= 0) {
      const Node& from = nodes[static_cast<std::size_t>(parent)];
      const V& centre = circles[static_cast<std::size_t>(from.circle)];
      // expand() passed only departures within a half turn of the arrival, the way it turns
      const V a = from.arrival - centre, x = departure - centre;
      node.sweep = incident[static_cast<std::size_t>(from.circle)].empty()  // a bare point: any turn
                       ? detail::arcSweep(std::atan2(a.y(), a.x()), std::atan2(x.y(), x.x()), from.orientation)
                       : from.orientation * std::atan2(std::max(0.0, from.orientation * (a.x() * x.y() - a.y() * x.x())), a.dot(x));
      g = from.g;
      const double begin = stop > 0.0 ? std::atan2(a.y(), a.x()) : 0.0;
      if (const auto entry = firstInSightOnArc(centre, begin, node.sweep)) {  // the route ends there, on the arc
        node.sweep = *entry;
        node.arrival = centre + r * V(std::cos(begin + *entry), std::sin(begin + *entry));
        node.departure = node.arrival;
        node.ends_on_arc = true;
        node.circle = -1;
        node.key = -1;
        node.g = g + r * std::abs(*entry);
        nodes.push_back(node);
        open.push({node.g, static_cast<int>(nodes.size()) - 1});
        return;
      }
      g += r * std::abs(node.sweep);
    }
    if (const auto t = firstInSight(departure, arrival)) {
      node.arrival = departure + *t * (arrival - departure);
      node.circle = -1;
      node.key = -1;
    } else if (to_target) {
      if (stop > 0.0 || !(arrival == goal_point)) return;  // not the goal
      node.circle = -1;
      node.key = -1;
    }
    node.g = g + (node.arrival - departure).norm();
    nodes.push_back(node);
    open.push({node.g + (node.circle < 0 ? 0.0 : heuristic(node.arrival)), static_cast<int>(nodes.size()) - 1});
  };

  // Expand: every leg from the node's circle (or the start) to every circle and target.
  const auto expand = [&](int index) {
    const bool at_start = index < 0;
    const int from_circle = at_start ? n : nodes[static_cast<std::size_t>(index)].circle;
    const int from_orientation = at_start ? 1 : nodes[static_cast<std::size_t>(index)].orientation;
    const V c1 = at_start ? start_point : circles[static_cast<std::size_t>(from_circle)];
    const double s1 = at_start ? 0.0 : from_orientation * r;
    const std::int64_t from_key = (static_cast<std::int64_t>(from_circle) * 2 + (from_orientation > 0 ? 1 : 0)) * n;
    // On a circle: the departure must be on the far side of its walls, and at most a half turn
    // on from the arrival the way the route turns (the far side spans at most pi).
    const V arrival = at_start ? V::Zero() : V(nodes[static_cast<std::size_t>(index)].arrival - c1);
    const auto departs = [&](const V& p) {
      if (at_start) return true;
      if (incident[static_cast<std::size_t>(from_circle)].empty()) return true;  // a bare point: any turn
      const V x = p - c1;
      return from_orientation * (arrival.x() * x.y() - arrival.y() * x.x()) >= -1e-12 * r * r && farSide(from_circle, p);
    };
    V p1, p2;
    for (int j = 0; j < n; ++j) {
      if (j == from_circle) continue;
      const V w = circles[static_cast<std::size_t>(j)] - c1;
      for (const int orientation : {1, -1}) {
        if (!at_start && orientation == from_orientation && !incident[static_cast<std::size_t>(from_circle)].empty()) {
          // The outer tangent leaves and meets both circles at the radial o (w_y, -w_x) / |w|:
          // tested before it is worked out (most fail), scaled by |w|.
          const V x = orientation * V(w.y(), -w.x());
          const double scale = std::abs(w.x()) + std::abs(w.y());
          if (from_orientation * (arrival.x() * x.y() - arrival.y() * x.x()) < -1e-12 * r * scale) continue;
          bool far = true;
          for (const V& along : incident[static_cast<std::size_t>(from_circle)]) far = far && x.dot(along) <= 1e-9 * scale;
          for (const V& along : incident[static_cast<std::size_t>(j)]) far = far && x.dot(along) <= 1e-9 * scale;
          if (!far) continue;
        }
        if (!detail::routeTangent(c1, s1, circles[static_cast<std::size_t>(j)], orientation * r, p1, p2)) continue;
        if (!farSide(j, p2) || !departs(p1)) continue;
        const std::int64_t key = (from_key + j) * 2 + (orientation > 0 ? 1 : 0);
        const std::uint8_t known = flags.get(key);
        if ((known & 4) || known == 1) continue;  // closed, or its leg is blocked
        push(index, p1, p2, j, orientation, key, false);
      }
    }
    for (const V& target : targets) {
      if (detail::routeTangent(c1, s1, target, 0.0, p1, p2) && departs(p1)) push(index, p1, p2, -1, 0, -1, true);
    }
  };

  std::optional<int> found;
  if ((goal_point - start_point).norm() <= stop && world.sees(start_point, goal_point)) {
    found = -1;  // already there
  } else {
    expand(-1);
  }
  while (!found && !open.empty()) {
    const int index = open.top().second;
    open.pop();
    const Node node = nodes[static_cast<std::size_t>(index)];
    if (node.key >= 0 && (flags.get(node.key) & 4)) continue;
    if (node.parent >= 0) {
      const Node& from = nodes[static_cast<std::size_t>(node.parent)];
      const V& centre = circles[static_cast<std::size_t>(from.circle)];
      if (!world.freeArc(centre, detail::angleAbout(centre, from.arrival), node.sweep, nearbyWalls(from.circle))) continue;
    }
    if (!node.ends_on_arc) {
      if (node.key >= 0) {
        std::uint8_t known = flags.get(node.key);
        if (!(known & 1)) {
          known = static_cast<std::uint8_t>(1 | (world.freeSegment(node.departure, node.arrival) ? 2 : 0));
          flags.set(node.key, known);
        }
        if (!(known & 2)) continue;
      } else if (!world.freeSegment(node.departure, node.arrival)) {
        continue;
      }
    }
    if (node.circle < 0) {
      const bool inside = local_area.empty() || pointInPolygon(node.arrival, local_area, world.eps);
      if (inside && (stop == 0.0 || world.sees(node.arrival, goal_point))) found = index;
      continue;
    }
    flags.set(node.key, static_cast<std::uint8_t>(flags.get(node.key) | 4));
    // An arrival that an earlier one on the same circle, turning the same way, reaches along a
    // free arc at no more cost adds nothing: every departure it has, the earlier one has too.
    std::vector<int>& expanded = expanded_on[static_cast<std::size_t>(node.circle) * 2 + (node.orientation > 0 ? 1 : 0)];
    const V& centre = circles[static_cast<std::size_t>(node.circle)];
    const bool bounded = !incident[static_cast<std::size_t>(node.circle)].empty();
    const bool dominated = bounded && std::any_of(expanded.begin(), expanded.end(), [&](int earlier) {
      const Node& other = nodes[static_cast<std::size_t>(earlier)];
      const V a = other.arrival - centre, b = node.arrival - centre;
      const double turn = node.orientation * (a.x() * b.y() - a.y() * b.x());
      if (turn < 0.0) return false;
      const double sweep = node.orientation * std::atan2(turn, a.dot(b));
      return other.g + r * std::abs(sweep) <= node.g + 1e-12 && world.freeArc(centre, std::atan2(a.y(), a.x()), sweep, nearbyWalls(node.circle));
    });
    if (dominated) continue;
    expanded.push_back(index);
    expand(index);
  }
  if (!found) {
    return fail(Error::kNoRoute, stop > 0.0 ? "no route comes within " + detail::routeNumber(stop) + " m of the goal: walled off for the clearance " + clearance_text
                                            : "the goal is walled off for the clearance " + clearance_text);
  }

  // -- the route: pieces from the end back to the start, then the walked polyline and the moves
  Route<Scalar> route;
  route.start = start;
  route.clearance = static_cast<Scalar>(r);
  const auto mapPoint = [&](const V& p) { return Vector2<Scalar>((p + origin).template cast<Scalar>()); };
  std::vector<RoutePiece<Scalar>> reversed;
  double length = 0.0;
  V end_point = start_point, end_direction(std::cos(double(start.heading)), std::sin(double(start.heading)));
  bool first = true;
  for (int index = *found; index >= 0; index = nodes[static_cast<std::size_t>(index)].parent) {
    const Node& node = nodes[static_cast<std::size_t>(index)];
    if (!node.ends_on_arc && (node.arrival - node.departure).norm() > 0.0) {
      RoutePiece<Scalar> leg;
      leg.from = mapPoint(node.departure);
      leg.to = mapPoint(node.arrival);
      leg.length = static_cast<Scalar>((node.arrival - node.departure).norm());
      length += (node.arrival - node.departure).norm();
      if (first) end_direction = (node.arrival - node.departure).normalized();
      first = false;
      reversed.push_back(leg);
    }
    if (index == *found) end_point = node.arrival;
    if (node.parent >= 0 && node.sweep != 0.0) {
      const Node& from = nodes[static_cast<std::size_t>(node.parent)];
      const V& centre = circles[static_cast<std::size_t>(from.circle)];
      RoutePiece<Scalar> arc;
      arc.from = mapPoint(from.arrival);
      arc.to = mapPoint(node.departure);
      arc.is_arc = true;
      arc.centre = mapPoint(centre);
      arc.radius = static_cast<Scalar>(r);
      arc.counter_clockwise = node.sweep > 0.0;
      arc.length = static_cast<Scalar>(r * std::abs(node.sweep));
      length += r * std::abs(node.sweep);
      if (first) {
        const V radial = (node.departure - centre).normalized();
        end_direction = node.sweep > 0.0 ? V(-radial.y(), radial.x()) : V(radial.y(), -radial.x());
      }
      first = false;
      reversed.push_back(arc);
    }
  }
  route.pieces.assign(reversed.rbegin(), reversed.rend());
  route.length = static_cast<Scalar>(length);
  double heading = std::atan2(end_direction.y(), end_direction.x());
  if (goal.heading) {
    heading = static_cast<double>(*goal.heading);
  } else if (stop > 0.0 && (goal_point - end_point).norm() > 0.0) {
    heading = detail::angleAbout(end_point, goal_point);
  }
  route.end = {static_cast<Scalar>(end_point.x() + origin.x()), static_cast<Scalar>(end_point.y() + origin.y()),
               wrapAngle(static_cast<Scalar>(heading))};

  // The walked polyline: an arc of angle A becomes m = ceil(A / step) tangents, step =
  // 2 acos(r / (r + tolerance)), their corners at r / cos(A / 2m) from the centre.
  const double tolerance = static_cast<double>(options.arc_tolerance);
  const double step = 2.0 * std::acos(r / (r + tolerance));
  std::vector<V> corners;
  for (std::size_t k = 0; k < route.pieces.size(); ++k) {
    const RoutePiece<Scalar>& piece = route.pieces[k];
    const bool last = k + 1 == route.pieces.size();
    if (!piece.is_arc) {
      if (last || !route.pieces[k + 1].is_arc) corners.push_back(local(piece.to));
      continue;
    }
    const V centre = local(piece.centre);
    const double begin = detail::angleAbout(centre, local(piece.from));
    const double angle = static_cast<double>(piece.length) / r;
    const int m = std::max(1, static_cast<int>(std::ceil(angle / step - 1e-12)));
    const double delta = angle / m, sign = piece.counter_clockwise ? 1.0 : -1.0;
    for (int i = 0; i < m; ++i) {
      const double a = begin + sign * (i + 0.5) * delta;
      corners.push_back(centre + (r / std::cos(delta / 2.0)) * V(std::cos(a), std::sin(a)));
    }
    if (last) corners.push_back(local(piece.to));
  }
  for (const V& corner : corners) route.waypoints.push_back(mapPoint(corner));
  if (!route.waypoints.empty()) route.waypoints.back() = route.end.translation();
  route.moves = movesAlong(start, route.waypoints, route.end.heading);
  return route;
}

/// @brief The shortest of planRoute()'s routes to each of @p goals (landmarkGoals(): either side
/// of a wall).
/// @return that route, or kEmptyInput (no goal), or the one goal's error, or kNoRoute naming each
/// goal's reason
template <typename Scalar>
Result<Route<Scalar>, RouteError> planRoute(const std::vector<Segment2<Scalar>>& walls, const Polygon2<Scalar>& area,
                                            const Pose2<Scalar>& start, const std::vector<RouteGoal<Scalar>>& goals,
                                            const RouteOptions<Scalar>& options = {},
                                            const Matrix2<Scalar>& position_covariance = Matrix2<Scalar>::Zero()) {
  if (goals.empty()) return RouteError{Error::kEmptyInput, "no goal to route to"};
  std::optional<Route<Scalar>> best;
  std::optional<RouteError> failure;
  for (const RouteGoal<Scalar>& goal : goals) {
    auto route = planRoute(walls, area, start, goal, options, position_covariance);
    if (!route) {
      if (route.error().error != Error::kNoRoute) return route.error();
      if (!failure) failure = route.error();
      else failure->reason += "; " + route.error().reason;
      continue;
    }
    if (!best || route->length < best->length) best = std::move(*route);
  }
  if (best) return std::move(*best);
  return *failure;
}

}  // namespace comap
