// MR.CLAM Dataset 7's snapshots, every robot's whole run: the evaluation of the snapshot solvers
// (comap-mrclam without --track) asserted on the shared data. Moved here from tests/io because at
// -O0 under the sanitizers they took a minute.
#include <comap/io/mrclam_evaluation.hpp>
#include <comap/io/svg_noise_plot.hpp>

#include <doctest/doctest.h>

#include "support/shared_data.hpp"
#include "support/svg_parse.hpp"

using namespace comap;
using comap::test::dataset7;
using comap::test::noDataset7;

TEST_SUITE("mrclam evaluation on Dataset 7") {
TEST_CASE("comap on MR.CLAM Dataset 7, split A, with the calibrated noise model" * doctest::skip(noDataset7())) {
  const auto dataset = io::readMrclamDataset(dataset7().string());
  REQUIRE(dataset);
  io::MrclamEvaluationOptions options;
  options.split = io::MrclamSplit::kA;
  // Calibrated on the known landmarks only: the unknown ones' survey is used for scoring alone.
  const auto noise =
      io::calibrateMrclamNoise(*dataset, [](int subject) { return io::isKnownInSplit(subject, io::MrclamSplit::kA); });
  REQUIRE(noise);
  options.noise = *noise;
  const io::MrclamEvaluation evaluation = io::evaluateMrclam(*dataset, options);
  MESSAGE("localized " << evaluation.localized << " of " << evaluation.with_two_known << ", median "
                       << evaluation.position_median << " m, p90 " << evaluation.position_p90 << " m, heading "
                       << evaluation.heading_median * 180.0 / 3.141592653589793 << " deg, coverage "
                       << evaluation.coverage95 << ", map " << evaluation.map.mean_error << " m, robot 1 "
                       << evaluation.robot1_map.mean_error << " m");
  CHECK(evaluation.snapshots == 1093);
  CHECK(evaluation.localized >= 300);
  CHECK(evaluation.position_median <= 0.13);
  CHECK(evaluation.heading_median * 180.0 / 3.141592653589793 <= 1.4);
  CHECK(evaluation.coverage95 >= 0.88);
  CHECK(evaluation.coverage95 <= 0.98);
  CHECK(evaluation.map.unknown == 10);
  CHECK(evaluation.map.landmarks.size() == 10);
  CHECK(evaluation.map.mean_error <= 0.040);
  // Sharing pays: all five robots' map is at least as good as robot 1's alone.
  CHECK(evaluation.robot1_map.landmarks.size() == 10);
  CHECK(evaluation.map.mean_error <= evaluation.robot1_map.mean_error);
  CHECK(evaluation.robot_sightings > 0);

  // The noise plot of the calibration draws every sighting, the bins and the fit.
  const auto residuals = io::mrclamResiduals(*dataset, io::mrclamAllSnapshots(*dataset), [](int) { return true; });
  const auto bins = rangeNoiseBins(residuals);
  REQUIRE(bins);
  const auto svg = io::noiseFitSvgString(residuals, *bins, *noise);
  REQUIRE(svg);
  const auto elements = test::svgElements(*svg);
  CHECK(test::ofClass(elements, "fit").size() == 2);
  CHECK(test::ofClass(elements, "band95").size() == 2);
  CHECK(test::ofClass(elements, "bin").size() == 2 * bins->size());
}

TEST_CASE("the joint mode on Dataset 7, split A, localizes 1.5 times as many snapshots" * doctest::skip(noDataset7())) {
  const auto dataset = io::readMrclamDataset(dataset7().string());
  REQUIRE(dataset);
  io::MrclamEvaluationOptions options;
  const auto noise =
      io::calibrateMrclamNoise(*dataset, [](int subject) { return io::isKnownInSplit(subject, io::MrclamSplit::kA); });
  REQUIRE(noise);
  options.noise = *noise;
  const io::MrclamEvaluation independent = io::evaluateMrclam(*dataset, options);
  options.map.solver = PoseSolver::kJoint;
  const io::MrclamEvaluation joint = io::evaluateMrclam(*dataset, options);
  MESSAGE("joint: localized " << joint.localized << " (independent " << independent.localized << "), median "
                              << joint.position_median << " m, map " << joint.map.mean_error << " m");
  CHECK(joint.localized >= 1.5 * independent.localized);
  CHECK(joint.robot_sightings == 571);
  CHECK(joint.tied_sightings > 0);
  CHECK(joint.tied_sightings < joint.robot_sightings);
  CHECK(joint.position_median <= 0.18);
  CHECK(joint.map.landmarks.size() == 10);
  CHECK(joint.map.mean_error <= 0.040);
}

}  // TEST_SUITE
