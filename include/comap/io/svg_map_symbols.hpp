/// @file
/// The symbols of the map pictures (landmarks, truth, robots, confidence ellipses, walls), their
/// colours and sizes, and the legend that names them.
#pragma once

#include <comap/core/result.hpp>
#include <comap/core/types.hpp>
#include <comap/io/svg.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace comap::io {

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

inline constexpr double kKnownRadius = 6.0;
inline constexpr double kUnknownHalf = 7.0;
inline constexpr double kTruthHalf = 5.0;
inline constexpr double kRobotRadius = 9.0;
inline constexpr double kArrowLength = 34.0;
inline constexpr double kLabelSize = 12.0;
inline constexpr double kYawTick = 14.0;
inline const char* const kKnownColour = "#1b1b1b";
inline const char* const kUnknownColour = "#7b3fa0";
inline const char* const kConflictColour = "#d62728";
inline const char* const kTruthColour = "#6b6b6b";
inline const char* const kWallColour = "#3c3c3c";

/// Robot colours, by robot or group index (blue, orange, green, teal, brown, pink, olive, grey).
inline const char* robotColour(std::size_t index) {
  static const char* const palette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#17becf",
                                        "#8c564b", "#e377c2", "#bcbd22", "#7f7f7f"};
  return palette[index % (sizeof palette / sizeof palette[0])];
}

// Symbols: the map's elements carry a class naming what they are; legend samples "legend-symbol".

/// An oriented landmark's yaw [rad, map frame]: a tick kYawTick px long from @p from px off the
/// symbol's centre (u, v), along the yaw (the picture's v axis points down).
inline void yawTick(SvgDocument& svg, double u, double v, double yaw, double from, const std::string& colour,
                    const std::string& css_class = "landmark-yaw") {
  SvgStyle style;
  style.stroke = colour;
  style.stroke_width = 2.5;
  const double du = std::cos(yaw), dv = -std::sin(yaw);
  svg.line(u + from * du, v + from * dv, u + (from + kYawTick) * du, v + (from + kYawTick) * dv, style, css_class);
}

/// A known landmark: a black disc of radius kKnownRadius [px], white-edged.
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

/// A true landmark position: a hollow grey square of half-side kTruthHalf [px].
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

/// A label waiting for its place: the point it names [px], the room its symbol takes round it
/// [px], its text and colour.
struct PendingLabel {
  double u, v, clearance;
  std::string text;
  std::string colour;
};

/// @brief Every label of @p pending placed clear of what @p labels holds (LabelPlacer::place) and
/// drawn bold with a halo, in a group "labels".
inline void drawLabels(SvgDocument& svg, LabelPlacer& labels, const std::vector<PendingLabel>& pending) {
  svg.beginGroup("labels");
  for (const PendingLabel& label : pending) {
    const auto [x, y] = labels.place(label.u, label.v, label.clearance, label.text, kLabelSize);
    SvgTextStyle style;
    style.size = kLabelSize;
    style.fill = label.colour;
    style.bold = true;
    style.halo = true;
    svg.text(x, y, label.text, style, "label");
  }
  svg.endGroup();
}

/// @brief Known landmarks (black discs, group "known-landmarks") and unknown ones (purple diamonds,
/// group "unknown-landmarks") at their map points through @p frame, each an obstacle for @p labels
/// and given a pending label of its id.
inline void drawLandmarkSymbols(SvgDocument& svg, const SvgFrame& frame, LabelPlacer& labels, std::vector<PendingLabel>& pending,
                                const std::vector<std::pair<LandmarkId, Vector2<double>>>& known,
                                const std::vector<std::pair<LandmarkId, Vector2<double>>>& unknown) {
  svg.beginGroup("known-landmarks");
  for (const auto& landmark : known) {
    const double u = frame.u(landmark.second.x()), v = frame.v(landmark.second.y());
    knownSymbol(svg, u, v);
    labels.addObstacle({u - kKnownRadius, v - kKnownRadius, u + kKnownRadius, v + kKnownRadius});
    pending.push_back({u, v, kKnownRadius, std::to_string(landmark.first), kKnownColour});
  }
  svg.endGroup();
  svg.beginGroup("unknown-landmarks");
  for (const auto& landmark : unknown) {
    const double u = frame.u(landmark.second.x()), v = frame.v(landmark.second.y());
    unknownSymbol(svg, u, v, false, "unknown-landmark");
    labels.addObstacle({u - kUnknownHalf, v - kUnknownHalf, u + kUnknownHalf, v + kUnknownHalf});
    pending.push_back({u, v, kUnknownHalf, std::to_string(landmark.first), kUnknownColour});
  }
  svg.endGroup();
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

  /// Append a row: @p text beside the symbol @p draw draws (none when @p draw is empty).
  void add(std::string text, std::function<void(SvgDocument&, double, double)> draw) {
    rows_.push_back({std::move(text), std::move(draw)});
  }
  /// Whether the legend has no rows.
  bool empty() const { return rows_.empty(); }
  /// Box width [px]: room for the longest text (0.62 em a character, DejaVu Sans' average
  /// advance with a little to spare) and 8 px, at least @p at_least.
  double width(double at_least = 200.0) const {
    std::size_t longest = 0;
    for (const Row& row : rows_) longest = std::max(longest, row.text.size());
    return std::max(at_least, 38.0 + 0.62 * kTextSize * double(longest) + 8.0);
  }
  /// Box height [px]: 12 px and kRowHeight a row; 0 without rows.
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

}  // namespace detail
}  // namespace comap::io
