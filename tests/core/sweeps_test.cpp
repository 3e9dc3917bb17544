#include <comap/core/sweeps.hpp>

#include "support/checks.hpp"
#include "support/error_checks.hpp"
#include "support/geometry_oracles.hpp"
#include "support/matrices.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace {

template <typename Scalar>
comap::Observation<Scalar> at(comap::LandmarkId id, double x, double y, double sigma = 0.1) {
  const comap::Vector2<Scalar> p(static_cast<Scalar>(x), static_cast<Scalar>(y));
  return comap::Observation<Scalar>::fromPoint(id, p, static_cast<Scalar>(sigma));
}

using comap::test::matrix2;

/// Three sweeps, hand-worked below:
///   id 3: (0, 0) (2, 0) (1, 3), sigmas 0.1 0.2 0.3    -> mean (1, 1)
///   id 5: (1, 2) (3, 2) (2, 2), full covariances       -> mean (2, 2)
///   id 7: (4, 4) in sweep 1, (6, 4) in sweep 3          -> mean (5, 4)
///   id 9: (1, 1) in sweep 3 only
template <typename Scalar> std::vector<std::vector<comap::Observation<Scalar>>> threeSweeps() {
  using O = comap::Observation<Scalar>;
  const comap::Vector2<Scalar> p52(Scalar(2), Scalar(2));
  return {
      {at<Scalar>(5, 1, 2), at<Scalar>(3, 0, 0, 0.1), at<Scalar>(7, 4, 4)},
      {at<Scalar>(3, 2, 0, 0.2), O::fromPoint(5, comap::Vector2<Scalar>(Scalar(3), Scalar(2)),
                                              matrix2<Scalar>(0.02, 0.01, 0.01, 0.03))},
      {at<Scalar>(9, 1, 1), O::fromPoint(5, p52, matrix2<Scalar>(0.04, -0.01, -0.01, 0.05)), at<Scalar>(3, 1, 3, 0.3),
       at<Scalar>(7, 6, 4)},
  };
}

template <typename Scalar>
std::vector<comap::LandmarkId> idsOf(const std::vector<comap::FusedObservation<Scalar>>& fused) {
  std::vector<comap::LandmarkId> ids;
  ids.reserve(fused.size());
  for (const auto& mark : fused) ids.push_back(mark.observation.id);
  return ids;
}

}  // namespace

TEST_SUITE("sweeps") {
TEST_CASE_TEMPLATE("SweepRecorder keeps the first sighting of each id per sweep", Scalar, float, double) {
  comap::SweepRecorder<Scalar> recorder;
  CHECK(recorder.sweeps().empty());
  recorder.startSweep();
  CHECK(recorder.record(at<Scalar>(64, 1, 2)) == comap::SweepRecord::kRecorded);
  CHECK(recorder.record(at<Scalar>(80, 3, 4)) == comap::SweepRecord::kRecorded);
  CHECK(recorder.record(at<Scalar>(64, 9, 9)) == comap::SweepRecord::kIgnoredRepeat);
  recorder.startSweep();
  CHECK(recorder.record(at<Scalar>(64, 1.5, 2.5)) == comap::SweepRecord::kRecorded);  // new sweep: seen again
  CHECK(recorder.record(at<Scalar>(64, 7, 7)) == comap::SweepRecord::kIgnoredRepeat);
  recorder.startSweep();  // an empty sweep stays

  const auto& sweeps = recorder.sweeps();
  REQUIRE(sweeps.size() == 3);
  REQUIRE(sweeps[0].size() == 2);
  CHECK(sweeps[0][0].id == 64);
  CHECK(sweeps[0][0].p_robot == comap::Vector2<Scalar>(Scalar(1), Scalar(2)));  // the first, not (9, 9)
  CHECK(sweeps[0][1].id == 80);
  REQUIRE(sweeps[1].size() == 1);
  CHECK(sweeps[1][0].p_robot == comap::Vector2<Scalar>(Scalar(1.5), Scalar(2.5)));
  CHECK(sweeps[2].empty());
}

TEST_CASE_TEMPLATE("SweepRecorder drops id 0 and invalid observations", Scalar, float, double) {
  comap::SweepRecorder<Scalar> recorder;
  SUBCASE("id 0 is NAOqi's no-mark and opens no sweep") {
    CHECK(recorder.record(at<Scalar>(0, 1, 2)) == comap::SweepRecord::kIgnoredNoMark);
    CHECK(recorder.sweeps().empty());
    recorder.startSweep();
    CHECK(recorder.record(at<Scalar>(0, 1, 2)) == comap::SweepRecord::kIgnoredNoMark);
    CHECK(recorder.record(at<Scalar>(0, 1, 2)) == comap::SweepRecord::kIgnoredNoMark);  // never a repeat
    REQUIRE(recorder.sweeps().size() == 1);
    CHECK(recorder.sweeps()[0].empty());
  }
  SUBCASE("a non-finite point") {
    CHECK(recorder.record(at<Scalar>(64, std::numeric_limits<double>::quiet_NaN(), 2)) ==
          comap::SweepRecord::kIgnoredInvalid);
    CHECK(recorder.sweeps().empty());
    recorder.startSweep();
    CHECK(recorder.record(at<Scalar>(64, 1, std::numeric_limits<double>::infinity())) ==
          comap::SweepRecord::kIgnoredInvalid);
    REQUIRE(recorder.sweeps().size() == 1);
    CHECK(recorder.sweeps()[0].empty());
    // The id was not taken by the invalid sighting: a valid one is still recorded.
    CHECK(recorder.record(at<Scalar>(64, 1, 2)) == comap::SweepRecord::kRecorded);
  }
  SUBCASE("an invalid covariance") {
    recorder.startSweep();
    auto observation = at<Scalar>(64, 1, 2);
    observation.covariance = matrix2<Scalar>(1, 2, 2, 1);  // indefinite
    CHECK(recorder.record(observation) == comap::SweepRecord::kIgnoredInvalid);
    observation.covariance = matrix2<Scalar>(0, 0, 0, 0);
    CHECK(recorder.record(observation) == comap::SweepRecord::kIgnoredInvalid);
    CHECK(recorder.sweeps()[0].empty());
  }
}

TEST_CASE_TEMPLATE("SweepRecorder: record() before startSweep() opens sweep 1", Scalar, float, double) {
  comap::SweepRecorder<Scalar> recorder;
  CHECK(recorder.record(at<Scalar>(64, 1, 2)) == comap::SweepRecord::kRecorded);
  CHECK(recorder.record(at<Scalar>(64, 1, 2)) == comap::SweepRecord::kIgnoredRepeat);
  CHECK(recorder.record(at<Scalar>(65, 1, 2)) == comap::SweepRecord::kRecorded);
  REQUIRE(recorder.sweeps().size() == 1);
  CHECK(recorder.sweeps()[0].size() == 2);
}

TEST_CASE_TEMPLATE("fuseSweeps by default keeps the ids seen in every sweep averaged and sorted", Scalar, float,
                   double) {
  const Scalar tol = comap::test::pick<Scalar>(1e-6, 1e-14);
  const auto fused = comap::fuseSweeps(threeSweeps<Scalar>());
  REQUIRE(fused);
  REQUIRE(fused->size() == 2);
  CHECK(idsOf(*fused) == std::vector<comap::LandmarkId>{3, 5});  // 5 came first in sweep 1

  const auto& mark3 = (*fused)[0];
  CHECK(mark3.num_sweeps == 3);
  // Mean of (0, 0), (2, 0), (1, 3) = (1, 1).
  CHECK(comap::test::near(mark3.observation.p_robot, comap::Vector2<Scalar>(Scalar(1), Scalar(1)), tol));
  // Deviations (-1, -1), (1, -1), (0, 2): sample covariance (1/3) [2 0; 0 6] = [2/3 0; 0 2].
  CHECK(comap::test::near(mark3.sample_covariance, matrix2<Scalar>(2.0 / 3.0, 0, 0, 2), tol));
  // Spread = sqrt(2/3 + 2) = sqrt(8/3) = 1.632993161855452 m.
  CHECK(mark3.spread == doctest::Approx(1.632993161855452).epsilon(tol));
  // Covariance: mean of 0.01 I, 0.04 I, 0.09 I = (0.14 / 3) I, divided by n = 3: (0.14 / 9) I.
  CHECK(comap::test::near(mark3.observation.covariance, matrix2<Scalar>(0.14 / 9, 0, 0, 0.14 / 9), tol));

  const auto& mark5 = (*fused)[1];
  CHECK(mark5.num_sweeps == 3);
  // Mean of (1, 2), (3, 2), (2, 2) = (2, 2); deviations (-1, 0), (1, 0), (0, 0).
  CHECK(comap::test::near(mark5.observation.p_robot, comap::Vector2<Scalar>(Scalar(2), Scalar(2)), tol));
  CHECK(comap::test::near(mark5.sample_covariance, matrix2<Scalar>(2.0 / 3.0, 0, 0, 0), tol));
  // sqrt(2/3) = 0.816496580927726 m
  CHECK(mark5.spread == doctest::Approx(0.816496580927726).epsilon(tol));
  // Covariances 0.01 I, [0.02 0.01; 0.01 0.03], [0.04 -0.01; -0.01 0.05]: sum [0.07 0; 0 0.09], / 3 / 3.
  CHECK(comap::test::near(mark5.observation.covariance, matrix2<Scalar>(0.07 / 9, 0, 0, 0.09 / 9), tol));
}

TEST_CASE_TEMPLATE("fuseSweeps respects min_sweeps", Scalar, float, double) {
  const Scalar tol = comap::test::pick<Scalar>(1e-6, 1e-14);
  const auto sweeps = threeSweeps<Scalar>();
  SUBCASE("min_sweeps = 1 keeps every id") {
    const auto fused = comap::fuseSweeps(sweeps, comap::SweepFusionOptions{1});
    REQUIRE(fused);
    CHECK(idsOf(*fused) == std::vector<comap::LandmarkId>{3, 5, 7, 9});
    const auto& mark9 = (*fused)[3];
    CHECK(mark9.num_sweeps == 1);
    CHECK(mark9.spread == Scalar(0));
    CHECK(mark9.sample_covariance == comap::Matrix2<Scalar>::Zero());
    CHECK(comap::test::near(mark9.observation.p_robot, comap::Vector2<Scalar>(Scalar(1), Scalar(1)), tol));
    CHECK(comap::test::near(mark9.observation.covariance, matrix2<Scalar>(0.01, 0, 0, 0.01), tol));
  }
  SUBCASE("min_sweeps = 2 adds the id seen in two of the three sweeps") {
    const auto fused = comap::fuseSweeps(sweeps, comap::SweepFusionOptions{2});
    REQUIRE(fused);
    CHECK(idsOf(*fused) == std::vector<comap::LandmarkId>{3, 5, 7});
    const auto& mark7 = (*fused)[2];
    CHECK(mark7.num_sweeps == 2);
    // Mean of (4, 4), (6, 4) = (5, 4); spread 1; covariance 0.01 I / 2.
    CHECK(comap::test::near(mark7.observation.p_robot, comap::Vector2<Scalar>(Scalar(5), Scalar(4)), tol));
    CHECK(mark7.spread == doctest::Approx(1.0).epsilon(tol));
    CHECK(comap::test::near(mark7.observation.covariance, matrix2<Scalar>(0.005, 0, 0, 0.005), tol));
  }
  SUBCASE("min_sweeps = 3 is every sweep here") {
    const auto fused = comap::fuseSweeps(sweeps, comap::SweepFusionOptions{3});
    REQUIRE(fused);
    CHECK(idsOf(*fused) == std::vector<comap::LandmarkId>{3, 5});
  }
  SUBCASE("min_sweeps above the number of sweeps keeps nothing (not an error)") {
    const auto fused = comap::fuseSweeps(sweeps, comap::SweepFusionOptions{4});
    REQUIRE(fused);
    CHECK(fused->empty());
  }
}

TEST_CASE_TEMPLATE("fuseSweeps divides the mean covariance by the number of sweeps", Scalar, float, double) {
  const comap::Matrix2<Scalar> covariance = matrix2<Scalar>(0.04, 0.01, 0.01, 0.09);
  for (int n = 1; n <= 6; ++n) {
    CAPTURE(n);
    std::vector<std::vector<comap::Observation<Scalar>>> sweeps;
    sweeps.reserve(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      sweeps.push_back({comap::Observation<Scalar>::fromPoint(
          12, comap::Vector2<Scalar>(Scalar(1), Scalar(i)), covariance)});
    }
    const auto fused = comap::fuseSweeps(sweeps);
    REQUIRE(fused);
    REQUIRE(fused->size() == 1);
    CHECK(comap::test::near((*fused)[0].observation.covariance, covariance / Scalar(n),
                            comap::test::pick<Scalar>(1e-8, 1e-16)));
    // Positions (1, 0) ... (1, n - 1): mean (1, (n - 1) / 2), spread sqrt((n^2 - 1) / 12).
    CHECK(comap::test::near((*fused)[0].observation.p_robot,
                            comap::Vector2<Scalar>(Scalar(1), Scalar(n - 1) / Scalar(2)),
                            comap::test::pick<Scalar>(1e-6, 1e-14)));
    CHECK((*fused)[0].spread ==
          doctest::Approx(std::sqrt((n * n - 1) / 12.0)).epsilon(comap::test::pick<Scalar>(1e-6, 1e-14)));
  }
}

TEST_CASE_TEMPLATE("fuseSweeps of the sweeps of a SweepRecorder and observationsOf", Scalar, float, double) {
  comap::SweepRecorder<Scalar> recorder;
  for (int sweep = 0; sweep < 3; ++sweep) {
    recorder.startSweep();
    CHECK(recorder.record(at<Scalar>(80, 2.0 + 0.1 * sweep, 1)) == comap::SweepRecord::kRecorded);
    CHECK(recorder.record(at<Scalar>(0, 5, 5)) == comap::SweepRecord::kIgnoredNoMark);
    CHECK(recorder.record(at<Scalar>(80, 9, 9)) == comap::SweepRecord::kIgnoredRepeat);
    CHECK(recorder.record(at<Scalar>(64, -1, 0.5)) == comap::SweepRecord::kRecorded);
    if (sweep != 1) CHECK(recorder.record(at<Scalar>(68, 3, 3)) == comap::SweepRecord::kRecorded);
  }
  const auto fused = comap::fuseSweeps(recorder.sweeps());
  REQUIRE(fused);
  const auto observations = comap::observationsOf(*fused);
  REQUIRE(observations.size() == 2);  // 68 missed sweep 2
  CHECK(observations[0].id == 64);
  CHECK(observations[1].id == 80);
  const Scalar tol = comap::test::pick<Scalar>(1e-6, 1e-14);
  CHECK(comap::test::near(observations[0].p_robot, comap::Vector2<Scalar>(Scalar(-1), Scalar(0.5)), tol));
  CHECK(comap::test::near(observations[1].p_robot, comap::Vector2<Scalar>(Scalar(2.1), Scalar(1)), tol));
  for (std::size_t i = 0; i < observations.size(); ++i) {
    CHECK(observations[i].covariance == (*fused)[i].observation.covariance);
  }
  CHECK(comap::observationsOf(std::vector<comap::FusedObservation<Scalar>>{}).empty());
}

TEST_CASE_TEMPLATE("fuseSweeps errors and empty sweeps", Scalar, float, double) {
  SUBCASE("kEmptyInput: no sweep at all") {
    CHECK(comap::test::errorOf(comap::fuseSweeps(std::vector<std::vector<comap::Observation<Scalar>>>{})) ==
          comap::Error::kEmptyInput);
    CHECK(comap::test::errorOf(comap::fuseSweeps(comap::SweepRecorder<Scalar>{}.sweeps(),
                                                 comap::SweepFusionOptions{1})) == comap::Error::kEmptyInput);
  }
  SUBCASE("an empty sweep among others does not count: the study drops empty data") {
    auto sweeps = threeSweeps<Scalar>();
    const auto without = comap::fuseSweeps(sweeps);
    sweeps.emplace_back();
    const auto with = comap::fuseSweeps(sweeps);
    REQUIRE(without);
    REQUIRE(with);
    REQUIRE(!without->empty());
    CHECK(idsOf(*with) == idsOf(*without));
  }
  SUBCASE("id 0 and invalid sightings in hand-built sweeps are ignored as SweepRecorder ignores them") {
    auto sweeps = threeSweeps<Scalar>();
    const auto clean = comap::fuseSweeps(sweeps);
    for (auto& sweep : sweeps) {
      sweep.push_back(comap::Observation<Scalar>::fromPoint(0, comap::Vector2<Scalar>(Scalar(1), Scalar(1)), Scalar(0.1)));
      auto broken = comap::Observation<Scalar>::fromPoint(77, comap::Vector2<Scalar>(Scalar(1), Scalar(1)), Scalar(0.1));
      broken.p_robot.x() = std::numeric_limits<Scalar>::quiet_NaN();
      sweep.push_back(broken);
    }
    const auto fused = comap::fuseSweeps(sweeps);
    REQUIRE(clean);
    REQUIRE(fused);
    CHECK(idsOf(*fused) == idsOf(*clean));
  }
}

TEST_CASE_TEMPLATE("fuseSweeps counts sweeps not sightings for an id repeated within a sweep", Scalar, float,
                   double) {
  // Sweeps built by hand (not by SweepRecorder) may hold an id twice. Id 3 is in sweep 1 only, so it
  // is not "seen in every sweep" and must be dropped; and it was seen in 1 sweep, not 2.
  std::vector<std::vector<comap::Observation<Scalar>>> sweeps = {
      {at<Scalar>(3, 0, 0), at<Scalar>(3, 0.2, 0), at<Scalar>(5, 1, 1)},
      {at<Scalar>(5, 1, 1)},
  };
  const auto every = comap::fuseSweeps(sweeps);
  REQUIRE(every);
  CHECK(idsOf(*every) == std::vector<comap::LandmarkId>{5});
  const auto any = comap::fuseSweeps(sweeps, comap::SweepFusionOptions{1});
  REQUIRE(any);
  REQUIRE(any->size() == 2);
  CHECK((*any)[0].num_sweeps == 1);
  CHECK((*any)[0].observation.p_robot.x() == Scalar(0));  // the sweep's first sighting, as SweepRecorder keeps
}
}
