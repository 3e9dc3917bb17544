#include <comap/sim/experiment.hpp>

#include <comap/sim/scenario.hpp>

#include "support/error_checks.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <vector>

namespace {

template <typename Scalar> std::vector<comap::Scenario<Scalar>> studyScenarios() {
  return {comap::sim::studyExperiment1<Scalar>(), comap::sim::studyExperiment2<Scalar>(),
          comap::sim::studyExperiment3<Scalar>(), comap::sim::studyExperiment4<Scalar>()};
}

}  // namespace

TEST_SUITE("sim/experiment") {
TEST_CASE_TEMPLATE("the ML solver maps every study experiment better than the pairwise method", Scalar, float, double) {
  // Issue 4: over the same simulated detections, lower mean absolute error in every scenario.
  comap::sim::ExperimentOptions<Scalar> options;
  options.trials = 100;
  options.seed = 11;
  options.solvers = {comap::PoseSolver::kStudyPairwise, comap::PoseSolver::kMaximumLikelihood};
  for (const auto& scenario : studyScenarios<Scalar>()) {
    CAPTURE(scenario.name);
    const auto errors = comap::sim::runExperiment(scenario, options);
    REQUIRE(errors);
    REQUIRE(errors->size() == 2);
    const auto& pairwise = (*errors)[0];
    const auto& ml = (*errors)[1];
    MESSAGE(scenario.name << ": all " << pairwise.all_m << " m pairwise, " << ml.all_m << " m ML");
    CHECK(pairwise.trials == 100);
    // The fit test refuses 0.1 % of clean poses (measured 0.1 to 0.15 % over 4000 robots in each
    // scenario): at most 2 of these 200, and only their marks go unplaced.
    CHECK(ml.robots_missing <= 2);
    CHECK(ml.unknown_missing <= 5 * ml.robots_missing);
    CHECK(ml.all_m < pairwise.all_m);
    CHECK(ml.robot_position_m < pairwise.robot_position_m);
    CHECK(ml.robot_heading_rad < pairwise.robot_heading_rad);
    CHECK(ml.unknown_m < pairwise.unknown_m);
  }
}

TEST_CASE_TEMPLATE("runExperiment without noise scores every solver near zero", Scalar, float, double) {
  comap::sim::ExperimentOptions<Scalar> options;
  options.trials = 3;
  const Scalar sigma = sizeof(Scalar) == 4 ? Scalar(1e-6) : Scalar(1e-10);
  options.sensing.noise = {sigma, sigma, sigma};
  const double tolerance = sizeof(Scalar) == 4 ? 2e-3 : 1e-7;
  options.solvers = {comap::PoseSolver::kStudyPairwise, comap::PoseSolver::kClosedForm,
                     comap::PoseSolver::kMaximumLikelihood, comap::PoseSolver::kRobust};
  const auto errors = comap::sim::runExperiment(comap::sim::studyExperiment1<Scalar>(), options);
  REQUIRE(errors);
  for (const auto& e : *errors) {
    CHECK(e.robots_localized == 6);  // 2 robots x 3 trials
    CHECK(e.robots_missing == 0);
    CHECK(e.unknown_placed == 15);   // 5 marks x 3 trials
    CHECK(e.all_m < tolerance);
    CHECK(e.robot_heading_rad < tolerance);
  }
}

TEST_CASE("runExperiment is reproducible from its seed and calls back per trial") {
  comap::sim::ExperimentOptions<double> options;
  options.trials = 5;
  options.seed = 3;
  int calls = 0;
  options.progress = [&](int done, int total) {
    ++calls;
    CHECK(done == (calls - 1) % 5 + 1);
    CHECK(total == 5);
  };
  const auto scenario = comap::sim::studyExperiment2<double>();
  const auto first = comap::sim::runExperiment(scenario, options);
  const auto second = comap::sim::runExperiment(scenario, options);
  REQUIRE(first);
  REQUIRE(second);
  CHECK(calls == 10);
  for (std::size_t s = 0; s < first->size(); ++s) {
    CHECK((*first)[s].all_m == (*second)[s].all_m);
    CHECK((*first)[s].robot_heading_rad == (*second)[s].robot_heading_rad);
  }
  options.seed = 4;
  const auto other = comap::sim::runExperiment(scenario, options);
  REQUIRE(other);
  CHECK((*other)[0].all_m != (*first)[0].all_m);
}

TEST_CASE("runExperiment counts a robot that sees too few known marks as missing") {
  auto scenario = comap::sim::studyExperiment2<double>();
  scenario.known.pop_back();  // one known mark left: nobody can be localized
  comap::sim::ExperimentOptions<double> options;
  options.trials = 4;
  const auto errors = comap::sim::runExperiment(scenario, options);
  REQUIRE(errors);
  for (const auto& e : *errors) {
    CHECK(e.robots_localized == 0);
    CHECK(e.robots_missing == 8);
    CHECK(e.unknown_placed == 0);
    CHECK(e.unknown_missing == 16);
    CHECK(e.all_m == 0.0);
  }
}

TEST_CASE("runExperiment rejects an empty experiment") {
  comap::sim::ExperimentOptions<double> options;
  options.trials = 0;
  CHECK(comap::test::errorOf(comap::sim::runExperiment(comap::sim::studyExperiment1<double>(), options)) ==
        comap::Error::kEmptyInput);
  options.trials = 1;
  options.solvers.clear();
  CHECK(comap::test::errorOf(comap::sim::runExperiment(comap::sim::studyExperiment1<double>(), options)) ==
        comap::Error::kEmptyInput);
  options.solvers = {comap::PoseSolver::kMaximumLikelihood};
  auto no_robots = comap::sim::studyExperiment1<double>();
  no_robots.robots.clear();
  CHECK(comap::test::errorOf(comap::sim::runExperiment(no_robots, options)) == comap::Error::kEmptyInput);
  auto duplicate = comap::sim::studyExperiment1<double>();
  duplicate.known.push_back(duplicate.known.front());
  CHECK(comap::test::errorOf(comap::sim::runExperiment(duplicate, options)) == comap::Error::kDuplicateId);
}

TEST_CASE("studyReportedErrors converts the study Table 8 back to metres and radians") {
  const auto first = comap::sim::studyReportedErrors(1);
  REQUIRE(first);
  // The text of experiment 1: 12.7 cm in all, 11.3 cm for the robots, 0.08 rad.
  CHECK(first->all_m == doctest::Approx(0.1272));
  CHECK(first->robot_position_m == doctest::Approx(0.1128));
  CHECK(first->robot_heading_rad == doctest::Approx(0.025 * comap::pi<double>));
  CHECK(std::abs(first->robot_heading_rad - 0.08) < 0.005);
  const auto fourth = comap::sim::studyReportedErrors(4);
  REQUIRE(fourth);
  CHECK(fourth->all_m == doctest::Approx(0.2064));  // the text: 20.7 cm
  CHECK(comap::test::errorOf(comap::sim::studyReportedErrors(0)) == comap::Error::kInvalidId);
  CHECK(comap::test::errorOf(comap::sim::studyReportedErrors(5)) == comap::Error::kInvalidId);
}
}  // TEST_SUITE
