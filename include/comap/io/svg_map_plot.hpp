/// @file
/// The frame of the map pictures: layout of the plot beside its legend column, title, grid and
/// ticks, border, scale bar, clip path, and the scene's area and walls.
#pragma once

#include <comap/core/geometry.hpp>
#include <comap/core/result.hpp>
#include <comap/io/svg.hpp>
#include <comap/io/svg_map_symbols.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace comap::io::detail {

/// Whether @p value is neither NaN nor infinite.
inline bool finite(double value) { return std::isfinite(value); }

/// Whether every wall end and area vertex is finite.
template <typename Scalar> bool finiteScene(const std::vector<Segment2<Scalar>>& walls, const Polygon2<Scalar>& area) {
  for (const auto& wall : walls) {
    if (!wall.a.allFinite() || !wall.b.allFinite()) return false;
  }
  for (const auto& vertex : area) {
    if (!vertex.allFinite()) return false;
  }
  return true;
}

/// Grow @p bounds [m] to hold every wall end and area vertex.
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

/// The title (16 px bold) above the plot; nothing when @p title is empty.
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

/// The definition of the clip path "plot-area", the plot's rectangle.
inline std::string clipDefinition(const SvgFrame& frame) {
  return "<clipPath id=\"plot-area\"><rect x=\"" + svgNumber(frame.left) + "\" y=\"" + svgNumber(frame.top) +
         "\" width=\"" + svgNumber(frame.width()) + "\" height=\"" + svgNumber(frame.height()) + "\"/></clipPath>\n";
}

/// The area's outline (light floor fill when @p filled); nothing below 3 vertices.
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

/// The walls as thick dark lines, each one an obstacle of @p labels.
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

}  // namespace comap::io::detail
