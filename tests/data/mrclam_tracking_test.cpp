#include <comap/io/mrclam_tracking.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "support/error_checks.hpp"
#include "support/shared_data.hpp"

namespace {

using comap::test::dataset7;
using comap::test::noDataset7;

comap::io::MrclamTracking track(const comap::io::MrclamDataset& dataset, comap::io::MrclamSplit split, bool online = false) {
  auto options = comap::io::calibratedMrclamTrackOptions(dataset, split);
  REQUIRE(options);
  options->online = online;
  auto tracking = comap::io::trackMrclam(dataset, *options);
  REQUIRE(tracking);
  REQUIRE(tracking->scores.size() == (online ? 3u : 2u));
  for (const auto& score : tracking->scores) {
    MESSAGE(score.method << ": robots " << score.robots << ", samples " << score.samples << ", localized "
                         << score.localized_fraction << ", before fix " << score.before_fix_fraction << ", rmse "
                         << score.pos_rmse << ", median " << score.pos_median << ", p90 " << score.pos_p90 << ", heading "
                         << score.heading_median_deg << " deg, coverage95 " << score.coverage95 << ", map "
                         << score.map_mapped << "/" << score.map_unknown << " " << score.map_mean);
  }
  return std::move(*tracking);
}

}  // namespace

TEST_SUITE("mrclam tracking") {
TEST_CASE("trackMrclam: Dataset 7 split A, every robot over the whole run, batch and online against the EKF baseline" *
          doctest::skip(noDataset7())) {
  const auto dataset = comap::io::readMrclamDataset(dataset7().string());
  REQUIRE(dataset);
  const auto tracking = track(*dataset, comap::io::MrclamSplit::kA, true);
  const auto& batch = tracking.scores[0];
  const auto& online = tracking.scores[1];
  const auto& ekf = tracking.scores[2];
  CHECK(batch.method == "batch");
  CHECK(batch.robots == 5);
  CHECK(batch.localized_fraction >= 0.95);
  CHECK(batch.before_fix_fraction < 0.05);
  CHECK(batch.pos_median <= 0.08);
  CHECK(batch.pos_rmse <= 0.12);
  CHECK(batch.heading_median_deg <= 1.5);
  CHECK(batch.map_mapped == 10);
  CHECK(batch.map_unknown == 10);
  CHECK(batch.map_mean <= 0.030);
  // The baseline in the same run, on the same frames and first fixes: comap at most half of it.
  CHECK(ekf.method == "ekf");
  CHECK(ekf.samples == batch.samples);
  CHECK(batch.pos_median <= 0.5 * ekf.pos_median);
  CHECK(batch.pos_rmse <= 0.5 * ekf.pos_rmse);
  // Honest ellipses: the marginals count how the sighting and odometry errors repeat
  // (calibrateMrclamErrorCorrelation, mrclamOdometryRepeats). Measured 0.960.
  CHECK(batch.coverage95 >= 0.90);
  CHECK(batch.coverage95 <= 0.98);
  // Online: each sample scored with the fixed-lag smoother's estimate at its time (measured median
  // 0.0625 m, RMSE 0.088 m, heading 1.13 deg, coverage 0.964, map 0.034 m: each robot forgets its
  // bias for a mark unseen for a minute, bias_memory). Every method dead-reckons the commands as
  // each robot carries them out (fitMrclamCommandResponses: as logged, the online median was 0.068 m).
  CHECK(online.method == "online");
  CHECK(online.localized_fraction >= 0.95);
  CHECK(online.pos_median <= 0.10);
  CHECK(online.pos_rmse <= 0.16);
  CHECK(online.heading_median_deg <= 2.0);
  CHECK(online.coverage95 >= 0.88);
  CHECK(online.coverage95 <= 0.98);
  CHECK(online.map_mapped == 10);
  CHECK(online.map_mean <= 0.045);
  CHECK(online.pos_median <= 0.5 * ekf.pos_median);
  // Above 1.3 times the batch median (1.39): the smoother is at the best causal estimate of this model
  // (the next test), which is itself 1.42 times the batch over 200 times (comap-mrclam --causal 200,
  // docs/trajectories.md).
  CHECK(online.pos_median <= 1.6 * batch.pos_median);
  const auto& cost = tracking.online;
  MESSAGE("online: " << cost.updates << " updates, median " << cost.median_us << " us, p99 " << cost.p99_us << " us");
  CHECK(cost.updates > 300000);
  CHECK(cost.statistics.pending == 0);
  CHECK(cost.statistics.window_keyframes < 100);  // bounded by the lag, not the run
  // Bias pairs unseen for bias_memory left the prior: 121 variables at the end (185 keeping every pair).
  CHECK(cost.statistics.biases_retired > 0);
  CHECK(cost.statistics.prior_variables < 150);
}

}  // TEST_SUITE

// Suites of their own, so that ctest runs them beside the others.
TEST_SUITE("mrclam online causal") {
TEST_CASE("FixedLagSmoother on Dataset 7: as good as the best causal estimate, the batch solved on the data up to each time" *
          doctest::skip(noDataset7())) {
  // solveTrajectories() on the prefix up to t, read at t, is the full-information estimate of the
  // same model from the same data: the best any causal estimator of it can do. On 12 times (seed
  // 7) x 5 robots the online smoother is as close to the truth as it, both farther than the batch
  // (which sees the future).
  const auto dataset = comap::io::readMrclamDataset(dataset7().string());
  REQUIRE(dataset);
  auto options = comap::io::calibratedMrclamTrackOptions(*dataset, comap::io::MrclamSplit::kA);
  REQUIRE(options);
  options->online_bias_memory = std::numeric_limits<double>::infinity();  // every bias pair kept: the batch's model
  const auto compared = comap::io::compareMrclamCausal(*dataset, *options, 12, 7);
  REQUIRE(compared);
  MESSAGE(compared->samples << " samples: online median " << compared->online_median << ", causal batch " << compared->causal_median
                            << ", batch " << compared->batch_median);
  CHECK(compared->samples >= 50);
  CHECK(compared->online_median <= 1.1 * compared->causal_median);  // measured 0.0526 against 0.0526
  CHECK(compared->causal_median > compared->batch_median);           // the future helps: 0.0453
  CHECK(comap::test::errorOf(comap::io::compareMrclamCausal(*dataset, *options, 0)) == comap::Error::kEmptyInput);
}

}  // TEST_SUITE

TEST_SUITE("mrclam tracking variants") {
TEST_CASE("trackMrclam: Dataset 7 split A with every error taken as white, the ellipses too small" * doctest::skip(noDataset7())) {
  // The figure docs/trajectories.md compares against: the same estimate, marginals as white noise.
  const auto dataset = comap::io::readMrclamDataset(dataset7().string());
  REQUIRE(dataset);
  auto options = comap::io::calibratedMrclamTrackOptions(*dataset, comap::io::MrclamSplit::kA);
  REQUIRE(options);
  options->ekf = false;
  options->solver.error_correlation_time = 0.0;
  options->solver.common_bearing_correlation = 0.0;
  options->solver.odometry_repeats.setOnes();
  const auto white = comap::io::trackMrclam(*dataset, *options);
  REQUIRE(white);
  MESSAGE("as white noise: median " << white->scores[0].pos_median << ", coverage95 " << white->scores[0].coverage95);
  CHECK(white->scores[0].pos_median == doctest::Approx(0.04494).epsilon(0.01).scale(0.0));  // the estimate is the same
  CHECK(white->scores[0].coverage95 < 0.45);  // measured 0.304
}

TEST_CASE("calibrateMrclamErrorCorrelation: Dataset 7's sighting errors repeat over seconds" * doctest::skip(noDataset7())) {
  const auto dataset = comap::io::readMrclamDataset(dataset7().string());
  REQUIRE(dataset);
  const auto known_a = [](int subject) { return comap::io::isKnownInSplit(subject, comap::io::MrclamSplit::kA); };
  const auto correlation = comap::io::calibrateMrclamErrorCorrelation(*dataset, known_a);
  MESSAGE("split A: tau " << correlation.time << " s, common bearing " << correlation.common_bearing << ", pairs " << correlation.pairs);
  CHECK(correlation.pairs == 25);  // 5 robots x 5 known landmarks
  CHECK(correlation.time > 4.0);   // measured 5.9 s
  CHECK(correlation.time < 8.0);
  CHECK(correlation.common_bearing > 0.2);  // measured 0.34
  CHECK(correlation.common_bearing < 0.5);
  // Nothing to correlate: white.
  const auto none = comap::io::calibrateMrclamErrorCorrelation(comap::io::MrclamDataset{}, known_a);
  CHECK(none.pairs == 0);
  CHECK(none.time == 0.0);
  CHECK(none.common_bearing == 0.0);
}

TEST_CASE("trackMrclam: Dataset 7 split B" * doctest::skip(noDataset7())) {
  const auto dataset = comap::io::readMrclamDataset(dataset7().string());
  REQUIRE(dataset);
  const auto tracking = track(*dataset, comap::io::MrclamSplit::kB);
  CHECK(tracking.scores[0].robots == 5);
  CHECK(tracking.scores[0].pos_median <= 0.08);
  CHECK(tracking.scores[0].map_mapped == 5);
  CHECK(tracking.scores[0].coverage95 >= 0.90);  // measured 0.978
  CHECK(tracking.scores[0].coverage95 <= 0.98);
}

TEST_CASE("trackMrclam: a dataset folder without the robots' groundtruth is tracked and mapped, the robots unscored" *
          doctest::skip(noDataset7())) {
  const auto full = comap::io::readMrclamDataset(dataset7().string());
  REQUIRE(full);
  // The same folder as read without any RobotK_Groundtruth.dat.
  const auto dataset = comap::io::readMrclamDataset(dataset7().string(), [](const std::string& name) -> std::unique_ptr<std::istream> {
    if (name.find("_Groundtruth.dat") != std::string::npos && name != "Landmark_Groundtruth.dat") return nullptr;
    return std::make_unique<std::ifstream>(dataset7() / name, std::ios::binary);
  });
  REQUIRE(dataset);
  for (const auto& robot : dataset->robots) CHECK_FALSE(robot.has_groundtruth);
  const auto options = comap::io::calibratedMrclamTrackOptions(*full, comap::io::MrclamSplit::kA);  // --noise-from
  REQUIRE(options);
  auto without_ekf = *options;
  without_ekf.ekf = false;
  const auto tracking = comap::io::trackMrclam(*dataset, without_ekf);
  REQUIRE(tracking);
  REQUIRE(tracking->scores.size() == 1);
  CHECK_FALSE(tracking->scores[0].scored);
  CHECK(tracking->scores[0].samples == 0);
  CHECK(tracking->scores[0].robots == 5);
  CHECK(tracking->scores[0].map_mapped == 10);
  CHECK(tracking->scores[0].map_mean <= 0.030);
  // Without groundtruth nothing can be calibrated: a named error, not a guess.
  CHECK(comap::test::errorOf(comap::io::calibratedMrclamTrackOptions(*dataset, comap::io::MrclamSplit::kA)) ==
        comap::Error::kEmptyInput);
}
}
