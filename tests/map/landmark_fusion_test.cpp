// The joint shared map's second pass keeps what its first pass found (fuseAfterFirstPass), and
// the joint variance factor is the inliers' chi-square (jointVarianceFactor).
#include <comap/core/fusion.hpp>
#include <comap/map/joint_solver.hpp>
#include <comap/map/landmark_fusion.hpp>

#include "support/checks.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace test = comap::test;

namespace {

/// An unknown landmark placed by robots r0, r1, ... at @p points, each with sigma 0.01 m.
comap::UnknownLandmarkEstimate<double> placedAt(const std::vector<comap::Vector2<double>>& points) {
  comap::UnknownLandmarkEstimate<double> entry;
  entry.id = 9;
  for (std::size_t k = 0; k < points.size(); ++k) {
    entry.robots.push_back("r" + std::to_string(k));
    entry.placements.push_back({9, points[k], 1e-4 * comap::Matrix2<double>::Identity()});
  }
  return entry;
}

}  // namespace

TEST_SUITE("landmark_fusion") {
  TEST_CASE("a first-pass conflict stays a conflict when the second pass adds an agreeing placement") {
    // r0 and r1 disagreed in the first pass (a conflict: both left out); r2, localized only in
    // the second pass, agrees with r0. Without the first pass's verdict that would be a majority.
    auto entry = placedAt({{1.0, 1.5}, {1.5, 1.5}, {1.0, 1.5}});
    comap::fuseAfterFirstPass(entry, {true, true, false}, true, 9.21);
    CHECK(entry.conflict);
    CHECK(entry.outliers.empty());
    CHECK(test::near(entry.p_map, entry.placements[0].p_map, 0.0));  // the most certain (ties: first)
    CHECK(entry.max_mahalanobis_squared > 9.21);
  }

  TEST_CASE("first-pass outliers stay outliers and the second pass's are added") {
    // r3 was left out in the first pass; among the rest, r4 now disagrees with the majority.
    auto entry = placedAt({{1.0, 1.5}, {1.0, 1.5}, {1.0, 1.5}, {2.0, 1.5}, {1.0, 1.9}});
    comap::fuseAfterFirstPass(entry, {false, false, false, true, false}, false, 9.21);
    CHECK_FALSE(entry.conflict);
    REQUIRE(entry.outliers.size() == 2);
    CHECK(entry.outliers[0] == 3);
    CHECK(entry.outliers[1] == 4);
    // The estimate is the fusion of the three that agree, nothing else.
    const auto fused = comap::fuseMapped<double>({entry.placements[0], entry.placements[1], entry.placements[2]});
    CHECK(test::near(entry.p_map, fused.p_map, 1e-12));
    CHECK(test::near(entry.covariance, fused.covariance, 1e-16));
  }

  TEST_CASE("a landmark the joint solve leaves undetermined reports the fusion of its inliers, not of everyone") {
    // Two agree, a third (left out in the first pass) is 0.5 m off: p_map must not lean to it.
    auto entry = placedAt({{1.0, 1.5}, {1.02, 1.5}, {1.5, 1.5}});
    comap::fuseAfterFirstPass(entry, {false, false, true}, false, 9.21);
    CHECK_FALSE(entry.conflict);
    REQUIRE(entry.outliers.size() == 1);
    CHECK(test::near(entry.p_map, comap::Vector2<double>(1.01, 1.5), 1e-12));
  }

  TEST_CASE("nothing left after the first pass is a conflict") {
    auto entry = placedAt({{1.0, 1.5}, {1.0, 1.5}});
    comap::fuseAfterFirstPass(entry, {true, true}, false, 9.21);
    CHECK(entry.conflict);
  }

  TEST_CASE("the joint variance factor comes from the inliers: about 1 with right covariances and an outlier") {
    // Three robots see 6 surveyed landmarks with the noise their covariances say (0.02 m), and one
    // observation is 2 m off. The Huber cost counts the outlier (2 k |z| - k^2 = 484 for 100
    // sigma); the inliers' chi-square does not.
    std::mt19937 rng(11);
    std::normal_distribution<double> noise(0.0, 0.02);
    double factor_sum = 0.0, huber_sum = 0.0;
    const int seeds = 40;
    for (int seed = 0; seed < seeds; ++seed) {
      comap::JointProblem<double> problem;
      const comap::Vector2<double> marks[] = {{0, 0}, {3, 0}, {3, 3}, {0, 3}, {1.5, -1}, {1.5, 4}};
      for (int j = 0; j < 6; ++j) REQUIRE(problem.known.add(j + 1, marks[j]));
      const comap::Pose2<double> poses[] = {{1.0, 1.0, 0.3}, {2.0, 1.5, -1.0}, {1.5, 2.5, 2.0}};
      for (const auto& pose : poses) {
        problem.observations.emplace_back();
        for (int j = 0; j < 6; ++j) {
          const comap::Vector2<double> seen = pose.inverse() * marks[j] + comap::Vector2<double>(noise(rng), noise(rng));
          problem.observations.back().push_back(comap::Observation<double>::fromPoint(j + 1, seen, 0.02));
        }
      }
      problem.observations[1][2].p_robot.x() += 2.0;  // the outlier
      const auto solution = comap::solveJoint(problem);
      REQUIRE(solution);
      factor_sum += solution->variance_factor;
      huber_sum += solution->cost / solution->degrees_of_freedom;
    }
    const double factor = factor_sum / seeds;
    CAPTURE(factor);
    CAPTURE(huber_sum / seeds);
    // 40 fits of 17 inlier factors (25 degrees of freedom): the mean factor has a standard
    // deviation of about 0.045. Measured: 1.19, against 1.08 for the same data without the
    // outlier (whose pull, bounded by the loss, still shifts its robot's other residuals) and 18.8
    // from the Huber cost.
    CHECK(factor > 0.8);
    CHECK(factor < 1.3);
    CHECK(huber_sum / seeds > 10.0);  // what the Huber cost would have made of it
  }

  TEST_CASE("jointVarianceFactor by hand") {
    // No gate: chi-square over 2 n - p; the default gate g = 13.8: over c (2 n - p), c = 0.9931.
    CHECK(comap::jointVarianceFactor(30.0, 10, 5, std::numeric_limits<double>::infinity()) == doctest::Approx(2.0));
    const double g = comap::kJointInlierGate;
    const double c = 1.0 - 0.5 * g * std::exp(-0.5 * g) / (1.0 - std::exp(-0.5 * g));
    CHECK(c == doctest::Approx(0.9931).epsilon(1e-4));
    CHECK(comap::jointVarianceFactor(15.0 * c, 10, 5) == doctest::Approx(1.0));
    CHECK(comap::jointVarianceFactor(3.0, 1, 3) == 1.0);  // no redundancy: 1
  }
}
