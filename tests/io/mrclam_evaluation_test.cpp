#include <comap/io/mrclam_evaluation.hpp>
#include <comap/io/svg_noise_plot.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <string>


using namespace comap;

namespace {

/// A made-up dataset: robot 1 still at the origin facing +x, seeing landmarks 6 (known in split
/// A), 9 (known) and 7 (unknown) exactly, in two frames 0.5 s apart; robots 2-5 have no data.
io::MrclamDataset exactDataset() {
  io::MrclamDataset dataset;
  for (int subject = 1; subject <= 9; ++subject) {
    dataset.barcode_of_subject[subject] = 10 * subject;
    dataset.subject_of_barcode[10 * subject] = subject;
  }
  dataset.landmarks = {{6, 3.0, 1.0, 0.0, 0.0}, {7, 4.0, -1.0, 0.0, 0.0}, {9, 2.0, -2.0, 0.0, 0.0}};
  for (int k = 1; k <= 5; ++k) dataset.robots.push_back({k, {}, {}, {}});
  auto& robot = dataset.robots[0];
  for (int sample = 0; sample <= 90; ++sample) robot.groundtruth.push_back({100.0 + sample / 60.0, 0.0, 0.0, 0.0});
  for (const double time : {100.2, 100.7}) {
    for (const auto& landmark : dataset.landmarks) {
      robot.measurements.push_back({time, 10 * landmark.subject, std::hypot(landmark.x, landmark.y),
                                    std::atan2(landmark.y, landmark.x)});
    }
  }
  return dataset;
}

}  // namespace

TEST_SUITE("mrclam_evaluation") {

TEST_CASE("evaluateMrclam localizes noise-free snapshots exactly and maps the unknown landmark") {
  const io::MrclamDataset dataset = exactDataset();
  io::MrclamEvaluationOptions options;
  options.noise.range_sigma_at_zero = 0.05;
  options.noise.bearing_sigma = 0.01;
  const io::MrclamEvaluation evaluation = io::evaluateMrclam(dataset, options);
  CHECK(evaluation.snapshots == 1);  // the two frames are one still window of 0.5 s
  CHECK(evaluation.with_two_known == 1);
  REQUIRE(evaluation.localized == 1);
  CHECK(evaluation.position_median < 1e-9);
  CHECK(evaluation.heading_median < 1e-9);
  CHECK(evaluation.coverage95 == 1.0);
  CHECK(evaluation.map.unknown == 1);
  REQUIRE(evaluation.map.landmarks.size() == 1);
  CHECK(evaluation.map.landmarks[0].subject == 7);
  CHECK(evaluation.map.mean_error < 1e-9);
  CHECK(evaluation.robot1_map.mean_error < 1e-9);
  CHECK(evaluation.shared_map.robots().at(0).name == "robot1@100.200");

  // Split B knows only landmark 7: nothing is localized, nothing mapped, and it says so with NaN.
  options.split = io::MrclamSplit::kB;
  const io::MrclamEvaluation split_b = io::evaluateMrclam(dataset, options);
  CHECK(split_b.localized == 0);
  CHECK(std::isnan(split_b.position_median));
  CHECK(split_b.map.landmarks.empty());
  CHECK(std::isnan(split_b.map.mean_error));
}

TEST_CASE("mrclamResiduals measures each sighting against the groundtruth, one frame per snapshot") {
  io::MrclamDataset dataset = exactDataset();
  dataset.robots[0].measurements[0].range += 0.1;     // landmark 6 in the first frame
  dataset.robots[0].measurements[1].bearing -= 0.02;  // landmark 7
  const auto snapshots = io::mrclamAllSnapshots(dataset);
  REQUIRE(snapshots.size() == 1);
  const auto residuals = io::mrclamResiduals(dataset, snapshots, [](int subject) { return subject != 9; });
  REQUIRE(residuals.size() == 2);
  CHECK(residuals[0].true_range == doctest::Approx(std::hypot(3.0, 1.0)));
  CHECK(residuals[0].range_error == doctest::Approx(0.05));   // fused with the exact second frame
  CHECK(residuals[1].bearing_error == doctest::Approx(-0.01));
  CHECK(residuals[0].frame == residuals[1].frame);
}

TEST_CASE("noiseFitSvgString refuses to plot nothing") {
  CHECK_FALSE(io::noiseFitSvgString({}, {}, RangeBearingNoise<double>{}));
}

}  // TEST_SUITE
