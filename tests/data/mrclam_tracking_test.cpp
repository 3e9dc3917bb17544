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
  // (calibrateMrclamErrorCorrelation, mrclamOdometryRepeats). Measured 0.933.
  CHECK(batch.coverage95 >= 0.90);
  CHECK(batch.coverage95 <= 0.98);
  // Online: each sample scored with the fixed-lag smoother's estimate at its time (measured median
  // 0.068 m, RMSE 0.116 m, heading 1.38 deg, coverage 0.936, map 0.036 m: each robot forgets its
  // bias for a mark unseen for a minute, bias_memory; keeping every pair gives 0.067, 0.112,
  // 1.24, 0.932 and 0.023 m, at 1.39 times the heap at 100 s instead of 1.11).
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
  // Above 1.3 times the batch median (1.48): see the next test, no causal estimate of this model gets there.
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
  const auto options = comap::io::calibratedMrclamTrackOptions(*dataset, comap::io::MrclamSplit::kA);
  REQUIRE(options);
  auto problem = comap::io::mrclamTrajectoryProblem(*dataset, options->split, options->noise, options->odometry_noise);
  REQUIRE(problem);
  const auto& full = problem->problem;
  std::vector<std::string> names;
  for (std::size_t r = 0; r < full.robots.size(); ++r) names.push_back(std::to_string(r));
  comap::FixedLagOptions<double> online_options;
  online_options.trajectory = options->solver;
  online_options.bias_memory = std::numeric_limits<double>::infinity();  // every bias pair kept: the batch's model
  auto smoother = *comap::FixedLagSmoother<double>::make(full.known, names, online_options);
  auto solver = options->solver;
  solver.marginals = false;
  const auto batch = comap::solveTrajectories(full, solver);
  REQUIRE(batch);
  const auto events = comap::trajectoryEvents(full);
  std::mt19937 rng(7);
  const double start = dataset->robots[0].groundtruth.front().time + 60.0;
  std::vector<double> times;
  times.reserve(12);
  for (int i = 0; i < 12; ++i) times.push_back(std::uniform_real_distribution<double>(start, start + 780.0)(rng));
  std::sort(times.begin(), times.end());
  std::vector<double> online_errors, causal_errors, batch_errors;
  std::size_t next = 0;
  for (const double t : times) {
    for (; next < events.size() && events[next].time <= t; ++next) REQUIRE(comap::feedEvent(smoother, full, events[next], names));
    comap::TrajectoryProblem<double> prefix;
    prefix.known = full.known;
    for (const auto& run : full.robots) {
      comap::RobotRun<double> cut;
      for (const auto& frame : run.frames) {
        if (frame.time <= t) cut.frames.push_back(frame);
      }
      std::vector<comap::Odometry<double>> increments;
      for (const auto& o : run.odometry.increments()) {
        if (o.t_end <= t) increments.push_back(o);
      }
      cut.odometry = *comap::OdometryChain<double>::make(increments);
      prefix.robots.push_back(std::move(cut));
    }
    for (const auto& sighting : full.sightings) {
      if (sighting.time <= t) prefix.sightings.push_back(sighting);
    }
    const auto causal = comap::solveTrajectories(prefix, solver);
    REQUIRE(causal);
    for (std::size_t r = 0; r < names.size(); ++r) {
      const auto truth = comap::io::interpolateGroundtruth(dataset->robots[r].groundtruth, t, 0.25);
      const auto a = smoother.poseAt(names[r], t);
      const auto c = comap::poseAt(causal->robots[r], prefix.robots[r].odometry, std::min(t, prefix.robots[r].odometry.endTime()));
      const auto b = comap::poseAt(batch->robots[r], full.robots[r].odometry, t);
      if (!truth || !a || !c || !b) continue;
      online_errors.push_back(std::hypot(a->T_map_robot.x - truth->x, a->T_map_robot.y - truth->y));
      causal_errors.push_back(std::hypot(c->T_map_robot.x - truth->x, c->T_map_robot.y - truth->y));
      batch_errors.push_back(std::hypot(b->T_map_robot.x - truth->x, b->T_map_robot.y - truth->y));
    }
  }
  const double online_median = comap::io::detail::quantileOf(online_errors, 0.5);
  const double causal_median = comap::io::detail::quantileOf(causal_errors, 0.5);
  const double batch_median = comap::io::detail::quantileOf(batch_errors, 0.5);
  MESSAGE(online_errors.size() << " samples: online median " << online_median << ", causal batch " << causal_median << ", batch "
                               << batch_median);
  CHECK(online_errors.size() >= 50);
  CHECK(online_median <= 1.1 * causal_median);  // measured 0.0563 against 0.0560 (0.0511 with the default bias_memory)
  CHECK(causal_median > batch_median);           // the future helps: 0.0470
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
  CHECK(white->scores[0].pos_median == doctest::Approx(0.0458).epsilon(0.01));  // the estimate is the same
  CHECK(white->scores[0].coverage95 < 0.45);  // measured 0.381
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
  CHECK(tracking.scores[0].coverage95 >= 0.90);  // measured 0.973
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
