/// @file
/// SVG picture of a shared map: area, walls, landmarks, robots, 95 % ellipses, legend and scale.
#pragma once

#include <comap/core/geometry.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/result.hpp>
#include <comap/io/file_output.hpp>
#include <comap/io/svg.hpp>
#include <comap/map/shared_map.hpp>

#include <cmath>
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
  std::vector<NamedPose<Scalar>> true_robots;   ///< dashed grey, matched to estimates by name
  std::vector<MapPoint<Scalar>> true_unknown;   ///< hollow squares, joined to the estimate of that id
};

/// Options of the map picture. Programmer errors (non-finite or out-of-range options) assert.
struct MapSvgOptions {
  std::string title;                  ///< drawn above the plot when not empty
  double pixels_per_metre = 0.0;      ///< picture scale; 0: the plot's longer side is plot_size_px
  double plot_size_px = 600.0;        ///< longer side of the plot when pixels_per_metre is 0
  double margin_m = -1.0;             ///< map margin around the content [m]; < 0: 8 % of the larger extent
  double ellipse_probability = 0.95;  ///< probability inside each covariance ellipse, in (0, 1)
  bool labels = true;                 ///< landmark ids and robot names
  bool legend = true;
  bool scale_bar = true;
  bool grid = true;                   ///< light grid lines and axis ticks [m]
};

/// Semi-axes [m] and direction of a confidence ellipse.
struct EllipseAxes {
  double major = 0.0;  ///< semi-major axis a [m]
  double minor = 0.0;  ///< semi-minor axis b [m]
  double angle = 0.0;  ///< direction of the major axis from the map x axis, counter-clockwise [rad]
};

/// @brief The ellipse holding probability @p probability of a 2-D Gaussian of covariance C:
/// x^T C^-1 x = k, k = -2 ln(1 - p) (chi-square, 2 dof; 5.991 for 95 %). With C = [a b; b c],
/// lambda_1,2 = (a + c)/2 +- sqrt(((a - c)/2)^2 + b^2), semi-axes sqrt(k lambda_i), major axis at
/// 0.5 atan2(2b, a - c).
/// @return kNonFiniteInput, or kInvalidCovariance if C is not symmetric positive semi-definite
template <typename Scalar> Result<EllipseAxes> confidenceEllipse(const Matrix2<Scalar>& covariance, double probability) {
  COMAP_ASSERT(probability > 0.0 && probability < 1.0);
  if (!covariance.allFinite()) return Error::kNonFiniteInput;
  const double a = double(covariance(0, 0)), b = double(covariance(0, 1)), c = double(covariance(1, 1));
  const double tolerance = 1e-6 * (std::abs(a) + std::abs(c)) + 1e-300;
  if (std::abs(b - double(covariance(1, 0))) > tolerance) return Error::kInvalidCovariance;
  const double mean = 0.5 * (a + c);
  const double radius = std::hypot(0.5 * (a - c), b);
  const double lambda_major = mean + radius, lambda_minor = mean - radius;
  if (a < 0.0 || c < 0.0 || lambda_minor < -tolerance) return Error::kInvalidCovariance;
  const double k = -2.0 * std::log1p(-probability);
  return EllipseAxes{std::sqrt(k * lambda_major), std::sqrt(k * std::max(lambda_minor, 0.0)),
                     0.5 * std::atan2(2.0 * b, a - c)};
}

namespace detail {

inline bool finite(double value) { return std::isfinite(value); }

template <typename Scalar> bool finiteScene(const std::vector<Segment2<Scalar>>& walls, const Polygon2<Scalar>& area) {
  for (const auto& wall : walls) {
    if (!wall.a.allFinite() || !wall.b.allFinite()) return false;
  }
  for (const auto& vertex : area) {
    if (!vertex.allFinite()) return false;
  }
  return true;
}

template <typename Scalar>
void addSceneBounds(MapBounds& bounds, const std::vector<Segment2<Scalar>>& walls, const Polygon2<Scalar>& area) {
  for (const auto& wall : walls) {
    bounds.add(double(wall.a.x()), double(wall.a.y()));
    bounds.add(double(wall.b.x()), double(wall.b.y()));
  }
  for (const auto& vertex : area) bounds.add(double(vertex.x()), double(vertex.y()));
}

/// Where the plot, the legend and the margins go.
struct PlotLayout {
  SvgFrame frame;
  double width = 0.0;     ///< whole picture [px]
  double height = 0.0;
  double legend_x = 0.0;  ///< top-left corner of the legend [px]
  double legend_y = 0.0;
};

inline constexpr double kAxisRoom = 46.0;       ///< left of the plot, for the y tick labels [px]
inline constexpr double kBottomRoom = 70.0;     ///< below the plot: x tick labels and the scale bar [px]
inline constexpr double kLegendGap = 22.0;

/// @brief The layout of a plot of @p content (grown by the margin) beside a legend of the given size.
inline PlotLayout layoutPlot(const MapBounds& content, double margin_m, double pixels_per_metre, double plot_size_px,
                             bool has_title, double legend_width, double legend_height) {
  COMAP_ASSERT(finite(margin_m) && finite(pixels_per_metre) && pixels_per_metre >= 0.0);
  COMAP_ASSERT(finite(plot_size_px) && plot_size_px > 0.0);
  const MapBounds flat = withMargin(content, 0.0);
  const double extent = std::max(flat.max_x - flat.min_x, flat.max_y - flat.min_y);
  const double margin = margin_m >= 0.0 ? margin_m : 0.08 * extent;
  PlotLayout layout;
  layout.frame.bounds = withMargin(flat, margin);
  const double larger = std::max(layout.frame.bounds.max_x - layout.frame.bounds.min_x,
                                 layout.frame.bounds.max_y - layout.frame.bounds.min_y);
  layout.frame.pixels_per_metre = pixels_per_metre > 0.0 ? pixels_per_metre : plot_size_px / larger;
  layout.frame.left = kAxisRoom;
  layout.frame.top = has_title ? 40.0 : 14.0;
  layout.legend_x = layout.frame.left + layout.frame.width() + kLegendGap;
  layout.legend_y = layout.frame.top;
  layout.width = layout.legend_x + (legend_width > 0.0 ? legend_width + 12.0 : 0.0);
  layout.height = layout.frame.top + std::max(layout.frame.height() + kBottomRoom, legend_height + 12.0);
  return layout;
}

inline void drawTitle(SvgDocument& svg, const PlotLayout& layout, const std::string& title) {
  if (title.empty()) return;
  SvgTextStyle style;
  style.size = 16.0;
  style.bold = true;
  svg.text(layout.frame.left, 26.0, title, style, "title");
}

/// Light grid lines every tick step inside the plot, tick labels [m] left of and below it.
inline void drawGrid(SvgDocument& svg, const SvgFrame& frame) {
  const MapBounds& b = frame.bounds;
  const double step = niceStep(std::max(b.max_x - b.min_x, b.max_y - b.min_y) / 5.0);
  SvgStyle grid;
  grid.stroke = "#e3e3e3";
  grid.stroke_width = 1.0;
  SvgTextStyle label;
  label.size = 11.0;
  label.fill = "#666666";
  const int decimals = step >= 1.0 ? 0 : step >= 0.1 ? 1 : 2;
  svg.beginGroup("grid");
  for (double x = std::ceil(b.min_x / step - 1e-9) * step; x <= b.max_x + 1e-9; x += step) {
    svg.line(frame.u(x), frame.v(b.min_y), frame.u(x), frame.v(b.max_y), grid);
    label.anchor = "middle";
    svg.text(frame.u(x), frame.v(b.min_y) + 15.0, svgNumber(x, decimals), label);
  }
  for (double y = std::ceil(b.min_y / step - 1e-9) * step; y <= b.max_y + 1e-9; y += step) {
    svg.line(frame.u(b.min_x), frame.v(y), frame.u(b.max_x), frame.v(y), grid);
    label.anchor = "end";
    svg.text(frame.u(b.min_x) - 5.0, frame.v(y) + 4.0, svgNumber(y, decimals), label);
  }
  svg.endGroup();
}

/// The plot's frame line.
inline void drawPlotBorder(SvgDocument& svg, const SvgFrame& frame) {
  SvgStyle border;
  border.stroke = "#999999";
  svg.rect(frame.left, frame.top, frame.width(), frame.height(), border, "plot-border");
}

/// A bar of a nice length (at most 45 % of the plot's width) below the plot, labelled in metres.
inline void drawScaleBar(SvgDocument& svg, const SvgFrame& frame) {
  const double length_m = niceStep((frame.bounds.max_x - frame.bounds.min_x) / 2.2);
  const double length_px = length_m * frame.pixels_per_metre;
  const double x = frame.left;
  const double y = frame.top + frame.height() + 34.0;
  svg.beginGroup("scale-bar");
  SvgStyle dark;
  dark.fill = "#222222";
  SvgStyle light;
  light.fill = "#ffffff";
  light.stroke = "#222222";
  svg.rect(x, y, length_px / 2.0, 6.0, dark);
  svg.rect(x + length_px / 2.0, y, length_px / 2.0, 6.0, light);
  SvgTextStyle label;
  label.size = 11.0;
  label.anchor = "middle";
  svg.text(x, y + 20.0, "0", label);
  const std::string text = length_m >= 1.0 ? svgNumber(length_m, 0) + " m" : svgNumber(length_m * 100.0, 0) + " cm";
  svg.text(x + length_px, y + 20.0, text, label);
  svg.endGroup();
}

inline std::string clipDefinition(const SvgFrame& frame) {
  return "<clipPath id=\"plot-area\"><rect x=\"" + svgNumber(frame.left) + "\" y=\"" + svgNumber(frame.top) +
         "\" width=\"" + svgNumber(frame.width()) + "\" height=\"" + svgNumber(frame.height()) + "\"/></clipPath>\n";
}

template <typename Scalar>
void drawArea(SvgDocument& svg, const SvgFrame& frame, const Polygon2<Scalar>& area, bool filled) {
  if (area.size() < 3) return;
  std::vector<std::pair<double, double>> points;
  for (const auto& vertex : area) points.emplace_back(frame.u(double(vertex.x())), frame.v(double(vertex.y())));
  SvgStyle style;
  style.fill = filled ? "#f6f4ee" : "none";
  style.stroke = "#b8b2a0";
  style.stroke_width = 1.0;
  svg.polygon(points, style, "area");
}

template <typename Scalar>
void drawWalls(SvgDocument& svg, const SvgFrame& frame, const std::vector<Segment2<Scalar>>& walls, LabelPlacer& labels) {
  if (walls.empty()) return;
  svg.beginGroup("walls", "stroke-linecap=\"square\"");
  SvgStyle style;
  style.stroke = "#3c3c3c";
  style.stroke_width = 4.0;
  for (const auto& wall : walls) {
    const double u1 = frame.u(double(wall.a.x())), v1 = frame.v(double(wall.a.y()));
    const double u2 = frame.u(double(wall.b.x())), v2 = frame.v(double(wall.b.y()));
    svg.line(u1, v1, u2, v2, style, "wall");
    labels.addObstacleLine(u1, v1, u2, v2);
  }
  svg.endGroup();
}

inline constexpr double kKnownRadius = 6.0;
inline constexpr double kUnknownHalf = 7.0;
inline constexpr double kTruthHalf = 5.0;
inline constexpr double kRobotRadius = 9.0;
inline constexpr double kArrowLength = 34.0;
inline constexpr double kLabelSize = 12.0;
inline const char* const kKnownColour = "#1b1b1b";
inline const char* const kUnknownColour = "#7b3fa0";
inline const char* const kConflictColour = "#d62728";
inline const char* const kTruthColour = "#6b6b6b";

/// Robot colours, in the order robots were added (blue, orange, green, teal, brown, pink, olive, grey).
inline const char* robotColour(std::size_t index) {
  static const char* const palette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#17becf",
                                        "#8c564b", "#e377c2", "#bcbd22", "#7f7f7f"};
  return palette[index % (sizeof palette / sizeof palette[0])];
}

// Symbols: the map's elements carry a class naming what they are; legend samples "legend-symbol".
inline void knownSymbol(SvgDocument& svg, double u, double v, bool legend = false) {
  SvgStyle style;
  style.fill = kKnownColour;
  style.stroke = "#ffffff";
  style.stroke_width = 1.5;
  svg.circle(u, v, kKnownRadius, style, legend ? "legend-symbol" : "known-landmark");
}

inline void unknownSymbol(SvgDocument& svg, double u, double v, bool conflict, bool legend = false) {
  SvgStyle style;
  style.fill = conflict ? kConflictColour : kUnknownColour;
  style.stroke = "#ffffff";
  style.stroke_width = 1.2;
  const double h = kUnknownHalf;
  svg.polygon({{u, v - h}, {u + h, v}, {u, v + h}, {u - h, v}}, style,
              legend ? "legend-symbol" : conflict ? "unknown-landmark conflict" : "unknown-landmark");
}

inline void truthSymbol(SvgDocument& svg, double u, double v, bool legend = false) {
  SvgStyle style;
  style.stroke = kTruthColour;
  style.stroke_width = 1.5;
  svg.rect(u - kTruthHalf, v - kTruthHalf, 2.0 * kTruthHalf, 2.0 * kTruthHalf, style,
           legend ? "legend-symbol" : "true-landmark");
}

/// A robot body and its heading arrow (a line, class "robot-heading", from the centre, then a head).
/// @p size scales the body and arrow (1: the map's symbol; smaller in the legend, where labels is null).
inline void robotSymbol(SvgDocument& svg, double u, double v, double heading, const std::string& colour, bool truth,
                        LabelPlacer* labels, double size = 1.0) {
  const double du = std::cos(heading), dv = -std::sin(heading);  // picture y grows downwards
  const double length = size * kArrowLength, radius = size * kRobotRadius, head = size * 9.0;
  const double tip_u = u + length * du, tip_v = v + length * dv;
  const double base_u = u + (length - head) * du, base_v = v + (length - head) * dv;
  SvgStyle body;
  body.fill = truth ? "none" : colour;
  body.fill_opacity = truth ? 1.0 : 0.3;
  body.stroke = colour;
  body.stroke_width = truth ? 1.5 : 2.5;
  if (truth) body.dash = "3 2";
  const bool legend = labels == nullptr && size != 1.0;
  const auto name = [&](const char* estimated, const char* true_pose) {
    return legend ? "legend-symbol" : truth ? true_pose : estimated;
  };
  svg.circle(u, v, radius, body, name("robot", "true-robot"));
  SvgStyle shaft;
  shaft.stroke = colour;
  shaft.stroke_width = truth ? 1.5 : 2.5;
  if (truth) shaft.dash = "3 2";
  svg.line(u, v, base_u, base_v, shaft, name("robot-heading", "true-robot-heading"));
  SvgStyle arrowhead;
  arrowhead.fill = colour;
  const double half = size * 5.0;
  svg.polygon({{tip_u, tip_v}, {base_u - half * dv, base_v + half * du}, {base_u + half * dv, base_v - half * du}}, arrowhead,
              name("robot-arrowhead", "true-robot-arrowhead"));
  if (labels != nullptr) {
    labels->addObstacle({u - radius, v - radius, u + radius, v + radius});
    labels->addObstacleLine(u, v, tip_u, tip_v);
  }
}

inline void ellipseSymbol(SvgDocument& svg, const SvgFrame& frame, double x, double y, const EllipseAxes& axes,
                          const std::string& colour, bool dashed, bool legend = false) {
  SvgStyle style;
  style.fill = colour;
  style.fill_opacity = 0.12;
  style.stroke = colour;
  style.stroke_width = 1.2;
  if (dashed) style.dash = "4 3";
  svg.ellipse(frame.u(x), frame.v(y), axes.major * frame.pixels_per_metre, axes.minor * frame.pixels_per_metre,
              SvgFrame::rotationDegrees(axes.angle), style, legend ? "legend-symbol" : "covariance");
}

/// One legend row: a symbol drawn by @p draw at (u, v), then the text.
struct LegendRows {
  SvgDocument* svg = nullptr;
  double x = 0.0;
  double y = 0.0;
  static constexpr double kRowHeight = 22.0;

  template <typename Draw> void add(const std::string& text, Draw draw) {
    draw(x + 14.0, y + 11.0);
    SvgTextStyle style;
    style.size = 12.0;
    svg->text(x + 32.0, y + 15.0, text, style);
    y += kRowHeight;
  }
};

/// The text of a landmark label: the id, and "(conflict)" when the fusion gate failed.
inline std::string landmarkLabel(LandmarkId id, bool conflict) {
  return std::to_string(id) + (conflict ? " conflict" : "");
}

}  // namespace detail

/// @brief Draw @p map (solved; an unsolved map shows its known landmarks only) with @p scene as SVG.
/// Map frame x right, y up; the picture's y axis points down. Known landmarks: black circles;
/// unknown estimates: purple diamonds (red when two robots' placements failed the fusion gate);
/// true positions: grey squares, dashed line to the estimate; robots: filled discs with a heading
/// arrow, true poses dashed; ellipses hold options.ellipse_probability (5.991 = chi-square 2 dof
/// at 95 %) of the position covariance: robots' cov_pose top-left 2x2, landmarks' covariance
/// (zero: no ellipse). Bounds: everything drawn but the ellipses (clipped to the plot), plus margin.
/// @return the SVG document, or kNonFiniteInput (a NaN or Inf anywhere in the map or scene) or
/// kInvalidCovariance (a covariance not symmetric positive semi-definite)
template <typename Scalar>
Result<std::string> mapSvgString(const SharedMap<Scalar>& map, const MapSvgScene<Scalar>& scene = {},
                                 const MapSvgOptions& options = {}) {
  const double p = options.ellipse_probability;
  struct Ellipse {
    double x, y;
    EllipseAxes axes;
    std::string colour;
    bool dashed;
  };
  std::vector<Ellipse> ellipses;
  const auto addEllipse = [&](double x, double y, const Matrix2<Scalar>& covariance, const std::string& colour,
                              bool dashed) -> Status {
    if (!covariance.allFinite()) return Error::kNonFiniteInput;
    if (covariance.isZero(Scalar(0))) return {};
    const auto axes = confidenceEllipse(covariance, p);
    if (!axes) return axes.error();
    ellipses.push_back({x, y, *axes, colour, dashed});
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
  std::vector<std::string> not_localized;
  for (std::size_t i = 0; i < map.robots().size(); ++i) {
    const auto& robot = map.robots()[i];
    if (!robot.estimate) {
      not_localized.push_back(robot.name);
      continue;
    }
    const Pose2<Scalar>& pose = robot.estimate->T_map_robot;
    if (!pose.isFinite()) return Error::kNonFiniteInput;
    content.add(double(pose.x), double(pose.y));
    if (const Status s = addEllipse(double(pose.x), double(pose.y), robot.estimate->cov_pose.template topLeftCorner<2, 2>(),
                                    detail::robotColour(i), false);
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

  bool any_conflict = false;
  for (const auto& landmark : map.unknownLandmarks()) any_conflict = any_conflict || landmark.conflict;
  int legend_rows = 0;
  if (options.legend) {
    legend_rows = 1 + (map.knownLandmarks().empty() ? 0 : 1) + (map.unknownLandmarks().empty() ? 0 : 1) +
                  (any_conflict ? 1 : 0) + (scene.true_unknown.empty() ? 0 : 1) +
                  static_cast<int>(map.robots().size() - not_localized.size()) + (scene.true_robots.empty() ? 0 : 1) +
                  (ellipses.empty() ? 0 : 1) + (scene.walls.empty() ? 0 : 1) + static_cast<int>(not_localized.size());
  }
  const double legend_width = options.legend ? 200.0 : 0.0;
  const double legend_height = options.legend ? 12.0 + legend_rows * detail::LegendRows::kRowHeight : 0.0;
  const detail::PlotLayout layout = detail::layoutPlot(content, options.margin_m, options.pixels_per_metre,
                                                       options.plot_size_px, !options.title.empty(), legend_width,
                                                       legend_height);
  const SvgFrame& frame = layout.frame;
  SvgDocument svg(layout.width, layout.height);
  svg.addDefinition(detail::clipDefinition(frame));
  detail::drawTitle(svg, layout, options.title);
  detail::drawArea(svg, frame, scene.area, true);
  if (options.grid) detail::drawGrid(svg, frame);
  LabelPlacer labels;
  detail::drawWalls(svg, frame, scene.walls, labels);

  svg.beginGroup("covariances", "clip-path=\"url(#plot-area)\"");
  for (const auto& e : ellipses) detail::ellipseSymbol(svg, frame, e.x, e.y, e.axes, e.colour, e.dashed);
  svg.endGroup();

  // Error lines from the true unknown positions to their estimates, then the true squares.
  const auto findEstimate = [&](LandmarkId id) -> const UnknownLandmarkEstimate<Scalar>* {
    for (const auto& landmark : map.unknownLandmarks()) {
      if (landmark.id == id) return &landmark;
    }
    return nullptr;
  };
  svg.beginGroup("truth");
  for (const auto& truth : scene.true_unknown) {
    const double u = frame.u(double(truth.p_map.x())), v = frame.v(double(truth.p_map.y()));
    if (const auto* estimate = findEstimate(truth.id)) {
      SvgStyle style;
      style.stroke = detail::kTruthColour;
      style.stroke_width = 1.2;
      style.dash = "3 2";
      const double eu = frame.u(double(estimate->p_map.x())), ev = frame.v(double(estimate->p_map.y()));
      svg.line(u, v, eu, ev, style, "estimate-error");
      labels.addObstacleLine(u, v, eu, ev);
    }
    detail::truthSymbol(svg, u, v);
    labels.addObstacle({u - detail::kTruthHalf, v - detail::kTruthHalf, u + detail::kTruthHalf, v + detail::kTruthHalf});
  }
  for (const auto& truth : scene.true_robots) {
    const Pose2<Scalar>& pose = truth.T_map_robot;
    detail::robotSymbol(svg, frame.u(double(pose.x)), frame.v(double(pose.y)), double(pose.heading),
                        detail::kTruthColour, true, &labels);
  }
  svg.endGroup();

  struct Label {
    double u, v, clearance;
    std::string text;
    std::string colour;
  };
  std::vector<Label> pending;
  svg.beginGroup("known-landmarks");
  for (const auto& landmark : map.knownLandmarks().all()) {
    const double u = frame.u(double(landmark.p_map.x())), v = frame.v(double(landmark.p_map.y()));
    detail::knownSymbol(svg, u, v);
    const double r = detail::kKnownRadius;
    labels.addObstacle({u - r, v - r, u + r, v + r});
    pending.push_back({u, v, r, std::to_string(landmark.id), detail::kKnownColour});
  }
  svg.endGroup();
  svg.beginGroup("unknown-landmarks");
  for (const auto& landmark : map.unknownLandmarks()) {
    const double u = frame.u(double(landmark.p_map.x())), v = frame.v(double(landmark.p_map.y()));
    detail::unknownSymbol(svg, u, v, landmark.conflict);
    const double h = detail::kUnknownHalf;
    labels.addObstacle({u - h, v - h, u + h, v + h});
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
    detail::robotSymbol(svg, u, v, double(pose.heading), detail::robotColour(i), false, &labels);
    pending.push_back({u, v, detail::kRobotRadius, robot.name, detail::robotColour(i)});
  }
  svg.endGroup();

  if (options.labels) {
    svg.beginGroup("labels");
    for (const auto& label : pending) {
      const auto [x, y] = labels.place(label.u, label.v, label.clearance, label.text, detail::kLabelSize);
      SvgTextStyle style;
      style.size = detail::kLabelSize;
      style.fill = label.colour;
      style.bold = true;
      style.halo = true;
      svg.text(x, y, label.text, style, "label");
    }
    svg.endGroup();
  }
  detail::drawPlotBorder(svg, frame);
  if (options.scale_bar) detail::drawScaleBar(svg, frame);

  if (options.legend) {
    svg.beginGroup("legend");
    SvgStyle box;
    box.fill = "#ffffff";
    box.stroke = "#bbbbbb";
    svg.rect(layout.legend_x, layout.legend_y, legend_width, legend_height, box);
    detail::LegendRows rows{&svg, layout.legend_x + 6.0, layout.legend_y + 6.0};
    const std::string percent = svgNumber(100.0 * p, 1) + " % ellipse";
    if (!map.knownLandmarks().empty()) rows.add("known landmark", [&](double u, double v) { detail::knownSymbol(svg, u, v, true); });
    if (!map.unknownLandmarks().empty()) {
      rows.add("unknown, estimated", [&](double u, double v) { detail::unknownSymbol(svg, u, v, false, true); });
    }
    if (any_conflict) {
      rows.add("unknown, conflicting", [&](double u, double v) { detail::unknownSymbol(svg, u, v, true, true); });
    }
    if (!scene.true_unknown.empty()) rows.add("unknown, true", [&](double u, double v) { detail::truthSymbol(svg, u, v, true); });
    for (std::size_t i = 0; i < map.robots().size(); ++i) {
      const auto& robot = map.robots()[i];
      if (!robot.estimate) continue;
      rows.add(robot.name + ", estimated", [&](double u, double v) {
        detail::robotSymbol(svg, u - 7.0, v, 0.0, detail::robotColour(i), false, nullptr, 0.55);
      });
    }
    if (!scene.true_robots.empty()) {
      rows.add("robot, true pose", [&](double u, double v) {
        detail::robotSymbol(svg, u - 7.0, v, 0.0, detail::kTruthColour, true, nullptr, 0.55);
      });
    }
    if (!ellipses.empty()) {
      rows.add(percent, [&](double u, double v) {
        detail::ellipseSymbol(svg, SvgFrame{MapBounds{0, 0, 0, 0, false}, 1.0, u, v}, 0.0, 0.0,
                              EllipseAxes{9.0, 5.0, 0.5}, detail::kUnknownColour, false, true);
      });
    }
    if (!scene.walls.empty()) {
      rows.add("wall", [&](double u, double v) {
        SvgStyle wall;
        wall.stroke = "#3c3c3c";
        wall.stroke_width = 4.0;
        svg.line(u - 9.0, v, u + 9.0, v, wall);
      });
    }
    for (const auto& name : not_localized) {
      rows.add(name + ": not localized", [&](double u, double v) {
        SvgStyle cross;
        cross.stroke = detail::kConflictColour;
        cross.stroke_width = 2.0;
        svg.line(u - 5.0, v - 5.0, u + 5.0, v + 5.0, cross);
        svg.line(u - 5.0, v + 5.0, u + 5.0, v - 5.0, cross);
      });
    }
    rows.add("map frame: x right, y up", [](double, double) {});
    svg.endGroup();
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
