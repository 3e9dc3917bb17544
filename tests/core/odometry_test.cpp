#include <comap/core/odometry.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "support/checks.hpp"
#include "support/error_checks.hpp"

using namespace comap;

namespace {

OdometryNoise<double> smallNoise() {
  OdometryNoise<double> noise;
  noise.alpha1 = 0.02;
  noise.alpha2 = 0.001;
  noise.alpha3 = 0.01;
  noise.alpha4 = 0.002;
  noise.lateral_per_forward = 0.005;
  noise.forward_floor = 1e-5;
  noise.lateral_floor = 2e-5;
  noise.turn_floor = 1e-5;
  return noise;
}

/// e^T P^-1 e of a pose error against an odometry's delta and covariance.
double nees(const Pose2d& sample, const Odometry<double>& odometry) {
  const Eigen::Vector3d e(sample.x - odometry.delta.x, sample.y - odometry.delta.y,
                          wrapAngle(sample.heading - odometry.delta.heading));
  return e.dot(odometry.covariance.ldlt().solve(e));
}

/// The exact unicycle arc of (v, w) held for h, as a pose.
Pose2d arc(double v, double w, double h) {
  const double phi = w * h;
  if (std::abs(phi) < 1e-9) return {v * h, 0.0, 0.0};
  return {v / w * std::sin(phi), v / w * (1.0 - std::cos(phi)), wrapAngle(phi)};
}

/// 4000 end poses of a robot under continuous white velocity noise, simulated on 0.025 s substeps
/// (finer than the model's 0.05 s): each adds N(0, q h) to the forward, lateral and turn
/// displacement of the arc, in the robot frame at its start. Computed once for both scalars.
struct MonteCarlo {
  std::vector<VelocityCommand> commands = {{0.0, 0.3, 0.5}, {0.7, 0.2, -0.8}, {1.5, 0.4, 0.1}};
  double t_begin = 0.2, t_end = 2.2;
  std::vector<Pose2d> samples;
};

const MonteCarlo& monteCarlo() {
  static const MonteCarlo mc = [] {
    MonteCarlo result;
    const OdometryNoise<double> noise = smallNoise();
    const double h = 0.025;
    std::mt19937 rng(20240607);
    std::normal_distribution<double> gaussian(0.0, 1.0);
    for (int trial = 0; trial < 4000; ++trial) {
      Pose2d pose;
      std::size_t held = 0;
      for (int k = 0; k < 80; ++k) {
        const double t = result.t_begin + k * h;
        while (held + 1 < result.commands.size() && result.commands[held + 1].time <= t + 1e-12) ++held;
        const double v = result.commands[held].v, w = result.commands[held].w;
        Pose2d step = arc(v, w, h);
        step.x += std::sqrt(noise.forwardDensity(v, w) * h) * gaussian(rng);
        step.y += std::sqrt(noise.lateralDensity(v) * h) * gaussian(rng);
        step.heading += std::sqrt(noise.turnDensity(v, w) * h) * gaussian(rng);
        pose = pose * step;
      }
      result.samples.push_back(pose);
    }
    return result;
  }();
  return mc;
}

}  // namespace

TEST_SUITE("core/odometry") {

TEST_CASE_TEMPLATE("integrateVelocityCommands: a straight line, exact mean and covariance", Scalar, float, double) {
  const std::vector<VelocityCommand> commands = {{0.0, 0.2, 0.0}};
  const auto noise = smallNoise().cast<Scalar>();
  const auto odometry = integrateVelocityCommands(commands, 1.0, 3.0, noise);
  REQUIRE(odometry);
  CHECK(odometry->t_begin == 1.0);
  CHECK(odometry->t_end == 3.0);
  CHECK(odometry->delta.x == doctest::Approx(0.4).epsilon(1e-6));
  CHECK(odometry->delta.y == doctest::Approx(0.0).epsilon(1e-6));
  CHECK(odometry->delta.heading == doctest::Approx(0.0).epsilon(1e-6));
  const double qf = 1e-5 + 0.02 * 0.04, ql = 2e-5 + 0.005 * 0.04, qt = 1e-5 + 0.01 * 0.04;
  CHECK(odometry->covariance(0, 0) == doctest::Approx(qf * 2.0).epsilon(1e-5));  // along the path: exact
  CHECK(odometry->covariance(2, 2) == doctest::Approx(qt * 2.0).epsilon(1e-5));
  // Lateral: ql T + qt v^2 T^3 / 3 in continuous time; 40 steps of 0.05 s come within (1 / 40)^2.
  CHECK(odometry->covariance(1, 1) == doctest::Approx(ql * 2.0 + qt * 0.04 * 8.0 / 3.0).epsilon(2e-3));
  CHECK(odometry->covariance(1, 2) == doctest::Approx(qt * 0.2 * 2.0 * 2.0 / 2.0).epsilon(2e-3));  // qt v T^2 / 2
  CHECK(odometry->covariance(0, 1) == doctest::Approx(0.0).epsilon(1e-9));
  CHECK(odometry->covariance(0, 2) == doctest::Approx(0.0).epsilon(1e-9));
  CHECK(odometry->covariance(1, 0) == odometry->covariance(0, 1));
  CHECK(odometry->covariance(2, 1) == odometry->covariance(1, 2));
}

TEST_CASE_TEMPLATE("integrateVelocityCommands: arcs in closed form, a full circle, a turn in place", Scalar, float,
                   double) {
  const auto zero = OdometryNoise<Scalar>::zero();
  const double quarter = pi<double> / 2.0;
  SUBCASE("a quarter circle of radius v / w") {
    const auto odometry = integrateVelocityCommands<Scalar>({{0.0, 1.0, quarter}}, 0.0, 1.0, zero);
    REQUIRE(odometry);
    const double radius = 1.0 / quarter;
    CHECK(odometry->delta.x == doctest::Approx(radius).epsilon(1e-6));
    CHECK(odometry->delta.y == doctest::Approx(radius).epsilon(1e-6));
    CHECK(odometry->delta.heading == doctest::Approx(quarter).epsilon(1e-6));
    CHECK(odometry->covariance.isZero());
  }
  SUBCASE("a full circle, held 4 s at 90 deg/s and cut into 80 steps, closes") {
    const auto odometry = integrateVelocityCommands<Scalar>({{0.0, 0.5, quarter}}, 0.0, 4.0, zero);
    REQUIRE(odometry);
    CHECK(std::abs(odometry->delta.x) < 1e-5);
    CHECK(std::abs(odometry->delta.y) < 1e-5);
    CHECK(std::abs(wrapAngle(odometry->delta.heading)) < 1e-5);
  }
  SUBCASE("a clockwise half circle") {
    const auto odometry = integrateVelocityCommands<Scalar>({{0.0, 0.3, -0.6}}, 0.0, pi<double> / 0.6, zero);
    REQUIRE(odometry);
    CHECK(std::abs(odometry->delta.x) < 1e-5);
    CHECK(odometry->delta.y == doctest::Approx(-1.0).epsilon(1e-5));  // 2 r = 2 (0.3 / 0.6)
    CHECK(std::abs(odometry->delta.heading) == doctest::Approx(pi<double>).epsilon(1e-6));
  }
  SUBCASE("a turn in place") {
    const auto noise = smallNoise().cast<Scalar>();
    const auto odometry = integrateVelocityCommands<Scalar>({{0.0, 0.0, 1.0}}, 0.0, 2.0, noise);
    REQUIRE(odometry);
    CHECK(std::abs(odometry->delta.x) < 1e-6);
    CHECK(std::abs(odometry->delta.y) < 1e-6);
    CHECK(odometry->delta.heading == doctest::Approx(2.0).epsilon(1e-6));
    CHECK(odometry->covariance(2, 2) == doctest::Approx((1e-5 + 0.002) * 2.0).epsilon(1e-5));
    // Position noise while turning: trace (qf + ql) T whatever the heading, qf = 1e-5 + alpha2 w^2.
    CHECK(odometry->covariance(0, 0) + odometry->covariance(1, 1) == doctest::Approx((1e-5 + 0.001 + 2e-5) * 2.0).epsilon(1e-4));
  }
}

TEST_CASE_TEMPLATE("integrateVelocityCommands: partial intervals, at rest before the first command", Scalar, float,
                   double) {
  const auto zero = OdometryNoise<Scalar>::zero();
  const std::vector<VelocityCommand> commands = {{10.0, 1.0, 0.0}, {11.0, 0.0, 1.0}, {12.0, 2.0, 0.0}};
  SUBCASE("half of the first command, the whole turn, half of the last") {
    const auto odometry = integrateVelocityCommands(commands, 10.5, 12.5, zero);
    REQUIRE(odometry);
    CHECK(odometry->delta.x == doctest::Approx(0.5 + std::cos(1.0)).epsilon(1e-6));
    CHECK(odometry->delta.y == doctest::Approx(std::sin(1.0)).epsilon(1e-6));
    CHECK(odometry->delta.heading == doctest::Approx(1.0).epsilon(1e-6));
  }
  SUBCASE("within one held command") {
    const auto odometry = integrateVelocityCommands(commands, 11.25, 11.75, zero);
    REQUIRE(odometry);
    CHECK(std::abs(odometry->delta.x) < 1e-7);
    CHECK(odometry->delta.heading == doctest::Approx(0.5).epsilon(1e-6));
  }
  SUBCASE("from before the first command: at rest until it") {
    const auto odometry = integrateVelocityCommands(commands, 8.0, 10.5, zero);
    REQUIRE(odometry);
    CHECK(odometry->delta.x == doctest::Approx(0.5).epsilon(1e-6));
    CHECK(odometry->delta.heading == Scalar(0));
  }
  SUBCASE("entirely before the first command: no motion, the floors' covariance") {
    const auto noise = smallNoise().cast<Scalar>();
    const auto odometry = integrateVelocityCommands(commands, 5.0, 9.0, noise);
    REQUIRE(odometry);
    CHECK(test::near(odometry->delta, Pose2<Scalar>{}, Scalar(0)));
    CHECK(odometry->covariance(0, 0) == doctest::Approx(1e-5 * 4.0).epsilon(1e-5));
    CHECK(odometry->covariance(1, 1) == doctest::Approx(2e-5 * 4.0).epsilon(1e-5));
    CHECK(odometry->covariance(2, 2) == doctest::Approx(1e-5 * 4.0).epsilon(1e-5));
  }
  SUBCASE("after the last command: held on") {
    const auto odometry = integrateVelocityCommands(commands, 12.0, 20.0, zero);
    REQUIRE(odometry);
    CHECK(odometry->delta.x == doctest::Approx(16.0).epsilon(1e-6));
  }
  SUBCASE("no commands at all: at rest") {
    const auto odometry = integrateVelocityCommands({}, 0.0, 1.0, zero);
    REQUIRE(odometry);
    CHECK(odometry->delta.x == Scalar(0));
  }
}

TEST_CASE("integrateVelocityCommands over consecutive intervals composes to the whole, mean and covariance") {
  // 60 000 commands at 67 Hz and 10 000 intervals over them: the smoother's load (and fast).
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> speed(0.0, 0.3), turn(-0.8, 0.8);
  std::vector<VelocityCommand> commands;
  commands.reserve(60000);
  for (int k = 0; k < 60000; ++k) commands.push_back({100.0 + k / 67.0, speed(rng), turn(rng)});
  REQUIRE(checkVelocityCommands(commands));
  const auto noise = smallNoise();
  Pose2d pose;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  const double begin = 100.0, length = 60000 / 67.0 / 10000.0;
  for (int k = 0; k < 10000; ++k) {
    const auto piece = integrateVelocityCommands(commands, begin + k * length, begin + (k + 1) * length, noise);
    REQUIRE(piece);
    const Eigen::Vector2d d = pose.rotation() * piece->delta.translation();
    Eigen::Matrix3d J_delta = Eigen::Matrix3d::Identity(), J_step = Eigen::Matrix3d::Identity();
    J_delta.block<2, 1>(0, 2) = Eigen::Vector2d(-d.y(), d.x());
    J_step.block<2, 2>(0, 0) = pose.rotation();
    covariance = J_delta * covariance * J_delta.transpose() + J_step * piece->covariance * J_step.transpose();
    pose = pose * piece->delta;
  }
  // The first 1000 intervals against one integration over them (steps cut at the same places).
  const auto whole = integrateVelocityCommands(commands, begin, begin + 10000 * length, noise);
  REQUIRE(whole);
  CHECK(test::near(whole->delta, pose, 1e-6));
  CHECK((whole->covariance - covariance).cwiseAbs().maxCoeff() <= 1e-6 * covariance.cwiseAbs().maxCoeff());
}

TEST_CASE_TEMPLATE("integrateVelocityCommands' covariance matches a fixed-seed Monte Carlo (NEES mean 3)", Scalar, float,
                   double) {
  const auto& mc = monteCarlo();
  const auto model = integrateVelocityCommands(mc.commands, mc.t_begin, mc.t_end, smallNoise().cast<Scalar>());
  REQUIRE(model);
  Odometry<double> odometry;
  odometry.delta = model->delta.template cast<double>();
  odometry.covariance = model->covariance.template cast<double>();
  double sum = 0.0;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Pose2d& pose : mc.samples) {
    sum += nees(pose, odometry);
    const Eigen::Vector3d e(pose.x - odometry.delta.x, pose.y - odometry.delta.y,
                            wrapAngle(pose.heading - odometry.delta.heading));
    scatter += e * e.transpose();
  }
  // NEES of a correct covariance is chi-square(3): mean 3, sigma of the mean sqrt(6 / n) = 1.3 % at n = 4000.
  const double mean = sum / static_cast<double>(mc.samples.size());
  CAPTURE(mean);
  CHECK(mean == doctest::Approx(3.0).epsilon(0.04));  // 3 sigma of the mean
  const Eigen::Matrix3d sample = scatter / static_cast<double>(mc.samples.size());
  for (int i = 0; i < 3; ++i) {
    CAPTURE(i);
    CHECK(sample(i, i) == doctest::Approx(odometry.covariance(i, i)).epsilon(0.08));  // 2.2 % sigma each
  }
}

TEST_CASE_TEMPLATE("integrateVelocityCommands names every bad input", Scalar, float, double) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto noise = OdometryNoise<Scalar>{};
  const std::vector<VelocityCommand> commands = {{0.0, 0.2, 0.1}, {1.0, 0.3, 0.0}};
  SUBCASE("t_end <= t_begin") {
    CHECK(test::errorOf(integrateVelocityCommands(commands, 1.0, 1.0, noise)) == Error::kTimeOrder);
    CHECK(test::errorOf(integrateVelocityCommands(commands, 2.0, 1.0, noise)) == Error::kTimeOrder);
  }
  SUBCASE("max_step <= 0") {
    CHECK(test::errorOf(integrateVelocityCommands(commands, 0.0, 1.0, noise, 0.0)) == Error::kTimeOrder);
  }
  SUBCASE("NaN times, max_step and commands") {
    CHECK(test::errorOf(integrateVelocityCommands(commands, nan, 1.0, noise)) == Error::kNonFiniteInput);
    CHECK(test::errorOf(integrateVelocityCommands(commands, 0.0, nan, noise)) == Error::kNonFiniteInput);
    CHECK(test::errorOf(integrateVelocityCommands(commands, 0.0, 1.0, noise, nan)) == Error::kNonFiniteInput);
    auto bad = commands;
    bad[1].w = nan;
    CHECK(test::errorOf(integrateVelocityCommands(bad, 0.5, 2.0, noise)) == Error::kNonFiniteInput);
    CHECK(integrateVelocityCommands(bad, 0.0, 0.5, noise));  // the bad command is not used
  }
  SUBCASE("bad noise") {
    auto bad = noise;
    bad.alpha3 = Scalar(-1);
    CHECK(test::errorOf(checkOdometryNoise(bad)) == Error::kInvalidCovariance);
    CHECK(test::errorOf(integrateVelocityCommands(commands, 0.0, 1.0, bad)) == Error::kInvalidCovariance);
    bad.alpha3 = std::numeric_limits<Scalar>::infinity();
    CHECK(test::errorOf(checkOdometryNoise(bad)) == Error::kNonFiniteInput);
    CHECK(checkOdometryNoise(OdometryNoise<Scalar>::walkingNao()));
    CHECK(checkOdometryNoise(OdometryNoise<Scalar>::zero()));
  }
}

TEST_CASE("checkVelocityCommands: finite, strictly increasing times") {
  CHECK(checkVelocityCommands({}));
  CHECK(checkVelocityCommands({{0.0, 0.1, 0.0}, {0.5, 0.1, 0.0}}));
  CHECK(test::errorOf(checkVelocityCommands({{0.0, 0.1, 0.0}, {0.0, 0.1, 0.0}})) == Error::kTimeOrder);
  CHECK(test::errorOf(checkVelocityCommands({{1.0, 0.1, 0.0}, {0.5, 0.1, 0.0}})) == Error::kTimeOrder);
  CHECK(test::errorOf(checkVelocityCommands({{0.0, std::nan(""), 0.0}})) == Error::kNonFiniteInput);
  CHECK(test::errorOf(checkVelocityCommands({{0.0, 0.1, 0.0}, {std::nan(""), 0.1, 0.0}})) == Error::kNonFiniteInput);
}

TEST_CASE_TEMPLATE("odometryFromPoses: delta in the begin frame and Thrun's rot1-trans-rot2 covariance", Scalar, float,
                   double) {
  OdometryPoseNoise<Scalar> noise;
  noise.alpha1 = Scalar(0.01);
  noise.alpha2 = Scalar(0.0025);
  noise.alpha3 = Scalar(0.0049);
  noise.alpha4 = Scalar(0.0004);
  noise.rotation_floor = Scalar(1e-6);
  noise.translation_floor = Scalar(2e-6);
  SUBCASE("straight ahead, from a turned and shifted odometry frame") {
    const Pose2<Scalar> begin{Scalar(1), Scalar(2), Scalar(0.5)};
    const Pose2<Scalar> end = begin * Pose2<Scalar>{Scalar(0.8), Scalar(0), Scalar(0)};
    const auto odometry = odometryFromPoses(begin, end, 3.0, 5.0, noise);
    REQUIRE(odometry);
    CHECK(test::near(odometry->delta, Pose2<Scalar>{Scalar(0.8), Scalar(0), Scalar(0)}, Scalar(1e-6)));
    const double var_rot = 0.0025 * 0.64 + 1e-6 * 2.0;  // rot1 = rot2 = 0
    const double var_trans = 0.0049 * 0.64 + 2e-6 * 2.0;
    CHECK(odometry->covariance(0, 0) == doctest::Approx(var_trans).epsilon(1e-5));
    CHECK(odometry->covariance(1, 1) == doctest::Approx(0.64 * var_rot + 2e-6 * 2.0).epsilon(1e-5));  // + across
    CHECK(odometry->covariance(1, 2) == doctest::Approx(0.8 * var_rot).epsilon(1e-5));
    CHECK(odometry->covariance(2, 2) == doctest::Approx(2.0 * var_rot).epsilon(1e-5));
    CHECK(std::abs(odometry->covariance(0, 1)) < 1e-9);
  }
  SUBCASE("a turn in place") {
    const auto odometry = odometryFromPoses(Pose2<Scalar>{}, Pose2<Scalar>{Scalar(0), Scalar(0), Scalar(1)}, 0.0, 1.0, noise);
    REQUIRE(odometry);
    CHECK(odometry->delta.heading == doctest::Approx(1.0).epsilon(1e-6));
    CHECK(odometry->covariance(2, 2) == doctest::Approx(0.01 * 1.0 + 2e-6).epsilon(1e-5));  // rot1 = 0, rot2 = 1
    CHECK(odometry->covariance(0, 0) == doctest::Approx(0.0004 + 2e-6).epsilon(1e-5));
  }
  SUBCASE("standing still: the floors alone, positive definite") {
    const auto odometry = odometryFromPoses(Pose2<Scalar>{}, Pose2<Scalar>{}, 0.0, 10.0, noise);
    REQUIRE(odometry);
    CHECK(odometry->covariance(0, 0) == doctest::Approx(2e-5).epsilon(1e-5));
    CHECK(odometry->covariance(1, 1) == doctest::Approx(2e-5).epsilon(1e-5));
    CHECK(odometry->covariance(2, 2) == doctest::Approx(2e-5).epsilon(1e-5));  // rot1 and rot2 floors
    CHECK(odometry->covariance.template cast<double>().llt().info() == Eigen::Success);
  }
  SUBCASE("millimetres of jitter backwards are not a half turn") {
    const auto odometry = odometryFromPoses(Pose2<Scalar>{}, Pose2<Scalar>{Scalar(-0.004), Scalar(0.001), Scalar(0)},
                                            0.0, 10.0, noise);
    REQUIRE(odometry);
    // rot1 = 0 below 1 cm: no alpha1 pi^2 = 0.099 rad^2 of heading variance.
    CHECK(odometry->covariance(2, 2) < 1e-4);
    CHECK(odometry->covariance(0, 0) < 1e-4);
  }
  SUBCASE("errors") {
    const Pose2<Scalar> pose{};
    CHECK(test::errorOf(odometryFromPoses(pose, pose, 1.0, 1.0, noise)) == Error::kTimeOrder);
    CHECK(test::errorOf(odometryFromPoses(pose, Pose2<Scalar>{std::numeric_limits<Scalar>::quiet_NaN(), Scalar(0), Scalar(0)},
                                          0.0, 1.0, noise)) == Error::kNonFiniteInput);
    auto bad = noise;
    bad.alpha2 = Scalar(-0.1);
    CHECK(test::errorOf(odometryFromPoses(pose, pose, 0.0, 1.0, bad)) == Error::kInvalidCovariance);
    CHECK(odometryFromPoses(pose, pose, 0.0, 1.0, OdometryPoseNoise<Scalar>::walkingNao()));
  }
}

TEST_CASE_TEMPLATE("odometryResidual: zero at the truth, Jacobians against finite differences", Scalar, float, double) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uniform(-3.0, 3.0);
  for (int trial = 0; trial < 20; ++trial) {
    CAPTURE(trial);
    const Pose2d a{uniform(rng), uniform(rng), wrapAngle(uniform(rng))};
    const Pose2d b{uniform(rng), uniform(rng), wrapAngle(uniform(rng))};
    Odometry<Scalar> exact;
    exact.delta = (a.inverse() * b).cast<Scalar>();
    const auto at_truth = odometryResidual(a.cast<Scalar>(), b.cast<Scalar>(), exact);
    CHECK(at_truth.error.cwiseAbs().maxCoeff() < 1e-5);
    Odometry<double> odometry;
    odometry.delta = {0.3, -0.2, 0.4};
    Odometry<Scalar> measured;
    measured.delta = odometry.delta.cast<Scalar>();
    const auto r = odometryResidual(a.cast<Scalar>(), b.cast<Scalar>(), measured);
    const double step = 1e-6;
    for (int k = 0; k < 3; ++k) {
      CAPTURE(k);
      Eigen::Vector3d da = Eigen::Vector3d::Zero();
      da(k) = step;
      const auto shift = [](const Pose2d& p, const Eigen::Vector3d& d) { return Pose2d{p.x + d(0), p.y + d(1), p.heading + d(2)}; };
      const Eigen::Vector3d fd_a = (odometryResidual(shift(a, da), b, odometry).error -
                                    odometryResidual(shift(a, -da), b, odometry).error) / (2.0 * step);
      const Eigen::Vector3d fd_b = (odometryResidual(a, shift(b, da), odometry).error -
                                    odometryResidual(a, shift(b, -da), odometry).error) / (2.0 * step);
      CHECK((r.J_a.col(k).template cast<double>() - fd_a).cwiseAbs().maxCoeff() < 1e-4);
      CHECK((r.J_b.col(k).template cast<double>() - fd_b).cwiseAbs().maxCoeff() < 1e-4);
    }
  }
}

}  // TEST_SUITE
