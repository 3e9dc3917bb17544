#include <comap/core/study_pose_solver.hpp>

#include "support/checks.hpp"
#include "support/error_checks.hpp"
#include "support/map_fixtures.hpp"
#include "support/random.hpp"
#include "support/tolerance.hpp"

#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace test = comap::test;

namespace {

template <typename Scalar> comap::Correspondence<Scalar> makeCorrespondence(comap::LandmarkId id, Scalar robot_x,
                                                                           Scalar robot_y, Scalar map_x,
                                                                           Scalar map_y) {
  comap::Correspondence<Scalar> c;
  c.id = id;
  c.p_robot = comap::Vector2<Scalar>(robot_x, robot_y);
  c.cov_robot = Scalar(0.0025) * comap::Matrix2<Scalar>::Identity();
  c.p_map = comap::Vector2<Scalar>(map_x, map_y);
  return c;
}

/// @brief Recover @p truth from noise-free correspondences of @p count well-separated random
/// landmarks, the heading to within @p heading_tolerance [rad], the position to within kPose.
template <typename Scalar>
void checkExactRecovery(const comap::Pose2<Scalar>& truth, int count, std::mt19937& rng, Scalar heading_tolerance) {
  const auto correspondences = test::observeExactly(truth, test::separatedPoints<Scalar>(rng, count));
  const auto estimate = comap::solvePoseStudy(correspondences);
  REQUIRE(estimate);
  CHECK(std::abs(estimate->T_map_robot.x - truth.x) <= test::Tolerance<Scalar>::kPose);
  CHECK(std::abs(estimate->T_map_robot.y - truth.y) <= test::Tolerance<Scalar>::kPose);
  CHECK(std::abs(comap::wrapAngle(estimate->T_map_robot.heading - truth.heading)) <= heading_tolerance);
  CHECK(estimate->T_map_robot.heading > -comap::pi<Scalar>);
  CHECK(estimate->T_map_robot.heading <= comap::pi<Scalar>);
  CHECK(estimate->num_used == count);
  CHECK(estimate->rejected.empty());
}

/// @brief Heading tolerance for the study's acos(cos) extractor at @p heading: an error d in cos
/// moves acos(cos) by d / |sin h|, and by at most ~sqrt(2 d) at h = 0 or pi, so the tolerance is
/// kPose + min(16 epsilon / |sin h|, 8 sqrt(epsilon)): about kPose 0.001 rad from 0 in double, ~2e-3 rad
/// in float, ~1.2e-7 rad (double) and ~2.8e-3 rad (float) at exactly 0 or pi.
template <typename Scalar> Scalar acosHeadingTolerance(Scalar heading) {
  const Scalar epsilon = std::numeric_limits<Scalar>::epsilon();
  const Scalar floor = Scalar(8) * std::sqrt(epsilon);
  const Scalar sine = std::abs(std::sin(heading));
  return test::Tolerance<Scalar>::kPose + (sine > Scalar(0) ? std::min(Scalar(16) * epsilon / sine, floor) : floor);
}

}  // namespace

TEST_SUITE("study_pose_solver") {
TEST_CASE("solveStudySystem's closed form is the study's column-pivoting QR solution of Eq. 10") {
  // The study solved A u = b with Eigen's colPivHouseholderQr; the closed form must give the same
  // u and A^-1 on any non-coincident pair (double, random pairs of points a few metres apart).
  std::mt19937 rng(2017);
  std::uniform_real_distribution<double> coordinate(-5.0, 5.0);
  for (int trial = 0; trial < 200; ++trial) {
    CAPTURE(trial);
    comap::Correspondence<double> first, second;
    first.p_robot = {coordinate(rng), coordinate(rng)};
    second.p_robot = {coordinate(rng), coordinate(rng)};
    first.p_map = {coordinate(rng), coordinate(rng)};
    second.p_map = {coordinate(rng), coordinate(rng)};
    if ((first.p_robot - second.p_robot).norm() < 0.1) continue;
    Eigen::Matrix4d a;
    a << -first.p_robot.y(), first.p_robot.x(), 1, 0, first.p_robot.x(), first.p_robot.y(), 0, 1,
        -second.p_robot.y(), second.p_robot.x(), 1, 0, second.p_robot.x(), second.p_robot.y(), 0, 1;
    const Eigen::Vector4d b(first.p_map.x(), first.p_map.y(), second.p_map.x(), second.p_map.y());
    const Eigen::ColPivHouseholderQR<Eigen::Matrix4d> qr(a);
    const auto solution = comap::solveStudySystem(first, second);
    const double scale = 1.0 + qr.solve(b).cwiseAbs().maxCoeff();
    CHECK(test::near(solution.u, qr.solve(b).eval(), 1e-12 * scale));
    CHECK(test::near((a * solution.inverse).eval(), Eigen::Matrix4d::Identity().eval(), 1e-12 * scale));
  }
}

TEST_CASE_TEMPLATE("solveStudyPair solves the 4x4 system on hand-worked pairs", Scalar, float, double) {
  const Scalar tol = test::Tolerance<Scalar>::kPose;
  SUBCASE("pose (1, 2, pi/2)") {
    // R(pi/2) (1, 0) + (1, 2) = (1, 3); R(pi/2) (0, 1) + (1, 2) = (0, 2).
    const auto first = makeCorrespondence<Scalar>(1, Scalar(1), Scalar(0), Scalar(1), Scalar(3));
    const auto second = makeCorrespondence<Scalar>(2, Scalar(0), Scalar(1), Scalar(0), Scalar(2));
    const comap::Vector3<Scalar> pair = comap::solveStudyPair(first, second);
    CHECK(test::near(pair, comap::Vector3<Scalar>(Scalar(1), Scalar(2), comap::pi<Scalar> / Scalar(2)), tol));
  }
  SUBCASE("pose (0, 0, -pi/2) comes back unwrapped as 3 pi / 2") {
    // R(-pi/2) (1, 0) = (0, -1); R(-pi/2) (0, 1) = (1, 0).
    const auto first = makeCorrespondence<Scalar>(1, Scalar(1), Scalar(0), Scalar(0), Scalar(-1));
    const auto second = makeCorrespondence<Scalar>(2, Scalar(0), Scalar(1), Scalar(1), Scalar(0));
    const comap::Vector3<Scalar> pair = comap::solveStudyPair(first, second);
    CHECK(test::near(pair, comap::Vector3<Scalar>(Scalar(0), Scalar(0), Scalar(1.5) * comap::pi<Scalar>), tol));
  }
  SUBCASE("a pair twice as long in the robot frame: sin = 0.5, cos = 0, heading pi/2") {
    // Rows: (0, 0 | 1, 0) -> x0 = 0, (0, 0 | 0, 1) -> y0 = 0, 2 cos = 0, 2 sin = 1.
    const auto first = makeCorrespondence<Scalar>(1, Scalar(0), Scalar(0), Scalar(0), Scalar(0));
    const auto second = makeCorrespondence<Scalar>(2, Scalar(2), Scalar(0), Scalar(0), Scalar(1));
    const comap::Vector3<Scalar> pair = comap::solveStudyPair(first, second);
    CHECK(test::near(pair, comap::Vector3<Scalar>(Scalar(0), Scalar(0), comap::pi<Scalar> / Scalar(2)), tol));
  }
}

TEST_CASE_TEMPLATE("solvePoseStudy recovers random poses exactly from 2 landmarks", Scalar, float, double) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 100; ++trial) {
    CAPTURE(trial);
    checkExactRecovery(test::randomPose2<Scalar>(rng), 2, rng, test::Tolerance<Scalar>::kPose);
  }
}

TEST_CASE_TEMPLATE("solvePoseStudy recovers random poses exactly from 3 to 6 landmarks", Scalar, float, double) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 120; ++trial) {
    CAPTURE(trial);
    const int count = 3 + trial % 4;
    CAPTURE(count);
    checkExactRecovery(test::randomPose2<Scalar>(rng), count, rng, test::Tolerance<Scalar>::kPose);
  }
}

TEST_CASE_TEMPLATE("solvePoseStudy recovers headings near 0 = 2 pi and near pi", Scalar, float, double) {
  std::mt19937 rng(42);
  const Scalar p = comap::pi<Scalar>;
  const std::vector<Scalar> headings = {Scalar(-0.001), Scalar(0.001), Scalar(0),        p - Scalar(0.001),
                                        p,              comap::wrapAngle(p + Scalar(0.001))};
  for (const Scalar heading : headings) {
    CAPTURE(heading);
    for (int trial = 0; trial < 20; ++trial) {
      CAPTURE(trial);
      const int count = 2 + trial % 5;
      CAPTURE(count);
      const comap::Vector2<Scalar> position = test::randomPoint<Scalar>(rng);
      checkExactRecovery(comap::Pose2<Scalar>{position.x(), position.y(), heading}, count, rng,
                         acosHeadingTolerance(heading));
    }
  }
}

TEST_CASE_TEMPLATE("solvePoseStudy applies the quadrant rule in all four quadrants", Scalar, float, double) {
  std::mt19937 rng(42);
  const Scalar p = comap::pi<Scalar>;
  // True heading (wrapped) and the unwrapped pair heading range [low, high) the study's rule gives.
  struct Quadrant {
    Scalar heading;
    Scalar low;
    Scalar high;
  };
  const std::vector<Quadrant> quadrants = {
      {Scalar(0.7), Scalar(0), p / Scalar(2)},
      {Scalar(2.2), p / Scalar(2), p},
      {Scalar(-2.2), p, Scalar(1.5) * p},
      {Scalar(-0.7), Scalar(1.5) * p, Scalar(2) * p},
  };
  for (const Quadrant& quadrant : quadrants) {
    CAPTURE(quadrant.heading);
    for (int trial = 0; trial < 10; ++trial) {
      CAPTURE(trial);
      const comap::Vector2<Scalar> position = test::randomPoint<Scalar>(rng);
      const comap::Pose2<Scalar> truth{position.x(), position.y(), quadrant.heading};
      const auto correspondences = test::observeExactly(truth, test::separatedPoints<Scalar>(rng, 3));
      const comap::Vector3<Scalar> pair = comap::solveStudyPair(correspondences[0], correspondences[1]);
      CHECK(pair.z() >= quadrant.low);
      CHECK(pair.z() < quadrant.high);
      const auto estimate = comap::solvePoseStudy(correspondences);
      REQUIRE(estimate);
      CHECK(test::near(estimate->T_map_robot, truth, test::Tolerance<Scalar>::kPose));
    }
  }
}

TEST_CASE_TEMPLATE("the arithmetic heading mean fails near heading 0 = 2 pi, the circular mean does not", Scalar,
                   float, double) {
  // Truth: the identity pose. Four landmarks on the map's x axis, seen with noise across the line of
  // sight (robot-frame y = -0.01, 0.03, -0.03, 0.01). Pair (i, j) heading: atan((y_i - y_j) / (x_j - x_i)):
  // -0.04, +0.01, -0.0067, +0.06, +0.01, -0.04, i.e. three pairs just above 0 and three just below 2 pi.
  const std::vector<Scalar> xs = {Scalar(-1.5), Scalar(-0.5), Scalar(0.5), Scalar(1.5)};
  const std::vector<Scalar> ys = {Scalar(-0.01), Scalar(0.03), Scalar(-0.03), Scalar(0.01)};
  std::vector<comap::Correspondence<Scalar>> correspondences;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    correspondences.push_back(makeCorrespondence<Scalar>(comap::LandmarkId(i + 1), xs[i], ys[i], xs[i], Scalar(0)));
  }
  int below_two_pi = 0;
  int above_zero = 0;
  for (std::size_t i = 0; i < correspondences.size(); ++i) {
    for (std::size_t j = i + 1; j < correspondences.size(); ++j) {
      const Scalar heading = comap::solveStudyPair(correspondences[i], correspondences[j]).z();
      if (heading > Scalar(0) && heading < Scalar(0.1)) ++above_zero;
      if (heading > Scalar(2) * comap::pi<Scalar> - Scalar(0.1) && heading < Scalar(2) * comap::pi<Scalar>) {
        ++below_two_pi;
      }
    }
  }
  REQUIRE(above_zero == 3);
  REQUIRE(below_two_pi == 3);

  comap::StudySolverOptions arithmetic;
  arithmetic.heading_mean = comap::HeadingMean::kArithmetic;
  const auto wrong = comap::solvePoseStudy(correspondences, arithmetic);
  const auto right = comap::solvePoseStudy(correspondences);
  REQUIRE(wrong);
  REQUIRE(right);
  // Arithmetic: pi + (sum of the signed pair headings) / 6 = pi - 0.0011; circular: about -0.0011.
  CHECK(std::abs(comap::wrapAngle(wrong->T_map_robot.heading - comap::pi<Scalar>)) < Scalar(0.01));
  CHECK(std::abs(right->T_map_robot.heading) < Scalar(0.01));
  CHECK(std::abs(right->T_map_robot.x) < Scalar(0.01));
  CHECK(std::abs(right->T_map_robot.y) < Scalar(0.01));
}

TEST_CASE_TEMPLATE("the arithmetic heading mean agrees with the circular mean away from heading 0", Scalar, float,
                   double) {
  std::mt19937 rng(42);
  comap::StudySolverOptions arithmetic;
  arithmetic.heading_mean = comap::HeadingMean::kArithmetic;
  for (int trial = 0; trial < 20; ++trial) {
    CAPTURE(trial);
    const comap::Vector2<Scalar> position = test::randomPoint<Scalar>(rng);
    const comap::Pose2<Scalar> truth{position.x(), position.y(), test::uniform<Scalar>(rng, 0.5, 2.6)};
    const auto correspondences = test::observeExactly(truth, test::separatedPoints<Scalar>(rng, 4));
    const auto estimate = comap::solvePoseStudy(correspondences, arithmetic);
    REQUIRE(estimate);
    CHECK(test::near(estimate->T_map_robot, truth, test::Tolerance<Scalar>::kPose));
  }
}

TEST_CASE_TEMPLATE("solvePoseStudy fills the quality of an exact estimate", Scalar, float, double) {
  std::mt19937 rng(42);
  const auto truth = test::randomPose2<Scalar>(rng);
  const auto correspondences = test::observeExactly(truth, test::separatedPoints<Scalar>(rng, 5));
  const auto estimate = comap::solvePoseStudy(correspondences);
  REQUIRE(estimate);
  CHECK(estimate->num_used == 5);
  CHECK(estimate->rejected.empty());
  CHECK(estimate->iterations == 0);
  CHECK(estimate->rms_residual <= Scalar(10) * test::Tolerance<Scalar>::kPose);
  // The pairwise method is not efficient: its covariance lies above the Cramer-Rao bound.
  const comap::Matrix3<Scalar> information = comap::poseInformation(correspondences, estimate->T_map_robot);
  const comap::Matrix3<Scalar> excess = estimate->cov_pose - information.inverse();
  Eigen::SelfAdjointEigenSolver<comap::Matrix3<Scalar>> eigen(excess);
  CHECK(eigen.eigenvalues().minCoeff() >= -Scalar(1e-4) * information.inverse().norm());
  CHECK(eigen.eigenvalues().maxCoeff() > Scalar(0));
}

TEST_CASE("the pairwise covariance is this estimator's own: NEES near 3 over 2000 noisy trials") {
  // Small isotropic noise (1 cm at 1-4 m) keeps the estimator in its linear regime; the mean
  // normalized estimation error squared of (x, y, heading) is 3 for a consistent covariance
  // (standard error 0.055 over 2000 trials). The Cramer-Rao bound would give a NEES well above 3.
  std::mt19937 rng(7);
  std::normal_distribution<double> gaussian(0.0, 1.0);
  const comap::Pose2<double> truth{0.5, -0.3, 0.8};
  const std::vector<comap::Vector2<double>> points = {{2.0, 1.0}, {1.5, -1.2}, {3.5, 0.3}, {0.9, 2.6}};
  const double sigma = 0.01;
  double nees = 0.0;
  double nees_bound = 0.0;
  const int trials = 2000;
  for (int trial = 0; trial < trials; ++trial) {
    auto correspondences = test::observeExactly(truth, points, sigma);
    for (auto& c : correspondences) c.p_robot += sigma * comap::Vector2<double>(gaussian(rng), gaussian(rng));
    const auto estimate = comap::solvePoseStudy(correspondences);
    REQUIRE(estimate);
    const comap::Vector3<double> error(estimate->T_map_robot.x - truth.x, estimate->T_map_robot.y - truth.y,
                                       comap::wrapAngle(estimate->T_map_robot.heading - truth.heading));
    nees += error.dot(estimate->cov_pose.inverse() * error);
    nees_bound += error.dot(comap::poseInformation(correspondences, estimate->T_map_robot) * error);
  }
  CHECK(nees / trials > 2.8);
  CHECK(nees / trials < 3.2);
  CHECK(nees_bound / trials > 3.3);
}

TEST_CASE_TEMPLATE("solvePoseStudy skips a coincident pair among three landmarks", Scalar, float, double) {
  const comap::Pose2<Scalar> truth{Scalar(0.4), Scalar(-1.2), Scalar(2.5)};
  const std::vector<comap::Vector2<Scalar>> points = {
      comap::Vector2<Scalar>(Scalar(1), Scalar(1)), comap::Vector2<Scalar>(Scalar(-2), Scalar(0.5)),
      comap::Vector2<Scalar>(Scalar(3), Scalar(-1))};
  auto correspondences = test::observeExactly(truth, points);

  SUBCASE("two ids at one map point: the pair is skipped, both ids are used in other pairs") {
    correspondences[2].p_map = correspondences[1].p_map;
    correspondences[2].p_robot = correspondences[1].p_robot;
    const auto estimate = comap::solvePoseStudy(correspondences);
    REQUIRE(estimate);
    CHECK(test::near(estimate->T_map_robot, truth, test::Tolerance<Scalar>::kPose));
    CHECK(estimate->num_used == 3);
    CHECK(estimate->rejected.empty());
  }
  SUBCASE("a landmark coincident with one in the map and another in the robot frame is rejected") {
    correspondences[2].p_map = correspondences[0].p_map;
    correspondences[2].p_robot = correspondences[1].p_robot;
    const auto estimate = comap::solvePoseStudy(correspondences);
    REQUIRE(estimate);
    CHECK(test::near(estimate->T_map_robot, truth, test::Tolerance<Scalar>::kPose));
    CHECK(estimate->num_used == 2);
    CHECK(estimate->rejected == std::vector<comap::LandmarkId>{3});
  }
}

TEST_CASE_TEMPLATE("solvePoseStudy reports each error", Scalar, float, double) {
  const comap::Pose2<Scalar> truth{Scalar(1), Scalar(2), Scalar(0.3)};
  const std::vector<comap::Vector2<Scalar>> points = {comap::Vector2<Scalar>(Scalar(0), Scalar(0)),
                                                      comap::Vector2<Scalar>(Scalar(2), Scalar(1)),
                                                      comap::Vector2<Scalar>(Scalar(-1), Scalar(3))};
  auto correspondences = test::observeExactly(truth, points);
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  const Scalar inf = std::numeric_limits<Scalar>::infinity();

  SUBCASE("kTooFewLandmarks") {
    const std::vector<comap::Correspondence<Scalar>> none;
    const std::vector<comap::Correspondence<Scalar>> one(correspondences.begin(), correspondences.begin() + 1);
    CHECK(test::errorOf(comap::solvePoseStudy(none)) == comap::Error::kTooFewLandmarks);
    CHECK(test::errorOf(comap::solvePoseStudy(one)) == comap::Error::kTooFewLandmarks);
  }
  SUBCASE("kNonFiniteInput") {
    SUBCASE("NaN in p_robot") { correspondences[1].p_robot.x() = nan; }
    SUBCASE("Inf in p_map") { correspondences[2].p_map.y() = inf; }
    CHECK(test::errorOf(comap::solvePoseStudy(correspondences)) == comap::Error::kNonFiniteInput);
  }
  SUBCASE("kInvalidCovariance") {
    SUBCASE("cov_robot not positive definite") {
      correspondences[0].cov_robot << Scalar(0.01), Scalar(0.02), Scalar(0.02), Scalar(0.01);
    }
    SUBCASE("cov_map nonzero and not positive definite") {
      correspondences[1].cov_map << Scalar(-0.01), Scalar(0), Scalar(0), Scalar(0.01);
    }
    CHECK(test::errorOf(comap::solvePoseStudy(correspondences)) == comap::Error::kInvalidCovariance);
  }
  SUBCASE("kCoincidentLandmarks") {
    correspondences.resize(2);
    SUBCASE("same map point") { correspondences[1].p_map = correspondences[0].p_map; }
    SUBCASE("same robot-frame point") { correspondences[1].p_robot = correspondences[0].p_robot; }
    CHECK(test::errorOf(comap::solvePoseStudy(correspondences)) == comap::Error::kCoincidentLandmarks);
  }
  SUBCASE("kAmbiguousMean") {
    // Map (0, 0) seen at (0, 0) and at (2, 0), map (1, 0) seen at (1, 0): the two usable pairs have
    // headings 0 and pi, which cancel out; the pair at one map point is skipped.
    correspondences = {makeCorrespondence<Scalar>(1, Scalar(0), Scalar(0), Scalar(0), Scalar(0)),
                       makeCorrespondence<Scalar>(2, Scalar(1), Scalar(0), Scalar(1), Scalar(0)),
                       makeCorrespondence<Scalar>(3, Scalar(2), Scalar(0), Scalar(0), Scalar(0))};
    CHECK(test::errorOf(comap::solvePoseStudy(correspondences)) == comap::Error::kAmbiguousMean);
  }
}

TEST_CASE_TEMPLATE("solvePoseStudy on KnownLandmarks and Observations uses only the known ids", Scalar, float,
                   double) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 20; ++trial) {
    CAPTURE(trial);
    const auto truth = test::randomPose2<Scalar>(rng);
    const auto points = test::separatedPoints<Scalar>(rng, 5);
    comap::KnownLandmarks<Scalar> known;
    REQUIRE(known.add(10, points[0]));
    REQUIRE(known.add(20, points[1]));
    REQUIRE(known.add(30, points[2]));
    // 40 and 50 are not known; 30 is known but not seen.
    const std::vector<comap::Observation<Scalar>> observations = {
        test::observePoint(truth, 40, points[3], Scalar(0.05)), test::observePoint(truth, 20, points[1], Scalar(0.05)),
        test::observePoint(truth, 50, points[4], Scalar(0.05)), test::observePoint(truth, 10, points[0], Scalar(0.05))};
    const auto estimate = comap::solvePoseStudy(known, observations);
    REQUIRE(estimate);
    CHECK(test::near(estimate->T_map_robot, truth, test::Tolerance<Scalar>::kPose));
    CHECK(estimate->num_used == 2);  // the two known ids 20 and 10; 30 and 50 are unknown
    CHECK(estimate->rejected.empty());
  }
}

TEST_CASE_TEMPLATE("solvePoseStudy on KnownLandmarks and Observations needs two known ids", Scalar, float, double) {
  SUBCASE("kTooFewLandmarks") {
    comap::KnownLandmarks<Scalar> known;
    REQUIRE(known.add(1, comap::Vector2<Scalar>(Scalar(0), Scalar(0))));
    const std::vector<comap::Observation<Scalar>> observations = {
        comap::Observation<Scalar>::fromPoint(1, comap::Vector2<Scalar>(Scalar(1), Scalar(0)), Scalar(0.05)),
        comap::Observation<Scalar>::fromPoint(2, comap::Vector2<Scalar>(Scalar(0), Scalar(1)), Scalar(0.05)),
        comap::Observation<Scalar>::fromPoint(3, comap::Vector2<Scalar>(Scalar(1), Scalar(1)), Scalar(0.05))};
    CHECK(test::errorOf(comap::solvePoseStudy(known, observations)) == comap::Error::kTooFewLandmarks);
  }
}
}
