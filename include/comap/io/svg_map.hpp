/// @file
/// SVG picture of a shared map: area, walls, landmarks, robots (coloured by robot or by group),
/// truth, 95 % ellipses, legend, scale, and a panel of the landmark errors magnified.
#pragma once

#include <comap/core/geometry.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/result.hpp>
#include <comap/io/file_output.hpp>
#include <comap/io/svg.hpp>
#include <comap/map/shared_map.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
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

/// @brief The layout of a plot of @p content (grown by the margin) beside a legend of the given
/// size, at least as wide as a title of @p title_characters characters (16 px bold).
inline PlotLayout layoutPlot(const MapBounds& content, double margin_m, double pixels_per_metre, double plot_size_px,
                             bool has_title, double legend_width, double legend_height,
                             std::size_t title_characters = 0) {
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
  layout.width = std::max(layout.width, layout.frame.left + 10.0 * double(title_characters) + 12.0);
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

inline const char* const kWallColour = "#3c3c3c";

template <typename Scalar>
void drawWalls(SvgDocument& svg, const SvgFrame& frame, const std::vector<Segment2<Scalar>>& walls, LabelPlacer& labels) {
  if (walls.empty()) return;
  svg.beginGroup("walls", "stroke-linecap=\"square\"");
  SvgStyle style;
  style.stroke = kWallColour;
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

/// Robot colours, by robot or group index (blue, orange, green, teal, brown, pink, olive, grey).
inline const char* robotColour(std::size_t index) {
  static const char* const palette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#17becf",
                                        "#8c564b", "#e377c2", "#bcbd22", "#7f7f7f"};
  return palette[index % (sizeof palette / sizeof palette[0])];
}

// Symbols: the map's elements carry a class naming what they are; legend samples "legend-symbol".
inline void knownSymbol(SvgDocument& svg, double u, double v, const std::string& css_class = "known-landmark") {
  SvgStyle style;
  style.fill = kKnownColour;
  style.stroke = "#ffffff";
  style.stroke_width = 1.5;
  svg.circle(u, v, kKnownRadius, style, css_class);
}

/// A diamond of half-diagonal @p half [px], purple (red when @p conflict).
inline void unknownSymbol(SvgDocument& svg, double u, double v, bool conflict, const std::string& css_class,
                          double half = kUnknownHalf) {
  SvgStyle style;
  style.fill = conflict ? kConflictColour : kUnknownColour;
  style.stroke = "#ffffff";
  style.stroke_width = 1.2;
  svg.polygon({{u, v - half}, {u + half, v}, {u, v + half}, {u - half, v}}, style, css_class);
}

inline void truthSymbol(SvgDocument& svg, double u, double v, const std::string& css_class = "true-landmark") {
  SvgStyle style;
  style.stroke = kTruthColour;
  style.stroke_width = 1.5;
  svg.rect(u - kTruthHalf, v - kTruthHalf, 2.0 * kTruthHalf, 2.0 * kTruthHalf, style, css_class);
}

/// The dashed grey line from a true position to its estimate, @p width px wide.
inline void errorLine(SvgDocument& svg, double u1, double v1, double u2, double v2, const std::string& css_class,
                      double width = 1.2) {
  SvgStyle style;
  style.stroke = kTruthColour;
  style.stroke_width = width;
  style.dash = "3 2";
  svg.line(u1, v1, u2, v2, style, css_class);
}

/// How a robot symbol looks: its colour, dashed outline for a true pose, size (1: the map's symbol).
struct RobotLook {
  std::string colour;
  bool truth = false;
  double size = 1.0;
  std::string halo;  ///< when set, the symbol is drawn on a solid outline of this colour first
};

/// A robot body and its heading arrow (a line, class "robot-heading", from the centre, then a head);
/// @p css_class overrides the classes ("legend-symbol" in the legend, where @p labels is null).
inline void robotSymbol(SvgDocument& svg, double u, double v, double heading, const RobotLook& look,
                        LabelPlacer* labels, const std::string& css_class = "") {
  const double du = std::cos(heading), dv = -std::sin(heading);  // picture y grows downwards
  const double length = look.size * kArrowLength, radius = look.size * kRobotRadius, head = look.size * 9.0;
  const double tip_u = u + length * du, tip_v = v + length * dv;
  const double base_u = u + (length - head) * du, base_v = v + (length - head) * dv;
  const double half = look.size * 5.0;
  const std::vector<std::pair<double, double>> arrowhead_points = {
      {tip_u, tip_v}, {base_u - half * dv, base_v + half * du}, {base_u + half * dv, base_v - half * du}};
  const double line_width = (look.truth ? 1.5 : 2.5) * std::min(1.0, std::sqrt(look.size));  // thinner when small
  const auto name = [&](const char* estimated, const char* true_pose) {
    return !css_class.empty() ? css_class : std::string(look.truth ? true_pose : estimated);
  };
  if (!look.halo.empty()) {
    SvgStyle outline;
    outline.stroke = look.halo;
    outline.stroke_width = line_width + 2.0;
    svg.circle(u, v, radius, outline, name("robot-halo", "true-robot-halo"));
    svg.line(u, v, base_u, base_v, outline, name("robot-halo", "true-robot-halo"));
    outline.fill = look.halo;
    outline.stroke_width = 2.0;
    svg.polygon(arrowhead_points, outline, name("robot-halo", "true-robot-halo"));
  }
  SvgStyle body;
  body.fill = look.truth ? "none" : look.colour;
  body.fill_opacity = look.truth ? 1.0 : 0.3;
  body.stroke = look.colour;
  body.stroke_width = line_width;
  if (look.truth) body.dash = "3 2";
  svg.circle(u, v, radius, body, name("robot", "true-robot"));
  SvgStyle shaft;
  shaft.stroke = look.colour;
  shaft.stroke_width = line_width;
  if (look.truth) shaft.dash = "3 2";
  svg.line(u, v, base_u, base_v, shaft, name("robot-heading", "true-robot-heading"));
  SvgStyle arrowhead;
  arrowhead.fill = look.colour;
  svg.polygon(arrowhead_points, arrowhead, name("robot-arrowhead", "true-robot-arrowhead"));
  if (labels != nullptr) {
    labels->addObstacle({u - radius, v - radius, u + radius, v + radius});
    labels->addObstacleLine(u, v, tip_u, tip_v);
  }
}

/// A confidence ellipse at picture (u, v); @p scale [px/m] turns its axes into pixels.
inline void ellipseSymbol(SvgDocument& svg, double u, double v, double scale, const EllipseAxes& axes,
                          const std::string& colour, bool dashed, const std::string& css_class = "covariance") {
  SvgStyle style;
  style.fill = colour;
  style.fill_opacity = 0.12;
  style.stroke = colour;
  style.stroke_width = 1.2;
  if (dashed) style.dash = "4 3";
  svg.ellipse(u, v, axes.major * scale, axes.minor * scale, SvgFrame::rotationDegrees(axes.angle), style, css_class);
}

/// A wall's line, centred at (u, v), @p half_length [px] either side (the legend's sample).
inline void wallSample(SvgDocument& svg, double u, double v, double half_length) {
  SvgStyle wall;
  wall.stroke = kWallColour;
  wall.stroke_width = 4.0;
  svg.line(u - half_length, v, u + half_length, v, wall, "legend-symbol");
}

/// A legend: rows of a symbol (drawn by a callback at its centre) and a text, in a framed box.
class Legend {
 public:
  static constexpr double kRowHeight = 22.0;
  static constexpr double kTextSize = 12.0;

  void add(std::string text, std::function<void(SvgDocument&, double, double)> draw) {
    rows_.push_back({std::move(text), std::move(draw)});
  }
  bool empty() const { return rows_.empty(); }
  /// Box width [px]: room for the longest text (0.62 em a character, DejaVu Sans' average
  /// advance with a little to spare) and 8 px, at least @p at_least.
  double width(double at_least = 200.0) const {
    std::size_t longest = 0;
    for (const Row& row : rows_) longest = std::max(longest, row.text.size());
    return std::max(at_least, 38.0 + 0.62 * kTextSize * double(longest) + 8.0);
  }
  double height() const { return rows_.empty() ? 0.0 : 12.0 + double(rows_.size()) * kRowHeight; }

  /// The box at (x, y), @p width wide, in a group of class "legend"; symbols centred at x + 20.
  void draw(SvgDocument& svg, double x, double y, double width) const {
    svg.beginGroup("legend");
    SvgStyle box;
    box.fill = "#ffffff";
    box.stroke = "#bbbbbb";
    svg.rect(x, y, width, height(), box, "legend-box");
    double row_y = y + 6.0;
    for (const Row& row : rows_) {
      if (row.draw) row.draw(svg, x + 20.0, row_y + 11.0);
      SvgTextStyle style;
      style.size = kTextSize;
      svg.text(x + 38.0, row_y + 15.0, row.text, style, "legend-text");
      row_y += kRowHeight;
    }
    svg.endGroup();
  }

 private:
  struct Row {
    std::string text;
    std::function<void(SvgDocument&, double, double)> draw;
  };
  std::vector<Row> rows_;
};

/// The text of a landmark label: the id, and "(conflict)" when the fusion gate failed.
inline std::string landmarkLabel(LandmarkId id, bool conflict) {
  return std::to_string(id) + (conflict ? " conflict" : "");
}

/// A length in words at a sensible unit: "2 m", "5 cm", "4 mm" (at most @p decimals decimals).
inline std::string lengthText(double metres, int decimals = 0) {
  const double magnitude = std::abs(metres);
  if (magnitude >= 1.0) return svgNumber(metres, decimals) + " m";
  if (magnitude >= 0.01 - 1e-12) return svgNumber(metres * 100.0, decimals) + " cm";
  return svgNumber(metres * 1000.0, decimals) + " mm";
}

/// The robots' groups: names in order of first appearance, the group of each robot, and counts.
struct RobotGroups {
  bool grouped = false;                ///< from MapSvgScene::robot_groups, not one per robot
  std::vector<std::string> names;
  std::vector<std::size_t> of_robot;   ///< group index of each of map.robots()
  std::vector<int> members, localized;
};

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

/// One mapped unknown landmark against its true position, for the error panel.
struct LandmarkErrorCell {
  LandmarkId id = 0;
  double dx = 0.0, dy = 0.0;  ///< estimate - truth [m], map frame
  bool conflict = false;
  bool has_ellipse = false;
  EllipseAxes axes;
};

/// @brief The size and scale of the error panel: cells of kCell px in at most 3 columns, the
/// largest error e_max drawn at most kReach px long: magnification m = the largest one-digit
/// number (1 to 9) times a power of ten with m e_max s <= kReach (s the map's px/m, m <= 9e6);
/// a ring and a bar of a nice length (niceStep) of at most 36 px.
struct ErrorPanel {
  static constexpr double kCell = 96.0;
  static constexpr double kHeader = 16.0;   ///< id and error above each cell's drawing
  static constexpr double kTitle = 24.0;
  static constexpr double kFooter = 34.0;   ///< the scale bar
  static constexpr double kReach = 34.0;
  std::size_t columns = 0, rows = 0;
  double magnification = 1.0;
  double pixels_per_metre = 1.0;  ///< in the cells: magnification times the map's
  double ring_m = 0.0;            ///< radius of the cells' ring and length of the bar [m]
  double width() const { return double(columns) * kCell; }
  double height() const { return kTitle + double(rows) * kCell + kFooter; }
};

inline ErrorPanel planErrorPanel(const std::vector<LandmarkErrorCell>& cells, double map_pixels_per_metre) {
  ErrorPanel panel;
  panel.columns = std::min<std::size_t>(cells.size(), 3);
  panel.rows = (cells.size() + panel.columns - 1) / panel.columns;
  double largest = 0.0;
  for (const auto& cell : cells) largest = std::max(largest, std::hypot(cell.dx, cell.dy));
  const double at_most = largest * map_pixels_per_metre > 1e-9 ? ErrorPanel::kReach / (largest * map_pixels_per_metre) : 1.0;
  const double limited = std::min(at_most, 1e6);
  const double power = std::pow(10.0, std::floor(std::log10(limited) + 1e-9));
  panel.magnification = std::max(1.0, std::floor(limited / power * (1.0 + 1e-9))) * power;
  panel.pixels_per_metre = panel.magnification * map_pixels_per_metre;
  panel.ring_m = niceStep(36.0 / panel.pixels_per_metre);
  return panel;
}

/// "x20", "x2.5", "x0.5": the magnification in words.
inline std::string magnificationText(double magnification) { return "x" + svgNumber(magnification, 3); }

/// The error panel at (x, y): a title, one cell per landmark (truth at the centre, the estimate at
/// truth + m (estimate - truth), a ring of radius ring_m), a bar of ring_m.
inline void drawErrorPanel(SvgDocument& svg, double x, double y, const ErrorPanel& panel,
                           const std::vector<LandmarkErrorCell>& cells, bool ellipses) {
  const double s = panel.pixels_per_metre;
  const double ring_px = panel.ring_m * s;
  svg.beginGroup("error-panel");
  SvgTextStyle title;
  title.size = 12.0;
  title.bold = true;
  svg.text(x, y + 14.0, "Landmark errors, drawn " + magnificationText(panel.magnification), title, "error-panel-title");
  for (std::size_t k = 0; k < cells.size(); ++k) {
    const LandmarkErrorCell& cell = cells[k];
    const std::size_t column = k % panel.columns, row = k / panel.columns;  // cells fill the panel row by row
    const double cx = x + double(column) * ErrorPanel::kCell;
    const double cy = y + ErrorPanel::kTitle + double(row) * ErrorPanel::kCell;
    const std::string clip = "error-cell-" + std::to_string(k);
    svg.addDefinition("<clipPath id=\"" + clip + "\"><rect x=\"" + svgNumber(cx + 2.0) + "\" y=\"" +
                      svgNumber(cy + ErrorPanel::kHeader) + "\" width=\"" + svgNumber(ErrorPanel::kCell - 4.0) +
                      "\" height=\"" + svgNumber(ErrorPanel::kCell - ErrorPanel::kHeader - 2.0) + "\"/></clipPath>\n");
    SvgStyle frame;
    frame.fill = "#fbfbfb";
    frame.stroke = "#cccccc";
    svg.rect(cx + 2.0, cy + 2.0, ErrorPanel::kCell - 4.0, ErrorPanel::kCell - 4.0, frame, "error-cell");
    const double u = cx + ErrorPanel::kCell / 2.0;
    const double v = cy + ErrorPanel::kHeader + (ErrorPanel::kCell - ErrorPanel::kHeader) / 2.0;
    const double eu = u + cell.dx * s, ev = v - cell.dy * s;
    svg.beginGroup("error-cell-drawing", "clip-path=\"url(#" + clip + ")\"");
    SvgStyle cross;
    cross.stroke = "#e2e2e2";
    svg.line(cx + 2.0, v, cx + ErrorPanel::kCell - 2.0, v, cross);
    svg.line(u, cy + ErrorPanel::kHeader, u, cy + ErrorPanel::kCell - 2.0, cross);
    SvgStyle ring;
    ring.stroke = "#b5b5b5";
    ring.dash = "2 2";
    svg.circle(u, v, ring_px, ring, "error-ring");
    const std::string colour = cell.conflict ? kConflictColour : kUnknownColour;
    if (ellipses && cell.has_ellipse) ellipseSymbol(svg, eu, ev, s, cell.axes, colour, cell.conflict, "error-covariance");
    SvgStyle vector;
    vector.stroke = colour;
    vector.stroke_width = 2.0;
    svg.line(u, v, eu, ev, vector, "error-vector");
    truthSymbol(svg, u, v, "error-truth");
    unknownSymbol(svg, eu, ev, cell.conflict, "error-estimate", 5.0);
    svg.endGroup();
    SvgTextStyle id;
    id.size = 12.0;
    id.bold = true;
    id.fill = colour;
    svg.text(cx + 7.0, cy + 15.0, landmarkLabel(cell.id, cell.conflict), id, "error-id");
    SvgTextStyle error;
    error.size = 11.0;
    error.anchor = "end";
    error.fill = "#333333";
    svg.text(cx + ErrorPanel::kCell - 7.0, cy + 15.0, lengthText(std::hypot(cell.dx, cell.dy), 1), error, "error-size");
  }
  const double bar_y = y + ErrorPanel::kTitle + double(panel.rows) * ErrorPanel::kCell + 8.0;
  SvgStyle bar;
  bar.fill = "#222222";
  svg.rect(x + 2.0, bar_y, ring_px, 5.0, bar, "error-scale-bar");
  SvgTextStyle note;
  note.size = 11.0;
  svg.text(x + 2.0, bar_y + 20.0, "bar, dashed rings: " + lengthText(panel.ring_m) + " (errors drawn " +
           magnificationText(panel.magnification) + ")", note, "error-scale-text");
  svg.endGroup();
}

}  // namespace detail

/// @brief Draw @p map (solved; an unsolved map shows its known landmarks only) with @p scene as SVG.
/// Map frame x right, y up; the picture's y axis points down. Known landmarks: black circles;
/// unknown estimates: purple diamonds (red when two robots' placements failed the fusion gate);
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
    detail::unknownSymbol(svg, u, v, landmark.conflict, landmark.conflict ? "unknown-landmark conflict" : "unknown-landmark");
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
    const std::string colour = detail::robotColour(groups.of_robot[i]);
    detail::robotSymbol(svg, u, v, double(pose.heading), {colour, false, robot_size, ""}, &labels);
    if (!groups.grouped) pending.push_back({u, v, robot_size * detail::kRobotRadius, robot.name, colour});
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
