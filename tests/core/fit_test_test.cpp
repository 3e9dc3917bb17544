#include <comap/core/fit_test.hpp>
#include <comap/core/observation.hpp>
#include <comap/map/map_solver.hpp>

#include "support/error_checks.hpp"
#include "support/map_fixtures.hpp"

#include <doctest/doctest.h>

#include <Eigen/Cholesky>

#include <cmath>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace test = comap::test;

namespace {

/// Landmark @p id at @p p_map seen from @p pose at @p p_robot_offset from where it truly is, sigma I.
template <typename Scalar>
comap::Correspondence<Scalar> seenFrom(const comap::Pose2<Scalar>& pose, comap::LandmarkId id,
                                       const comap::Vector2<Scalar>& p_map, const comap::Vector2<Scalar>& offset,
                                       Scalar sigma) {
  return {id, pose.inverse() * p_map + offset, sigma * sigma * comap::Matrix2<Scalar>::Identity(), p_map,
          comap::Matrix2<Scalar>::Zero()};
}

}  // namespace

TEST_SUITE("fit_test") {

TEST_CASE("chiSquareUpperTail and chiSquareQuantile against tabulated values") {
  // Q(x; 2) = e^(-x/2) exactly; the others are the tables' 5 % and 0.1 % points.
  CHECK(comap::chiSquareUpperTail(2.0, 2) == doctest::Approx(std::exp(-1.0)).epsilon(1e-14));
  const struct { int dof; double x; double tail; } table[] = {
      {1, 3.841458820694124, 0.05}, {1, 10.827566170662733, 0.001}, {2, 5.991464547107979, 0.05},
      {3, 7.814727903251178, 0.05}, {5, 20.515005652432873, 0.001}, {9, 16.918977604620448, 0.05},
      {17, 40.79021671295526, 0.001}, {197, 230.7473, 0.05}};
  for (const auto& row : table) {
    CAPTURE(row.dof);
    CHECK(comap::chiSquareUpperTail(row.x, row.dof) == doctest::Approx(row.tail).epsilon(row.dof > 100 ? 1e-3 : 1e-9));
    CHECK(comap::chiSquareQuantile(row.dof, 1.0 - row.tail) == doctest::Approx(row.x).epsilon(row.dof > 100 ? 1e-5 : 1e-8));
  }
  CHECK(comap::chiSquareUpperTail(0.0, 3) == 1.0);
  CHECK(comap::chiSquareUpperTail(std::numeric_limits<double>::infinity(), 3) == 0.0);
  CHECK(comap::chiSquareUpperTail(5000.0, 3) == 0.0);  // underflows to zero, no NaN
}

TEST_CASE_TEMPLATE("two landmarks: their distance apart, seen against the map", Scalar, float, double) {
  const comap::Pose2<Scalar> pose = test::pose<Scalar>(1.0, 2.0, 0.5);
  const Scalar sigma = Scalar(0.05);
  // Seen 0.5 m farther apart than the map's 2 m: the ML pose splits the difference, each residual
  // is 0.25 m along the line, cost = 2 (0.25 / 0.05)^2 = 50 with 1 degree of freedom.
  const std::vector<comap::Correspondence<Scalar>> stretched = {
      seenFrom(pose, 3, test::point<Scalar>(0, 0), test::point<Scalar>(0, 0), sigma),
      seenFrom(pose, 7, test::point<Scalar>(2, 0), test::point<Scalar>(0, 0), sigma)};
  std::vector<comap::Correspondence<Scalar>> far = stretched;
  far[1].p_robot = far[0].p_robot + (far[1].p_robot - far[0].p_robot) * Scalar(1.25);
  const auto test_far = comap::testFit(far);
  REQUIRE(test_far);
  CHECK(test_far->dof == 1);
  CHECK(test_far->cost == doctest::Approx(50.0).epsilon(1e-3));
  CHECK_FALSE(test_far->consistent);
  CHECK(test_far->threshold == doctest::Approx(10.8276).epsilon(1e-4));
  CHECK(comap::describe(*test_far) ==
        "landmarks 3 and 7 are 2.50 m apart as seen, 2.00 m in the map (0.50 m more); chi-square 50.0 > 10.8 (1 dof)");
  // 5 cm farther apart: 2 (0.025 / 0.05)^2 = 0.5, well inside.
  far[1].p_robot = stretched[0].p_robot + (stretched[1].p_robot - stretched[0].p_robot) * Scalar(1.025);
  const auto test_near = comap::testFit(far);
  REQUIRE(test_near);
  CHECK(test_near->cost == doctest::Approx(0.5).epsilon(1e-3));
  CHECK(test_near->consistent);
  CHECK(test::errorOf(comap::testFit(std::vector<comap::Correspondence<Scalar>>(1, far[0]))) ==
        comap::Error::kTooFewLandmarks);
}

TEST_CASE("three or more landmarks: the one that misses most is named, in metres") {
  const comap::Pose2<double> pose = test::pose<double>(1.0, 2.0, 0.5);
  std::vector<comap::Correspondence<double>> seen;
  seen.reserve(4);
  const double corners[4][2] = {{0, 0}, {3, 0}, {3, 3}, {0, 3}};
  for (int k = 0; k < 4; ++k) {
    seen.push_back(seenFrom(pose, k + 1, test::point<double>(corners[k][0], corners[k][1]), test::point<double>(0, 0), 0.02));
  }
  seen[2].p_robot += test::point<double>(0.4, -0.3);  // landmark 3 seen 0.5 m off
  const auto fit = comap::testFit(seen);
  REQUIRE(fit);
  CHECK(fit->dof == 5);
  CHECK_FALSE(fit->consistent);
  CHECK(fit->first == 3);
  CHECK(fit->worst_miss == doctest::Approx(0.5).epsilon(1e-6));  // the other three fit exactly
  CHECK(comap::describe(*fit).find("landmark 3 is seen 0.50 m from where the others place it") == 0);
}

TEST_CASE("above 50 observations the worst is named from the fit to all, without n refits") {
  const comap::Pose2<double> pose = test::pose<double>(-3.0, 1.0, -2.0);
  std::vector<comap::Correspondence<double>> seen;
  seen.reserve(60);
  for (int k = 0; k < 60; ++k) {
    const double angle = 0.1047 * k;
    seen.push_back(seenFrom(pose, k + 1, test::point<double>((1.0 + 0.05 * k) * std::cos(angle), (1.0 + 0.05 * k) * std::sin(angle)),
                            test::point<double>(0, 0), 0.02));
  }
  seen[41].p_robot += test::point<double>(0.0, 0.5);
  const auto fit = comap::testFit(seen);
  REQUIRE(fit);
  CHECK_FALSE(fit->consistent);
  CHECK(fit->first == 42);
  CHECK(fit->worst_miss > 0.45);  // the others absorb a little of it
  CHECK(fit->worst_miss < 0.5);
}

TEST_CASE_TEMPLATE("the shared map refuses a 2-landmark robot whose marks are 0.5 m farther apart than in the map",
                   Scalar, float, double) {
  comap::SharedMap<Scalar> map;
  REQUIRE(map.addKnownLandmark(1, test::point<Scalar>(1, 1)));
  REQUIRE(map.addKnownLandmark(2, test::point<Scalar>(3, 1)));
  const comap::Pose2<Scalar> pose = test::pose<Scalar>(2.0, -1.0, 1.2);
  const Scalar sigma = Scalar(0.05);
  const comap::Vector2<Scalar> a = pose.inverse() * test::point<Scalar>(1, 1);
  const comap::Vector2<Scalar> b = pose.inverse() * test::point<Scalar>(3, 1);
  const comap::Vector2<Scalar> direction = (b - a).normalized();
  REQUIRE(map.addRobot("far", {comap::Observation<Scalar>::fromPoint(1, a - Scalar(0.25) * direction, sigma),
                               comap::Observation<Scalar>::fromPoint(2, b + Scalar(0.25) * direction, sigma)}));
  REQUIRE(map.addRobot("true", {comap::Observation<Scalar>::fromPoint(1, a, sigma),
                                comap::Observation<Scalar>::fromPoint(2, b, sigma)}));
  for (const comap::PoseSolver solver : {comap::PoseSolver::kAuto, comap::PoseSolver::kClosedForm,
                                         comap::PoseSolver::kStudyPairwise, comap::PoseSolver::kRobust,
                                         comap::PoseSolver::kJoint}) {
    const std::string solver_name = comap::toString(solver);
    CAPTURE(solver_name);
    comap::SharedMapOptions<Scalar> options;
    options.solver = solver;
    map.solve(options);
    CHECK(test::errorOf(map.robotPose("far")) == comap::Error::kInconsistentObservations);
    CHECK(map.robotPose("true"));
    // The test off: the stretched robot is placed, as before, except by the robust solver (and the
    // joint one, which starts from it), whose own 2-landmark gate already refuses it.
    options.fit_test.enabled = false;
    map.solve(options);
    const auto placed = map.robotPose("far");
    if (solver == comap::PoseSolver::kRobust || solver == comap::PoseSolver::kJoint) {
      CHECK(test::errorOf(placed) == comap::Error::kInconsistentObservations);
    } else {
      CHECK_MESSAGE(placed, std::string(placed ? "" : comap::toString(placed.error())));
    }
  }
}

TEST_CASE("bearings in degrees: out of range refused, small ones fail the fit test") {
  CHECK(test::errorOf(comap::checkRangeBearing(2.0, 45.0)) == comap::Error::kBearingOutOfRange);
  CHECK(test::errorOf(comap::checkRangeBearing(2.0f, -3.2f)) == comap::Error::kBearingOutOfRange);
  CHECK(comap::checkRangeBearing(2.0, M_PI));
  CHECK(comap::checkRangeBearing(2.0f, static_cast<float>(-M_PI)));
  CHECK(test::errorOf(comap::checkRangeBearing(0.0, 1.0)) == comap::Error::kInvalidDistance);
  CHECK(test::errorOf(comap::checkRangeBearing(1.0, std::nan(""))) == comap::Error::kNonFiniteInput);
  // The robot at (3.5, 3.0, -2.0) sees known landmarks nearly straight ahead, their
  // bearings of about 2 degrees given as degrees: each stays within [-pi, pi], the fit test
  // refuses the robot.
  const comap::Pose2<double> pose = test::pose<double>(3.5, 3.0, -2.0);
  const double seen[3][2] = {{1.5, 0.05}, {3.0, -0.1}, {2.2, 0.08}};  // robot frame [m]
  comap::SharedMap<double> map;
  for (int k = 0; k < 3; ++k) REQUIRE(map.addKnownLandmark(k + 1, pose * test::point<double>(seen[k][0], seen[k][1])));
  for (const int count : {2, 3}) {
    CAPTURE(count);
    std::vector<comap::Observationd> in_degrees;
    for (int k = 0; k < count; ++k) {
      const double bearing_degrees = std::atan2(seen[k][1], seen[k][0]) * 180.0 / M_PI;
      REQUIRE(std::abs(bearing_degrees) < M_PI);
      in_degrees.push_back(comap::Observationd::fromRangeBearing(k + 1, std::hypot(seen[k][0], seen[k][1]),
                                                                 bearing_degrees, 0.05, 0.02));
    }
    comap::SharedMap<double> one = map;
    REQUIRE(one.addRobot("degrees", in_degrees));
    one.solve({});
    CHECK(test::errorOf(one.robotPose("degrees")) == comap::Error::kInconsistentObservations);
  }
}

TEST_CASE("the fit test's false-alarm rate on clean data is its nominal level") {
  // 4000 robots, each seeing 2 to 6 known landmarks 1 to 4 m away with anisotropic, correlated
  // Gaussian noise exactly as their covariances say; ML through the shared map. Binomial standard
  // deviation of the rate: 0.05 % at 0.1 %, 0.16 % at 1 %; the test asks for 0.5 %.
  std::mt19937 rng(20261220);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gaussian(0.0, 1.0);
  const int trials = 4000;
  int refused_default = 0, refused_one_percent = 0, solved = 0, degenerate = 0;
  comap::SharedMapOptions<double> one_percent;
  one_percent.fit_test.probability = 0.99;
  for (int trial = 0; trial < trials; ++trial) {
    const int n = 2 + trial % 5;
    const comap::Pose2<double> pose{unit(rng) * 10.0 - 5.0, unit(rng) * 10.0 - 5.0, (unit(rng) * 2.0 - 1.0) * M_PI};
    comap::SharedMap<double> map;
    std::vector<comap::Observationd> observations;
    for (int k = 0; k < n; ++k) {
      const double range = 1.0 + 3.0 * unit(rng);
      const double bearing = (unit(rng) * 2.0 - 1.0) * 1.0;
      const Eigen::Vector2d p_robot(range * std::cos(bearing), range * std::sin(bearing));
      REQUIRE(map.addKnownLandmark(k + 1, pose * p_robot));
      const double sx = 0.02 + 0.06 * unit(rng), sy = 0.02 + 0.06 * unit(rng), rho = 1.6 * unit(rng) - 0.8;
      Eigen::Matrix2d covariance;
      covariance << sx * sx, rho * sx * sy, rho * sx * sy, sy * sy;
      const Eigen::Matrix2d root = covariance.llt().matrixL();
      const Eigen::Vector2d noise = root * Eigen::Vector2d(gaussian(rng), gaussian(rng));
      observations.push_back(comap::Observationd::fromPoint(k + 1, p_robot + noise, covariance));
    }
    REQUIRE(map.addRobot("r", observations));
    map.solve({});
    const auto pose_default = map.robotPose("r");
    if (test::errorOf(pose_default) == comap::Error::kDegenerateGeometry) {  // two landmarks nearly in line
      ++degenerate;
      continue;
    }
    if (!pose_default) {
      REQUIRE(test::errorOf(pose_default) == comap::Error::kInconsistentObservations);
      ++refused_default;
    }
    map.solve(one_percent);
    const auto pose_one_percent = map.robotPose("r");
    if (!pose_one_percent) {
      REQUIRE(test::errorOf(pose_one_percent) == comap::Error::kInconsistentObservations);
      ++refused_one_percent;
    }
    solved += pose_default ? 1 : 0;
  }
  const int tested = trials - degenerate;
  const double rate_default = double(refused_default) / tested;
  const double rate_one_percent = double(refused_one_percent) / tested;
  CHECK(degenerate <= trials / 100);
  MESSAGE("false alarms: " << rate_default * 100 << " % at 0.1 %, " << rate_one_percent * 100 << " % at 1 %");
  CHECK(std::abs(rate_default - 0.001) <= 0.005);
  CHECK(std::abs(rate_one_percent - 0.01) <= 0.005);
  CHECK(refused_one_percent >= refused_default);  // the tests are nested
  CHECK(solved + refused_default == tested);
}

}  // TEST_SUITE
