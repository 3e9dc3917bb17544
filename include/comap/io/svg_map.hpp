/// @file
/// SVG picture of a shared map: area, walls, landmarks, robots (coloured by robot or by group),
/// truth, 95 % ellipses, legend, scale, and a panel of the landmark errors magnified.
#pragma once

#include <comap/core/geometry.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/result.hpp>
#include <comap/io/file_output.hpp>
#include <comap/io/svg.hpp>
#include <comap/io/svg_error_panel.hpp>
#include <comap/io/svg_map_plot.hpp>
#include <comap/io/svg_map_symbols.hpp>
#include <comap/map/shared_map.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>
#include <ostream>
#include <string>
#include <vector>

namespace comap::io {

/// A landmark id at a map position [m] (a true position, or a known mark drawn over a heat map).
template <typename Scalar> struct MapPoint {
  LandmarkId id = 0;
  Vector2<Scalar> p_map = Vector2<Scalar>::Zero();
};

/// A robot's name and pose in the map (a true pose, drawn next to the estimate of that name).
template <typename Scalar> struct NamedPose {
  std::string name;
  Pose2<Scalar> T_map_robot;
};

/// What the map itself does not hold but the picture can show: the room and, in a simulation, the truth.
template <typename Scalar> struct MapSvgScene {
  std::vector<Segment2<Scalar>> walls;     ///< drawn as thick dark lines
  Polygon2<Scalar> area;                   ///< drawn as a light floor under everything
  std::vector<NamedPose<Scalar>> true_robots;   ///< dashed grey, joined to the estimate of that name
  std::vector<MapPoint<Scalar>> true_unknown;   ///< hollow squares, joined to the estimate of that id
  /// The group of each of map.robots(), in order: one colour and one legend row per group (e.g.
  /// "robot1" for the snapshots "robot1@..." of one robot); grouped robots are not labelled on the
  /// map, the legend names their groups. Empty: every robot is its own group. Size 0 or
  /// map.robots().size() (asserts).
  std::vector<std::string> robot_groups;
};

/// Options of the map picture. Programmer errors (non-finite or out-of-range options) assert.
struct MapSvgOptions {
  std::string title;                  ///< drawn above the plot when not empty
  double pixels_per_metre = 0.0;      ///< picture scale; 0: the plot's longer side is plot_size_px
  double plot_size_px = 600.0;        ///< longer side of the plot when pixels_per_metre is 0
  double margin_m = -1.0;             ///< map margin around the content [m]; < 0: 8 % of the larger extent
  double ellipse_probability = 0.95;  ///< probability inside each covariance ellipse, in (0, 1)
  bool ellipses = true;               ///< draw the covariance ellipses (they are checked either way)
  double robot_scale = 1.0;           ///< robot symbol size, > 0 (1: a 9 px disc and a 34 px arrow)
  bool labels = true;                 ///< landmark ids and the names of ungrouped robots
  bool legend = true;
  /// Beside the map, one cell per mapped unknown landmark with a true position: its error
  /// (estimate - truth) magnified by a factor the panel states, with a centimetre scale.
  bool error_panel = true;
  bool scale_bar = true;
  bool grid = true;                   ///< light grid lines and axis ticks [m]
};

namespace detail {

/// The robots' groups: names in order of first appearance, the group of each robot, and counts.
struct RobotGroups {
  bool grouped = false;                ///< from MapSvgScene::robot_groups, not one per robot
  std::vector<std::string> names;
  std::vector<std::size_t> of_robot;   ///< group index of each of map.robots()
  std::vector<int> members, localized;
};

/// The groups of @p map's robots: @p groups (one per robot) or, when empty, one per robot.
template <typename Scalar>
RobotGroups robotGroups(const SharedMap<Scalar>& map, const std::vector<std::string>& groups) {
  COMAP_ASSERT(groups.empty() || groups.size() == map.robots().size());
  RobotGroups result;
  result.grouped = !groups.empty();
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < map.robots().size(); ++i) {
    const std::string& name = result.grouped ? groups[i] : map.robots()[i].name;
    const auto [at, added] = index.emplace(name, result.names.size());
    if (added) {
      result.names.push_back(name);
      result.members.push_back(0);
      result.localized.push_back(0);
    }
    result.of_robot.push_back(at->second);
    ++result.members[at->second];
    if (map.robots()[i].estimate) ++result.localized[at->second];
  }
  return result;
}

}  // namespace detail

/// @brief Draw @p map (solved; an unsolved map shows its known landmarks only) with @p scene as SVG.
/// Map frame x right, y up; the picture's y axis points down. Known landmarks: black circles;
/// unknown estimates: purple diamonds (red when two robots' placements failed the fusion gate);
/// an oriented landmark's yaw: a tick off its symbol, pointing along the yaw;
/// true positions: grey squares, dashed line to the estimate; robots: filled discs with a heading
/// arrow, one colour per robot or per scene.robot_groups group, true poses dashed grey and joined
/// to their estimate; ellipses hold options.ellipse_probability (5.991 = chi-square 2 dof at 95 %)
/// of the position covariance: robots' cov_pose top-left 2x2, landmarks' covariance (zero: no
/// ellipse). Beside the map: the legend and, with options.error_panel and truth, each mapped
/// landmark's error magnified m times (m = 1, 2, 3 or 5 times a power of ten, the largest error at
/// most 34 px). Bounds: everything drawn but the ellipses (clipped to the plot), plus margin.
/// @return the SVG document, or kNonFiniteInput (a NaN or Inf anywhere in the map or scene) or
/// kInvalidCovariance (a covariance not symmetric positive semi-definite)
template <typename Scalar>
Result<std::string> mapSvgString(const SharedMap<Scalar>& map, const MapSvgScene<Scalar>& scene = {},
                                 const MapSvgOptions& options = {}) {
  COMAP_ASSERT(std::isfinite(options.robot_scale) && options.robot_scale > 0.0);
  const double p = options.ellipse_probability;
  const detail::RobotGroups groups = detail::robotGroups(map, scene.robot_groups);
  struct Ellipse {
    double x, y;
    EllipseAxes axes;
    std::string colour;
    bool dashed;
  };
  std::vector<Ellipse> ellipses;
  const auto ellipseOf = [&](const Matrix2<Scalar>& covariance, EllipseAxes& axes) -> Result<bool> {
    if (!covariance.allFinite()) return Error::kNonFiniteInput;
    if (covariance.isZero(Scalar(0))) return false;
    const auto found = confidenceEllipse(covariance, p);
    if (!found) return found.error();
    axes = *found;
    return true;
  };
  const auto addEllipse = [&](double x, double y, const Matrix2<Scalar>& covariance, const std::string& colour,
                              bool dashed) -> Status {
    EllipseAxes axes;
    const Result<bool> has = ellipseOf(covariance, axes);
    if (!has) return has.error();
    if (*has) ellipses.push_back({x, y, axes, colour, dashed});
    return {};
  };

  MapBounds content;
  if (!detail::finiteScene(scene.walls, scene.area)) return Error::kNonFiniteInput;
  detail::addSceneBounds(content, scene.walls, scene.area);
  for (const auto& landmark : map.knownLandmarks().all()) {
    if (!landmark.p_map.allFinite()) return Error::kNonFiniteInput;
    content.add(double(landmark.p_map.x()), double(landmark.p_map.y()));
    if (const Status s = addEllipse(double(landmark.p_map.x()), double(landmark.p_map.y()), landmark.covariance,
                                    detail::kKnownColour, false);
        !s) {
      return s.error();
    }
  }
  for (std::size_t i = 0; i < map.robots().size(); ++i) {
    const auto& robot = map.robots()[i];
    if (!robot.estimate) continue;
    const Pose2<Scalar>& pose = robot.estimate->T_map_robot;
    if (!pose.isFinite()) return Error::kNonFiniteInput;
    content.add(double(pose.x), double(pose.y));
    if (const Status s = addEllipse(double(pose.x), double(pose.y), robot.estimate->cov_pose.template topLeftCorner<2, 2>(),
                                    detail::robotColour(groups.of_robot[i]), false);
        !s) {
      return s.error();
    }
  }
  for (const auto& landmark : map.unknownLandmarks()) {
    if (!landmark.p_map.allFinite()) return Error::kNonFiniteInput;
    content.add(double(landmark.p_map.x()), double(landmark.p_map.y()));
    if (const Status s = addEllipse(double(landmark.p_map.x()), double(landmark.p_map.y()), landmark.covariance,
                                    landmark.conflict ? detail::kConflictColour : detail::kUnknownColour,
                                    landmark.conflict);
        !s) {
      return s.error();
    }
  }
  for (const auto& robot : scene.true_robots) {
    if (!robot.T_map_robot.isFinite()) return Error::kNonFiniteInput;
    content.add(double(robot.T_map_robot.x), double(robot.T_map_robot.y));
  }
  for (const auto& landmark : scene.true_unknown) {
    if (!landmark.p_map.allFinite()) return Error::kNonFiniteInput;
    content.add(double(landmark.p_map.x()), double(landmark.p_map.y()));
  }
  const auto findEstimate = [&](LandmarkId id) -> const UnknownLandmarkEstimate<Scalar>* {
    for (const auto& landmark : map.unknownLandmarks()) {
      if (landmark.id == id) return &landmark;
    }
    return nullptr;
  };
  const auto findRobot = [&](const std::string& name) -> const RobotEntry<Scalar>* {
    const std::size_t index = map.robotIndex(name);
    return index < map.robots().size() && map.robots()[index].estimate ? &map.robots()[index] : nullptr;
  };

  // The error panel's cells: mapped unknown landmarks with a true position, by id.
  std::vector<detail::LandmarkErrorCell> error_cells;
  bool any_error_line = false;
  for (const auto& truth : scene.true_unknown) {
    const auto* estimate = findEstimate(truth.id);
    if (estimate == nullptr) continue;
    any_error_line = true;
    detail::LandmarkErrorCell cell;
    cell.id = truth.id;
    cell.dx = double(estimate->p_map.x()) - double(truth.p_map.x());
    cell.dy = double(estimate->p_map.y()) - double(truth.p_map.y());
    cell.conflict = estimate->conflict;
    const Result<bool> has = ellipseOf(estimate->covariance, cell.axes);
    cell.has_ellipse = has && *has;
    error_cells.push_back(cell);
  }
  std::sort(error_cells.begin(), error_cells.end(),
            [](const detail::LandmarkErrorCell& a, const detail::LandmarkErrorCell& b) { return a.id < b.id; });
  for (const auto& truth : scene.true_robots) any_error_line = any_error_line || findRobot(truth.name) != nullptr;
  const bool draw_panel = options.error_panel && !error_cells.empty();
  const bool draw_ellipses = options.ellipses && !ellipses.empty();

  // The legend's rows, before the layout: its size sets the picture's width.
  bool any_conflict = false;
  for (const auto& landmark : map.unknownLandmarks()) any_conflict = any_conflict || landmark.conflict;
  detail::Legend legend;
  const double legend_robot = 0.55;
  if (options.legend) {
    if (!map.knownLandmarks().empty()) {
      legend.add("known landmark", [](SvgDocument& svg, double u, double v) { detail::knownSymbol(svg, u, v, "legend-symbol"); });
    }
    bool any_oriented = false;
    for (const auto& landmark : map.knownLandmarks().all()) any_oriented = any_oriented || landmark.oriented;
    for (const auto& landmark : map.unknownLandmarks()) any_oriented = any_oriented || landmark.oriented;
    if (any_oriented) {
      legend.add("facing (a tag's yaw)", [](SvgDocument& svg, double u, double v) {
        detail::yawTick(svg, u - detail::kYawTick / 2 - 2.0, v, 0.0, 2.0, detail::kKnownColour, "legend-symbol");
      });
    }
    if (!map.unknownLandmarks().empty()) {
      legend.add("unknown, estimated", [](SvgDocument& svg, double u, double v) {
        detail::unknownSymbol(svg, u, v, false, "legend-symbol");
      });
    }
    if (any_conflict) {
      legend.add("unknown, conflicting", [](SvgDocument& svg, double u, double v) {
        detail::unknownSymbol(svg, u, v, true, "legend-symbol");
      });
    }
    if (!scene.true_unknown.empty()) {
      legend.add("unknown, true position", [](SvgDocument& svg, double u, double v) {
        detail::truthSymbol(svg, u, v, "legend-symbol");
      });
    }
    if (any_error_line) {
      legend.add("truth to estimate", [](SvgDocument& svg, double u, double v) {
        detail::errorLine(svg, u - 10.0, v + 5.0, u + 10.0, v - 5.0, "legend-symbol");
      });
    }
    for (std::size_t g = 0; g < groups.names.size(); ++g) {
      if (groups.localized[g] == 0) continue;
      const std::string text = groups.members[g] == 1 ? groups.names[g] + ", estimated"
                                                      : groups.names[g] + ": " + std::to_string(groups.localized[g]) +
                                                            " of " + std::to_string(groups.members[g]) + " localized";
      legend.add(text, [g, legend_robot](SvgDocument& svg, double u, double v) {
        detail::robotSymbol(svg, u - 7.0, v, 0.0, {detail::robotColour(g), false, legend_robot, ""}, nullptr,
                            "legend-symbol");
      });
    }
    if (!scene.true_robots.empty()) {
      legend.add("robot, true pose", [legend_robot](SvgDocument& svg, double u, double v) {
        detail::robotSymbol(svg, u - 7.0, v, 0.0, {detail::kTruthColour, true, legend_robot, ""}, nullptr, "legend-symbol");
      });
    }
    if (draw_ellipses) {
      legend.add(svgNumber(100.0 * p, 1) + " % ellipse", [](SvgDocument& svg, double u, double v) {
        detail::ellipseSymbol(svg, u, v, 1.0, EllipseAxes{9.0, 5.0, 0.5}, detail::kUnknownColour, false, "legend-symbol");
      });
    }
    if (!scene.walls.empty()) {
      legend.add("wall", [](SvgDocument& svg, double u, double v) { detail::wallSample(svg, u, v, 9.0); });
    }
    for (std::size_t g = 0; g < groups.names.size(); ++g) {
      if (groups.localized[g] != 0) continue;
      const std::string text = groups.members[g] == 1 ? groups.names[g] + ": not localized"
                                                      : groups.names[g] + ": none of " +
                                                            std::to_string(groups.members[g]) + " localized";
      legend.add(text, [](SvgDocument& svg, double u, double v) {
        SvgStyle cross;
        cross.stroke = detail::kConflictColour;
        cross.stroke_width = 2.0;
        svg.line(u - 5.0, v - 5.0, u + 5.0, v + 5.0, cross, "legend-symbol");
        svg.line(u - 5.0, v + 5.0, u + 5.0, v - 5.0, cross, "legend-symbol");
      });
    }
    legend.add("map frame: x right, y up", nullptr);
  }

  // A first layout gives the map's scale, which sets the error panel's magnification and size.
  const auto layoutWith = [&](double column_width, double column_height) {
    return detail::layoutPlot(content, options.margin_m, options.pixels_per_metre, options.plot_size_px,
                              !options.title.empty(), column_width, column_height, options.title.size());
  };
  detail::ErrorPanel panel;
  double column_width = options.legend ? legend.width() : 0.0;
  double column_height = legend.height();
  if (draw_panel) {
    panel = detail::planErrorPanel(error_cells, layoutWith(column_width, column_height).frame.pixels_per_metre);
    column_width = std::max(column_width, panel.width());
    column_height += (legend.empty() ? 0.0 : 16.0) + panel.height();
  }
  const detail::PlotLayout layout = layoutWith(column_width, column_height);
  const SvgFrame& frame = layout.frame;
  SvgDocument svg(layout.width, layout.height);
  svg.addDefinition(detail::clipDefinition(frame));
  detail::drawTitle(svg, layout, options.title);
  detail::drawArea(svg, frame, scene.area, true);
  if (options.grid) detail::drawGrid(svg, frame);
  LabelPlacer labels;
  detail::drawWalls(svg, frame, scene.walls, labels);

  if (draw_ellipses) {
    svg.beginGroup("covariances", "clip-path=\"url(#plot-area)\"");
    for (const auto& e : ellipses) {
      detail::ellipseSymbol(svg, frame.u(e.x), frame.v(e.y), frame.pixels_per_metre, e.axes, e.colour, e.dashed);
    }
    svg.endGroup();
  }

  // Error lines from the true positions to their estimates, then the true squares and poses.
  const double robot_size = options.robot_scale;
  svg.beginGroup("truth");
  for (const auto& truth : scene.true_unknown) {
    const double u = frame.u(double(truth.p_map.x())), v = frame.v(double(truth.p_map.y()));
    if (const auto* estimate = findEstimate(truth.id)) {
      const double eu = frame.u(double(estimate->p_map.x())), ev = frame.v(double(estimate->p_map.y()));
      detail::errorLine(svg, u, v, eu, ev, "estimate-error");
      labels.addObstacleLine(u, v, eu, ev);
    }
    detail::truthSymbol(svg, u, v);
    labels.addObstacle({u - detail::kTruthHalf, v - detail::kTruthHalf, u + detail::kTruthHalf, v + detail::kTruthHalf});
  }
  for (const auto& truth : scene.true_robots) {
    const Pose2<Scalar>& pose = truth.T_map_robot;
    const double u = frame.u(double(pose.x)), v = frame.v(double(pose.y));
    detail::robotSymbol(svg, u, v, double(pose.heading), {detail::kTruthColour, true, robot_size, ""}, &labels);
    if (const auto* robot = findRobot(truth.name)) {
      const Pose2<Scalar>& estimate = robot->estimate->T_map_robot;
      detail::errorLine(svg, u, v, frame.u(double(estimate.x)), frame.v(double(estimate.y)), "pose-error",
                        std::min(1.2, robot_size * 1.5));
    }
  }
  svg.endGroup();

  std::vector<detail::PendingLabel> pending;
  // An oriented landmark's yaw as a tick off its symbol, kept clear of the labels.
  const auto addYaw = [&](double u, double v, double yaw, double from, const char* colour) {
    detail::yawTick(svg, u, v, yaw, from, colour);
    const double reach = from + detail::kYawTick;
    labels.addObstacleLine(u, v, u + reach * std::cos(yaw), v - reach * std::sin(yaw));
  };
  svg.beginGroup("known-landmarks");
  for (const auto& landmark : map.knownLandmarks().all()) {
    const double u = frame.u(double(landmark.p_map.x())), v = frame.v(double(landmark.p_map.y()));
    detail::knownSymbol(svg, u, v);
    const double r = detail::kKnownRadius;
    labels.addObstacle({u - r, v - r, u + r, v + r});
    if (landmark.oriented) addYaw(u, v, double(landmark.yaw), r, detail::kKnownColour);
    pending.push_back({u, v, r, std::to_string(landmark.id), detail::kKnownColour});
  }
  svg.endGroup();
  svg.beginGroup("unknown-landmarks");
  for (const auto& landmark : map.unknownLandmarks()) {
    const double u = frame.u(double(landmark.p_map.x())), v = frame.v(double(landmark.p_map.y()));
    detail::unknownSymbol(svg, u, v, landmark.conflict, landmark.conflict ? "unknown-landmark conflict" : "unknown-landmark");
    const double h = detail::kUnknownHalf;
    labels.addObstacle({u - h, v - h, u + h, v + h});
    if (landmark.oriented) addYaw(u, v, double(landmark.yaw), h, landmark.conflict ? detail::kConflictColour : detail::kUnknownColour);
    pending.push_back({u, v, h, detail::landmarkLabel(landmark.id, landmark.conflict),
                       landmark.conflict ? detail::kConflictColour : detail::kUnknownColour});
  }
  for (const auto& truth : scene.true_unknown) {
    if (findEstimate(truth.id) != nullptr) continue;  // labelled at its estimate
    pending.push_back({frame.u(double(truth.p_map.x())), frame.v(double(truth.p_map.y())), detail::kTruthHalf,
                       std::to_string(truth.id) + " not mapped", detail::kTruthColour});
  }
  svg.endGroup();
  svg.beginGroup("robots");
  for (std::size_t i = 0; i < map.robots().size(); ++i) {
    const auto& robot = map.robots()[i];
    if (!robot.estimate) continue;
    const Pose2<Scalar>& pose = robot.estimate->T_map_robot;
    const double u = frame.u(double(pose.x)), v = frame.v(double(pose.y));
    const std::string colour = detail::robotColour(groups.of_robot[i]);
    detail::robotSymbol(svg, u, v, double(pose.heading), {colour, false, robot_size, ""}, &labels);
    if (!groups.grouped) pending.push_back({u, v, robot_size * detail::kRobotRadius, robot.name, colour});
  }
  svg.endGroup();

  if (options.labels) detail::drawLabels(svg, labels, pending);
  detail::drawPlotBorder(svg, frame);
  if (options.scale_bar) detail::drawScaleBar(svg, frame);

  if (!legend.empty()) legend.draw(svg, layout.legend_x, layout.legend_y, column_width);
  if (draw_panel) {
    const double panel_y = layout.legend_y + (legend.empty() ? 0.0 : legend.height() + 16.0);
    detail::drawErrorPanel(svg, layout.legend_x, panel_y, panel, error_cells, options.ellipses);
  }
  return svg.str();
}

/// @brief mapSvgString() to @p out; nothing is written on error.
/// @return the errors of mapSvgString()
template <typename Scalar>
Status writeMapSvg(const SharedMap<Scalar>& map, std::ostream& out, const MapSvgScene<Scalar>& scene = {},
                   const MapSvgOptions& options = {}) {
  const Result<std::string> svg = mapSvgString(map, scene, options);
  if (!svg) return svg.error();
  out << *svg;
  return {};
}

/// @brief mapSvgString() to @p path whole or not at all (writeFileWhole); nothing is written on error.
/// @return the errors of mapSvgString(), or kIoError
template <typename Scalar>
Status writeMapSvgFile(const SharedMap<Scalar>& map, const std::string& path, const MapSvgScene<Scalar>& scene = {},
                       const MapSvgOptions& options = {}) {
  const Result<std::string> svg = mapSvgString(map, scene, options);
  if (!svg) return svg.error();
  return writeFileWhole(path, *svg);
}

}  // namespace comap::io

#ifdef COMAP_IO_INSTANCE
namespace comap::io {
COMAP_IO_INSTANCE Result<std::string> mapSvgString(const SharedMap<float>&, const MapSvgScene<float>&, const MapSvgOptions&);
COMAP_IO_INSTANCE Result<std::string> mapSvgString(const SharedMap<double>&, const MapSvgScene<double>&, const MapSvgOptions&);
}  // namespace comap::io
#endif
