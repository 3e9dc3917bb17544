// Route planning across a room of 100 wall segments, corner to corner (issue target: under 1 ms), and in the
// study's room. A route that is not found, or comes nearer a wall than the clearance, is an
// error, not a time.
#include <comap/map/route_planner.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace {

using Walls = std::vector<comap::Segment2<double>>;

/// A 12 m square (4 walls) and 96 free-standing walls of 0.6 m inside it, placed by a fixed seed
/// at least 0.6 m from each other and from the outer walls (wider than a NAO's 2 x 0.26 m, so every
/// gap is passable), none within 0.8 m of the corners (0.5, 0.5) and (11.5, 11.5) the route joins.
Walls scatteredRoom() {
  Walls walls = {{{0, 0}, {12, 0}}, {{12, 0}, {12, 12}}, {{12, 12}, {0, 12}}, {{0, 12}, {0, 0}}};
  std::mt19937 rng(100);
  std::uniform_real_distribution<double> where(0.9, 11.1), turn(-M_PI, M_PI);
  const auto apart = [](const comap::Segment2<double>& s, const comap::Segment2<double>& t) {
    return !comap::segmentsIntersect(s, t) && comap::distanceToSegment(s.a, t) >= 0.6 && comap::distanceToSegment(s.b, t) >= 0.6 &&
           comap::distanceToSegment(t.a, s) >= 0.6 && comap::distanceToSegment(t.b, s) >= 0.6;
  };
  while (walls.size() < 100) {
    const Eigen::Vector2d centre(where(rng), where(rng));
    const double a = turn(rng);
    const Eigen::Vector2d half = 0.3 * Eigen::Vector2d(std::cos(a), std::sin(a));
    const comap::Segment2<double> wall{centre - half, centre + half};
    bool ok = comap::distanceToSegment(Eigen::Vector2d(0.5, 0.5), wall) > 0.8 &&
              comap::distanceToSegment(Eigen::Vector2d(11.5, 11.5), wall) > 0.8;
    for (const auto& other : walls) ok = ok && apart(wall, other);
    if (ok) walls.push_back(wall);
  }
  return walls;
}

/// An office floor of 12 x 8 m in 100 wall segments: two rows of 6 offices (2 x 3.5 m) either side
/// of a 1 m corridor, each office's front wall with a 0.9 m door, a desk (a 0.8 x 1.6 m island of 4
/// segments) and a 1 m shelf, two benches in the corridor; from the far corner of the first office
/// to the far corner of the last one across the corridor.
Walls officeFloor() {
  Walls walls = {{{0, 0}, {12, 0}}, {{12, 0}, {12, 8}}, {{12, 8}, {0, 8}}, {{0, 8}, {0, 0}}};
  for (const double y0 : {0.0, 4.5}) {  // the rows: offices y 0..3.5 and y 4.5..8, the corridor between
    const double front = y0 == 0.0 ? 3.5 : 4.5;
    for (int k = 0; k < 6; ++k) {
      const double x0 = 2.0 * k, x1 = x0 + 2.0;
      if (k > 0) walls.push_back({{x0, y0}, {x0, y0 + 3.5}});  // the partition on its left
      walls.push_back({{x0, front}, {x0 + 0.5, front}});       // the front wall, the door 0.5..1.4
      walls.push_back({{x0 + 1.4, front}, {x1, front}});
      const Eigen::Vector2d desk(x0 + 0.6, y0 + 1.0);  // a desk island 0.8 x 1.6
      walls.push_back({desk, desk + Eigen::Vector2d(0.8, 0)});
      walls.push_back({desk + Eigen::Vector2d(0.8, 0), desk + Eigen::Vector2d(0.8, 1.6)});
      walls.push_back({desk + Eigen::Vector2d(0.8, 1.6), desk + Eigen::Vector2d(0, 1.6)});
      walls.push_back({desk + Eigen::Vector2d(0, 1.6), desk});
      const double shelf = y0 == 0.0 ? y0 + 2.0 : y0 + 0.5;  // along the right partition, 0.35 m off it
      walls.push_back({{x1 - 0.35, shelf}, {x1 - 0.35, shelf + 1.0}});
    }
  }
  walls.push_back({{3.0, 3.8}, {3.6, 3.8}});  // benches, 0.3 m off the corridor's walls
  walls.push_back({{8.0, 4.2}, {8.6, 4.2}});
  return walls;
}

Walls studyRoom() {
  return {{{0, 0}, {2.4, 0}},       {{2.4, 0}, {2.4, 2.4}},       {{2.4, 2.4}, {0, 2.4}},      {{0, 2.4}, {0, 0}},
          {{1.16, 0}, {1.16, 1.0}}, {{1.16, 1.0}, {1.23, 1.0}}, {{1.23, 1.0}, {1.23, 0}}};
}

/// Whether every leg of @p route keeps @p clearance from every wall (exact segment distances).
bool legsClear(const comap::Route<double>& route, const Walls& walls, double clearance) {
  for (const auto& piece : route.pieces) {
    if (piece.is_arc) continue;
    const comap::Segment2<double> leg{piece.from, piece.to};
    for (const auto& wall : walls) {
      const double d = comap::segmentsIntersect(leg, wall)
                           ? 0.0
                           : std::min({comap::distanceToSegment(leg.a, wall), comap::distanceToSegment(leg.b, wall),
                                       comap::distanceToSegment(wall.a, leg), comap::distanceToSegment(wall.b, leg)});
      if (d < clearance - 1e-9) return false;
    }
  }
  return true;
}

void runRoute(benchmark::State& state, const Walls& walls, const comap::Pose2<double>& start, const Eigen::Vector2d& goal) {
  const auto area = comap::areaFromWalls(walls);
  const auto route = comap::planRoute(walls, area, start, comap::pointGoal<double>(goal));
  if (!route) {
    state.SkipWithError(toString(route.error()).c_str());
    return;
  }
  if (!legsClear(*route, walls, static_cast<double>(route->clearance))) {
    state.SkipWithError("a leg comes nearer a wall than the clearance");
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(comap::planRoute(walls, area, start, comap::pointGoal<double>(goal)));
  state.counters["walls"] = static_cast<double>(walls.size());
  state.counters["pieces"] = static_cast<double>(route->pieces.size());
  state.counters["length_m"] = static_cast<double>(route->length);
  state.counters["straight_m"] = (goal - start.translation()).norm();
}

void BM_RouteScattered100Walls(benchmark::State& state) {
  runRoute(state, scatteredRoom(), comap::Pose2<double>{0.5, 0.5, 0.0}, {11.5, 11.5});
}

void BM_RouteOfficeFloor(benchmark::State& state) {
  runRoute(state, officeFloor(), comap::Pose2<double>{0.3, 0.3, 0.0}, {11.7, 7.7});
}

void BM_RouteStudyRoom(benchmark::State& state) {
  runRoute(state, studyRoom(), comap::Pose2<double>{0.75, 0.60, 1.57}, {1.80, 0.40});
}

BENCHMARK(BM_RouteScattered100Walls)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RouteOfficeFloor)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RouteStudyRoom)->Unit(benchmark::kMicrosecond);

}  // namespace
