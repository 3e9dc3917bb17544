/// @file
/// SVG plot of a range noise fit: every sighting's range error against its true range, the range
/// bins' robust statistics, and the fitted bias +- sigma_r(r) and 95 % band.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/range_bearing_noise.hpp>
#include <comap/core/result.hpp>
#include <comap/io/file_output.hpp>
#include <comap/io/svg.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace comap::io {

/// Options of noiseFitSvgString().
struct NoisePlotOptions {
  std::string title;          ///< drawn above the plot when not empty
  double width_px = 640.0;    ///< whole picture
  double height_px = 400.0;
  double max_error_m = 0.0;   ///< half-height of the error axis [m]; 0: 4 sigma_r at the farthest bin
};

/// @brief The plot of @p noise fitted to @p residuals (with their rangeNoiseBins() @p bins): grey
/// dots (range error vs true range; those beyond the axis drawn on its edge), one bar per bin
/// (median +- robust sigma), the fitted range_bias +- sigma_r(r) (solid) and +- 1.96 sigma_r(r)
/// (dashed), and the fitted numbers. @return kEmptyInput without residuals or bins
inline Result<std::string> noiseFitSvgString(const std::vector<RangeBearingResidual<double>>& residuals,
                                             const std::vector<RangeNoiseBin<double>>& bins,
                                             const RangeBearingNoise<double>& noise, const NoisePlotOptions& options = {}) {
  if (residuals.empty() || bins.empty()) return Error::kEmptyInput;
  double max_range = 0.0;
  for (const auto& residual : residuals) max_range = std::max(max_range, residual.true_range);
  max_range = std::ceil(max_range);
  const double max_error =
      options.max_error_m > 0.0 ? options.max_error_m : 4.0 * noise.rangeSigma(bins.back().range);
  const double left = 56.0, right = 16.0, top = options.title.empty() ? 28.0 : 52.0, bottom = 48.0;
  const double plot_w = options.width_px - left - right, plot_h = options.height_px - top - bottom;
  const auto u = [&](double range) { return left + plot_w * range / max_range; };
  const auto v = [&](double error) {
    return top + plot_h * (0.5 - 0.5 * std::clamp(error, -max_error, max_error) / max_error);
  };

  SvgDocument svg(options.width_px, options.height_px);
  svg.rect(0, 0, options.width_px, options.height_px, {"#ffffff", "", 0.0, "", 1.0, 1.0});
  const SvgStyle grid{"none", "#dddddd", 1.0, "", 1.0, 1.0};
  const SvgTextStyle tick{11.0, "#444444", "middle", false, false};
  for (int metre = 0; metre <= static_cast<int>(max_range); ++metre) {
    svg.line(u(metre), top, u(metre), top + plot_h, grid, "grid");
    svg.text(u(metre), top + plot_h + 16.0, std::to_string(metre), tick);
  }
  const double error_step = max_error > 0.4 ? 0.2 : max_error > 0.2 ? 0.1 : 0.05;
  for (double error = -std::floor(max_error / error_step) * error_step; error <= max_error + 1e-9; error += error_step) {
    svg.line(left, v(error), left + plot_w, v(error), grid, "grid");
    svg.text(left - 6.0, v(error) + 4.0, svgNumber(error, 2), {11.0, "#444444", "end", false, false});
  }
  svg.text(left + plot_w / 2, options.height_px - 10.0, "true range [m]", tick);
  svg.text(left - 6.0, top - 6.0, "range error [m]", {11.0, "#444444", "start", false, false});
  if (!options.title.empty()) svg.text(options.width_px / 2, 22.0, options.title, {14.0, "#222222", "middle", true, false});

  svg.beginGroup("residuals");
  for (const auto& residual : residuals) {
    svg.circle(u(residual.true_range), v(residual.range_error), 1.2, {"#9a9a9a", "", 0.0, "", 0.5, 1.0});
  }
  svg.endGroup();
  const auto curve = [&](double factor, const SvgStyle& style, const std::string& css_class) {
    const int steps = 100;
    std::vector<std::pair<double, double>> points;
    for (int k = 0; k <= steps; ++k) {
      const double range = max_range * k / steps;
      points.emplace_back(u(range), v(noise.range_bias + factor * noise.rangeSigma(range)));
    }
    svg.polyline(points, style, css_class);
  };
  const SvgStyle fit{"none", "#c0392b", 2.0, "", 1.0, 1.0};
  const SvgStyle band{"none", "#c0392b", 1.5, "6 4", 1.0, 1.0};
  curve(1.0, fit, "fit");
  curve(-1.0, fit, "fit");
  curve(1.96, band, "band95");
  curve(-1.96, band, "band95");
  for (const auto& bin : bins) {
    const SvgStyle bar{"none", "#1f4e9c", 2.0, "", 1.0, 1.0};
    svg.line(u(bin.range), v(bin.bias - bin.sigma), u(bin.range), v(bin.bias + bin.sigma), bar, "bin");
    svg.circle(u(bin.range), v(bin.bias), 3.0, {"#1f4e9c", "", 0.0, "", 1.0, 1.0}, "bin");
  }
  constexpr double kDegrees = 180.0 / pi<double>;
  const std::string range_model = "sigma_r(r) = " + svgNumber(noise.range_sigma_at_zero, 4) + " + " +
                                  svgNumber(noise.range_sigma_per_metre, 4) + " r m, bias " +
                                  svgNumber(noise.range_bias, 3) + " m";
  const std::string bearing_model = "bearing: sigma " + svgNumber(noise.bearing_sigma * kDegrees, 2) + " deg + " +
                                    svgNumber(noise.bearing_common_sigma * kDegrees, 2) + " deg common to a frame, bias " +
                                    svgNumber(noise.bearing_bias * kDegrees, 2) + " deg";
  const SvgTextStyle note{11.0, "#222222", "start", false, true};
  svg.text(left + 8.0, top + 16.0, range_model, note);
  svg.text(left + 8.0, top + 30.0, bearing_model, note);
  svg.text(left + 8.0, top + plot_h - 10.0,
           "grey: sightings; blue: bin median +- robust sigma; red: fit +- sigma_r(r), dashed +- 1.96 sigma_r(r)", note);
  return svg.str();
}

/// noiseFitSvgString() written whole to @p path (nothing is left on error).
/// @return its errors, or kIoError
inline Status writeNoiseFitSvgFile(const std::vector<RangeBearingResidual<double>>& residuals,
                                   const std::vector<RangeNoiseBin<double>>& bins, const RangeBearingNoise<double>& noise,
                                   const std::string& path, const NoisePlotOptions& options = {}) {
  const auto svg = noiseFitSvgString(residuals, bins, noise, options);
  if (!svg) return svg.error();
  return writeFileWhole(path, *svg);
}

}  // namespace comap::io
