#include <comap/core/pose_solver.hpp>

#include <comap/core/angles.hpp>
#include <comap/core/pose_estimate.hpp>

#include "support/checks.hpp"
#include "support/error_checks.hpp"
#include "support/map_fixtures.hpp"
#include "support/random.hpp"
#include "support/tolerance.hpp"

#include <doctest/doctest.h>

#include <Eigen/LU>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace test = comap::test;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// Headings the closed form must get right: around 0, pi (the atan2 branch cut) and 2 pi.
const std::vector<double>& specialHeadings() {
  static const std::vector<double> headings = {0.0,        1e-7,        -1e-7,       1e-4,       -1e-4,
                                               kPi,        kPi - 1e-7,  -kPi + 1e-7, kPi - 1e-4, -kPi + 1e-4,
                                               2.0 * kPi,  2.0 * kPi - 1e-7, 2.0 * kPi - 1e-4, kPi / 2.0, -kPi / 2.0};
  return headings;
}

template <typename Scalar> std::vector<comap::Correspondence<double>> toDouble(
    const std::vector<comap::Correspondence<Scalar>>& correspondences) {
  std::vector<comap::Correspondence<double>> result;
  result.reserve(correspondences.size());
  for (const auto& c : correspondences) {
    result.push_back({c.id, c.p_robot.template cast<double>(), c.cov_robot.template cast<double>(),
                      c.p_map.template cast<double>(), c.cov_map.template cast<double>()});
  }
  return result;
}

struct OracleResult {
  double heading = 0;
  double cost = 0;
};

/// The weighted cost sum w_i |g_i - R l_i - t|^2 at each of @p headings, t from the weighted
/// centroids (the optimal t for any heading), in double, with w_i = 2 / tr(cov_robot + cov_map).
std::vector<double> costsAt(const std::vector<comap::Correspondence<double>>& correspondences,
                            const std::vector<double>& headings) {
  double sum_w = 0;
  Eigen::Vector2d l_bar = Eigen::Vector2d::Zero();
  Eigen::Vector2d g_bar = Eigen::Vector2d::Zero();
  std::vector<double> w;
  for (const auto& c : correspondences) {
    w.push_back(2.0 / (c.cov_robot.trace() + c.cov_map.trace()));
    sum_w += w.back();
    l_bar += w.back() * c.p_robot;
    g_bar += w.back() * c.p_map;
  }
  l_bar /= sum_w;
  g_bar /= sum_w;
  std::vector<double> ax, ay, bx, by;
  for (const auto& c : correspondences) {
    ax.push_back(c.p_robot.x() - l_bar.x());
    ay.push_back(c.p_robot.y() - l_bar.y());
    bx.push_back(c.p_map.x() - g_bar.x());
    by.push_back(c.p_map.y() - g_bar.y());
  }
  std::vector<double> costs;
  costs.reserve(headings.size());
  for (const double heading : headings) {
    const double c = std::cos(heading), s = std::sin(heading);
    double cost = 0;
    for (std::size_t i = 0; i < w.size(); ++i) {
      const double rx = bx[i] - (c * ax[i] - s * ay[i]);
      const double ry = by[i] - (s * ax[i] + c * ay[i]);
      cost += w[i] * (rx * rx + ry * ry);
    }
    costs.push_back(cost);
  }
  return costs;
}

double costAt(const std::vector<comap::Correspondence<double>>& correspondences, double heading) {
  return costsAt(correspondences, {heading}).front();
}

/// Brute force: the best of @p steps headings evenly spaced over [-pi, pi).
OracleResult bruteForceHeading(const std::vector<comap::Correspondence<double>>& correspondences, int steps) {
  std::vector<double> headings;
  headings.reserve(static_cast<std::size_t>(steps));
  for (int k = 0; k < steps; ++k) headings.push_back(-kPi + 2.0 * kPi * k / steps);
  const auto costs = costsAt(correspondences, headings);
  OracleResult best{0.0, std::numeric_limits<double>::infinity()};
  for (int k = 0; k < steps; ++k) {
    if (costs[k] < best.cost) best = {headings[k], costs[k]};
  }
  return best;
}

/// Correspondences of @p points_map seen from @p truth with isotropic noise of a random sigma in
/// [0.02, 0.2] m per landmark (so the weights differ).
template <typename Scalar>
std::vector<comap::Correspondence<Scalar>> observeNoisy(std::mt19937& rng, const comap::Pose2<Scalar>& truth,
                                                        const std::vector<comap::Vector2<Scalar>>& points_map) {
  std::normal_distribution<double> unit(0.0, 1.0);
  auto correspondences = test::observeExactly(truth, points_map);
  for (auto& c : correspondences) {
    const double sigma = test::uniform<double>(rng, 0.02, 0.2);
    c.p_robot += comap::Vector2<Scalar>(Scalar(sigma * unit(rng)), Scalar(sigma * unit(rng)));
    c.cov_robot = Scalar(sigma * sigma) * comap::Matrix2<Scalar>::Identity();
  }
  return correspondences;
}

}  // namespace

TEST_SUITE("pose_solver") {
TEST_CASE_TEMPLATE("solvePose2 recovers random poses exactly from two noise-free landmarks", Scalar, float, double) {
  std::mt19937 rng(101);
  const auto& headings = specialHeadings();
  for (int trial = 0; trial < 150; ++trial) {
    CAPTURE(trial);
    auto truth = test::randomPose2<Scalar>(rng);
    if (trial < static_cast<int>(headings.size())) truth.heading = Scalar(headings[trial]);
    CAPTURE(truth.heading);
    const auto points = test::separatedPoints<Scalar>(rng, 2);
    const auto estimate = comap::solvePose2(test::observeExactly(truth, points));
    REQUIRE(estimate);
    CHECK(test::near(estimate->T_map_robot, truth, test::Tolerance<Scalar>::kPose));
    CHECK(estimate->num_used == 2);
    CHECK(estimate->T_map_robot.heading > -comap::pi<Scalar>);
    CHECK(estimate->T_map_robot.heading <= comap::pi<Scalar>);
  }
}

TEST_CASE_TEMPLATE("solvePose2 recovers random poses exactly from 3 to 10 noise-free landmarks", Scalar, float, double) {
  std::mt19937 rng(202);
  const auto& headings = specialHeadings();
  for (int trial = 0; trial < 160; ++trial) {
    CAPTURE(trial);
    const int count = 3 + trial % 8;
    CAPTURE(count);
    auto truth = test::randomPose2<Scalar>(rng);
    if (trial < static_cast<int>(headings.size())) truth.heading = Scalar(headings[trial]);
    CAPTURE(truth.heading);
    const auto points = test::separatedPoints<Scalar>(rng, count);
    const auto estimate = comap::solvePose2(test::observeExactly(truth, points));
    REQUIRE(estimate);
    CHECK(test::near(estimate->T_map_robot, truth, test::Tolerance<Scalar>::kPose));
    CHECK(estimate->num_used == count);
    // Noise-free: the optimum fits exactly. rms comes from J* = sum|a|^2 + sum|b|^2 - 2 sqrt(D^2 + X^2),
    // which cancels to eps(double) * spread, so sqrt of that: ~1e-7 m even in double.
    CHECK(double(estimate->rms_residual) <= (sizeof(Scalar) >= 8 ? 1e-6 : 1e-4));
  }
}

TEST_CASE_TEMPLATE("solvePose2 equals a brute-force heading scan of the weighted cost", Scalar, float, double) {
  std::mt19937 rng(303);
  constexpr int kSteps = 100000;
  const double step = 2.0 * kPi / kSteps;
  for (int trial = 0; trial < 20; ++trial) {
    CAPTURE(trial);
    const int count = 2 + trial % 6;
    const auto truth = test::randomPose2<Scalar>(rng);
    const auto points = test::separatedPoints<Scalar>(rng, count, 1.0);
    const auto correspondences = observeNoisy(rng, truth, points);
    const auto estimate = comap::solvePose2(correspondences, comap::GeometryGate{10.0});
    REQUIRE(estimate);
    const auto oracle = bruteForceHeading(toDouble(correspondences), kSteps);
    CAPTURE(oracle.heading);
    CAPTURE(estimate->T_map_robot.heading);
    CHECK(std::abs(comap::wrapAngle(double(estimate->T_map_robot.heading) - oracle.heading)) <= step);
    // The closed form is the exact minimum: never above the best grid point, and its cost is the
    // cost of the scan's formula at its own heading.
    CHECK(double(estimate->cost) <= oracle.cost * (1.0 + 1e-5) + 1e-9);
    const double own = costAt(toDouble(correspondences), double(estimate->T_map_robot.heading));
    CHECK(double(estimate->cost) == doctest::Approx(own).epsilon(1e-4));
  }
}

TEST_CASE_TEMPLATE("solvePose2 keeps its digits at UTM-size map coordinates", Scalar, float, double) {
  std::mt19937 rng(404);
  for (int trial = 0; trial < 20; ++trial) {
    CAPTURE(trial);
    const double heading = test::uniform<double>(rng, -kPi, kPi);
    const comap::Pose2<double> truth{5e5 + test::uniform<double>(rng, -50, 50),
                                     5e6 + test::uniform<double>(rng, -50, 50), heading};
    std::vector<comap::Correspondence<Scalar>> correspondences;
    for (int i = 0; i < 10; ++i) {
      const Eigen::Vector2d p_map = truth.translation() + test::randomPoint<double>(rng, 10.0) +
                                    Eigen::Vector2d(5.0, 0.0);
      comap::Correspondence<Scalar> c;
      c.id = comap::LandmarkId(i) + 1;
      c.p_map = p_map.cast<Scalar>();  // float: rounded to 0.5 m spacing in y, 1/16 m in x
      c.p_robot = (truth.inverse() * p_map).cast<Scalar>();
      c.cov_robot = Scalar(0.05 * 0.05) * comap::Matrix2<Scalar>::Identity();
      correspondences.push_back(c);
    }
    const auto estimate = comap::solvePose2(correspondences);
    REQUIRE(estimate);
    const comap::Pose2<double> result = estimate->T_map_robot.template cast<double>();
    if constexpr (sizeof(Scalar) >= 8) {
      CHECK(std::abs(result.x - truth.x) <= 1e-6);
      CHECK(std::abs(result.y - truth.y) <= 1e-6);
      CHECK(std::abs(comap::wrapAngle(result.heading - truth.heading)) <= 1e-9);
    } else {
      // The truth of the float problem is the pose that fits the float-rounded points, solved in
      // double; the float result itself can only be as fine as float spacing at its coordinates.
      const auto reference = comap::solvePose2(toDouble(correspondences));
      REQUIRE(reference);
      const comap::Pose2<double> fit = reference->T_map_robot;
      const auto half_spacing = [](double value) {
        const float f = float(value);
        return 0.5 * double(std::nextafter(f, std::numeric_limits<float>::infinity()) - f);
      };
      CHECK(std::abs(result.x - fit.x) <= 0.05 + half_spacing(fit.x));
      CHECK(std::abs(result.y - fit.y) <= 0.05 + half_spacing(fit.y));
      CHECK(std::abs(comap::wrapAngle(result.heading - fit.heading)) <= 1e-5);
    }
  }
}

TEST_CASE_TEMPLATE("solvePose2 treats a duplicated correspondence as one with doubled weight", Scalar, float, double) {
  std::mt19937 rng(505);
  for (int trial = 0; trial < 20; ++trial) {
    CAPTURE(trial);
    const auto truth = test::randomPose2<Scalar>(rng);
    const auto points = test::separatedPoints<Scalar>(rng, 4, 1.0);
    const auto correspondences = observeNoisy(rng, truth, points);
    auto duplicated = correspondences;
    duplicated.push_back(correspondences[1]);
    auto doubled = correspondences;
    doubled[1].cov_robot *= Scalar(0.5);
    const comap::GeometryGate gate{10.0};
    const auto a = comap::solvePose2(duplicated, gate);
    const auto b = comap::solvePose2(doubled, gate);
    REQUIRE(a);
    REQUIRE(b);
    const Scalar tol = sizeof(Scalar) >= 8 ? Scalar(1e-9) : Scalar(1e-4);
    CHECK(test::near(a->T_map_robot, b->T_map_robot, tol));
    CHECK(test::relativeError(a->cov_pose, b->cov_pose.template cast<double>()) <= double(tol));
    CHECK(double(a->cost) == doctest::Approx(double(b->cost)).epsilon(double(tol)));
    CHECK(double(a->rms_residual) == doctest::Approx(double(b->rms_residual)).epsilon(double(tol)));
    // ... and the weight matters: the undoubled problem gives a different pose.
    const auto plain = comap::solvePose2(correspondences, gate);
    REQUIRE(plain);
    CHECK_FALSE(test::near(plain->T_map_robot, b->T_map_robot, Scalar(1e-3) * tol));
  }
}

TEST_CASE_TEMPLATE("solvePose2 cov_pose equals the inverse of poseInformation for isotropic noise", Scalar, float, double) {
  std::mt19937 rng(606);
  for (int trial = 0; trial < 100; ++trial) {
    CAPTURE(trial);
    const int count = 2 + trial % 7;
    const auto truth = test::randomPose2<Scalar>(rng);
    const auto points = test::separatedPoints<Scalar>(rng, count, 1.0);
    auto correspondences = test::observeExactly(truth, points);
    for (auto& c : correspondences) {
      const double sigma_robot = test::uniform<double>(rng, 0.01, 0.1);
      const double sigma_map = trial % 2 == 0 ? 0.0 : test::uniform<double>(rng, 0.0, 0.05);
      c.cov_robot = Scalar(sigma_robot * sigma_robot) * comap::Matrix2<Scalar>::Identity();
      c.cov_map = Scalar(sigma_map * sigma_map) * comap::Matrix2<Scalar>::Identity();
    }
    const auto estimate = comap::solvePose2(correspondences, comap::GeometryGate{10.0});
    REQUIRE(estimate);
    const Eigen::Matrix3d expected =
        comap::poseInformation(toDouble(correspondences), truth.template cast<double>()).inverse();
    CHECK(test::relativeError(estimate->cov_pose, expected) <= (sizeof(Scalar) >= 8 ? 1e-9 : 2e-3));
  }
}

TEST_CASE_TEMPLATE("solvePose2 cost and rms on a hand-worked two-point case", Scalar, float, double) {
  // l = (-1, 0), (1, 0); g = (2, -1), (4, -3) = t + (-1, 1), t + (1, -1) with t = (3, -2).
  // Centred: D = 2, X = -2, heading = atan2(-2, 2) = -pi/4. With w = 1 / 0.1^2 = 100:
  // cost = w (sum |a|^2 + sum |b|^2 - 2 sqrt(D^2 + X^2)) = 100 (2 + 4 - 4 sqrt 2),
  // rms = sqrt(cost / W) = sqrt((6 - 4 sqrt 2) / 2) = sqrt 2 - 1,
  // cov_pose = diag(1/W, 1/W, 1/S) = diag(1/200, 1/200, 1/200) (l_bar = 0: no lever arm).
  std::vector<comap::Correspondence<Scalar>> correspondences(2);
  correspondences[0].p_robot = {Scalar(-1), Scalar(0)};
  correspondences[0].p_map = {Scalar(2), Scalar(-1)};
  correspondences[1].p_robot = {Scalar(1), Scalar(0)};
  correspondences[1].p_map = {Scalar(4), Scalar(-3)};
  for (auto& c : correspondences) c.cov_robot = Scalar(0.01) * comap::Matrix2<Scalar>::Identity();
  const auto estimate = comap::solvePose2(correspondences);
  REQUIRE(estimate);
  const double eps = sizeof(Scalar) >= 8 ? 1e-12 : 1e-5;
  CHECK(test::near(estimate->T_map_robot, comap::Pose2<Scalar>{Scalar(3), Scalar(-2), -comap::pi<Scalar> / Scalar(4)},
                   test::Tolerance<Scalar>::kTight * Scalar(4)));
  CHECK(double(estimate->cost) == doctest::Approx(100.0 * (6.0 - 4.0 * std::sqrt(2.0))).epsilon(eps));
  CHECK(double(estimate->rms_residual) == doctest::Approx(std::sqrt(2.0) - 1.0).epsilon(eps));
  CHECK(test::near(estimate->cov_pose, comap::Matrix3<Scalar>(Scalar(1.0 / 200.0) * comap::Matrix3<Scalar>::Identity()),
                   Scalar(eps) * Scalar(0.01)));
  CHECK(estimate->num_used == 2);
  CHECK(estimate->iterations == 0);
  // The cost is the Mahalanobis sum at the returned pose.
  double direct = 0;
  for (const auto& c : correspondences) direct += 100.0 * comap::pointResidual(estimate->T_map_robot, c.p_map, c.p_robot).error.template cast<double>().squaredNorm();
  CHECK(double(estimate->cost) == doctest::Approx(direct).epsilon(sizeof(Scalar) >= 8 ? 1e-9 : 1e-4));
}

TEST_CASE_TEMPLATE("solvePose2 reports each Error", Scalar, float, double) {
  std::mt19937 rng(707);
  const auto truth = test::randomPose2<Scalar>(rng);
  const auto points = test::separatedPoints<Scalar>(rng, 3);
  const auto good = test::observeExactly(truth, points);
  REQUIRE(comap::solvePose2(good));

  SUBCASE("kTooFewLandmarks for 0 and 1 correspondences") {
    CHECK(test::errorOf(comap::solvePose2(std::vector<comap::Correspondence<Scalar>>{})) ==
          comap::Error::kTooFewLandmarks);
    CHECK(test::errorOf(comap::solvePose2(std::vector<comap::Correspondence<Scalar>>{good[0]})) ==
          comap::Error::kTooFewLandmarks);
  }
  SUBCASE("kNonFiniteInput for NaN and Inf") {
    const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
    const Scalar inf = std::numeric_limits<Scalar>::infinity();
    for (std::size_t i = 0; i < good.size(); ++i) {
      CAPTURE(i);
      auto bad = good;
      bad[i].p_robot.x() = nan;
      CHECK(test::errorOf(comap::solvePose2(bad)) == comap::Error::kNonFiniteInput);
      bad = good;
      bad[i].p_map.y() = inf;
      CHECK(test::errorOf(comap::solvePose2(bad)) == comap::Error::kNonFiniteInput);
      bad = good;
      bad[i].p_robot.y() = -inf;
      CHECK(test::errorOf(comap::solvePose2(bad)) == comap::Error::kNonFiniteInput);
    }
  }
  SUBCASE("kInvalidCovariance for a negative or zero trace") {
    auto bad = good;
    bad[1].cov_robot = Scalar(-0.01) * comap::Matrix2<Scalar>::Identity();
    CHECK(test::errorOf(comap::solvePose2(bad)) == comap::Error::kInvalidCovariance);
    bad = good;
    bad[0].cov_robot.setZero();
    CHECK(test::errorOf(comap::solvePose2(bad)) == comap::Error::kInvalidCovariance);
  }
  SUBCASE("kCoincidentLandmarks for one robot-frame point or one map point") {
    auto same_robot = good;
    for (auto& c : same_robot) c.p_robot = good[0].p_robot;
    CHECK(test::errorOf(comap::solvePose2(same_robot)) == comap::Error::kCoincidentLandmarks);
    auto same_map = good;
    for (auto& c : same_map) c.p_map = good[2].p_map;
    CHECK(test::errorOf(comap::solvePose2(same_map)) == comap::Error::kCoincidentLandmarks);
  }
  SUBCASE("kDegenerateGeometry for two landmarks 1 mm apart with 5 cm sigma") {
    // Var(heading) = 1 / sum w |a_i|^2 = 1 / (400 * 2 * 0.0005^2): sigma = 70 rad > 0.25 rad.
    const std::vector<comap::Vector2<Scalar>> close = {{Scalar(2), Scalar(1)}, {Scalar(2.001), Scalar(1)}};
    const auto near_pair = test::observeExactly(truth, close, Scalar(0.05));
    CHECK(test::errorOf(comap::solvePose2(near_pair)) == comap::Error::kDegenerateGeometry);
    // The gate is the caller's: a lax one accepts the same input.
    CHECK(comap::solvePose2(near_pair, comap::GeometryGate{1000.0}));
  }
}
}  // TEST_SUITE
