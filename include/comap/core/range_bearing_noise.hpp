/// @file
/// Range-bearing noise: a model with range-dependent range noise and biases, fitted robustly from
/// sightings whose true range and bearing are known (groundtruth).
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/observation.hpp>
#include <comap/core/result.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>
#include <utility>
#include <vector>

namespace comap {

/// @brief A range-bearing sensor's noise: range error ~ N(range_bias, sigma_r(r)^2) with
/// sigma_r(r) = max(min_range_sigma, range_sigma_at_zero + range_sigma_per_metre r), bearing
/// error ~ N(bearing_bias, bearing_sigma^2) independent from sighting to sighting, plus a bearing
/// error ~ N(0, bearing_common_sigma^2) shared by all sightings of one frame (camera yaw jitter):
/// a rotation of them all, which moves the robot's heading and not its position. Errors are
/// measured minus true.
template <typename Scalar> struct RangeBearingNoise {
  Scalar range_sigma_at_zero = Scalar(0.05);    ///< [m]
  Scalar range_sigma_per_metre = Scalar(0.0);   ///< [m/m]
  Scalar min_range_sigma = Scalar(0.005);       ///< floor of sigma_r [m]
  Scalar range_bias = Scalar(0);                ///< [m]
  Scalar bearing_sigma = Scalar(0.01);          ///< [rad]
  Scalar bearing_bias = Scalar(0);              ///< [rad]
  Scalar bearing_common_sigma = Scalar(0);      ///< [rad], see SharedMapOptions::heading_jitter_sigma

  /// sigma_r(r) = max(min_range_sigma, range_sigma_at_zero + range_sigma_per_metre r) [m].
  Scalar rangeSigma(Scalar range) const {
    return std::max(min_range_sigma, range_sigma_at_zero + range_sigma_per_metre * range);
  }

  /// @brief The observation of a measured (range, bearing), biases removed:
  /// Observation::fromRangeBearing(id, r - range_bias, b - bearing_bias, sigma_r(r), bearing_sigma).
  Observation<Scalar> observe(LandmarkId id, Scalar range, Scalar bearing) const {
    const Scalar corrected_range = range - range_bias;
    return Observation<Scalar>::fromRangeBearing(id, corrected_range, wrapAngle(bearing - bearing_bias),
                                                 rangeSigma(corrected_range), bearing_sigma);
  }

  /// @brief Usable: every field finite, bearing_sigma and the sigma_r floor positive.
  /// @return kNonFiniteInput or kInvalidCovariance
  Status check() const {
    const Scalar fields[] = {range_sigma_at_zero, range_sigma_per_metre, min_range_sigma, range_bias,
                             bearing_sigma,       bearing_bias,          bearing_common_sigma};
    for (const Scalar field : fields) {
      if (!std::isfinite(field)) return Error::kNonFiniteInput;
    }
    if (!(min_range_sigma > Scalar(0) && bearing_sigma > Scalar(0) && bearing_common_sigma >= Scalar(0))) {
      return Error::kInvalidCovariance;
    }
    return {};
  }
};

/// One sighting with its truth: the true range [m], the range and bearing errors (measured minus
/// true) [m], [rad], and the frame it was seen in (sightings with one `frame` were taken together).
template <typename Scalar> struct RangeBearingResidual {
  Scalar true_range = Scalar(0);
  Scalar range_error = Scalar(0);
  Scalar bearing_error = Scalar(0);
  long frame = 0;
};

/// Options of fitRangeBearingNoise().
struct NoiseFitOptions {
  double range_bin_width = 0.5;  ///< sightings are grouped by true range in bins this wide [m]
  int min_bin_count = 30;        ///< a bin with fewer sightings is left out of the sigma_r fit
  double min_range_sigma = 0.005;  ///< floor put into the fitted model [m]
  /// Each sigma is the p quantile of |error - median| over the Gaussian's, Phi^-1((1 + p) / 2):
  /// p = 0.5 is 1.4826 MAD; 0.95 (default) makes 95 % intervals hold 95 % of the data while a few
  /// % of gross errors still barely move it.
  double scale_quantile = 0.95;
};

namespace detail {

/// Median of @p values (reordered in place); the mean of the two middle ones for an even count.
template <typename Scalar> Scalar medianInPlace(std::vector<Scalar>& values) {
  const std::size_t middle = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(middle), values.end());
  const Scalar upper = values[middle];
  if (values.size() % 2 == 1) return upper;
  const Scalar lower = *std::max_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(middle));
  return Scalar(0.5) * (lower + upper);
}

/// The standard normal quantile Phi^-1(p) for 0 < p < 1 (Newton's method on erf).
inline double normalQuantile(double p) {
  double z = 0.0;
  for (int iteration = 0; iteration < 100; ++iteration) {
    const double cdf = 0.5 * std::erfc(-z / std::sqrt(2.0));
    const double density = std::exp(-0.5 * z * z) / std::sqrt(2.0 * 3.141592653589793);
    const double step = (cdf - p) / density;
    z -= std::max(-1.0, std::min(1.0, step));
    if (std::abs(step) < 1e-14) break;
  }
  return z;
}

/// Robust location and scale: the median m and the scale_quantile quantile of |x - m| over the
/// Gaussian's (1.4826 median |x - m| for 0.5), a sigma for Gaussian data.
template <typename Scalar> std::pair<Scalar, Scalar> medianAndRobustSigma(std::vector<Scalar> values, double scale_quantile = 0.5) {
  const Scalar median = medianInPlace(values);
  for (Scalar& value : values) value = std::abs(value - median);
  const auto rank = static_cast<std::size_t>(std::min(static_cast<double>(values.size() - 1),
                                                      std::floor(scale_quantile * static_cast<double>(values.size()))));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(rank), values.end());
  return {median, static_cast<Scalar>(static_cast<double>(values[rank]) / normalQuantile(0.5 * (1.0 + scale_quantile)))};
}

}  // namespace detail

/// Robust statistics of the range errors of sightings whose true range falls in one bin.
template <typename Scalar> struct RangeNoiseBin {
  Scalar range = Scalar(0);   ///< the bin's centre [m]
  int count = 0;              ///< sightings in it
  Scalar bias = Scalar(0);    ///< median range error [m]
  Scalar sigma = Scalar(0);   ///< robust sigma of the error (NoiseFitOptions::scale_quantile) [m]
};

/// @brief Check @p residuals and @p options, then group the range errors by true range into bins
/// of range_bin_width; bins with fewer than max(2, min_bin_count) sightings are left out.
/// @return kInvalidSize (bin width or sigma floor not positive), kNonFiniteInput, kInvalidDistance
/// (a negative true range); kInvalidSize also for a scale_quantile outside (0, 1)
template <typename Scalar>
Result<std::vector<RangeNoiseBin<Scalar>>> rangeNoiseBins(const std::vector<RangeBearingResidual<Scalar>>& residuals,
                                                          const NoiseFitOptions& options = {}) {
  if (!(options.range_bin_width > 0.0) || !(options.min_range_sigma > 0.0) || !(options.scale_quantile > 0.0) ||
      !(options.scale_quantile < 1.0)) {
    return Error::kInvalidSize;
  }
  std::vector<std::vector<Scalar>> errors_by_bin;
  for (const auto& residual : residuals) {
    if (!std::isfinite(residual.true_range) || !std::isfinite(residual.range_error) ||
        !std::isfinite(residual.bearing_error)) {
      return Error::kNonFiniteInput;
    }
    if (residual.true_range < Scalar(0)) return Error::kInvalidDistance;
    const double bin_index = std::floor(static_cast<double>(residual.true_range) / options.range_bin_width);
    if (bin_index > 1e6) return Error::kInvalidDistance;
    const auto bin = static_cast<std::size_t>(bin_index);
    if (bin >= errors_by_bin.size()) errors_by_bin.resize(bin + 1);
    errors_by_bin[bin].push_back(residual.range_error);
  }
  std::vector<RangeNoiseBin<Scalar>> bins;
  for (std::size_t bin = 0; bin < errors_by_bin.size(); ++bin) {
    const auto& errors = errors_by_bin[bin];
    if (static_cast<int>(errors.size()) < std::max(2, options.min_bin_count)) continue;
    const auto [bias, sigma] = detail::medianAndRobustSigma(errors, options.scale_quantile);
    bins.push_back({static_cast<Scalar>((static_cast<double>(bin) + 0.5) * options.range_bin_width),
                    static_cast<int>(errors.size()), bias, sigma});
  }
  return bins;
}

/// @brief Fit a RangeBearingNoise robustly (a few % of gross errors barely move it): the biases
/// are medians; sigma_r(r) is the weighted least-squares line through the rangeNoiseBins() sigmas,
/// each weighted by n / sigma^2 (the inverse variance of a sigma from n samples), flat with one
/// bin; bearing_sigma is the robust sigma of (e_i - e_j) / sqrt(2) over pairs of sightings of one
/// frame (what the common part cancels from), and bearing_common_sigma = sqrt(s^2 - bearing_sigma^2)
/// with s the robust sigma of all bearing errors (0 when no frame has two sightings: then
/// bearing_sigma = s). Robust sigmas follow NoiseFitOptions::scale_quantile.
/// @return rangeNoiseBins()'s errors, kEmptyInput (no bin has min_bin_count sightings), or
/// kInvalidCovariance (a bearing sigma of 0: all bearing errors alike)
template <typename Scalar>
Result<RangeBearingNoise<Scalar>> fitRangeBearingNoise(const std::vector<RangeBearingResidual<Scalar>>& residuals,
                                                       const NoiseFitOptions& options = {}) {
  const auto bins = rangeNoiseBins(residuals, options);
  if (!bins) return bins.error();
  // Weighted least squares of sigma = a + b r over the bins: normal equations in (a, b).
  double s = 0.0, sr = 0.0, srr = 0.0, ss = 0.0, srs = 0.0;
  int bins_used = 0;
  for (const auto& bin : *bins) {
    const double sigma = static_cast<double>(bin.sigma);
    if (!(sigma > 0.0)) continue;
    const double range = static_cast<double>(bin.range);
    const double weight = static_cast<double>(bin.count) / (sigma * sigma);
    s += weight;
    sr += weight * range;
    srr += weight * range * range;
    ss += weight * sigma;
    srs += weight * range * sigma;
    ++bins_used;
  }
  if (bins_used == 0) return Error::kEmptyInput;
  RangeBearingNoise<Scalar> noise;
  const double determinant = s * srr - sr * sr;
  if (bins_used == 1 || !(determinant > 1e-12 * s * srr)) {
    noise.range_sigma_at_zero = static_cast<Scalar>(ss / s);
    noise.range_sigma_per_metre = Scalar(0);
  } else {
    noise.range_sigma_per_metre = static_cast<Scalar>((s * srs - sr * ss) / determinant);
    noise.range_sigma_at_zero = static_cast<Scalar>((srr * ss - sr * srs) / determinant);
  }
  noise.min_range_sigma = static_cast<Scalar>(options.min_range_sigma);
  std::vector<Scalar> range_errors, bearing_errors;
  range_errors.reserve(residuals.size());
  bearing_errors.reserve(residuals.size());
  std::map<long, std::vector<Scalar>> bearing_errors_by_frame;
  for (const auto& residual : residuals) {
    range_errors.push_back(residual.range_error);
    bearing_errors.push_back(wrapAngle(residual.bearing_error));
    bearing_errors_by_frame[residual.frame].push_back(bearing_errors.back());
  }
  std::vector<Scalar> differences;  // (e_i - e_j) / sqrt(2) within a frame: the common part cancels
  for (const auto& [frame, errors] : bearing_errors_by_frame) {
    for (std::size_t i = 0; i < errors.size(); ++i) {
      for (std::size_t j = i + 1; j < errors.size(); ++j) {
        differences.push_back(wrapAngle(errors[i] - errors[j]) / std::sqrt(Scalar(2)));
      }
    }
  }
  noise.range_bias = detail::medianInPlace(range_errors);
  const auto [bearing_bias, bearing_sigma] = detail::medianAndRobustSigma(bearing_errors, options.scale_quantile);
  noise.bearing_bias = bearing_bias;
  noise.bearing_sigma = bearing_sigma;
  if (!differences.empty()) {
    const Scalar independent = detail::medianAndRobustSigma(differences, options.scale_quantile).second;
    if (independent < bearing_sigma) {
      noise.bearing_common_sigma = std::sqrt(bearing_sigma * bearing_sigma - independent * independent);
      noise.bearing_sigma = independent;
    }
  }
  if (const Status valid = noise.check(); !valid) return valid.error();
  return noise;
}

}  // namespace comap
