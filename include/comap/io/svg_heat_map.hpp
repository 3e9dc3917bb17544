/// @file
/// SVG heat map of a scalar over a grid of map positions (e.g. predicted position sigma), viridis
/// colours with a colour legend, missing values grey, optionally walls, landmarks and robots on top.
#pragma once

#include <comap/core/geometry.hpp>
#include <comap/core/grid.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/result.hpp>
#include <comap/io/file_output.hpp>
#include <comap/io/svg.hpp>
#include <comap/io/svg_map.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

namespace comap::io {

/// What to draw over the heat map.
template <typename Scalar> struct HeatMapOverlay {
  std::vector<Segment2<Scalar>> walls;
  Polygon2<Scalar> area;                        ///< outline only
  std::vector<MapPoint<Scalar>> known_landmarks;  ///< black circles with their ids
  std::vector<MapPoint<Scalar>> unknown_landmarks;  ///< purple diamonds with their ids
  std::vector<NamedPose<Scalar>> robots;        ///< outlined robots with heading arrows and names
};

/// Options of the heat map. Programmer errors (non-finite options other than the NaN defaults) assert.
struct HeatMapOptions {
  std::string title;                       ///< above the plot when not empty
  std::string value_label = "value";       ///< above the colour bar, e.g. "position sigma [m]"
  std::string missing_label = "no value";  ///< beside the grey swatch, e.g. "not localizable"
  /// Colour range: values at or below colour_min get the darkest colour, at or above colour_max the
  /// brightest; NaN: the smallest / largest finite value of the grid.
  double colour_min = std::numeric_limits<double>::quiet_NaN();
  double colour_max = std::numeric_limits<double>::quiet_NaN();
  int value_decimals = 3;                  ///< digits after the point in the colour bar's tick labels
  double pixels_per_metre = 0.0;           ///< 0: the plot's longer side is plot_size_px
  double plot_size_px = 600.0;
  double margin_m = -1.0;                  ///< around grid and overlay [m]; < 0: 5 % of the larger extent
  bool scale_bar = true;
  bool grid = true;                        ///< axis ticks [m] (grid lines are drawn under the cells)
};

/// Grey of the cells without a value.
inline constexpr const char* kHeatMapMissingColour = "#a0a0a0";

namespace detail {

/// The look of the overlay's robots: white and dashed on a dark outline, readable on any colour.
inline RobotLook heatMapRobotLook(double size) { return {"#ffffff", true, size, "#222222"}; }

}  // namespace detail

/// @brief Draw @p grid as an SVG heat map: one rectangle per cell, coloured by viridisColour((v -
/// min) / (max - min)) over the colour range, NaN cells grey; a colour bar with ticks at nice
/// steps and at both ends, ">=" / "<=" on its ends when values lie beyond a given range; @p overlay on
/// top, and a legend of its symbols. Cells tile the grid without gaps at any zoom: each edge is
/// rounded once and shared, and each cell's rectangle reaches across its right and upper
/// neighbours (never beyond the grid), which are drawn after it and cover it, so that an
/// anti-aliased edge blends two cells' colours and never shows the background.
/// @return the SVG document, or kEmptyInput (no cells), kInvalidGrid (a non-positive or
/// non-finite cell size, or values.size() != columns * rows) or kNonFiniteInput (an infinite
/// value, a non-finite corner or overlay coordinate)
template <typename Scalar>
Result<std::string> heatMapSvgString(const Grid2<Scalar>& grid, const HeatMapOverlay<Scalar>& overlay = {},
                                     const HeatMapOptions& options = {}) {
  if (grid.columns <= 0 || grid.rows <= 0) return Error::kEmptyInput;
  const double dx = double(grid.cell_size.x()), dy = double(grid.cell_size.y());
  if (!(std::isfinite(dx) && std::isfinite(dy) && dx > 0.0 && dy > 0.0) ||
      grid.values.size() != std::size_t(grid.columns) * std::size_t(grid.rows)) {
    return Error::kInvalidGrid;
  }
  if (!grid.min_corner.allFinite()) return Error::kNonFiniteInput;
  double low = std::numeric_limits<double>::infinity(), high = -low;
  for (const Scalar value : grid.values) {
    if (std::isnan(value)) continue;
    if (std::isinf(value)) return Error::kNonFiniteInput;
    low = std::min(low, double(value));
    high = std::max(high, double(value));
  }
  const bool any_value = low <= high;
  if (!detail::finiteScene(overlay.walls, overlay.area)) return Error::kNonFiniteInput;
  for (const auto* points : {&overlay.known_landmarks, &overlay.unknown_landmarks}) {
    for (const auto& point : *points) {
      if (!point.p_map.allFinite()) return Error::kNonFiniteInput;
    }
  }
  for (const auto& robot : overlay.robots) {
    if (!robot.T_map_robot.isFinite()) return Error::kNonFiniteInput;
  }
  COMAP_ASSERT(std::isnan(options.colour_min) || std::isfinite(options.colour_min));
  COMAP_ASSERT(std::isnan(options.colour_max) || std::isfinite(options.colour_max));
  double colour_min = std::isnan(options.colour_min) ? (any_value ? low : 0.0) : options.colour_min;
  double colour_max = std::isnan(options.colour_max) ? (any_value ? high : 1.0) : options.colour_max;
  if (colour_max < colour_min) {
    // One end set beyond the data's other end: the range collapses onto the end that was set.
    if (!std::isnan(options.colour_min) && !std::isnan(options.colour_max)) return Error::kInvalidGrid;
    if (std::isnan(options.colour_max)) colour_max = colour_min;
    else colour_min = colour_max;
  }
  const bool flat = colour_max - colour_min <= 1e-12 * std::max(1.0, std::abs(colour_max));
  if (flat) colour_max = colour_min + 1.0;
  const auto colourOf = [&](double value) {
    return svgColour(viridisColour(flat ? 0.5 : (value - colour_min) / (colour_max - colour_min)));
  };

  const double x0 = double(grid.min_corner.x()), y0 = double(grid.min_corner.y());
  MapBounds content;
  content.add(x0, y0);
  content.add(x0 + grid.columns * dx, y0 + grid.rows * dy);
  detail::addSceneBounds(content, overlay.walls, overlay.area);
  for (const auto* points : {&overlay.known_landmarks, &overlay.unknown_landmarks}) {
    for (const auto& point : *points) content.add(double(point.p_map.x()), double(point.p_map.y()));
  }
  for (const auto& robot : overlay.robots) content.add(double(robot.T_map_robot.x), double(robot.T_map_robot.y));
  const double extent = std::max(content.max_x - content.min_x, content.max_y - content.min_y);
  const double margin = options.margin_m >= 0.0 ? options.margin_m : 0.05 * extent;

  // Below the colour bar, a legend of every kind of symbol drawn over the cells.
  detail::Legend symbols;
  if (!overlay.robots.empty()) {
    symbols.add("robot, heading", [](SvgDocument& svg, double u, double v) {
      detail::robotSymbol(svg, u - 7.0, v, 0.0, detail::heatMapRobotLook(0.55), nullptr, "legend-symbol");
    });
  }
  if (!overlay.known_landmarks.empty()) {
    symbols.add("known landmark", [](SvgDocument& svg, double u, double v) { detail::knownSymbol(svg, u, v, "legend-symbol"); });
  }
  if (!overlay.unknown_landmarks.empty()) {
    symbols.add("unknown landmark", [](SvgDocument& svg, double u, double v) {
      detail::unknownSymbol(svg, u, v, false, "legend-symbol");
    });
  }
  if (!overlay.walls.empty()) {
    symbols.add("wall", [](SvgDocument& svg, double u, double v) { detail::wallSample(svg, u, v, 9.0); });
  }
  if (overlay.area.size() >= 3) {
    symbols.add("area outline", [](SvgDocument& svg, double u, double v) {
      SvgStyle outline;
      outline.stroke = "#b8b2a0";
      svg.line(u - 9.0, v, u + 9.0, v, outline, "legend-symbol");
    });
  }
  constexpr double kColourLegendHeight = 306.0;  // value label, bar, range notes, missing swatch
  const double legend_width = std::max(150.0, symbols.empty() ? 0.0 : symbols.width(150.0));
  const double legend_height = kColourLegendHeight + symbols.height();
  const detail::PlotLayout layout = detail::layoutPlot(content, margin, options.pixels_per_metre, options.plot_size_px,
                                                       !options.title.empty(), legend_width, legend_height,
                                                       options.title.size());
  const SvgFrame& frame = layout.frame;
  SvgDocument svg(layout.width, layout.height);
  detail::drawTitle(svg, layout, options.title);
  if (options.grid) detail::drawGrid(svg, frame);

  // Cells, row 0 (lowest) first, left to right: every edge rounded once to the 0.01 px svgNumber()
  // writes, shared by the cells on both sides; each rectangle reaches to the far edge of its right
  // and upper neighbours (drawn after it), so that what shows of it is its own cell, and the
  // background never shows through an anti-aliased edge (a half-covered pixel of the later cell
  // lies on the earlier one, not on white).
  const auto rounded = [](double value) { return std::round(value * 100.0) / 100.0; };
  std::vector<double> edge_u(std::size_t(grid.columns) + 1), edge_v(std::size_t(grid.rows) + 1);
  for (int column = 0; column <= grid.columns; ++column) edge_u[std::size_t(column)] = rounded(frame.u(x0 + column * dx));
  for (int row = 0; row <= grid.rows; ++row) edge_v[std::size_t(row)] = rounded(frame.v(y0 + row * dy));
  svg.beginGroup("heat-map", "shape-rendering=\"crispEdges\"");
  for (int row = 0; row < grid.rows; ++row) {
    const double top = edge_v[std::size_t(std::min(row + 2, grid.rows))];
    const double bottom = edge_v[std::size_t(row)];
    for (int column = 0; column < grid.columns; ++column) {
      const double left = edge_u[std::size_t(column)];
      const double right = edge_u[std::size_t(std::min(column + 2, grid.columns))];
      const double value = double(grid.values[std::size_t(row) * std::size_t(grid.columns) + std::size_t(column)]);
      SvgStyle style;
      style.fill = std::isnan(value) ? kHeatMapMissingColour : colourOf(value);
      svg.rect(left, top, right - left, bottom - top, style, std::isnan(value) ? "cell missing" : "cell");
    }
  }
  svg.endGroup();

  detail::drawArea(svg, frame, overlay.area, false);
  LabelPlacer labels;
  detail::drawWalls(svg, frame, overlay.walls, labels);
  struct Label {
    double u, v, clearance;
    std::string text;
  };
  std::vector<Label> pending;
  for (const auto& robot : overlay.robots) {
    const double u = frame.u(double(robot.T_map_robot.x)), v = frame.v(double(robot.T_map_robot.y));
    detail::robotSymbol(svg, u, v, double(robot.T_map_robot.heading), detail::heatMapRobotLook(1.0), &labels);
    pending.push_back({u, v, detail::kRobotRadius, robot.name});
  }
  for (const auto& landmark : overlay.known_landmarks) {
    const double u = frame.u(double(landmark.p_map.x())), v = frame.v(double(landmark.p_map.y()));
    detail::knownSymbol(svg, u, v);
    labels.addObstacle({u - detail::kKnownRadius, v - detail::kKnownRadius, u + detail::kKnownRadius,
                        v + detail::kKnownRadius});
    pending.push_back({u, v, detail::kKnownRadius, std::to_string(landmark.id)});
  }
  for (const auto& landmark : overlay.unknown_landmarks) {
    const double u = frame.u(double(landmark.p_map.x())), v = frame.v(double(landmark.p_map.y()));
    detail::unknownSymbol(svg, u, v, false, "unknown-landmark");
    labels.addObstacle({u - detail::kUnknownHalf, v - detail::kUnknownHalf, u + detail::kUnknownHalf,
                        v + detail::kUnknownHalf});
    pending.push_back({u, v, detail::kUnknownHalf, std::to_string(landmark.id)});
  }
  svg.beginGroup("labels");
  for (const auto& label : pending) {
    const auto [x, y] = labels.place(label.u, label.v, label.clearance, label.text, detail::kLabelSize);
    SvgTextStyle style;
    style.size = detail::kLabelSize;
    style.bold = true;
    style.halo = true;
    svg.text(x, y, label.text, style, "label");
  }
  svg.endGroup();
  detail::drawPlotBorder(svg, frame);
  if (options.scale_bar) detail::drawScaleBar(svg, frame);

  // Colour bar: a vertical gradient through the viridis samples, high values on top.
  std::string gradient = "<linearGradient id=\"colour-bar\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">\n";
  for (std::size_t i = 0; i < kViridisSamples.size(); ++i) {
    gradient += "<stop offset=\"" + svgNumber(double(i) / double(kViridisSamples.size() - 1), 4) +
                "\" stop-color=\"" + svgColour(kViridisSamples[i]) + "\"/>\n";
  }
  svg.addDefinition(gradient + "</linearGradient>\n");
  svg.beginGroup("colour-legend");
  const double bar_x = layout.legend_x + 6.0, bar_top = layout.legend_y + 30.0, bar_height = 220.0;
  SvgTextStyle heading;
  heading.size = 12.0;
  heading.bold = true;
  svg.text(layout.legend_x, layout.legend_y + 14.0, options.value_label, heading);
  SvgStyle bar;
  bar.fill = "url(#colour-bar)";
  bar.stroke = "#555555";
  svg.rect(bar_x, bar_top, 22.0, bar_height, bar, "colour-bar");
  SvgStyle tick;
  tick.stroke = "#333333";
  SvgTextStyle tick_label;
  tick_label.size = 11.0;
  const auto barV = [&](double value) { return bar_top + bar_height * (1.0 - (value - colour_min) / (colour_max - colour_min)); };
  const bool above = any_value && high > colour_max, below = any_value && low < colour_min;
  if (!flat) {
    // Both ends labelled, nice steps between them where they do not crowd an end.
    const auto drawTick = [&](double value) {
      const double v = barV(value);
      svg.line(bar_x + 22.0, v, bar_x + 27.0, v, tick);
      svg.text(bar_x + 30.0, v + 4.0, svgNumber(value, options.value_decimals), tick_label);
    };
    drawTick(colour_min);
    drawTick(colour_max);
    const double step = niceStep((colour_max - colour_min) / 4.0);
    for (double value = std::ceil(colour_min / step - 1e-9) * step; value <= colour_max + 1e-9 * step; value += step) {
      if (std::abs(barV(value) - barV(colour_min)) >= 14.0 && std::abs(barV(value) - barV(colour_max)) >= 14.0) {
        drawTick(value);
      }
    }
  } else {
    svg.text(bar_x + 30.0, bar_top + bar_height / 2.0 + 4.0, svgNumber(colour_min, options.value_decimals), tick_label);
  }
  tick_label.size = 10.0;
  if (above) svg.text(bar_x, bar_top - 4.0, "top: >= " + svgNumber(colour_max, options.value_decimals), tick_label);
  if (below) svg.text(bar_x, bar_top + bar_height + 13.0, "bottom: <= " + svgNumber(colour_min, options.value_decimals), tick_label);
  SvgStyle missing;
  missing.fill = kHeatMapMissingColour;
  missing.stroke = "#555555";
  const double swatch_y = bar_top + bar_height + 26.0;
  svg.rect(bar_x, swatch_y, 22.0, 16.0, missing, "missing-swatch");
  tick_label.size = 11.0;
  svg.text(bar_x + 30.0, swatch_y + 12.0, options.missing_label, tick_label);
  svg.endGroup();
  if (!symbols.empty()) symbols.draw(svg, layout.legend_x, layout.legend_y + kColourLegendHeight, legend_width);
  return svg.str();
}

/// @brief heatMapSvgString() to @p out; nothing is written on error.
template <typename Scalar>
Status writeHeatMapSvg(const Grid2<Scalar>& grid, std::ostream& out, const HeatMapOverlay<Scalar>& overlay = {},
                       const HeatMapOptions& options = {}) {
  const Result<std::string> svg = heatMapSvgString(grid, overlay, options);
  if (!svg) return svg.error();
  out << *svg;
  return {};
}

/// @brief heatMapSvgString() to @p path whole or not at all (writeFileWhole); nothing on error.
/// @return the errors of heatMapSvgString(), or kIoError
template <typename Scalar>
Status writeHeatMapSvgFile(const Grid2<Scalar>& grid, const std::string& path,
                           const HeatMapOverlay<Scalar>& overlay = {}, const HeatMapOptions& options = {}) {
  const Result<std::string> svg = heatMapSvgString(grid, overlay, options);
  if (!svg) return svg.error();
  return writeFileWhole(path, *svg);
}

}  // namespace comap::io

#ifdef COMAP_IO_INSTANCE
namespace comap::io {
COMAP_IO_INSTANCE Result<std::string> heatMapSvgString(const Grid2<float>&, const HeatMapOverlay<float>&, const HeatMapOptions&);
COMAP_IO_INSTANCE Result<std::string> heatMapSvgString(const Grid2<double>&, const HeatMapOverlay<double>&, const HeatMapOptions&);
}  // namespace comap::io
#endif
