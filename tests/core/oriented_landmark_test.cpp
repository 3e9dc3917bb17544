// Oriented landmarks (a tag's yaw known in the map and measured in the robot frame) through the
// core: the closed form, ML, the Cramer-Rao bound, the robust solver's gate, the fit test and
// projection; one oriented landmark localizes a robot.
#include <comap/core/correspondence.hpp>
#include <comap/core/crlb.hpp>
#include <comap/core/fusion.hpp>
#include <comap/core/fit_test.hpp>
#include <comap/core/known_landmarks.hpp>
#include <comap/core/ml_pose_solver.hpp>
#include <comap/core/observation.hpp>
#include <comap/core/pose_solver.hpp>
#include <comap/core/projection.hpp>
#include <comap/core/robust_pose_solver.hpp>

#include "support/error_checks.hpp"

#include <doctest/doctest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <cmath>
#include <random>
#include <vector>

namespace {

using comap::Error;
using comap::test::errorOf;

/// What robot @p T sees of landmark @p p_map with map yaw @p yaw_map: range-bearing noise
/// (sigma_range, sigma_bearing) and yaw noise sigma_yaw, drawn from @p rng when given.
template <typename Scalar>
comap::Observation<Scalar> orientedSighting(comap::LandmarkId id, const comap::Pose2<double>& T, const Eigen::Vector2d& p_map,
                                            double yaw_map, double sigma_range, double sigma_bearing, double sigma_yaw,
                                            std::mt19937* rng = nullptr) {
  const Eigen::Vector2d p = T.inverse() * p_map;
  double range = p.norm(), bearing = std::atan2(p.y(), p.x()), yaw = comap::wrapAngle(yaw_map - T.heading);
  if (rng != nullptr) {
    std::normal_distribution<double> normal;
    range += sigma_range * normal(*rng);
    bearing += sigma_bearing * normal(*rng);
    yaw = comap::wrapAngle(yaw + sigma_yaw * normal(*rng));
  }
  return comap::Observation<Scalar>::fromRangeBearing(id, Scalar(range), Scalar(bearing), Scalar(sigma_range), Scalar(sigma_bearing))
      .withYaw(Scalar(yaw), Scalar(sigma_yaw * sigma_yaw));
}

/// The covariance of the pose one oriented landmark gives, by hand: heading = yaw_map - yaw_robot
/// (variance v), t = g - R l, so Cov(t) = R C R^T + (R S l)(R S l)^T v, Cov(t, heading) = -R S l v.
Eigen::Matrix3d onePoseCovariance(const comap::Pose2<double>& T, const Eigen::Vector2d& l, const Eigen::Matrix2d& cov_l, double v) {
  const Eigen::Matrix2d r = T.rotation();
  const Eigen::Vector2d lever = r * Eigen::Vector2d(-l.y(), l.x());  // d(R l) / d heading
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  covariance.topLeftCorner<2, 2>() = r * cov_l * r.transpose() + lever * lever.transpose() * v;
  covariance.topRightCorner<2, 1>() = -lever * v;
  covariance.bottomLeftCorner<1, 2>() = -lever.transpose() * v;
  covariance(2, 2) = v;
  return covariance;
}

}  // namespace

TEST_SUITE("oriented landmarks") {
TEST_CASE_TEMPLATE("one known oriented landmark localizes a robot: closed form, ML, robust, bound", Scalar, float, double) {
  const comap::Pose2<double> truth{1.0, -0.5, 0.7};
  const Eigen::Vector2d g(3.0, 2.0);
  const double yaw_map = 2.0;  // the tag faces 2.0 rad in the map: the robot sees it at 2.0 - 0.7 = 1.3
  comap::KnownLandmarks<Scalar> known;
  REQUIRE(known.addOriented(7, g.cast<Scalar>(), Scalar(yaw_map)));
  const auto seen = orientedSighting<Scalar>(7, truth, g, yaw_map, 0.02, 0.01, 0.02);
  CHECK(double(seen.yaw) == doctest::Approx(1.3).epsilon(1e-6));
  const auto association = comap::associate(known, std::vector<comap::Observation<Scalar>>{seen});
  REQUIRE(association.known.size() == 1);
  REQUIRE(association.known.front().oriented);
  CHECK(double(association.known.front().yaw_variance) == doctest::Approx(0.0004).epsilon(1e-6));

  const double tolerance = sizeof(Scalar) >= 8 ? 1e-9 : 2e-5;
  const auto closed = comap::solvePose2(association.known);
  const auto ml = comap::solvePoseMaximumLikelihood(association.known);
  const auto robust = comap::solvePoseRobust(association.known);
  for (const auto* estimate : {&closed, &ml, &robust}) {
    REQUIRE(*estimate);
    CHECK(double((*estimate)->T_map_robot.x) == doctest::Approx(truth.x).epsilon(tolerance));
    CHECK(double((*estimate)->T_map_robot.y) == doctest::Approx(truth.y).epsilon(tolerance));
    CHECK(double((*estimate)->T_map_robot.heading) == doctest::Approx(truth.heading).epsilon(tolerance));
  }
  // The covariance, worked by hand, from ML and from the bound (the same information at the truth).
  const Eigen::Matrix3d expected = onePoseCovariance(truth, seen.p_robot.template cast<double>(), seen.covariance.template cast<double>(), 0.0004);
  const auto bound = comap::poseCovarianceBound(association.known, truth.cast<Scalar>());
  REQUIRE(bound);
  const double relative = sizeof(Scalar) >= 8 ? 1e-8 : 1e-3;
  CHECK((ml->cov_pose.template cast<double>() - expected).norm() <= relative * expected.norm());
  CHECK((bound->template cast<double>() - expected).norm() <= relative * expected.norm());
  CHECK(double(closed->cov_pose(2, 2)) == doctest::Approx(0.0004).epsilon(relative));  // 1 / (S + kappa), S = 0

  const auto fit = comap::testFit(association.known);
  REQUIRE(fit);
  CHECK(fit->dof == 0);
  CHECK(fit->consistent);

  // Without either yaw the landmark is a point, and one point does not give a pose.
  comap::Observation<Scalar> point_only = seen;
  point_only.oriented = false;
  const auto unoriented = comap::associate(known, std::vector<comap::Observation<Scalar>>{point_only}).known;
  CHECK_FALSE(unoriented.front().oriented);
  CHECK(errorOf(comap::solvePose2(unoriented)) == Error::kTooFewLandmarks);
  CHECK(errorOf(comap::solvePoseMaximumLikelihood(unoriented)) == Error::kTooFewLandmarks);
  CHECK(errorOf(comap::solvePoseRobust(unoriented)) == Error::kTooFewLandmarks);
  CHECK(errorOf(comap::poseCovarianceBound(unoriented, truth.cast<Scalar>())) == Error::kTooFewLandmarks);
  comap::KnownLandmarks<Scalar> points;
  REQUIRE(points.add(7, g.cast<Scalar>()));
  const auto map_unoriented = comap::associate(points, std::vector<comap::Observation<Scalar>>{seen}).known;
  CHECK_FALSE(map_unoriented.front().oriented);
  CHECK(errorOf(comap::solvePoseMaximumLikelihood(map_unoriented)) == Error::kTooFewLandmarks);
}

TEST_CASE_TEMPLATE("one oriented landmark far from the origin: the pose to the map's float resolution", Scalar, float, double) {
  const Eigen::Vector2d offset(1.0e5, -2.0e5);
  const comap::Pose2<double> truth{offset.x() + 1.0, offset.y() - 0.5, -2.9};
  const Eigen::Vector2d g = offset + Eigen::Vector2d(3.0, 2.0);
  const double yaw_map = 3.0;  // the robot sees it at wrap(3.0 + 2.9) = 5.9 - 2 pi
  comap::KnownLandmarks<Scalar> known;
  REQUIRE(known.addOriented(3, g.cast<Scalar>(), Scalar(yaw_map)));
  const auto seen = orientedSighting<Scalar>(3, truth, g, yaw_map, 0.02, 0.01, 0.02);
  CHECK(double(seen.yaw) == doctest::Approx(5.9 - 2.0 * M_PI).epsilon(1e-5));
  const auto correspondences = comap::associate(known, std::vector<comap::Observation<Scalar>>{seen}).known;
  // float spaces 1e5 m by 7.8 mm: the map coordinates themselves are only that precise
  const double position = sizeof(Scalar) >= 8 ? 1e-9 : 0.02, heading = sizeof(Scalar) >= 8 ? 1e-12 : 1e-5;
  for (const auto& estimate : {comap::solvePose2(correspondences), comap::solvePoseMaximumLikelihood(correspondences)}) {
    REQUIRE(estimate);
    CHECK(std::abs(double(estimate->T_map_robot.x) - truth.x) <= position);
    CHECK(std::abs(double(estimate->T_map_robot.y) - truth.y) <= position);
    CHECK(std::abs(comap::wrapAngle(double(estimate->T_map_robot.heading) - truth.heading)) <= heading);
    CHECK(estimate->cov_pose.allFinite());
  }
}

TEST_CASE("the closed form adds a measured heading to the points' heading information: 1 / (S + kappa)") {
  // Two isotropic points (sigma 0.1: w = 100) 2 m apart in the robot frame, one also oriented
  // with yaw sigma 0.05 (kappa = 400): S = w |l1 - l2|^2 / 2 = 200, Var(heading) = 1 / 600.
  const comap::Pose2<double> truth{0.5, 0.25, -0.4};
  const std::vector<Eigen::Vector2d> map = {{2.0, 1.0}, {2.0, -1.0}};
  std::vector<comap::Correspondence<double>> correspondences;
  for (std::size_t k = 0; k < map.size(); ++k) {
    comap::Correspondence<double> c;
    c.id = comap::LandmarkId(k + 1);
    c.p_map = map[k];
    c.p_robot = truth.inverse() * map[k];
    c.cov_robot = 0.01 * Eigen::Matrix2d::Identity();
    correspondences.push_back(c);
  }
  correspondences[0].oriented = true;
  correspondences[0].yaw_map = 1.0;
  correspondences[0].yaw_robot = comap::wrapAngle(1.0 - truth.heading);
  correspondences[0].yaw_variance = 0.0025;
  const auto closed = comap::solvePose2(correspondences);
  REQUIRE(closed);
  CHECK(closed->T_map_robot.heading == doctest::Approx(truth.heading).epsilon(1e-12));
  CHECK(closed->T_map_robot.x == doctest::Approx(truth.x).epsilon(1e-12));
  CHECK(closed->cov_pose(2, 2) == doctest::Approx(1.0 / 600.0).epsilon(1e-12));
  CHECK(closed->cost == doctest::Approx(0.0).epsilon(1e-9));
  const auto fit = comap::testFit(correspondences);
  REQUIRE(fit);
  CHECK(fit->dof == 2);  // 2 points (4) + 1 heading - 3
}

TEST_CASE("ML with oriented landmarks reaches the Cramer-Rao bound, and the yaws shrink it") {
  // 3 landmarks, 2 of them oriented (yaw sigma 3 deg), range-bearing noise; 400 seeded trials.
  // The sample standard deviation of 400 draws is within 10 % of the truth with probability
  // above 0.99 (its relative standard error is 1 / sqrt(800) = 3.5 %).
  const comap::Pose2<double> truth{0.3, -0.2, 0.9};
  const std::vector<Eigen::Vector2d> map = {{3.0, 1.0}, {1.0, 3.5}, {-1.5, 2.0}};
  const std::vector<double> yaws = {-2.5, 1.2, 0.0};
  const double sigma_range = 0.05, sigma_bearing = 0.02, sigma_yaw = 3.0 * M_PI / 180.0;
  comap::KnownLandmarks<double> known;
  REQUIRE(known.addOriented(1, map[0], yaws[0]));
  REQUIRE(known.addOriented(2, map[1], yaws[1]));
  REQUIRE(known.add(3, map[2]));
  std::vector<comap::Observation<double>> noiseless;
  for (std::size_t k = 0; k < map.size(); ++k) {
    noiseless.push_back(orientedSighting<double>(comap::LandmarkId(k + 1), truth, map[k], yaws[k], sigma_range, sigma_bearing, sigma_yaw));
  }
  const auto bound = comap::poseCovarianceBound(comap::associate(known, noiseless).known, truth);
  REQUIRE(bound);
  // Without the yaws (the same points) the information lacks exactly 2 / sigma_yaw^2 on the heading.
  std::vector<comap::Observation<double>> points = noiseless;
  for (auto& o : points) o.oriented = false;
  const auto point_bound = comap::poseCovarianceBound(comap::associate(known, points).known, truth);
  REQUIRE(point_bound);
  const Eigen::Matrix3d added = bound->inverse() - point_bound->inverse();
  const Eigen::Matrix3d expected_added = Eigen::Vector3d(0.0, 0.0, 2.0 / (sigma_yaw * sigma_yaw)).asDiagonal();
  CHECK((added - expected_added).norm() <= 1e-8 * bound->inverse().norm());
  CHECK((*bound)(2, 2) < (*point_bound)(2, 2));

  std::mt19937 rng(20261221);
  const int trials = 400;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  double nees = 0.0;
  for (int trial = 0; trial < trials; ++trial) {
    std::vector<comap::Observation<double>> seen;
    for (std::size_t k = 0; k < map.size(); ++k) {
      auto o = orientedSighting<double>(comap::LandmarkId(k + 1), truth, map[k], yaws[k], sigma_range, sigma_bearing, sigma_yaw, &rng);
      seen.push_back(o);
    }
    const auto estimate = comap::solvePoseMaximumLikelihood(comap::associate(known, seen).known);
    REQUIRE(estimate);
    const Eigen::Vector3d error(estimate->T_map_robot.x - truth.x, estimate->T_map_robot.y - truth.y,
                                comap::wrapAngle(estimate->T_map_robot.heading - truth.heading));
    scatter += error * error.transpose();
    nees += error.dot(estimate->cov_pose.ldlt().solve(error));
  }
  scatter /= trials;
  for (int i = 0; i < 3; ++i) {
    CAPTURE(i);
    CHECK(std::sqrt(scatter(i, i)) <= 1.10 * std::sqrt((*bound)(i, i)));
    CHECK(std::sqrt(scatter(i, i)) >= 0.90 * std::sqrt((*bound)(i, i)));
  }
  // NEES mean of 3 degrees of freedom: standard error sqrt(6 / 400) = 0.12, allowed 3 of them (3.19 measured).
  CHECK(std::abs(nees / trials - 3.0) <= 3.0 * 0.12);
}

TEST_CASE("the robust solver rejects an oriented landmark whose yaw is misread") {
  const comap::Pose2<double> truth{-0.4, 0.6, 2.2};
  const std::vector<Eigen::Vector2d> map = {{3.0, 1.0}, {1.0, 3.5}, {-1.5, 2.0}, {-2.0, -2.5}};
  comap::KnownLandmarks<double> known;
  std::vector<comap::Observation<double>> seen;
  for (std::size_t k = 0; k < map.size(); ++k) {
    const auto id = comap::LandmarkId(k + 10);
    REQUIRE(known.addOriented(id, map[k], 0.5 * double(k)));
    seen.push_back(orientedSighting<double>(id, truth, map[k], 0.5 * double(k), 0.02, 0.005, 0.02));
  }
  seen[2].yaw = comap::wrapAngle(seen[2].yaw + 1.0);  // the tag's point is right, its yaw 1 rad off
  const auto correspondences = comap::associate(known, seen).known;
  const auto ml = comap::solvePoseMaximumLikelihood(correspondences);
  REQUIRE(ml);
  CHECK(std::abs(ml->T_map_robot.heading - truth.heading) > 0.01);  // ML averages the misread in
  const auto robust = comap::solvePoseRobust(correspondences);
  REQUIRE(robust);
  CHECK(robust->rejected == std::vector<comap::LandmarkId>{12});
  CHECK(robust->T_map_robot.heading == doctest::Approx(truth.heading).epsilon(1e-9));
  CHECK(robust->T_map_robot.x == doctest::Approx(truth.x).epsilon(1e-9));
}

TEST_CASE("two misread yaws among five tags: the consensus search rejects both") {
  const comap::Pose2<double> truth{0.2, -0.1, -1.0};
  const std::vector<Eigen::Vector2d> map = {{3.0, 1.0}, {1.0, 3.5}, {-1.5, 2.0}, {-2.0, -2.5}, {2.5, -2.0}};
  comap::KnownLandmarks<double> known;
  std::vector<comap::Observation<double>> seen;
  for (std::size_t k = 0; k < map.size(); ++k) {
    const auto id = comap::LandmarkId(k + 20);
    REQUIRE(known.addOriented(id, map[k], 0.4 * double(k) - 1.0));
    seen.push_back(orientedSighting<double>(id, truth, map[k], 0.4 * double(k) - 1.0, 0.02, 0.005, 0.02));
  }
  seen[1].yaw = comap::wrapAngle(seen[1].yaw + 0.8);
  seen[4].yaw = comap::wrapAngle(seen[4].yaw - 0.6);
  const auto robust = comap::solvePoseRobust(comap::associate(known, seen).known);
  REQUIRE(robust);
  CHECK(robust->rejected == std::vector<comap::LandmarkId>{21, 24});
  CHECK(robust->T_map_robot.heading == doctest::Approx(truth.heading).epsilon(1e-9));
}

TEST_CASE("the robust gate maps a point and heading residual (3 degrees) to the 2-degree gate by equal probability") {
  comap::Correspondence<double> c;
  c.id = 1;
  c.p_map = Eigen::Vector2d(2.0, 1.0);
  c.cov_robot = 0.01 * Eigen::Matrix2d::Identity();
  const comap::Pose2<double> pose{0.0, 0.0, 0.3};
  c.p_robot = pose.inverse() * c.p_map + Eigen::Vector2d(0.1, 0.0);  // d^2 = 1 from the point
  c.oriented = true;
  c.yaw_map = 1.0;
  c.yaw_variance = 0.0004;
  c.yaw_robot = comap::wrapAngle(1.0 - 0.3) + 0.04;  // d_h^2 = 4 from the heading
  const double mapped = comap::detail::PoseGate<double>(pose)(c);
  // -2 ln Q_3(5) with Q_3 the chi-square(3) upper tail of fit_test.hpp
  CHECK(mapped == doctest::Approx(-2.0 * std::log(comap::chiSquareUpperTail(5.0, 3))).epsilon(1e-9));
  CHECK(mapped < 5.0);  // 5 with 3 degrees is less surprising than 5 with 2
  c.oriented = false;
  CHECK(comap::detail::PoseGate<double>(pose)(c) == doctest::Approx(1.0).epsilon(1e-9));
}

TEST_CASE("a measured heading that disagrees with the points' is weighted by information: (S h_p + kappa phi) / (S + kappa)") {
  // Two isotropic points give heading h_p = 0.5 with information S = 200; a tag says phi = 0.51
  // with kappa = 400: the closed form's heading is (200 0.5 + 400 0.51) / 600 to third order.
  const comap::Pose2<double> truth{0.0, 0.0, 0.5};
  std::vector<comap::Correspondence<double>> correspondences;
  for (const Eigen::Vector2d& g : {Eigen::Vector2d(2.0, 1.0), Eigen::Vector2d(2.0, -1.0)}) {
    comap::Correspondence<double> c;
    c.id = comap::LandmarkId(correspondences.size() + 1);
    c.p_map = g;
    c.p_robot = truth.inverse() * g;
    c.cov_robot = 0.01 * Eigen::Matrix2d::Identity();
    correspondences.push_back(c);
  }
  correspondences[0].oriented = true;
  correspondences[0].yaw_map = 1.51;
  correspondences[0].yaw_robot = 1.0;
  correspondences[0].yaw_variance = 0.0025;
  const auto closed = comap::solvePose2(correspondences);
  REQUIRE(closed);
  CHECK(closed->T_map_robot.heading == doctest::Approx((200.0 * 0.5 + 400.0 * 0.51) / 600.0).epsilon(1e-6));
  CHECK(closed->rms_residual > 0.0);  // the points no longer fit exactly
  CHECK(closed->rms_residual < 0.02);  // in metres: the heading's part is not in it
  const auto ml = comap::solvePoseMaximumLikelihood(correspondences);
  REQUIRE(ml);
  CHECK(ml->num_oriented == 1);
  CHECK(closed->num_oriented == 1);
  CHECK(ml->T_map_robot.heading == doctest::Approx(closed->T_map_robot.heading).epsilon(1e-4));
}

TEST_CASE("an oriented observation projects to the map with its yaw and the heading's variance") {
  comap::PoseEstimate<double> estimate;
  estimate.T_map_robot = {1.0, 2.0, 3.0};
  estimate.cov_pose = Eigen::Vector3d(0.01, 0.01, 0.0025).asDiagonal();
  const auto seen = comap::Observation<double>::fromPoint(5, Eigen::Vector2d(1.0, 0.0), 0.05).withYaw(0.5, 0.0004);
  const auto mapped = comap::projectToMap(estimate, seen);
  CHECK(mapped.oriented);
  CHECK(mapped.yaw == doctest::Approx(3.5 - 2.0 * M_PI).epsilon(1e-12));  // wrapped into (-pi, pi]
  CHECK(mapped.yaw_variance == doctest::Approx(0.0029).epsilon(1e-12));
  const auto plain = comap::projectToMap(estimate, comap::Observation<double>::fromPoint(5, Eigen::Vector2d(1.0, 0.0), 0.05));
  CHECK_FALSE(plain.oriented);
  CHECK(plain.p_map.isApprox(mapped.p_map));
}

TEST_CASE("fused placements average their yaws across the wrap, weighted by information") {
  comap::MappedLandmark<double> a, b, point;
  a.id = b.id = point.id = 9;
  a.covariance = b.covariance = point.covariance = 0.01 * Eigen::Matrix2d::Identity();
  a.oriented = b.oriented = true;
  a.yaw = 3.1;
  a.yaw_variance = 0.01;
  b.yaw = -3.1;  // 0.0832 rad from a, across pi
  b.yaw_variance = 0.03;
  const auto fused = comap::fuseMapped(std::vector<comap::MappedLandmark<double>>{point, a, b});
  CHECK(fused.oriented);
  // y = 3.1 + (1/0.03) (2 pi - 6.2) / (1/0.01 + 1/0.03) = 3.1 + 0.25 (2 pi - 6.2), variance 1 / 133.3
  CHECK(fused.yaw == doctest::Approx(comap::wrapAngle(3.1 + 0.25 * (2.0 * M_PI - 6.2))).epsilon(1e-12));
  CHECK(fused.yaw_variance == doctest::Approx(0.0075).epsilon(1e-12));
  const auto points_only = comap::fuseMapped(std::vector<comap::MappedLandmark<double>>{point, point});
  CHECK_FALSE(points_only.oriented);
}

TEST_CASE_TEMPLATE("bad yaws are named errors, and nothing is added", Scalar, float, double) {
  const auto point = comap::Observation<Scalar>::fromPoint(4, comap::Vector2<Scalar>(1, 0), Scalar(0.05));
  CHECK(comap::checkObservation(point.withYaw(Scalar(0.3), Scalar(0.01))));
  CHECK(errorOf(comap::checkObservation(point.withYaw(std::numeric_limits<Scalar>::quiet_NaN(), Scalar(0.01)))) == Error::kNonFiniteInput);
  CHECK(errorOf(comap::checkObservation(point.withYaw(Scalar(0.3), std::numeric_limits<Scalar>::infinity()))) == Error::kNonFiniteInput);
  CHECK(errorOf(comap::checkObservation(point.withYaw(Scalar(0.3), Scalar(0)))) == Error::kInvalidCovariance);
  CHECK(errorOf(comap::checkObservation(point.withYaw(Scalar(0.3), Scalar(-1)))) == Error::kInvalidCovariance);
  CHECK(errorOf(comap::checkObservation(point.withYaw(Scalar(30), Scalar(0.01)))) == Error::kBearingOutOfRange);  // degrees
  CHECK(errorOf(comap::checkObservationList(std::vector<comap::Observation<Scalar>>{point.withYaw(Scalar(0.3), Scalar(0))})) ==
        Error::kInvalidCovariance);

  comap::KnownLandmarks<Scalar> known;
  CHECK(errorOf(known.addOriented(1, comap::Vector2<Scalar>(1, 2), std::numeric_limits<Scalar>::quiet_NaN())) == Error::kNonFiniteInput);
  CHECK(errorOf(known.addOriented(1, comap::Vector2<Scalar>(1, 2), Scalar(4))) == Error::kBearingOutOfRange);
  CHECK(errorOf(known.addOriented(1, comap::Vector2<Scalar>(1, 2), Scalar(1), comap::Matrix2<Scalar>::Zero(), Scalar(-1))) ==
        Error::kInvalidCovariance);
  CHECK(known.empty());
  REQUIRE(known.addOriented(1, comap::Vector2<Scalar>(1, 2), Scalar(-M_PI)));  // surveyed: variance 0 allowed
  CHECK(double(known.find(1)->yaw) == doctest::Approx(M_PI).epsilon(1e-6));   // -pi is stored as pi
  CHECK(errorOf(known.addOriented(1, comap::Vector2<Scalar>(1, 2), Scalar(0))) == Error::kDuplicateId);

  comap::Correspondence<Scalar> c;
  c.id = 1;
  c.p_robot = comap::Vector2<Scalar>(1, 0);
  c.cov_robot = Scalar(0.01) * comap::Matrix2<Scalar>::Identity();
  c.oriented = true;
  c.yaw_map = Scalar(0.5);
  c.yaw_variance = Scalar(0);  // a correspondence needs the measurement's variance
  CHECK(errorOf(comap::solvePoseMaximumLikelihood(std::vector<comap::Correspondence<Scalar>>{c})) == Error::kInvalidCovariance);
  c.yaw_variance = Scalar(0.01);
  c.yaw_robot = std::numeric_limits<Scalar>::infinity();
  CHECK(errorOf(comap::solvePose2(std::vector<comap::Correspondence<Scalar>>{c})) == Error::kNonFiniteInput);
  CHECK(errorOf(comap::solvePoseRobust(std::vector<comap::Correspondence<Scalar>>{c})) == Error::kNonFiniteInput);
}
}
