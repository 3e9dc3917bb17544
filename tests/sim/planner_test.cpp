#include <comap/sim/planner.hpp>

#include <comap/core/crlb.hpp>
#include <comap/sim/scenario.hpp>

#include "support/error_checks.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace {

template <typename Scalar> Scalar bluenaoSigma(const comap::Scenario<Scalar>& scenario) {
  const comap::sim::SweepSimulationOptions<Scalar> options;
  REQUIRE(scenario.robots.front().name == "bluenao");
  const auto sigma = comap::sim::predictPositionSigma(scenario.robots.front().T_map_robot, scenario.known,
                                                      scenario.walls, options);
  REQUIRE(sigma);
  return *sigma;
}

}  // namespace

TEST_SUITE("sim/planner") {
TEST_CASE_TEMPLATE("the planner predicts the study findings at bluenao", Scalar, float, double) {
  const Scalar exp1 = bluenaoSigma(comap::sim::studyExperiment1<Scalar>());
  const Scalar exp2 = bluenaoSigma(comap::sim::studyExperiment2<Scalar>());
  const Scalar exp3 = bluenaoSigma(comap::sim::studyExperiment3<Scalar>());
  const Scalar exp4 = bluenaoSigma(comap::sim::studyExperiment4<Scalar>());
  MESSAGE("predicted position sigma at bluenao [m]: exp1 " << exp1 << ", exp2 " << exp2 << ", exp3 " << exp3
                                                          << ", exp4 " << exp4);
  CHECK(exp3 > exp2);  // the two known marks closer together
  CHECK(exp4 > exp2);  // the robot farther from them
  CHECK(exp1 < exp2);  // a third known mark
}

TEST_CASE_TEMPLATE("predictSweepCovariance in an open room is the bound of the visible marks over the sweeps", Scalar,
                   float, double) {
  // Without walls every known mark of experiment 1 is in view of bluenao: the bound equals
  // predictPoseCovariance with the Naomark covariance of each noise-free detection, over 3 sweeps.
  const auto scenario = comap::sim::studyExperiment1<Scalar>();
  const comap::sim::SweepSimulationOptions<Scalar> options;
  const auto& truth = scenario.robots.front().T_map_robot;
  const auto predicted = comap::sim::predictSweepCovariance(truth, scenario.known, {}, options);
  REQUIRE(predicted);
  struct SightedModel {
    const comap::Scenario<Scalar>* scenario;
    const comap::sim::SweepSimulationOptions<Scalar>* options;
    comap::Pose2<Scalar> pose;
    comap::Matrix2<Scalar> covarianceAt(const comap::Vector2<Scalar>& p_robot) const {
      for (const auto& mark : scenario->known) {
        if (((pose.inverse() * mark.p_map) - p_robot).norm() > Scalar(1e-4)) continue;
        const auto sighting = comap::sim::sightMark(pose, mark, {}, *options);
        return comap::observeNaomark(sighting.detection, options->mark_diameter, options->noise)->covariance /
               Scalar(options->num_sweeps);
      }
      return comap::Matrix2<Scalar>::Zero();
    }
  };
  std::vector<comap::Vector2<Scalar>> layout;
  for (const auto& mark : scenario.known) layout.push_back(mark.p_map);
  const auto expected = comap::predictPoseCovariance(truth, layout, SightedModel{&scenario, &options, truth});
  REQUIRE(expected);
  const Scalar tolerance = sizeof(Scalar) == 4 ? Scalar(1e-3) : Scalar(1e-9);
  CHECK(((*predicted - *expected).norm() / expected->norm()) < tolerance);
  // Twice the sweeps, half the covariance.
  auto six = options;
  six.num_sweeps = 6;
  const auto more = comap::sim::predictSweepCovariance(truth, scenario.known, {}, six);
  REQUIRE(more);
  CHECK(((*more * Scalar(2) - *predicted).norm() / predicted->norm()) < tolerance);
}

TEST_CASE_TEMPLATE("predictSweepCovariance needs two visible known marks", Scalar, float, double) {
  const auto scenario = comap::sim::studyExperiment2<Scalar>();
  const comap::sim::SweepSimulationOptions<Scalar> options;
  // Facing the bottom wall (heading -pi/2) bluenao sees neither known mark behind it.
  const comap::Pose2<Scalar> away{Scalar(0.75), Scalar(0.80), Scalar(-1.5708)};
  CHECK(comap::test::errorOf(comap::sim::predictSweepCovariance(away, scenario.known, scenario.walls, options)) ==
        comap::Error::kTooFewLandmarks);
  const comap::Pose2<Scalar> nan{std::numeric_limits<Scalar>::quiet_NaN(), Scalar(0), Scalar(0)};
  CHECK(comap::test::errorOf(comap::sim::predictSweepCovariance(nan, scenario.known, scenario.walls, options)) ==
        comap::Error::kNonFiniteInput);
}

TEST_CASE_TEMPLATE("planLayout grids the area and leaves out walls and blind spots", Scalar, float, double) {
  const auto scenario = comap::sim::studyExperiment2<Scalar>();
  comap::sim::LayoutPlanOptions<Scalar> options;
  options.cell_size = Scalar(0.10);
  const auto grid = comap::sim::planLayout(scenario, options);
  REQUIRE(grid);
  CHECK(grid->columns == 24);
  CHECK(grid->rows == 24);
  REQUIRE(grid->values.size() == 576u);
  int finite = 0;
  for (const Scalar value : grid->values) finite += std::isfinite(value) ? 1 : 0;
  CHECK(finite > 100);
  CHECK(finite < 576);
  const auto at = [&](Scalar x, Scalar y) {
    const int column = static_cast<int>(x / options.cell_size);
    const int row = static_cast<int>(y / options.cell_size);
    return grid->values[static_cast<std::size_t>(row) * static_cast<std::size_t>(grid->columns) + static_cast<std::size_t>(column)];
  };
  CHECK(std::isnan(at(Scalar(0.05), Scalar(1.25))));  // within 0.15 m of the left wall
  CHECK(std::isnan(at(Scalar(1.15), Scalar(0.55))));  // on the dividing wall
  // Bluenao's cell (0.75, 0.85) has the sigma predicted at its centre.
  const auto sigma = comap::sim::predictPositionSigma(comap::Pose2<Scalar>{Scalar(0.75), Scalar(0.85), options.heading},
                                                      scenario.known, scenario.walls, options.sensing);
  REQUIRE(sigma);
  CHECK(at(Scalar(0.75), Scalar(0.85)) == doctest::Approx(*sigma));
  options.cell_size = Scalar(0);
  CHECK(comap::test::errorOf(comap::sim::planLayout(scenario, options)) == comap::Error::kInvalidGrid);
  options.cell_size = Scalar(1e-4);  // 576 million cells: refused, not allocated
  CHECK(comap::test::errorOf(comap::sim::planLayout(scenario, options)) == comap::Error::kInvalidGrid);
  options.cell_size = std::numeric_limits<Scalar>::quiet_NaN();
  CHECK(comap::test::errorOf(comap::sim::planLayout(scenario, options)) == comap::Error::kInvalidGrid);
}
}  // TEST_SUITE
