/// @file
/// The error panel of the map picture: beside the map, one cell per mapped unknown landmark with a
/// true position, its error (estimate - truth) magnified by a stated factor, with a scale bar.
#pragma once

#include <comap/core/types.hpp>
#include <comap/io/svg.hpp>
#include <comap/io/svg_map_symbols.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

namespace comap::io::detail {

/// A length in words at a sensible unit: "2 m", "5 cm", "4 mm" (at most @p decimals decimals).
inline std::string lengthText(double metres, int decimals = 0) {
  const double magnitude = std::abs(metres);
  if (magnitude >= 1.0) return svgNumber(metres, decimals) + " m";
  if (magnitude >= 0.01 - 1e-12) return svgNumber(metres * 100.0, decimals) + " cm";
  return svgNumber(metres * 1000.0, decimals) + " mm";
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

/// The panel for @p cells beside a map of @p map_pixels_per_metre [px/m] (see ErrorPanel).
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

}  // namespace comap::io::detail
