// Theta* on a grid for the route tests (declared in route_oracles.hpp). Compiled on its own,
// optimized and without the sanitizers' instrumentation: it is the tests' oracle, not comap.
#include "support/route_oracles.hpp"

namespace comap::test {
namespace {

// Its own geometry, so that no comap template is instantiated here without the sanitizers.
double gridPointSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double length = d.squaredNorm();
  const double t = length > 0.0 ? std::clamp((p - a).dot(d) / length, 0.0, 1.0) : 0.0;
  return (p - (a + t * d)).norm();
}

double gridOrient(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

/// 0 when the segments cross (properly), else the least end-to-segment distance (a touch is 0 too).
double gridSegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Segment2<double>& wall) {
  const double d1 = gridOrient(wall.a, wall.b, p), d2 = gridOrient(wall.a, wall.b, q);
  const double d3 = gridOrient(p, q, wall.a), d4 = gridOrient(p, q, wall.b);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return 0.0;
  return std::min({gridPointSegment(p, wall.a, wall.b), gridPointSegment(q, wall.a, wall.b), gridPointSegment(wall.a, p, q),
                   gridPointSegment(wall.b, p, q)});
}

}  // namespace

std::optional<double> thetaStarLength(const std::vector<Segment2<double>>& walls, const Eigen::Vector2d& low,
                                             const Eigen::Vector2d& high, double cell, double clearance,
                                             const Eigen::Vector2d& start, const Eigen::Vector2d& goal) {
  // a wall whose box, grown by the clearance, misses the segment's box is farther than the clearance
  std::vector<Eigen::Vector4d> boxes;
  for (const auto& wall : walls) {
    boxes.emplace_back(std::min(wall.a.x(), wall.b.x()) - clearance, std::min(wall.a.y(), wall.b.y()) - clearance,
                       std::max(wall.a.x(), wall.b.x()) + clearance, std::max(wall.a.y(), wall.b.y()) + clearance);
  }
  const auto freeSegment = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const double x0 = std::min(a.x(), b.x()), x1 = std::max(a.x(), b.x()), y0 = std::min(a.y(), b.y()), y1 = std::max(a.y(), b.y());
    for (std::size_t k = 0; k < walls.size(); ++k) {
      const Eigen::Vector4d& box = boxes[k];
      if (x1 < box(0) || x0 > box(2) || y1 < box(1) || y0 > box(3)) continue;
      if (gridSegmentDistance(a, b, walls[k]) < clearance) return false;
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
    for (const auto& wall : walls) ok = ok && gridPointSegment(p, wall.a, wall.b) >= clearance;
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
    if (k == g) {
      // The path, shortened by joining each vertex to the farthest later one it sees (still free).
      std::vector<int> path = {g};
      while (path.back() != s) path.push_back(parent[static_cast<std::size_t>(path.back())]);
      std::reverse(path.begin(), path.end());
      double length = 0.0;
      for (std::size_t i = 0; i + 1 < path.size();) {
        std::size_t j = path.size() - 1;
        while (j > i + 1 && !freeSegment(point(path[i]), point(path[j]))) --j;
        length += (point(path[j]) - point(path[i])).norm();
        i = j;
      }
      return std::min(length, cost[static_cast<std::size_t>(g)]);
    }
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
