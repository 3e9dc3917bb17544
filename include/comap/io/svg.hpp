/// @file
/// Low-level SVG writing shared by the map and heat-map writers: numbers, escaping, colours, the
/// map-to-picture transform, a document builder and a label placer.
#pragma once

#include <comap/core/angles.hpp>

#include <comap/core/result.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <locale>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace comap::io {

/// @brief @p value with at most @p decimals digits after the point, trailing zeros and a trailing
/// point dropped, never "-0", '.' as decimal point whatever the global locale ("1.5", "-2", "0").
/// @param value finite
inline std::string svgNumber(double value, int decimals = 2) {
  COMAP_ASSERT(std::isfinite(value) && decimals >= 0 && decimals <= 12);
  std::ostringstream out;
  out.imbue(std::locale::classic());
  out << std::fixed << std::setprecision(decimals) << value;
  std::string text = out.str();
  if (text.find('.') != std::string::npos) {
    while (text.back() == '0') text.pop_back();
    if (text.back() == '.') text.pop_back();
  }
  if (text == "-0") text = "0";
  return text;
}

/// @brief @p text with & < > " ' replaced by XML character entities, safe in content and attributes.
inline std::string xmlEscape(const std::string& text) {
  std::string escaped;
  escaped.reserve(text.size());
  for (const char ch : text) {
    switch (ch) {
      case '&': escaped += "&amp;"; break;
      case '<': escaped += "&lt;"; break;
      case '>': escaped += "&gt;"; break;
      case '"': escaped += "&quot;"; break;
      case '\'': escaped += "&apos;"; break;
      default: escaped += ch;
    }
  }
  return escaped;
}

/// An sRGB colour, 8 bits per channel.
struct Rgb {
  int r = 0;
  int g = 0;
  int b = 0;
};

/// @return "#rrggbb" (lower-case hex) for @p colour, channels clamped to [0, 255]
inline std::string svgColour(const Rgb& colour) {
  const auto channel = [](int value) { return std::clamp(value, 0, 255); };
  char text[8];
  std::snprintf(text, sizeof text, "#%02x%02x%02x", channel(colour.r), channel(colour.g), channel(colour.b));
  return text;
}

/// Nine evenly spaced samples of the viridis colour map (van der Walt and Smith 2015, public domain),
/// dark blue-violet (low) to yellow (high); perceptually uniform and readable when printed grey.
inline constexpr std::array<Rgb, 9> kViridisSamples = {{{68, 1, 84},
                                                        {71, 45, 123},
                                                        {59, 82, 139},
                                                        {44, 114, 142},
                                                        {33, 144, 140},
                                                        {39, 173, 129},
                                                        {93, 200, 99},
                                                        {170, 220, 50},
                                                        {253, 231, 37}}};

/// @brief Viridis colour of @p t in [0, 1] (clamped): linear interpolation between kViridisSamples,
/// in sRGB, as an SVG linearGradient through the same samples interpolates.
inline Rgb viridisColour(double t) {
  COMAP_ASSERT(std::isfinite(t));
  const double position = std::clamp(t, 0.0, 1.0) * double(kViridisSamples.size() - 1);
  const std::size_t lower = std::min<std::size_t>(static_cast<std::size_t>(position), kViridisSamples.size() - 2);
  const double f = position - double(lower);
  const Rgb& a = kViridisSamples[lower];
  const Rgb& b = kViridisSamples[lower + 1];
  const auto mix = [f](int x, int y) { return static_cast<int>(std::lround(x + f * (y - x))); };
  return {mix(a.r, b.r), mix(a.g, b.g), mix(a.b, b.b)};
}

/// @brief A "nice" step for ticks or a scale bar: the largest of 1, 2, 5 times a power of ten that is
/// at most @p at_most (> 0).
inline double niceStep(double at_most) {
  COMAP_ASSERT(std::isfinite(at_most) && at_most > 0.0);
  const double power = std::pow(10.0, std::floor(std::log10(at_most)));
  for (const double mantissa : {5.0, 2.0, 1.0}) {
    if (mantissa * power <= at_most * (1.0 + 1e-9)) return mantissa * power;
  }
  return power;
}

/// An axis-aligned box in the map frame [m]; empty until a point is added.
struct MapBounds {
  double min_x = 0.0, min_y = 0.0, max_x = 0.0, max_y = 0.0;
  bool empty = true;

  void add(double x, double y) {
    if (empty) {
      min_x = max_x = x;
      min_y = max_y = y;
      empty = false;
      return;
    }
    min_x = std::min(min_x, x);
    max_x = std::max(max_x, x);
    min_y = std::min(min_y, y);
    max_y = std::max(max_y, y);
  }
};

/// @brief The map frame (x right, y up, metres) onto the picture (x right, y down, pixels):
/// u = left + (x - min_x) s,  v = top + (max_y - y) s,  s = pixels_per_metre.
struct SvgFrame {
  MapBounds bounds;               ///< the map area drawn (margin included), not empty
  double pixels_per_metre = 1.0;  ///< s > 0
  double left = 0.0;              ///< picture x of bounds.min_x [px]
  double top = 0.0;               ///< picture y of bounds.max_y [px]

  double u(double x) const { return left + (x - bounds.min_x) * pixels_per_metre; }
  double v(double y) const { return top + (bounds.max_y - y) * pixels_per_metre; }
  double width() const { return (bounds.max_x - bounds.min_x) * pixels_per_metre; }
  double height() const { return (bounds.max_y - bounds.min_y) * pixels_per_metre; }
  /// Picture angle [deg, clockwise as SVG rotate()] of a map direction at @p heading [rad, ccw].
  static double rotationDegrees(double heading) { return -heading * 180.0 / pi<double>; }
};

/// @brief Bounds grown by @p margin [m] on every side; an empty box becomes [0, 1] x [0, 1] first,
/// and a flat one is widened to 1 m along its flat axis, so that the picture is never degenerate.
inline MapBounds withMargin(MapBounds bounds, double margin) {
  if (bounds.empty) bounds = {0.0, 0.0, 1.0, 1.0, false};
  if (bounds.max_x - bounds.min_x < 1e-9) {
    bounds.min_x -= 0.5;
    bounds.max_x += 0.5;
  }
  if (bounds.max_y - bounds.min_y < 1e-9) {
    bounds.min_y -= 0.5;
    bounds.max_y += 0.5;
  }
  bounds.min_x -= margin;
  bounds.min_y -= margin;
  bounds.max_x += margin;
  bounds.max_y += margin;
  return bounds;
}

/// Paint of an SVG shape; empty strings and defaults are left out of the element.
struct SvgStyle {
  std::string fill = "none";
  std::string stroke;
  double stroke_width = 1.0;
  std::string dash;            ///< stroke-dasharray, e.g. "4 3"
  double fill_opacity = 1.0;
  double opacity = 1.0;
};

/// Font and placement of SVG text.
struct SvgTextStyle {
  double size = 12.0;             ///< font size [px]
  std::string fill = "#222222";
  std::string anchor = "start";   ///< text-anchor: start, middle or end
  bool bold = false;
  bool halo = false;              ///< a white outline under the glyphs, readable over lines
};

/// @brief Builds an SVG 1.1 document element by element. Coordinates in pixels, already mapped.
class SvgDocument {
 public:
  SvgDocument(double width, double height) : width_(width), height_(height) {}

  double width() const { return width_; }
  double height() const { return height_; }

  void line(double x1, double y1, double x2, double y2, const SvgStyle& style, const std::string& css_class = "") {
    open("line", css_class);
    attribute("x1", x1);
    attribute("y1", y1);
    attribute("x2", x2);
    attribute("y2", y2);
    paint(style);
    body_ += "/>\n";
  }

  void circle(double cx, double cy, double r, const SvgStyle& style, const std::string& css_class = "") {
    open("circle", css_class);
    attribute("cx", cx);
    attribute("cy", cy);
    attribute("r", r);
    paint(style);
    body_ += "/>\n";
  }

  /// An ellipse with semi-axes @p rx along its own x axis and @p ry, turned by @p degrees (SVG rotate).
  void ellipse(double cx, double cy, double rx, double ry, double degrees, const SvgStyle& style,
               const std::string& css_class = "") {
    open("ellipse", css_class);
    attribute("cx", cx);
    attribute("cy", cy);
    attribute("rx", rx);
    attribute("ry", ry);
    const std::string angle = svgNumber(degrees);
    if (angle != "0") {
      body_ += " transform=\"rotate(" + angle + ' ' + svgNumber(cx) + ' ' + svgNumber(cy) + ")\"";
    }
    paint(style);
    body_ += "/>\n";
  }

  void rect(double x, double y, double w, double h, const SvgStyle& style, const std::string& css_class = "") {
    open("rect", css_class);
    attribute("x", x);
    attribute("y", y);
    attribute("width", w);
    attribute("height", h);
    paint(style);
    body_ += "/>\n";
  }

  /// A closed polygon through @p points (picture coordinates).
  void polygon(const std::vector<std::pair<double, double>>& points, const SvgStyle& style,
               const std::string& css_class = "") {
    throughPoints("polygon", points, style, css_class);
  }

  /// An open line through @p points (picture coordinates).
  void polyline(const std::vector<std::pair<double, double>>& points, const SvgStyle& style,
                const std::string& css_class = "") {
    throughPoints("polyline", points, style, css_class);
  }

  /// A path of SVG path data @p d (e.g. "M 10 20 A 5 5 0 0 1 20 20": an elliptical arc).
  void path(const std::string& d, const SvgStyle& style, const std::string& css_class = "") {
    open("path", css_class);
    body_ += " d=\"" + xmlEscape(d) + '"';
    paint(style);
    body_ += "/>\n";
  }

  /// Text whose baseline starts (or is centred, or ends, by style.anchor) at (x, y).
  void text(double x, double y, const std::string& content, const SvgTextStyle& style,
            const std::string& css_class = "") {
    open("text", css_class);
    attribute("x", x);
    attribute("y", y);
    body_ += " font-size=\"" + svgNumber(style.size) + '"';
    if (style.anchor != "start") body_ += " text-anchor=\"" + style.anchor + '"';
    if (style.bold) body_ += " font-weight=\"bold\"";
    body_ += " fill=\"" + style.fill + '"';
    if (style.halo) body_ += " stroke=\"#ffffff\" stroke-width=\"3\" stroke-linejoin=\"round\" paint-order=\"stroke\"";
    body_ += '>' + xmlEscape(content) + "</text>\n";
  }

  /// Open a group; @p attributes is inserted verbatim (e.g. `clip-path="url(#plot)"`).
  void beginGroup(const std::string& css_class, const std::string& attributes = "") {
    open("g", css_class);
    if (!attributes.empty()) body_ += ' ' + attributes;
    body_ += ">\n";
    ++open_groups_;
  }
  void endGroup() {
    COMAP_ASSERT(open_groups_ > 0);
    body_ += "</g>\n";
    --open_groups_;
  }

  /// Markup for the <defs> section (gradients, clip paths), inserted verbatim.
  void addDefinition(const std::string& markup) { defs_ += markup; }

  /// @return the whole document: XML declaration, <svg> root with width, height and viewBox.
  std::string str() const {
    COMAP_ASSERT(open_groups_ == 0);
    std::string document = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    document += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" + svgNumber(width_) +
                "\" height=\"" + svgNumber(height_) + "\" viewBox=\"0 0 " + svgNumber(width_) + ' ' +
                svgNumber(height_) + "\" font-family=\"DejaVu Sans, Arial, Helvetica, sans-serif\">\n";
    if (!defs_.empty()) document += "<defs>\n" + defs_ + "</defs>\n";
    document += "<rect class=\"background\" x=\"0\" y=\"0\" width=\"" + svgNumber(width_) + "\" height=\"" +
                svgNumber(height_) + "\" fill=\"#ffffff\"/>\n";
    document += body_;
    document += "</svg>\n";
    return document;
  }

 private:
  void throughPoints(const char* element, const std::vector<std::pair<double, double>>& points, const SvgStyle& style,
                     const std::string& css_class) {
    open(element, css_class);
    body_ += " points=\"";
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (i != 0) body_ += ' ';
      body_ += svgNumber(points[i].first) + ',' + svgNumber(points[i].second);
    }
    body_ += '"';
    paint(style);
    body_ += "/>\n";
  }

  void open(const char* element, const std::string& css_class) {
    body_ += '<';
    body_ += element;
    if (!css_class.empty()) body_ += " class=\"" + xmlEscape(css_class) + '"';
  }
  void attribute(const char* name, double value) {
    body_ += ' ';
    body_ += name;
    body_ += "=\"" + svgNumber(value) + '"';
  }
  void paint(const SvgStyle& style) {
    body_ += " fill=\"" + (style.fill.empty() ? std::string("none") : style.fill) + '"';
    if (style.fill_opacity != 1.0) body_ += " fill-opacity=\"" + svgNumber(style.fill_opacity, 3) + '"';
    if (!style.stroke.empty()) {
      body_ += " stroke=\"" + style.stroke + "\" stroke-width=\"" + svgNumber(style.stroke_width) + '"';
      if (!style.dash.empty()) body_ += " stroke-dasharray=\"" + style.dash + '"';
    }
    if (style.opacity != 1.0) body_ += " opacity=\"" + svgNumber(style.opacity, 3) + '"';
  }

  double width_;
  double height_;
  std::string defs_;
  std::string body_;
  int open_groups_ = 0;
};

/// A box in picture coordinates [px].
struct PixelBox {
  double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;
};

/// @brief Places text labels next to their anchors where they overlap the least with what is drawn:
/// for each label, eight positions around the anchor are tried, scored by the area shared with the
/// obstacles (symbols, earlier labels) plus a penalty per line (wall, arrow) the text box crosses.
class LabelPlacer {
 public:
  /// Something drawn that labels should avoid.
  void addObstacle(const PixelBox& box) { boxes_.push_back(box); }
  void addObstacleLine(double x1, double y1, double x2, double y2) { lines_.push_back({x1, y1, x2, y2}); }

  /// @brief The baseline start of a label of @p text at font @p size beside a symbol of radius
  /// @p clearance [px] at (x, y); the chosen box becomes an obstacle for later labels.
  std::pair<double, double> place(double x, double y, double clearance, const std::string& text, double size) {
    const double w = 0.6 * size * static_cast<double>(text.size());
    const double h = 0.8 * size;  // cap height and a little
    const double gap = clearance + 2.0;
    // Candidates: upper right first (the usual place), then around the anchor.
    const std::array<std::pair<double, double>, 8> corners = {{{gap, -gap - h},
                                                               {gap, gap},
                                                               {-gap - w, -gap - h},
                                                               {-gap - w, gap},
                                                               {gap + 1.0, -h / 2.0},
                                                               {-gap - w - 1.0, -h / 2.0},
                                                               {-w / 2.0, -gap - h - 2.0},
                                                               {-w / 2.0, gap + 2.0}}};
    double best_score = 0.0;
    PixelBox best{};
    for (std::size_t i = 0; i < corners.size(); ++i) {
      const PixelBox box{x + corners[i].first, y + corners[i].second, x + corners[i].first + w,
                         y + corners[i].second + h};
      const double score = cost(box) + 0.5 * double(i);  // prefer earlier candidates on ties
      if (i == 0 || score < best_score) {
        best_score = score;
        best = box;
      }
    }
    boxes_.push_back(best);
    return {best.x0, best.y1};
  }

 private:
  struct Line {
    double x1, y1, x2, y2;
  };

  double cost(const PixelBox& box) const {
    double total = 0.0;
    for (const PixelBox& other : boxes_) {
      const double dx = std::min(box.x1, other.x1) - std::max(box.x0, other.x0);
      const double dy = std::min(box.y1, other.y1) - std::max(box.y0, other.y0);
      if (dx > 0.0 && dy > 0.0) total += dx * dy;
    }
    for (const Line& line : lines_) {
      if (crosses(box, line)) total += 60.0;
    }
    return total;
  }

  /// Whether segment @p line meets @p box (Liang-Barsky clipping).
  static bool crosses(const PixelBox& box, const Line& line) {
    double t0 = 0.0, t1 = 1.0;
    const double dx = line.x2 - line.x1, dy = line.y2 - line.y1;
    const std::array<double, 4> p = {-dx, dx, -dy, dy};
    const std::array<double, 4> q = {line.x1 - box.x0, box.x1 - line.x1, line.y1 - box.y0, box.y1 - line.y1};
    for (std::size_t i = 0; i < 4; ++i) {
      if (p[i] == 0.0) {
        if (q[i] < 0.0) return false;
        continue;
      }
      const double t = q[i] / p[i];
      if (p[i] < 0.0) t0 = std::max(t0, t);
      else t1 = std::min(t1, t);
      if (t0 > t1) return false;
    }
    return true;
  }

  std::vector<PixelBox> boxes_;
  std::vector<Line> lines_;
};

}  // namespace comap::io
