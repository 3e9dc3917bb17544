/// @file
/// The chi-square fit test of a pose: do the observations agree with one pose within their noise?
/// n landmarks give 2 n measurements for 3 pose unknowns: the ML cost is chi-square with 2 n - 3
/// degrees of freedom when the covariances are right (Bar-Shalom, Li and Kirubarajan 2001, 5.4).
#pragma once

#include <comap/core/correspondence.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/ml_pose_solver.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/pose_diagnostics.hpp>
#include <comap/core/pose_estimate.hpp>
#include <comap/core/result.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace comap {

/// @brief Upper tail Q(x; k) = P(X > x) of the chi-square distribution with k >= 1 degrees of
/// freedom, in closed form: even k, e^(-x/2) sum_{i < k/2} (x/2)^i / i!; odd k, erfc(sqrt(x/2)) +
/// e^(-x/2) sum_{i=1}^{(k-1)/2} (x/2)^(i-1/2) / Gamma(i + 1/2) (Abramowitz and Stegun 26.4.4, 26.4.5);
/// each term in logarithms, so that no power or factorial overflows.
inline double chiSquareUpperTail(double x, int dof) {
  if (!(x > 0.0)) return 1.0;
  if (std::isinf(x)) return 0.0;
  const double half = 0.5 * x;
  const double log_half = std::log(half);
  double tail = 0.0;
  if (dof % 2 == 0) {
    for (int i = 0; i < dof / 2; ++i) tail += std::exp(-half + i * log_half - std::lgamma(i + 1.0));
  } else {
    tail = std::erfc(std::sqrt(half));
    for (int i = 1; i <= (dof - 1) / 2; ++i) tail += std::exp(-half + (i - 0.5) * log_half - std::lgamma(i + 0.5));
  }
  return std::min(1.0, tail);
}

/// @brief The chi-square quantile: the x with P(X <= x) = @p probability for @p dof >= 1 degrees of
/// freedom, by bisection on chiSquareUpperTail() to a relative 1e-12.
inline double chiSquareQuantile(int dof, double probability) {
  const double tail = 1.0 - probability;
  double low = 0.0;
  double high = dof + 10.0 * std::sqrt(2.0 * dof) + 60.0;  // Q(high) < 1e-12 for the tails used here
  while (chiSquareUpperTail(high, dof) > tail) high *= 2.0;
  for (int step = 0; step < 200 && high - low > 1e-12 * high; ++step) {
    const double middle = 0.5 * (low + high);
    (chiSquareUpperTail(middle, dof) > tail ? low : high) = middle;
  }
  return 0.5 * (low + high);
}

/// The fit test's level.
struct FitTestOptions {
  bool enabled = true;
  /// A pose fails when its ML cost exceeds the chi-square (2 n - 3 dof) quantile of this
  /// probability: on observations whose covariances are right, 1 - probability of all poses with
  /// redundancy fail (the false-alarm rate, 0.1 %).
  double probability = 0.999;
};

/// What the fit test found for one pose.
template <typename Scalar> struct FitTest {
  int dof = 0;               ///< 2 n + m - 3, m of them oriented (0: no redundancy, nothing tested)
  Scalar cost = Scalar(0);   ///< the ML cost, sum of squared Mahalanobis residuals
  double p_value = 1.0;      ///< chiSquareUpperTail(cost, dof)
  double threshold = 0.0;    ///< the chi-square quantile the cost is held against
  bool consistent = true;
  /// Two landmarks: their distance apart as the robot sees them and in the map [m].
  Scalar seen_distance = Scalar(0), map_distance = Scalar(0);
  LandmarkId first = 0, second = 0;  ///< the two landmarks' ids (two landmarks), or the worst one (first)
  /// Three or more: how far the worst observation lies from where the pose fitted to all the others
  /// puts it [m] (leave-one-out; above 50 observations, from the pose fitted to all).
  Scalar worst_miss = Scalar(0);
};

namespace detail {

/// Up to this many observations, testFit() names the worst by leave-one-out refits.
inline constexpr std::size_t kMaxLeaveOneOut = 50;

/// The ML cost of @p correspondences, refined from @p start (or from the closed form).
template <typename Scalar>
Result<PoseEstimate<Scalar>> fitOf(const std::vector<Correspondence<Scalar>>& correspondences,
                                   const std::optional<Pose2<Scalar>>& start) {
  RefineOptions<Scalar> options;
  options.geometry.max_heading_sigma = std::numeric_limits<double>::infinity();  // tested, not gated
  if (start) return refinePose(correspondences, *start, options);
  return solvePoseMaximumLikelihood(correspondences, options);
}

}  // namespace detail

/// @brief The chi-square fit test of the pose that @p correspondences (the ones a solver used)
/// determine: the ML cost refined from @p start (a solver's pose; the closed form when none)
/// against the chi-square quantile of options.probability with 2 n - 3 degrees of freedom. For
/// 2 landmarks this is the test of their distance apart, seen against the map; for more, the
/// observation that misses most by leave-one-out is named.
/// An oriented correspondence adds one degree of freedom (its heading residual).
/// @return kTooFewLandmarks (n < 2, none oriented), or the ML solve's errors
template <typename Scalar>
Result<FitTest<Scalar>> testFit(const std::vector<Correspondence<Scalar>>& correspondences,
                                const std::optional<Pose2<Scalar>>& start = std::nullopt,
                                const FitTestOptions& options = {}) {
  const std::size_t n = correspondences.size();
  if (const Status enough = checkPoseCount(correspondences); !enough) return enough.error();
  const auto fit = detail::fitOf(correspondences, start);
  if (!fit) return fit.error();
  FitTest<Scalar> test;
  const auto oriented = std::count_if(correspondences.begin(), correspondences.end(), [](const auto& c) { return c.oriented; });
  test.dof = 2 * static_cast<int>(n) + static_cast<int>(oriented) - 3;
  test.cost = fit->cost;
  if (test.dof == 0) return test;  // one oriented landmark: the pose fits it exactly, nothing to test
  test.p_value = chiSquareUpperTail(static_cast<double>(fit->cost), test.dof);
  test.consistent = !options.enabled || test.p_value >= 1.0 - options.probability;
  if (test.consistent) return test;
  test.threshold = chiSquareQuantile(test.dof, options.probability);
  if (n == 2) {
    test.first = correspondences[0].id;
    test.second = correspondences[1].id;
    test.seen_distance = (correspondences[0].p_robot - correspondences[1].p_robot).norm();
    test.map_distance = (correspondences[0].p_map - correspondences[1].p_map).norm();
    return test;
  }
  if (n > detail::kMaxLeaveOneOut) {  // n refits of n would cost O(n^2): the largest residual of the fit instead
    for (const auto& c : correspondences) {
      const Scalar miss = (fit->T_map_robot.inverse() * c.p_map - c.p_robot).norm();
      if (miss > test.worst_miss) {
        test.worst_miss = miss;
        test.first = c.id;
      }
    }
    return test;
  }
  for (std::size_t left_out = 0; left_out < n; ++left_out) {
    std::vector<Correspondence<Scalar>> others;
    others.reserve(n - 1);
    for (std::size_t k = 0; k < n; ++k) {
      if (k != left_out) others.push_back(correspondences[k]);
    }
    const auto pose = detail::fitOf(others, std::optional<Pose2<Scalar>>(fit->T_map_robot));
    if (!pose) continue;
    const Correspondence<Scalar>& c = correspondences[left_out];
    const Scalar miss = (pose->T_map_robot.inverse() * c.p_map - c.p_robot).norm();
    if (miss > test.worst_miss) {
      test.worst_miss = miss;
      test.first = c.id;
    }
  }
  return test;
}

/// @brief A failed FitTest in words: which observations disagree and by how much in metres, e.g.
/// "landmarks 3 and 7 are 2.34 m apart as seen, 1.84 m in the map (0.50 m more)".
template <typename Scalar> std::string describe(const FitTest<Scalar>& test) {
  char text[320];
  if (test.second != 0) {
    const double seen = test.seen_distance, mapped = test.map_distance;
    std::snprintf(text, sizeof(text),
                  "landmarks %lld and %lld are %.2f m apart as seen, %.2f m in the map (%.2f m %s); "
                  "chi-square %.1f > %.1f (%d dof)",
                  static_cast<long long>(test.first), static_cast<long long>(test.second), seen, mapped,
                  std::fabs(seen - mapped), seen > mapped ? "more" : "less", static_cast<double>(test.cost),
                  test.threshold, test.dof);
  } else {
    std::snprintf(text, sizeof(text),
                  "landmark %lld is seen %.2f m from where the others place it (the worst of them); "
                  "chi-square %.1f > %.1f (%d dof)",
                  static_cast<long long>(test.first), static_cast<double>(test.worst_miss),
                  static_cast<double>(test.cost), test.threshold, test.dof);
  }
  return text;
}

}  // namespace comap
