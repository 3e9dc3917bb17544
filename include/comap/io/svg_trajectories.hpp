/// @file
/// SVG picture of robots' trajectories over the map: each robot's estimated path (solid) and true
/// path (thinner, dashed, lighter) in the robot's colour, known landmarks, mapped unknown landmarks
/// joined to their surveyed positions, legend, title, grid and scale bar.
#pragma once

#include <comap/core/result.hpp>
#include <comap/core/types.hpp>
#include <comap/io/file_output.hpp>
#include <comap/io/svg.hpp>
#include <comap/io/svg_map_plot.hpp>
#include <comap/io/svg_map_symbols.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace comap::io {

/// @brief One robot's estimated and true trajectories [m], map frame, in time order; an empty
/// point list draws nothing; a NaN point (either coordinate) breaks the polyline (a gap:
/// unlocalized, or groundtruth missing).
struct TrajectorySvgRobot {
  std::string name;
  std::vector<Vector2<double>> estimated;
  std::vector<Vector2<double>> truth;
};

/// @brief Everything drawn: known landmarks (id, map point), unknown landmarks' survey (id, point,
/// may be empty), the mapped unknown landmarks (id, estimate), robots (one colour each, in order).
/// Landmark points must be finite.
struct TrajectorySvgScene {
  std::vector<std::pair<LandmarkId, Vector2<double>>> known, true_unknown, mapped;
  std::vector<TrajectorySvgRobot> robots;
};

/// Options of the trajectory picture. Programmer errors (non-finite or out-of-range options) assert.
struct TrajectorySvgOptions {
  std::string title;                      ///< drawn above the plot when not empty
  double plot_size_px = 1000.0;           ///< longer side of the plot when pixels_per_metre is 0
  double line_width_px = 1.2;             ///< estimated trajectories, > 0
  double truth_line_width_px = 0.9;       ///< true trajectories (dashed, lighter), > 0
  double pixels_per_metre = 0.0;          ///< picture scale; 0: the plot's longer side is plot_size_px
  double margin_m = -1.0;                 ///< around the content [m]; < 0: 8 % of the larger extent
  /// Decimation: a point closer than this [px] to the last kept one is dropped, >= 0 ...
  double min_point_spacing_px = 0.5;
  /// ... and while a trajectory (estimated or true, all its pieces) keeps more points than this
  /// (>= 2), the spacing grows by 25 % a pass. The first and last point of every piece are kept.
  std::size_t max_points_per_trajectory = 2000;
  /// A ring at the first and a disc at the last point of each robot's estimate (of its truth
  /// when it has no estimate).
  bool endpoints = true;
  bool labels = true;                     ///< landmark ids
  bool legend = true;
  bool scale_bar = true;
  bool grid = true;                       ///< light grid lines and axis ticks [m]
};

namespace detail {

inline constexpr double kStartRadius = 4.0;  ///< the ring at a trajectory's first point [px]
inline constexpr double kEndRadius = 5.0;    ///< the disc at its last point [px]

/// Picture points [px] of one unbroken stretch of a trajectory.
using PixelPiece = std::vector<std::pair<double, double>>;

/// @brief The stretches of @p points between NaN points, mapped by @p frame (points finite or NaN).
inline std::vector<PixelPiece> trajectoryPieces(const std::vector<Vector2<double>>& points, const SvgFrame& frame) {
  std::vector<PixelPiece> pieces;
  bool open = false;
  for (const Vector2<double>& p : points) {
    if (std::isnan(p.x()) || std::isnan(p.y())) {
      open = false;
      continue;
    }
    if (!open) pieces.emplace_back();
    open = true;
    pieces.back().emplace_back(frame.u(p.x()), frame.v(p.y()));
  }
  return pieces;
}

/// @brief @p piece without the points closer than @p spacing [px] to the last kept one; the first
/// and the last point stay (the last replaces a kept point closer than @p spacing to it, unless that
/// is the first).
inline PixelPiece decimatePiece(const PixelPiece& piece, double spacing) {
  PixelPiece kept;
  const auto far = [spacing](const std::pair<double, double>& a, const std::pair<double, double>& b) {
    return std::hypot(a.first - b.first, a.second - b.second) >= spacing;
  };
  for (std::size_t i = 0; i < piece.size(); ++i) {
    if (i == 0 || (i + 1 < piece.size() && far(piece[i], kept.back()))) {
      kept.push_back(piece[i]);
    } else if (i + 1 == piece.size()) {
      if (kept.size() > 1 && !far(piece[i], kept.back())) kept.back() = piece[i];
      else kept.push_back(piece[i]);
    }
  }
  return kept;
}

/// @brief Every piece decimated with the spacing @p spacing, grown by 25 % a pass while the pieces
/// keep more than @p max_points in all (and pieces of two points could still shrink).
inline std::vector<PixelPiece> decimatePieces(const std::vector<PixelPiece>& pieces, double spacing,
                                              std::size_t max_points, double picture_diagonal) {
  double d = spacing;
  for (;;) {
    std::vector<PixelPiece> kept;
    std::size_t total = 0;
    for (const PixelPiece& piece : pieces) {
      kept.push_back(decimatePiece(piece, d));
      total += kept.back().size();
    }
    if (total <= max_points || d > picture_diagonal) return kept;
    d = std::max(1.25 * d, 0.5);
  }
}

/// A sample of a trajectory line for the legend, centred at (u, v), 24 px long.
inline void trajectorySample(SvgDocument& svg, double u, double v, const std::string& colour, double width,
                             bool truth) {
  SvgStyle style;
  style.stroke = colour;
  style.stroke_width = width;
  if (truth) {
    style.dash = "5 3";
    style.opacity = 0.6;
  }
  svg.line(u - 12.0, v, u + 12.0, v, style, "legend-symbol");
}

/// A trajectory's start: a white-filled ring of radius kStartRadius [px] in @p colour.
inline void startSymbol(SvgDocument& svg, double u, double v, const std::string& colour, const std::string& css_class) {
  SvgStyle ring;
  ring.fill = "#ffffff";
  ring.stroke = colour;
  ring.stroke_width = 1.8;
  svg.circle(u, v, kStartRadius, ring, css_class);
}

/// A trajectory's end: a white-edged disc of radius kEndRadius [px] in @p colour.
inline void endSymbol(SvgDocument& svg, double u, double v, const std::string& colour, const std::string& css_class) {
  SvgStyle disc;
  disc.fill = colour;
  disc.stroke = "#ffffff";
  disc.stroke_width = 1.5;
  svg.circle(u, v, kEndRadius, disc, css_class);
}

}  // namespace detail

/// @brief Draw @p scene's trajectories as SVG. Map frame x right, y up; the picture's y axis points
/// down. Robot i is drawn in robotColour(i) (the map's robot palette): its estimated trajectory as
/// solid polylines of options.line_width_px, its true one as dashed, lighter (60 % opacity)
/// polylines of options.truth_line_width_px, one polyline per stretch between NaN points (a stretch
/// of one point: a dot). Decimation in picture space (TrajectorySvgOptions::min_point_spacing_px and
/// max_points_per_trajectory) keeps the file small: 9000 poses of a 90 m path on a 1000 px plot
/// become at most 2000 points (0.5 px alone would keep nearly all of them: at 10 Hz and 0.15 m/s a
/// pose is 1.7 px from the last; the cap sets the spacing near 5 px). Landmarks as on the map: known black circles, mapped unknowns
/// purple diamonds, surveyed positions grey squares joined to the estimate of that id by a dashed
/// line, each labelled with its id ("id not mapped" for a survey without estimate). Bounds:
/// every finite point and landmark, plus margin.
/// @return the SVG document, or kNonFiniteInput (an infinite trajectory coordinate, or a non-finite
/// landmark; NaN in a trajectory is a gap), or kEmptyInput (no landmark and no trajectory point)
inline Result<std::string> trajectorySvgString(const TrajectorySvgScene& scene, const TrajectorySvgOptions& options = {}) {
  COMAP_ASSERT(std::isfinite(options.line_width_px) && options.line_width_px > 0.0);
  COMAP_ASSERT(std::isfinite(options.truth_line_width_px) && options.truth_line_width_px > 0.0);
  COMAP_ASSERT(std::isfinite(options.min_point_spacing_px) && options.min_point_spacing_px >= 0.0);
  COMAP_ASSERT(options.max_points_per_trajectory >= 2);

  MapBounds content;
  bool any_estimate = false, any_truth = false;
  std::vector<bool> robot_drawn;
  for (const TrajectorySvgRobot& robot : scene.robots) {
    bool drawn = false;
    for (const auto* points : {&robot.estimated, &robot.truth}) {
      for (const Vector2<double>& p : *points) {
        if (std::isinf(p.x()) || std::isinf(p.y())) return Error::kNonFiniteInput;
        if (std::isnan(p.x()) || std::isnan(p.y())) continue;
        content.add(p.x(), p.y());
        drawn = true;
        (points == &robot.estimated ? any_estimate : any_truth) = true;
      }
    }
    robot_drawn.push_back(drawn);
  }
  for (const auto* landmarks : {&scene.known, &scene.true_unknown, &scene.mapped}) {
    for (const auto& landmark : *landmarks) {
      if (!landmark.second.allFinite()) return Error::kNonFiniteInput;
      content.add(landmark.second.x(), landmark.second.y());
    }
  }
  if (content.empty) return Error::kEmptyInput;
  const auto findMapped = [&](LandmarkId id) -> const Vector2<double>* {
    for (const auto& landmark : scene.mapped) {
      if (landmark.first == id) return &landmark.second;
    }
    return nullptr;
  };
  bool any_error_line = false;
  for (const auto& survey : scene.true_unknown) any_error_line = any_error_line || findMapped(survey.first) != nullptr;

  detail::Legend legend;
  if (options.legend) {
    const double sample_width = std::max(2.0, options.line_width_px);
    for (std::size_t i = 0; i < scene.robots.size(); ++i) {
      if (!robot_drawn[i]) continue;
      legend.add(scene.robots[i].name, [i, sample_width](SvgDocument& svg, double u, double v) {
        detail::trajectorySample(svg, u, v, detail::robotColour(i), sample_width, false);
      });
    }
    if (any_estimate) {
      legend.add("estimated trajectory", [&options](SvgDocument& svg, double u, double v) {
        detail::trajectorySample(svg, u, v, detail::kWallColour, options.line_width_px, false);
      });
    }
    if (any_truth) {
      legend.add("true trajectory", [&options](SvgDocument& svg, double u, double v) {
        detail::trajectorySample(svg, u, v, detail::kWallColour, options.truth_line_width_px, true);
      });
    }
    if (options.endpoints && (any_estimate || any_truth)) {
      legend.add("start, end", [](SvgDocument& svg, double u, double v) {
        detail::startSymbol(svg, u - 7.0, v, detail::kWallColour, "legend-symbol");
        detail::endSymbol(svg, u + 7.0, v, detail::kWallColour, "legend-symbol");
      });
    }
    if (!scene.known.empty()) {
      legend.add("known landmark", [](SvgDocument& svg, double u, double v) { detail::knownSymbol(svg, u, v, "legend-symbol"); });
    }
    if (!scene.mapped.empty()) {
      legend.add("unknown, mapped", [](SvgDocument& svg, double u, double v) {
        detail::unknownSymbol(svg, u, v, false, "legend-symbol");
      });
    }
    if (!scene.true_unknown.empty()) {
      legend.add("unknown, surveyed", [](SvgDocument& svg, double u, double v) {
        detail::truthSymbol(svg, u, v, "legend-symbol");
      });
    }
    if (any_error_line) {
      legend.add("survey to estimate", [](SvgDocument& svg, double u, double v) {
        detail::errorLine(svg, u - 10.0, v + 5.0, u + 10.0, v - 5.0, "legend-symbol");
      });
    }
    legend.add("map frame: x right, y up", nullptr);
  }

  const detail::PlotLayout layout =
      detail::layoutPlot(content, options.margin_m, options.pixels_per_metre, options.plot_size_px, !options.title.empty(),
                         options.legend ? legend.width() : 0.0, legend.height(), options.title.size());
  const SvgFrame& frame = layout.frame;
  SvgDocument svg(layout.width, layout.height);
  svg.addDefinition(detail::clipDefinition(frame));
  detail::drawTitle(svg, layout, options.title);
  if (options.grid) detail::drawGrid(svg, frame);
  LabelPlacer labels;

  // Trajectories: all true ones under all estimated ones, each robot in its own group.
  const double diagonal = std::hypot(layout.width, layout.height);
  struct Ends {
    std::pair<double, double> first, last;
    std::string colour;
  };
  std::vector<Ends> ends;
  svg.beginGroup("trajectories", "clip-path=\"url(#plot-area)\" stroke-linejoin=\"round\" stroke-linecap=\"round\"");
  for (const bool truth : {true, false}) {
    for (std::size_t i = 0; i < scene.robots.size(); ++i) {
      const TrajectorySvgRobot& robot = scene.robots[i];
      const std::vector<detail::PixelPiece> pieces =
          detail::decimatePieces(detail::trajectoryPieces(truth ? robot.truth : robot.estimated, frame),
                                 options.min_point_spacing_px, options.max_points_per_trajectory, diagonal);
      if (pieces.empty()) continue;
      svg.beginGroup(truth ? "true-trajectories" : "estimated-trajectories",
                     "data-robot=\"" + xmlEscape(robot.name) + '"');
      SvgStyle style;
      style.stroke = detail::robotColour(i);
      style.stroke_width = truth ? options.truth_line_width_px : options.line_width_px;
      if (truth) {
        style.dash = "5 3";
        style.opacity = 0.6;
      }
      for (detail::PixelPiece piece : pieces) {
        if (piece.size() == 1) piece.push_back(piece.front());  // a dot, by the round line caps
        svg.polyline(piece, style, truth ? "true-trajectory" : "estimated-trajectory");
        for (std::size_t k = 1; k < piece.size(); ++k) {
          labels.addObstacleLine(piece[k - 1].first, piece[k - 1].second, piece[k].first, piece[k].second);
        }
      }
      svg.endGroup();
      // The endpoints of the estimate, or of the truth when there is no estimate.
      const bool has_estimate = std::any_of(robot.estimated.begin(), robot.estimated.end(),
                                            [](const Vector2<double>& p) { return !p.hasNaN(); });
      if (truth != has_estimate) ends.push_back({pieces.front().front(), pieces.back().back(), style.stroke});
    }
  }
  svg.endGroup();
  if (options.endpoints && !ends.empty()) {
    svg.beginGroup("trajectory-ends");
    for (const Ends& end : ends) {
      detail::startSymbol(svg, end.first.first, end.first.second, end.colour, "trajectory-start");
      detail::endSymbol(svg, end.last.first, end.last.second, end.colour, "trajectory-end");
      const double r = detail::kEndRadius;
      for (const auto& [u, v] : {end.first, end.last}) labels.addObstacle({u - r, v - r, u + r, v + r});
    }
    svg.endGroup();
  }

  std::vector<detail::PendingLabel> pending;
  svg.beginGroup("truth");
  for (const auto& survey : scene.true_unknown) {
    const double u = frame.u(survey.second.x()), v = frame.v(survey.second.y());
    if (const Vector2<double>* estimate = findMapped(survey.first)) {
      const double eu = frame.u(estimate->x()), ev = frame.v(estimate->y());
      detail::errorLine(svg, u, v, eu, ev, "estimate-error");
      labels.addObstacleLine(u, v, eu, ev);
    } else {
      pending.push_back({u, v, detail::kTruthHalf, std::to_string(survey.first) + " not mapped", detail::kTruthColour});
    }
    detail::truthSymbol(svg, u, v);
    labels.addObstacle({u - detail::kTruthHalf, v - detail::kTruthHalf, u + detail::kTruthHalf, v + detail::kTruthHalf});
  }
  svg.endGroup();
  detail::drawLandmarkSymbols(svg, frame, labels, pending, scene.known, scene.mapped);
  if (options.labels) detail::drawLabels(svg, labels, pending);
  detail::drawPlotBorder(svg, frame);
  if (options.scale_bar) detail::drawScaleBar(svg, frame);
  if (!legend.empty()) legend.draw(svg, layout.legend_x, layout.legend_y, legend.width());
  return svg.str();
}

/// @brief trajectorySvgString() to @p path whole or not at all (writeFileWhole); nothing is written on error.
/// @return the errors of trajectorySvgString(), or kIoError
inline Status writeTrajectorySvgFile(const TrajectorySvgScene& scene, const std::string& path,
                                     const TrajectorySvgOptions& options = {}) {
  const Result<std::string> svg = trajectorySvgString(scene, options);
  if (!svg) return svg.error();
  return writeFileWhole(path, *svg);
}

}  // namespace comap::io
