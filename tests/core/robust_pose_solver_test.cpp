#include <comap/core/robust_pose_solver.hpp>

#include "support/checks.hpp"
#include "support/range_bearing.hpp"
#include "support/error_checks.hpp"
#include "support/geometry_oracles.hpp"
#include "support/map_fixtures.hpp"
#include "support/random.hpp"
#include "support/tolerance.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace test = comap::test;

namespace {

/// The observation of landmark @p seen read as landmark @p read_as: its id and map position.
template <typename Scalar>
void misread(std::vector<comap::Correspondence<Scalar>>& correspondences, std::size_t seen, std::size_t read_as) {
  correspondences[seen].id = correspondences[read_as].id;
  correspondences[seen].p_map = correspondences[read_as].p_map;
}

/// Five landmarks 1.5 to 3.5 m from the robot, at least 2 m from each other.
template <typename Scalar> std::vector<comap::Vector2<Scalar>> fiveLandmarks() {
  return {{Scalar(3.0), Scalar(1.0)}, {Scalar(0.0), Scalar(2.0)}, {Scalar(-1.0), Scalar(-1.5)},
          {Scalar(2.5), Scalar(-2.0)}, {Scalar(1.5), Scalar(3.2)}};
}

template <typename Scalar> comap::Pose2<Scalar> fiveLandmarksRobot() {
  return {Scalar(1.0), Scalar(0.2), Scalar(0.7)};
}

template <typename Scalar> Scalar gate99() { return comap::chiSquare2Quantile(Scalar(0.99)); }

}  // namespace

TEST_SUITE("robust_pose_solver") {

TEST_CASE_TEMPLATE("chiSquare2Quantile is -2 ln of one minus p", Scalar, float, double) {
  const Scalar epsilon = test::pick<Scalar>(1e-5, 1e-12);
  CHECK(comap::chiSquare2Quantile(Scalar(0.99)) == doctest::Approx(9.210340371976184).epsilon(epsilon));  // -2 ln 0.01
  CHECK(comap::chiSquare2Quantile(Scalar(0.95)) == doctest::Approx(5.991464547107979).epsilon(epsilon));  // -2 ln 0.05
  CHECK(comap::chiSquare2Quantile(Scalar(0.5)) == doctest::Approx(1.386294361119891).epsilon(epsilon));   // 2 ln 2
  CHECK(comap::chiSquare2Quantile(Scalar(0)) == Scalar(0));
}

TEST_CASE_TEMPLATE("mahalanobisSquared by hand", Scalar, float, double) {
  const Scalar epsilon = test::pick<Scalar>(1e-5, 1e-12);
  comap::Correspondence<Scalar> c;
  c.cov_robot << Scalar(0.01), Scalar(0), Scalar(0), Scalar(0.04);
  SUBCASE("identity pose") {
    c.p_robot = {Scalar(1), Scalar(0)};
    c.p_map = {Scalar(1.3), Scalar(0.4)};  // e = (0.3, 0.4): 0.09 / 0.01 + 0.16 / 0.04
    CHECK(comap::mahalanobisSquared(c, comap::Pose2<Scalar>{}) == doctest::Approx(13.0).epsilon(epsilon));
  }
  SUBCASE("rotated pose with a map covariance") {
    const comap::Pose2<Scalar> pose{Scalar(1), Scalar(1), comap::pi<Scalar> / Scalar(2)};
    c.p_map = {Scalar(1), Scalar(3)};        // R^T (g - t) = R^T (0, 2) = (2, 0)
    c.p_robot = {Scalar(1.7), Scalar(0.4)};  // e = (0.3, -0.4)
    CHECK(comap::mahalanobisSquared(c, pose) == doctest::Approx(13.0).epsilon(epsilon));
    // Map x is robot -y and map y is robot x: diag(0.03, 0.01) in the map adds diag(0.01, 0.03).
    c.cov_map << Scalar(0.03), Scalar(0), Scalar(0), Scalar(0.01);
    CHECK(comap::mahalanobisSquared(c, pose) == doctest::Approx(0.09 / 0.02 + 0.16 / 0.07).epsilon(epsilon));
  }
}

TEST_CASE_TEMPLATE("solvePoseRobust on clean data is the ML pose with nothing rejected", Scalar, float, double) {
  std::mt19937 rng(5);
  int all_gated_in = 0;
  const int trials = 50;
  for (int trial = 0; trial < trials; ++trial) {
    CAPTURE(trial);
    const auto truth = test::randomPose2<Scalar>(rng);
    const auto correspondences =
        comap::test::observeRangeBearing(truth, test::separatedPoints<Scalar>(rng, 6, 1.0), Scalar(0.03), Scalar(0.01), &rng);
    const auto ml = comap::solvePoseMaximumLikelihood(correspondences);
    const auto robust = comap::solvePoseRobust(correspondences);
    REQUIRE(ml);
    REQUIRE(robust);
    const bool gated_in = std::all_of(correspondences.begin(), correspondences.end(), [&](const auto& c) {
      return comap::mahalanobisSquared(c, ml->T_map_robot, ml->cov_pose) <= gate99<Scalar>();
    });
    if (!gated_in) continue;  // a 1 % tail of clean noise: handled as an outlier, not this test's case
    ++all_gated_in;
    CHECK(robust->T_map_robot.x == ml->T_map_robot.x);
    CHECK(robust->T_map_robot.y == ml->T_map_robot.y);
    CHECK(robust->T_map_robot.heading == ml->T_map_robot.heading);
    CHECK(robust->rejected.empty());
    CHECK(robust->num_used == 6);
    CHECK(test::near(robust->cov_pose, ml->cov_pose, Scalar(0)));
  }
  CHECK(all_gated_in >= trials * 8 / 10);
}

TEST_CASE_TEMPLATE("solvePoseRobust rejects the one misread of five known landmarks", Scalar, float, double) {
  std::mt19937 rng(17);
  const auto truth = fiveLandmarksRobot<Scalar>();
  const auto points = fiveLandmarks<Scalar>();
  int exactly = 0;
  const int trials = 20;
  for (int trial = 0; trial < trials; ++trial) {
    CAPTURE(trial);
    const auto clean = comap::test::observeRangeBearing(truth, points, Scalar(0.03), Scalar(0.01), &rng);
    const std::size_t seen = static_cast<std::size_t>(trial % 5);
    const std::size_t read_as = (seen + 1 + static_cast<std::size_t>(trial / 5)) % 5;
    CAPTURE(seen);
    CAPTURE(read_as);
    auto correspondences = clean;
    misread(correspondences, seen, read_as);
    const auto ml = comap::solvePoseMaximumLikelihood(clean);
    const auto robust = comap::solvePoseRobust(correspondences);
    REQUIRE(ml);
    REQUIRE(robust);
    const comap::LandmarkId misread_id = clean[read_as].id;
    CHECK(std::count(robust->rejected.begin(), robust->rejected.end(), misread_id) == 1);
    CHECK(comap::mahalanobisSquared(correspondences[seen], robust->T_map_robot, robust->cov_pose) > gate99<Scalar>());
    CHECK(robust->num_used + static_cast<int>(robust->rejected.size()) == 5);
    // A correct observation in the 1 % tail of the gate may go with the misread; never more.
    CHECK(robust->num_used >= 3);
    if (robust->rejected == std::vector<comap::LandmarkId>{misread_id}) ++exactly;
    // Close to the clean ML: within 4 sigma of the clean ML's own uncertainty.
    const Scalar sigma_position = std::sqrt(ml->cov_pose(0, 0) + ml->cov_pose(1, 1));
    const Scalar sigma_heading = std::sqrt(ml->cov_pose(2, 2));
    CHECK((robust->T_map_robot.translation() - ml->T_map_robot.translation()).norm() <= Scalar(4) * sigma_position);
    CHECK(std::abs(comap::wrapAngle(robust->T_map_robot.heading - ml->T_map_robot.heading)) <=
          Scalar(4) * sigma_heading);
  }
  CHECK(exactly >= trials - 2);
}

// A look from the accuracy test (five known landmarks, seed 303, trial 331) in which observation 5,
// of landmark 5, was read as landmark 1. Landmark 3 is 2.04 m away: it sits just outside the gate
// of the three-member fit without it, but inside the fit of all four correct observations; the
// consensus must grow to it rather than settle on three.
TEST_CASE_TEMPLATE("solvePoseRobust grows the consensus to a correct observation that only the larger fit admits",
                   Scalar, float, double) {
  const auto correspondence = [](comap::LandmarkId id, double lx, double ly, double cxx, double cxy, double cyy,
                                 double gx, double gy) {
    comap::Correspondence<Scalar> c;
    c.id = id;
    c.p_robot = comap::Vector2<double>(lx, ly).cast<Scalar>();
    c.cov_robot << Scalar(cxx), Scalar(cxy), Scalar(cxy), Scalar(cyy);
    c.p_map = comap::Vector2<double>(gx, gy).cast<Scalar>();
    return c;
  };
  const std::vector<comap::Correspondence<Scalar>> correspondences{
      correspondence(1, 0.38605178952865465, -0.50772483663092127, 0.00031995090652774165, -0.00036728682190011603,
                     0.00052372770985636594, 1.1858961914092687, -1.3816940006433487),
      correspondence(2, -0.26376991758373669, 0.68854010531112542, 0.00015694228543059428, -0.00026776270069557741,
                     0.00075332899696602346, 0.62897899072557284, -2.5702071403484226),
      correspondence(3, -1.4543140876404663, 1.1636856743326254, 0.0065831162376313018, -0.0049899626260722649,
                     0.0043396937571604293, 0.8610190453123866, -4.0304289584955466),
      correspondence(4, 1.4113730346203606, 3.6672906115922546, 0.014803669535006714, 0.034453468910806022,
                     0.091067478416422112, -2.7539738707970427, -3.0283623552254246),
      correspondence(1, -1.761375325650139, 1.9436847986828112, 0.012904237348013763, -0.013480628318829662,
                     0.0155639632582161, 1.1858961914092687, -1.3816940006433487)};
  const auto robust = comap::solvePoseRobust(correspondences);
  REQUIRE(robust);
  CHECK(robust->rejected == std::vector<comap::LandmarkId>{1});
  CHECK(robust->num_used == 4);
  const auto correct = comap::solvePoseMaximumLikelihood(
      std::vector<comap::Correspondence<Scalar>>(correspondences.begin(), correspondences.end() - 1));
  REQUIRE(correct);
  CHECK(robust->T_map_robot.x == doctest::Approx(correct->T_map_robot.x).epsilon(test::Tolerance<Scalar>::kPose));
  CHECK(robust->T_map_robot.y == doctest::Approx(correct->T_map_robot.y).epsilon(test::Tolerance<Scalar>::kPose));
  CHECK(robust->T_map_robot.heading == doctest::Approx(correct->T_map_robot.heading).epsilon(test::Tolerance<Scalar>::kPose));
  for (const auto& c : correspondences) {
    CAPTURE(c.id);
    const bool rejected = c.p_robot.x() < Scalar(-1.7);
    CHECK((comap::mahalanobisSquared(c, robust->T_map_robot, robust->cov_pose) > gate99<Scalar>()) == rejected);
  }
}

TEST_CASE_TEMPLATE("solvePoseRobust on three known landmarks with one misread is inconsistent", Scalar, float, double) {
  std::mt19937 rng(19);
  const auto truth = fiveLandmarksRobot<Scalar>();
  auto points = fiveLandmarks<Scalar>();
  points.resize(3);
  for (int trial = 0; trial < 6; ++trial) {
    CAPTURE(trial);
    auto correspondences = comap::test::observeRangeBearing(truth, points, Scalar(0.03), Scalar(0.01), &rng);
    misread(correspondences, static_cast<std::size_t>(trial % 3), static_cast<std::size_t>((trial + 1 + trial / 3) % 3));
    CHECK(test::errorOf(comap::solvePoseRobust(correspondences)) == comap::Error::kInconsistentObservations);
  }
}

TEST_CASE_TEMPLATE("solvePoseRobust on two landmarks", Scalar, float, double) {
  const comap::Pose2<Scalar> truth{Scalar(0.5), Scalar(-1), Scalar(2.0)};
  SUBCASE("consistent: a pose") {
    const auto correspondences = comap::test::observeRangeBearing(
        truth, {comap::Vector2<Scalar>(Scalar(1.5), Scalar(0)), comap::Vector2<Scalar>(Scalar(-0.5), Scalar(1))},
        Scalar(0.03), Scalar(0.01), nullptr);
    const auto robust = comap::solvePoseRobust(correspondences);
    REQUIRE(robust);
    CHECK(test::near(robust->T_map_robot, truth, test::Tolerance<Scalar>::kPose));
    CHECK(robust->rejected.empty());
  }
  SUBCASE("inconsistent baselines: 1 m seen and 3 m in the map") {
    auto correspondences = test::observeExactly(
        comap::Pose2<Scalar>{},
        {comap::Vector2<Scalar>(Scalar(2), Scalar(-0.5)), comap::Vector2<Scalar>(Scalar(2), Scalar(0.5))},
        Scalar(0.03));
    correspondences[0].p_map = {Scalar(2), Scalar(-1.5)};
    correspondences[1].p_map = {Scalar(2), Scalar(1.5)};
    CHECK(test::errorOf(comap::solvePoseRobust(correspondences)) == comap::Error::kInconsistentObservations);
  }
}

TEST_CASE_TEMPLATE("solvePoseRobust with sampled pairs rejects every misread of seventy", Scalar, float, double) {
  std::mt19937 rng(23);
  const int count = 70;  // 2415 pairs > max_exhaustive_pairs = 2000: pairs are sampled
  REQUIRE(count * (count - 1) / 2 > comap::RobustOptions<Scalar>{}.max_exhaustive_pairs);
  for (int trial = 0; trial < 3; ++trial) {
    CAPTURE(trial);
    const auto truth = test::randomPose2<Scalar>(rng);
    const auto points = test::separatedPoints<Scalar>(rng, count, 0.5);
    auto correspondences = comap::test::observeRangeBearing(truth, points, Scalar(0.02), Scalar(0.002), &rng);
    std::vector<std::size_t> order(count);
    for (int k = 0; k < count; ++k) order[static_cast<std::size_t>(k)] = static_cast<std::size_t>(k);
    std::shuffle(order.begin(), order.end(), rng);
    std::vector<std::size_t> misread_indices(order.begin(), order.begin() + count / 10);
    std::vector<comap::LandmarkId> misread_ids;
    for (const std::size_t seen : misread_indices) {
      std::size_t read_as = seen;
      std::uniform_int_distribution<std::size_t> pick(0, count - 1);
      while (read_as == seen || (points[read_as] - points[seen]).norm() < Scalar(1)) read_as = pick(rng);
      misread(correspondences, seen, read_as);
      misread_ids.push_back(correspondences[seen].id);
    }
    const auto robust = comap::solvePoseRobust(correspondences);
    REQUIRE(robust);
    for (const std::size_t seen : misread_indices) {
      CAPTURE(seen);
      CHECK(comap::mahalanobisSquared(correspondences[seen], robust->T_map_robot, robust->cov_pose) > gate99<Scalar>());
    }
    for (const comap::LandmarkId id : misread_ids) {
      CAPTURE(id);
      CHECK(std::count(robust->rejected.begin(), robust->rejected.end(), id) >=
            std::count(misread_ids.begin(), misread_ids.end(), id));
    }
    CHECK(robust->num_used + static_cast<int>(robust->rejected.size()) == count);
    CHECK(robust->num_used >= count - count / 10 - 3);  // the misreads and at most a few 1 % tails
    CHECK((robust->T_map_robot.translation() - truth.translation()).norm() <= Scalar(0.05));
    CHECK(std::abs(comap::wrapAngle(robust->T_map_robot.heading - truth.heading)) <= Scalar(0.01));
  }
}

TEST_CASE_TEMPLATE("solvePoseRobust reports each error", Scalar, float, double) {
  auto correspondences = comap::test::observeRangeBearing(fiveLandmarksRobot<Scalar>(), fiveLandmarks<Scalar>(), Scalar(0.03),
                                             Scalar(0.01), nullptr);
  SUBCASE("kTooFewLandmarks") {
    const std::vector<comap::Correspondence<Scalar>> one(correspondences.begin(), correspondences.begin() + 1);
    CHECK(test::errorOf(comap::solvePoseRobust(one)) == comap::Error::kTooFewLandmarks);
  }
  SUBCASE("kNonFiniteInput") {
    correspondences[3].p_map.y() = std::numeric_limits<Scalar>::infinity();
    CHECK(test::errorOf(comap::solvePoseRobust(correspondences)) == comap::Error::kNonFiniteInput);
  }
  SUBCASE("kInvalidCovariance") {
    correspondences[0].cov_robot(1, 1) = Scalar(0);
    CHECK(test::errorOf(comap::solvePoseRobust(correspondences)) == comap::Error::kInvalidCovariance);
  }
  SUBCASE("kCoincidentLandmarks") {
    // Three landmarks at the robot itself: no pair proposes a pose.
    const comap::Vector2<Scalar> here(Scalar(1), Scalar(2));
    const auto at_robot =
        test::observeExactly(comap::Pose2<Scalar>{Scalar(1), Scalar(2), Scalar(0)}, {here, here, here});
    CHECK(test::errorOf(comap::solvePoseRobust(at_robot)) == comap::Error::kCoincidentLandmarks);
  }
  SUBCASE("kDegenerateGeometry") {
    const auto close = test::observeExactly(
        comap::Pose2<Scalar>{},
        {comap::Vector2<Scalar>(Scalar(2), Scalar(0)), comap::Vector2<Scalar>(Scalar(2), Scalar(0.001))},
        Scalar(0.05));
    CHECK(test::errorOf(comap::solvePoseRobust(close)) == comap::Error::kDegenerateGeometry);
  }
  SUBCASE("an unconverged fit of everything goes on to the pair hypotheses") {
    std::mt19937 rng(29);
    const auto noisy = comap::test::observeRangeBearing(fiveLandmarksRobot<Scalar>(), fiveLandmarks<Scalar>(), Scalar(0.3),
                                           Scalar(0.002), &rng);
    comap::RobustOptions<Scalar> options;
    options.refine.max_iterations = 1;  // the closed-form start is not the ML pose: one step is not enough
    CHECK(test::errorOf(comap::solvePoseMaximumLikelihood(noisy, options.refine)) == comap::Error::kNoConvergence);
    // The hypotheses gated without the unconverged fit's covariance find no trusted majority here.
    CHECK(test::errorOf(comap::solvePoseRobust(noisy, options)) == comap::Error::kInconsistentObservations);
    CHECK(comap::solvePoseRobust(noisy));
  }
  SUBCASE("kInconsistentObservations") {
    misread(correspondences, 0, 1);
    correspondences.resize(3);
    CHECK(test::errorOf(comap::solvePoseRobust(correspondences)) == comap::Error::kInconsistentObservations);
  }
}

}  // TEST_SUITE
