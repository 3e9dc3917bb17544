/// @file
/// SVG picture of a planned route (comap::planRoute) in its room: area and walls, the clearance
/// band the robot's centre keeps out of, the exact route (legs and arcs round wall ends), the
/// walked polyline, the start and end poses, the other robots, landmarks, legend, title, grid and
/// scale bar.
#pragma once

#include <comap/core/geometry.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/result.hpp>
#include <comap/core/types.hpp>
#include <comap/io/file_output.hpp>
#include <comap/io/svg.hpp>
#include <comap/io/svg_map_plot.hpp>
#include <comap/io/svg_map_symbols.hpp>
#include <comap/map/route_planner.hpp>
#include <comap/map/scenario.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace comap::io {

/// @brief Everything the route picture draws, map frame [m]: the room (walls, area), known and
/// unknown landmarks (id, point), robots (name, pose; one colour each, in order), the name of the
/// robot that walks and its route (planRoute()'s, in double; its moves are not drawn).
struct RouteSvgScene {
  std::vector<Segment2<double>> walls;
  Polygon2<double> area;
  std::vector<std::pair<LandmarkId, Vector2<double>>> known, unknown;
  std::vector<ScenarioRobot<double>> robots;
  /// The robot of `robots` that walks: the route is drawn in its colour and its symbol stands at
  /// route->start (its own entry is not drawn again). A name no robot has: the route takes the
  /// next colour of the palette, robotColour(robots.size()).
  std::string walker;
  std::optional<Route<double>> route;  ///< empty: the room alone
};

/// Options of the route picture. Programmer errors (non-finite or out-of-range options) assert.
struct RouteSvgOptions {
  std::string title;                  ///< drawn above the plot when not empty
  double plot_size_px = 600.0;        ///< longer side of the plot when pixels_per_metre is 0
  double pixels_per_metre = 0.0;      ///< picture scale; 0: the plot's longer side is plot_size_px
  double margin_m = -1.0;             ///< around the content [m]; < 0: 8 % of the larger extent
  double route_width_px = 3.5;        ///< the exact route (legs and arcs), > 0
  double walked_width_px = 1.3;       ///< the walked polyline (dashed, dark, over the route), > 0
  double robot_scale = 1.0;           ///< robot symbol size, > 0 (1: the map's 9 px disc, 34 px arrow)
  bool clearance_band = true;         ///< the band within route->clearance of every wall and area edge
  bool walked = true;                 ///< the walked polyline (Route::waypoints after the start)
  bool labels = true;                 ///< landmark ids and robot names
  bool legend = true;
  bool scale_bar = true;
  bool grid = true;                   ///< light grid lines and axis ticks [m]
};

/// @brief @p route in double (its moves too), for RouteSvgScene::route.
template <typename Scalar> Route<double> routeInDouble(const Route<Scalar>& route) {
  Route<double> out;
  out.start = route.start.template cast<double>();
  out.end = route.end.template cast<double>();
  out.clearance = double(route.clearance);
  out.length = double(route.length);
  for (const RoutePiece<Scalar>& piece : route.pieces) {
    out.pieces.push_back({piece.from.template cast<double>(), piece.to.template cast<double>(), piece.is_arc,
                          piece.centre.template cast<double>(), double(piece.radius), piece.counter_clockwise,
                          double(piece.length)});
  }
  for (const Vector2<Scalar>& p : route.waypoints) out.waypoints.push_back(p.template cast<double>());
  for (const RobotMove<Scalar>& move : route.moves) out.moves.push_back({double(move.x), double(move.y), double(move.theta)});
  return out;
}

/// @brief The route picture's scene of @p scenario (walls, area, marks, robots) with @p walker's @p route.
template <typename Scalar>
RouteSvgScene routeSvgScene(const Scenario<Scalar>& scenario, const std::string& walker, const Route<Scalar>& route) {
  RouteSvgScene scene;
  for (const Segment2<Scalar>& wall : scenario.walls) {
    scene.walls.push_back({wall.a.template cast<double>(), wall.b.template cast<double>()});
  }
  for (const Vector2<Scalar>& vertex : scenario.area) scene.area.push_back(vertex.template cast<double>());
  for (const ScenarioMark<Scalar>& mark : scenario.known) scene.known.emplace_back(mark.id, mark.p_map.template cast<double>());
  for (const ScenarioMark<Scalar>& mark : scenario.unknown) scene.unknown.emplace_back(mark.id, mark.p_map.template cast<double>());
  for (const ScenarioRobot<Scalar>& robot : scenario.robots) {
    scene.robots.push_back({robot.name, robot.T_map_robot.template cast<double>()});
  }
  scene.walker = walker;
  scene.route = routeInDouble(route);
  return scene;
}

namespace detail {

inline const char* const kClearanceColour = "#ef9a9a";  ///< the clearance band (drawn at kClearanceOpacity)
inline constexpr double kClearanceOpacity = 0.45;
inline const char* const kWalkedColour = "#1b1b1b";     ///< the walked polyline, over the route
inline constexpr const char* kWalkedDash = "5 3";

/// The angle [rad, in [0, 2 pi)] an arc turns from @p from to @p to about @p centre, the @p counter_clockwise way.
inline double routeArcAngle(const Vector2<double>& centre, const Vector2<double>& from, const Vector2<double>& to,
                            bool counter_clockwise) {
  const double a0 = std::atan2(from.y() - centre.y(), from.x() - centre.x());
  const double a1 = std::atan2(to.y() - centre.y(), to.x() - centre.x());
  double d = std::fmod(counter_clockwise ? a1 - a0 : a0 - a1, 2.0 * pi<double>);
  if (d < 0.0) d += 2.0 * pi<double>;
  return d;
}

/// @p count + 1 points [m] evenly along an arc piece, from `from` to `to`.
inline std::vector<Vector2<double>> routeArcPoints(const RoutePiece<double>& arc, int count) {
  const double begin = std::atan2(arc.from.y() - arc.centre.y(), arc.from.x() - arc.centre.x());
  const double angle = routeArcAngle(arc.centre, arc.from, arc.to, arc.counter_clockwise);
  const double sign = arc.counter_clockwise ? 1.0 : -1.0;
  std::vector<Vector2<double>> points;
  for (int i = 0; i <= count; ++i) {
    const double a = begin + sign * angle * double(i) / double(count);
    points.push_back(arc.centre + arc.radius * Vector2<double>(std::cos(a), std::sin(a)));
  }
  points.front() = arc.from;
  points.back() = arc.to;
  return points;
}

/// @brief An SVG path "M u0 v0 A R R 0 large sweep u1 v1" of an arc piece. The picture's v axis
/// points down, so the picture angle is minus the map angle: a counter-clockwise arc in the map
/// turns the negative-angle way of SVG, sweep-flag 0 (it still looks counter-clockwise, the
/// picture not being mirrored); a clockwise one has sweep-flag 1.
inline std::string routeArcPath(const RoutePiece<double>& arc, const SvgFrame& frame) {
  const double angle = routeArcAngle(arc.centre, arc.from, arc.to, arc.counter_clockwise);
  const std::string radius = svgNumber(arc.radius * frame.pixels_per_metre, 3);
  return "M " + svgNumber(frame.u(arc.from.x()), 3) + ' ' + svgNumber(frame.v(arc.from.y()), 3) + " A " + radius + ' ' +
         radius + " 0 " + (angle > pi<double> ? '1' : '0') + ' ' + (arc.counter_clockwise ? '0' : '1') + ' ' +
         svgNumber(frame.u(arc.to.x()), 3) + ' ' + svgNumber(frame.v(arc.to.y()), 3);
}

/// A sample of the clearance band for the legend, centred at (u, v).
inline void clearanceSample(SvgDocument& svg, double u, double v) {
  svg.beginGroup("legend-symbol", "opacity=\"" + svgNumber(kClearanceOpacity, 3) + "\" stroke-linecap=\"round\"");
  SvgStyle band;
  band.stroke = kClearanceColour;
  band.stroke_width = 12.0;
  svg.line(u - 6.0, v, u + 6.0, v, band, "legend-symbol");
  svg.endGroup();
}

/// A sample line for the legend, centred at (u, v), 24 px long.
inline void routeSample(SvgDocument& svg, double u, double v, const std::string& colour, double width, const std::string& dash) {
  SvgStyle style;
  style.stroke = colour;
  style.stroke_width = width;
  style.dash = dash;
  svg.line(u - 12.0, v, u + 12.0, v, style, "legend-symbol");
}

/// Whether two segments are the same, either way round, within @p tolerance [m].
inline bool sameSegment(const Segment2<double>& s, const Segment2<double>& t, double tolerance) {
  const auto near = [tolerance](const Vector2<double>& p, const Vector2<double>& q) { return (p - q).norm() <= tolerance; };
  return (near(s.a, t.a) && near(s.b, t.b)) || (near(s.a, t.b) && near(s.b, t.a));
}

}  // namespace detail

/// @brief Draw @p scene's route as SVG. Map frame x right, y up; the picture's y axis points down.
/// Bottom to top: the area (light floor) and grid; the clearance band (every wall and every area
/// edge, each segment once, stroked 2 route->clearance wide with round caps in a light translucent
/// red, class "clearance", in a group of class "clearance-band" whose opacity makes overlaps one
/// tint; clipped to the area when there is one): where the robot's centre may not go; the walls
/// (thick, dark, over the band); the exact route in the walker's colour, bold (group "route": legs
/// as lines of class "route-leg", arcs as paths of class "route-arc" with SVG elliptical-arc
/// commands, in the pieces' order); the walked
/// polyline (start, then the waypoints) thin, dark and dashed over it (class "route-walked"); the
/// end pose as a dashed hollow robot with its heading arrow (class "route-end"), the start as the
/// map's robot symbol (class "route-start"); the other robots (class "robot"), known landmarks
/// (black discs) and unknown ones (purple diamonds) with their ids, robot names; border, scale
/// bar and a legend beside the plot. Bounds: walls and area (without an area, the walls grown by
/// the clearance), the route (its arcs' extremes too), waypoints, robots and landmarks, plus margin.
/// @return the SVG document, or kNonFiniteInput (any coordinate, heading, clearance, radius or
/// length not finite), kInvalidDistance (a negative clearance, an arc's radius <= 0), or
/// kEmptyInput (no wall, area, landmark, robot or route)
inline Result<std::string> routeSvgString(const RouteSvgScene& scene, const RouteSvgOptions& options = {}) {
  COMAP_ASSERT(std::isfinite(options.route_width_px) && options.route_width_px > 0.0);
  COMAP_ASSERT(std::isfinite(options.walked_width_px) && options.walked_width_px > 0.0);
  COMAP_ASSERT(std::isfinite(options.robot_scale) && options.robot_scale > 0.0);
  using detail::finite;
  const auto finitePose = [](const Pose2<double>& pose) { return finite(pose.x) && finite(pose.y) && finite(pose.heading); };

  // -- input checks
  if (!detail::finiteScene(scene.walls, scene.area)) return Error::kNonFiniteInput;
  for (const auto* landmarks : {&scene.known, &scene.unknown}) {
    for (const auto& landmark : *landmarks) {
      if (!landmark.second.allFinite()) return Error::kNonFiniteInput;
    }
  }
  for (const auto& robot : scene.robots) {
    if (!finitePose(robot.T_map_robot)) return Error::kNonFiniteInput;
  }
  const Route<double>* route = scene.route ? &*scene.route : nullptr;
  if (route != nullptr) {
    if (!finitePose(route->start) || !finitePose(route->end) || !finite(route->clearance) || !finite(route->length)) {
      return Error::kNonFiniteInput;
    }
    for (const RoutePiece<double>& piece : route->pieces) {
      if (!piece.from.allFinite() || !piece.to.allFinite() || !finite(piece.length)) return Error::kNonFiniteInput;
      if (piece.is_arc && (!piece.centre.allFinite() || !finite(piece.radius))) return Error::kNonFiniteInput;
    }
    for (const Vector2<double>& p : route->waypoints) {
      if (!p.allFinite()) return Error::kNonFiniteInput;
    }
    if (route->clearance < 0.0) return Error::kInvalidDistance;
    for (const RoutePiece<double>& piece : route->pieces) {
      if (piece.is_arc && !(piece.radius > 0.0)) return Error::kInvalidDistance;
    }
  }

  // -- the walker, the band's segments, the bounds
  std::size_t walker = scene.robots.size();
  for (std::size_t i = 0; i < scene.robots.size() && route != nullptr; ++i) {
    if (scene.robots[i].name == scene.walker) {
      walker = i;
      break;
    }
  }
  const std::string colour = detail::robotColour(walker);
  const double clearance = route != nullptr ? route->clearance : 0.0;
  const bool draw_band = route != nullptr && options.clearance_band && clearance > 0.0;
  std::vector<Segment2<double>> band;
  if (draw_band) {
    std::vector<Segment2<double>> candidates = scene.walls;
    for (const Segment2<double>& edge : edgesOf(scene.area)) candidates.push_back(edge);
    for (const Segment2<double>& segment : candidates) {
      const bool repeated = std::any_of(band.begin(), band.end(), [&](const Segment2<double>& kept) {
        return detail::sameSegment(kept, segment, 1e-9 * (1.0 + segment.a.norm() + segment.b.norm()));
      });
      if (!repeated) band.push_back(segment);
    }
  }

  // Inside an area the band is clipped to it (the robot's centre stays inside anyway).
  const bool clip_band = scene.area.size() >= 3;
  MapBounds content;
  detail::addSceneBounds(content, scene.walls, scene.area);
  for (std::size_t k = 0; k < band.size() && !clip_band; ++k) {
    for (const Vector2<double>& end : {band[k].a, band[k].b}) {
      content.add(end.x() - clearance, end.y() - clearance);
      content.add(end.x() + clearance, end.y() + clearance);
    }
  }
  for (const auto* landmarks : {&scene.known, &scene.unknown}) {
    for (const auto& landmark : *landmarks) content.add(landmark.second.x(), landmark.second.y());
  }
  for (const auto& robot : scene.robots) content.add(robot.T_map_robot.x, robot.T_map_robot.y);
  if (route != nullptr) {
    content.add(route->start.x, route->start.y);
    content.add(route->end.x, route->end.y);
    for (const RoutePiece<double>& piece : route->pieces) {
      content.add(piece.from.x(), piece.from.y());
      content.add(piece.to.x(), piece.to.y());
      if (!piece.is_arc) continue;
      // The arc's extremes: the quarter points it passes.
      const double begin = std::atan2(piece.from.y() - piece.centre.y(), piece.from.x() - piece.centre.x());
      const double angle = detail::routeArcAngle(piece.centre, piece.from, piece.to, piece.counter_clockwise);
      for (int k = 0; k < 4; ++k) {
        const double quarter = 0.5 * pi<double> * k;
        double d = std::fmod(piece.counter_clockwise ? quarter - begin : begin - quarter, 2.0 * pi<double>);
        if (d < 0.0) d += 2.0 * pi<double>;
        if (d > angle) continue;
        content.add(piece.centre.x() + piece.radius * std::cos(quarter), piece.centre.y() + piece.radius * std::sin(quarter));
      }
    }
    for (const Vector2<double>& p : route->waypoints) content.add(p.x(), p.y());
  }
  if (content.empty) return Error::kEmptyInput;

  const bool draw_walked = route != nullptr && options.walked && !route->waypoints.empty();
  const bool draw_route = route != nullptr && !route->pieces.empty();
  bool other_robots = false;
  for (std::size_t i = 0; i < scene.robots.size(); ++i) other_robots = other_robots || i != walker;

  // -- the legend
  const double robot_size = options.robot_scale;
  const double legend_robot = std::min(robot_size, 0.6);
  detail::Legend legend;
  if (options.legend) {
    if (draw_route) {
      legend.add("route, " + svgNumber(route->length, 2) + " m", [&options, colour](SvgDocument& svg, double u, double v) {
        detail::routeSample(svg, u, v, colour, options.route_width_px, "");
      });
    }
    if (draw_walked) {
      legend.add("walked: " + std::to_string(route->waypoints.size()) + " waypoints", [&options](SvgDocument& svg, double u, double v) {
        detail::routeSample(svg, u, v, detail::kWalkedColour, options.walked_width_px, detail::kWalkedDash);
      });
    }
    if (draw_band) {
      legend.add("clearance band: " + svgNumber(clearance, 2) + " m", [](SvgDocument& svg, double u, double v) {
        detail::clearanceSample(svg, u, v);
      });
    }
    if (route != nullptr) {
      legend.add(scene.walker.empty() ? std::string("start") : "start: " + scene.walker,
                 [colour, legend_robot](SvgDocument& svg, double u, double v) {
                   detail::robotSymbol(svg, u - 7.0, v, 0.0, {colour, false, legend_robot, ""}, nullptr, "legend-symbol");
                 });
      legend.add("end, final heading", [colour, legend_robot](SvgDocument& svg, double u, double v) {
        detail::robotSymbol(svg, u - 7.0, v, 0.0, {colour, true, legend_robot, ""}, nullptr, "legend-symbol");
      });
    }
    for (std::size_t i = 0; i < scene.robots.size(); ++i) {
      if (i == walker) continue;
      legend.add(scene.robots[i].name, [i, legend_robot](SvgDocument& svg, double u, double v) {
        detail::robotSymbol(svg, u - 7.0, v, 0.0, {detail::robotColour(i), false, legend_robot, ""}, nullptr, "legend-symbol");
      });
    }
    if (!scene.known.empty()) {
      legend.add("known landmark", [](SvgDocument& svg, double u, double v) { detail::knownSymbol(svg, u, v, "legend-symbol"); });
    }
    if (!scene.unknown.empty()) {
      legend.add("unknown landmark", [](SvgDocument& svg, double u, double v) {
        detail::unknownSymbol(svg, u, v, false, "legend-symbol");
      });
    }
    if (!scene.walls.empty()) {
      legend.add("wall", [](SvgDocument& svg, double u, double v) { detail::wallSample(svg, u, v, 9.0); });
    }
    legend.add("map frame: x right, y up", nullptr);
  }

  // -- the picture
  const detail::PlotLayout layout =
      detail::layoutPlot(content, options.margin_m, options.pixels_per_metre, options.plot_size_px, !options.title.empty(),
                         options.legend ? legend.width() : 0.0, legend.height(), options.title.size());
  const SvgFrame& frame = layout.frame;
  const double s = frame.pixels_per_metre;
  SvgDocument svg(layout.width, layout.height);
  svg.addDefinition(detail::clipDefinition(frame));
  if (draw_band && clip_band) {
    std::string points;
    for (const Vector2<double>& vertex : scene.area) {
      points += (points.empty() ? "" : " ") + svgNumber(frame.u(vertex.x()), 3) + ',' + svgNumber(frame.v(vertex.y()), 3);
    }
    svg.addDefinition("<clipPath id=\"route-area\"><polygon points=\"" + points + "\"/></clipPath>\n");
  }
  detail::drawTitle(svg, layout, options.title);
  detail::drawArea(svg, frame, scene.area, true);
  if (options.grid) detail::drawGrid(svg, frame);
  LabelPlacer labels;

  if (draw_band) {
    svg.beginGroup("clearance-band", std::string(clip_band ? "clip-path=\"url(#route-area)\"" : "clip-path=\"url(#plot-area)\"") +
                                         " opacity=\"" + svgNumber(detail::kClearanceOpacity, 3) +
                                         "\" stroke-linecap=\"round\"");
    SvgStyle style;
    style.stroke = detail::kClearanceColour;
    style.stroke_width = 2.0 * clearance * s;
    for (const Segment2<double>& segment : band) {
      svg.line(frame.u(segment.a.x()), frame.v(segment.a.y()), frame.u(segment.b.x()), frame.v(segment.b.y()), style, "clearance");
    }
    svg.endGroup();
  }
  detail::drawWalls(svg, frame, scene.walls, labels);

  // The exact route: SvgDocument writes no <path>, so the group is written empty and its pieces
  // are put into it once the document is done.
  if (draw_route) {
    svg.beginGroup("route", "clip-path=\"url(#plot-area)\" stroke-linecap=\"round\" stroke-linejoin=\"round\" data-robot=\"" +
                                xmlEscape(scene.walker) + '"');
    SvgStyle paint;
    paint.stroke = colour;
    paint.stroke_width = options.route_width_px;
    for (const RoutePiece<double>& piece : route->pieces) {
      if (piece.is_arc) {
        svg.path(detail::routeArcPath(piece, frame), paint, "route-arc");
        const std::vector<Vector2<double>> points = detail::routeArcPoints(piece, 8);
        for (std::size_t k = 1; k < points.size(); ++k) {
          labels.addObstacleLine(frame.u(points[k - 1].x()), frame.v(points[k - 1].y()), frame.u(points[k].x()), frame.v(points[k].y()));
        }
      } else {
        const double u1 = frame.u(piece.from.x()), v1 = frame.v(piece.from.y());
        const double u2 = frame.u(piece.to.x()), v2 = frame.v(piece.to.y());
        svg.line(u1, v1, u2, v2, paint, "route-leg");
        labels.addObstacleLine(u1, v1, u2, v2);
      }
    }
    svg.endGroup();
  }
  if (draw_walked) {
    std::vector<std::pair<double, double>> points = {{frame.u(route->start.x), frame.v(route->start.y)}};
    for (const Vector2<double>& p : route->waypoints) points.emplace_back(frame.u(p.x()), frame.v(p.y()));
    svg.beginGroup("walked", "clip-path=\"url(#plot-area)\" stroke-linejoin=\"round\"");
    SvgStyle style;
    style.stroke = detail::kWalkedColour;
    style.stroke_width = options.walked_width_px;
    style.dash = detail::kWalkedDash;
    svg.polyline(points, style, "route-walked");
    svg.endGroup();
    for (std::size_t k = 1; k < points.size(); ++k) {
      labels.addObstacleLine(points[k - 1].first, points[k - 1].second, points[k].first, points[k].second);
    }
  }

  std::vector<detail::PendingLabel> pending;
  if (route != nullptr) {
    svg.beginGroup("route-ends");
    detail::robotSymbol(svg, frame.u(route->end.x), frame.v(route->end.y), route->end.heading, {colour, true, robot_size, ""},
                        &labels, "route-end");
    const double u = frame.u(route->start.x), v = frame.v(route->start.y);
    detail::robotSymbol(svg, u, v, route->start.heading, {colour, false, robot_size, ""}, &labels, "route-start");
    if (!scene.walker.empty()) pending.push_back({u, v, robot_size * detail::kRobotRadius, scene.walker, colour});
    svg.endGroup();
  }
  if (other_robots) {
    svg.beginGroup("robots");
    for (std::size_t i = 0; i < scene.robots.size(); ++i) {
      if (i == walker) continue;
      const Pose2<double>& pose = scene.robots[i].T_map_robot;
      const double u = frame.u(pose.x), v = frame.v(pose.y);
      detail::robotSymbol(svg, u, v, pose.heading, {detail::robotColour(i), false, robot_size, ""}, &labels);
      pending.push_back({u, v, robot_size * detail::kRobotRadius, scene.robots[i].name, detail::robotColour(i)});
    }
    svg.endGroup();
  }
  detail::drawLandmarkSymbols(svg, frame, labels, pending, scene.known, scene.unknown);
  if (options.labels) detail::drawLabels(svg, labels, pending);
  detail::drawPlotBorder(svg, frame);
  if (options.scale_bar) detail::drawScaleBar(svg, frame);
  if (!legend.empty()) legend.draw(svg, layout.legend_x, layout.legend_y, legend.width());

  return svg.str();
}

/// @brief routeSvgString() to @p path whole or not at all (writeFileWhole); nothing is written on error.
/// @return the errors of routeSvgString(), or kIoError
inline Status writeRouteSvgFile(const RouteSvgScene& scene, const std::string& path, const RouteSvgOptions& options = {}) {
  const Result<std::string> svg = routeSvgString(scene, options);
  if (!svg) return svg.error();
  return writeFileWhole(path, *svg);
}

}  // namespace comap::io
