#include <comap/core/angles.hpp>
#include <comap/core/command_response.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <vector>

#include "support/error_checks.hpp"

using namespace comap;

namespace {

/// A command every second for 200 s, v in [0, 0.3] m/s, w in [-0.6, 0.6] rad/s (seed 3).
std::vector<VelocityCommand> randomCommands() {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> v(0.0, 0.3), w(-0.6, 0.6);
  std::vector<VelocityCommand> commands;
  for (int k = 0; k <= 200; ++k) commands.push_back({double(k), v(rng), w(rng)});
  return commands;
}

/// Spans of 0.5 s from @p first on, the truth dead-reckoned from @p carried_out (each span inside
/// one command when first is the delay plus 2 s: an exact arc), plus N(0, sigma^2) on each component.
std::vector<MotionSpan> spansOf(const std::vector<VelocityCommand>& carried_out, double first, double sigma = 0.0) {
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<MotionSpan> spans;
  for (int k = 0; k < 390; ++k) {
    const double t0 = first + 0.5 * k, t1 = t0 + 0.5;
    const auto odometry = integrateVelocityCommands(carried_out, t0, t1, OdometryNoise<double>::zero());
    REQUIRE(odometry);
    Pose2d truth = odometry->delta;
    if (sigma > 0.0) truth = {truth.x + sigma * noise(rng), truth.y + sigma * noise(rng), truth.heading + sigma * noise(rng)};
    spans.push_back({t0, t1, truth});
  }
  return spans;
}

}  // namespace

TEST_CASE("respondedCommands: each command delayed and scaled, by hand") {
  const std::vector<VelocityCommand> logged = {{10.0, 0.2, 0.5}, {11.0, 0.0, -1.0}};
  const auto carried = respondedCommands(logged, {0.25, 0.9, 0.8});
  REQUIRE(carried);
  REQUIRE(carried->size() == 2);
  CHECK((*carried)[0].time == 10.25);
  CHECK((*carried)[0].v == doctest::Approx(0.18));
  CHECK((*carried)[0].w == doctest::Approx(0.4));
  CHECK((*carried)[1].time == 11.25);
  CHECK((*carried)[1].w == doctest::Approx(-0.8));
  // The identity changes nothing.
  const auto same = respondedCommands(logged, {});
  REQUIRE(same);
  CHECK((*same)[1].time == 11.0);
  CHECK((*same)[0].v == 0.2);
}

TEST_CASE("respondedCommands refuses a response that cannot be right, naming why") {
  const std::vector<VelocityCommand> logged = {{0.0, 0.2, 0.5}};
  CHECK(test::errorOf(respondedCommands(logged, {std::nan(""), 1.0, 1.0})) == Error::kNonFiniteInput);
  CHECK(test::errorOf(respondedCommands(logged, {-0.1, 1.0, 1.0})) == Error::kTimeOrder);   // before the command
  CHECK(test::errorOf(respondedCommands(logged, {200.0, 1.0, 1.0})) == Error::kTimeOrder);  // milliseconds?
  CHECK(test::errorOf(respondedCommands(logged, {0.2, 0.0, 1.0})) == Error::kInvalidWeight);
  CHECK(test::errorOf(respondedCommands(logged, {0.2, 1.0, -0.9})) == Error::kInvalidWeight);
  CHECK(test::errorOf(respondedCommands(logged, {0.2, 1.0, 90.0})) == Error::kInvalidWeight);
  CHECK(test::errorOf(respondedCommands({{1.0, 0.0, 0.0}, {0.5, 0.0, 0.0}}, {})) == Error::kTimeOrder);
}

TEST_CASE("fitCommandResponse recovers a delay and scales exactly from exact arcs") {
  const auto logged = randomCommands();
  const auto carried = *respondedCommands(logged, {0.25, 0.9, 0.85});
  const auto fitted = fitCommandResponse(logged, spansOf(carried, 2.25));
  REQUIRE(fitted);
  CHECK(fitted->delay == doctest::Approx(0.25).epsilon(1e-9));
  CHECK(fitted->v_scale == doctest::Approx(0.9).epsilon(1e-9));
  CHECK(fitted->w_scale == doctest::Approx(0.85).epsilon(1e-9));
  // Commands carried out as logged: the identity.
  const auto identity = fitCommandResponse(logged, spansOf(logged, 2.0));
  REQUIRE(identity);
  CHECK(identity->delay == 0.0);
  CHECK(identity->v_scale == doctest::Approx(1.0).epsilon(1e-9));
  CHECK(identity->w_scale == doctest::Approx(1.0).epsilon(1e-9));
}

TEST_CASE("fitCommandResponse under noise: within a step of the delay and a percent of the scales") {
  const auto logged = randomCommands();
  const auto carried = *respondedCommands(logged, {0.23, 0.88, 0.93});
  // 5 mm and 5 mrad per 0.5 s span, about MR.CLAM's groundtruth and slip noise.
  const auto fitted = fitCommandResponse(logged, spansOf(carried, 2.25, 0.005));
  REQUIRE(fitted);
  MESSAGE("delay " << fitted->delay << ", v " << fitted->v_scale << ", w " << fitted->w_scale);
  CHECK(std::abs(fitted->delay - 0.23) <= 0.0051);  // the grid's step, 5 ms
  CHECK(fitted->v_scale == doctest::Approx(0.88).epsilon(0.01).scale(0.0));
  CHECK(fitted->w_scale == doctest::Approx(0.93).epsilon(0.01).scale(0.0));
}

TEST_CASE("fitCommandResponse: an axis never commanded keeps scale 1; bad spans and options are named") {
  std::vector<VelocityCommand> straight;
  for (int k = 0; k <= 60; ++k) straight.push_back({double(k), 0.1 + 0.002 * k, 0.0});
  const auto slower = *respondedCommands(straight, {0.0, 0.95, 1.0});
  std::vector<MotionSpan> spans;
  for (int k = 0; k < 100; ++k) {
    const double t0 = 2.0 + 0.5 * k;
    const auto odometry = integrateVelocityCommands(slower, t0, t0 + 0.5, OdometryNoise<double>::zero());
    REQUIRE(odometry);
    spans.push_back({t0, t0 + 0.5, odometry->delta});
  }
  const auto fitted = fitCommandResponse(straight, spans);
  REQUIRE(fitted);
  CHECK(fitted->w_scale == 1.0);
  CHECK(fitted->v_scale == doctest::Approx(0.95).epsilon(1e-6));
  // Turn commands of a thousandth of the turn noise determine no scale either (a standard error
  // over 10 %): 1, not the noise's ratio.
  auto wobbly = straight;
  for (std::size_t k = 0; k < wobbly.size(); ++k) wobbly[k].w = k % 2 == 0 ? 1e-5 : -1e-5;
  std::mt19937 rng(5);
  std::normal_distribution<double> turn_noise(0.0, 0.01);
  auto noisy = spans;
  for (auto& span : noisy) span.truth.heading += turn_noise(rng);
  const auto undetermined = fitCommandResponse(wobbly, noisy);
  REQUIRE(undetermined);
  CHECK(undetermined->w_scale == 1.0);

  CHECK(test::errorOf(fitCommandResponse(straight, std::vector<MotionSpan>(spans.begin(), spans.begin() + 5))) == Error::kEmptyInput);
  auto backwards = spans;
  backwards[3].t_end = backwards[3].t_begin;
  CHECK(test::errorOf(fitCommandResponse(straight, backwards)) == Error::kTimeOrder);
  auto not_finite = spans;
  not_finite[4].truth.heading = std::nan("");
  CHECK(test::errorOf(fitCommandResponse(straight, not_finite)) == Error::kNonFiniteInput);
  CommandResponseFitOptions options;
  options.delay_step = 0.0;
  CHECK(test::errorOf(fitCommandResponse(straight, spans, options)) == Error::kTimeOrder);
  options.delay_step = std::nan("");
  CHECK(test::errorOf(fitCommandResponse(straight, spans, options)) == Error::kNonFiniteInput);
  options = {};
  options.max_delay = -0.1;
  CHECK(test::errorOf(fitCommandResponse(straight, spans, options)) == Error::kTimeOrder);
  options.max_delay = 6.0;  // beyond what checkCommandResponse() accepts
  CHECK(test::errorOf(fitCommandResponse(straight, spans, options)) == Error::kTimeOrder);
  options.max_delay = 1.0;
  options.delay_step = 1e-5;  // 10^5 delays
  CHECK(test::errorOf(fitCommandResponse(straight, spans, options)) == Error::kTimeOrder);
  // Motion the commands cannot explain: the robot goes backwards while told to go forwards.
  auto reversed = spans;
  for (auto& span : reversed) span.truth.x = -span.truth.x;
  CHECK(test::errorOf(fitCommandResponse(straight, reversed)) == Error::kInvalidWeight);
  // Spans before the commands (plus the longest delay tried) cannot be used.
  std::vector<MotionSpan> early(30, MotionSpan{-5.0, -4.5, Pose2d{}});
  CHECK(test::errorOf(fitCommandResponse(straight, early)) == Error::kEmptyInput);
}

TEST_CASE("detail::arcLength: the unicycle arc's length from its chord") {
  // A quarter circle of radius 1: chord sqrt(2), arc pi / 2.
  CHECK(detail::arcLength(Pose2d{1.0, 1.0, 0.5 * pi<double>}) == doctest::Approx(0.5 * pi<double>));
  CHECK(detail::arcLength(Pose2d{-0.3, 0.0, 0.0}) == doctest::Approx(-0.3));
  CHECK(detail::arcLength(Pose2d{0.2, 1e-9, 1e-8}) == doctest::Approx(0.2));
}
