#include <comap/map/map_solver.hpp>

#include "support/checks.hpp"
#include "support/error_checks.hpp"
#include "support/map_fixtures.hpp"
#include "support/tolerance.hpp"

#include <doctest/doctest.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace test = comap::test;

namespace {

/// A 2 m square of surveyed known landmarks 1-4 at (0, 0), (2, 0), (2, 2), (0, 2).
template <typename Scalar> void addSquare(comap::SharedMap<Scalar>& map) {
  REQUIRE(map.addKnownLandmark(1, comap::Vector2<Scalar>(Scalar(0), Scalar(0))));
  REQUIRE(map.addKnownLandmark(2, comap::Vector2<Scalar>(Scalar(2), Scalar(0))));
  REQUIRE(map.addKnownLandmark(3, comap::Vector2<Scalar>(Scalar(2), Scalar(2))));
  REQUIRE(map.addKnownLandmark(4, comap::Vector2<Scalar>(Scalar(0), Scalar(2))));
}

template <typename Scalar> comap::Vector2<Scalar> squareCorner(comap::LandmarkId id) {
  switch (id) {
    case 1: return {Scalar(0), Scalar(0)};
    case 2: return {Scalar(2), Scalar(0)};
    case 3: return {Scalar(2), Scalar(2)};
    default: return {Scalar(0), Scalar(2)};
  }
}

// Headings +-pi/2, away from 0 and pi where the study's acos heading rule loses precision
// (about 1e-3 rad in float; see study_pose_solver_test.cpp).
template <typename Scalar> comap::Pose2<Scalar> alphaPose() {
  return {Scalar(0.5), Scalar(0.5), comap::pi<Scalar> / Scalar(2)};
}
template <typename Scalar> comap::Pose2<Scalar> betaPose() {
  return {Scalar(1.5), Scalar(0.5), -comap::pi<Scalar> / Scalar(2)};
}

template <typename Scalar>
const comap::UnknownLandmarkEstimate<Scalar>* findUnknown(const comap::SharedMap<Scalar>& map, comap::LandmarkId id) {
  for (const auto& landmark : map.unknownLandmarks()) {
    if (landmark.id == id) return &landmark;
  }
  return nullptr;
}

/// Noise-free observations of the square's corners @p ids from @p T_map_robot.
template <typename Scalar>
std::vector<comap::Observation<Scalar>> observeCorners(const comap::Pose2<Scalar>& T_map_robot,
                                                       const std::vector<comap::LandmarkId>& ids, Scalar sigma) {
  std::vector<comap::Observation<Scalar>> observations;
  observations.reserve(ids.size());
  for (const comap::LandmarkId id : ids) {
    observations.push_back(test::observePoint(T_map_robot, id, squareCorner<Scalar>(id), sigma));
  }
  return observations;
}

}  // namespace

TEST_SUITE("shared_map") {
TEST_CASE_TEMPLATE("SharedMap localizes two robots and maps unknown landmarks exactly without noise", Scalar, float,
                   double) {
  const Scalar tol = test::Tolerance<Scalar>::kPose;
  comap::SharedMap<Scalar> map;
  addSquare(map);
  const comap::Pose2<Scalar> alpha = alphaPose<Scalar>();
  const comap::Pose2<Scalar> beta = betaPose<Scalar>();
  const comap::Vector2<Scalar> shared(Scalar(1), Scalar(1.5));    // id 100, seen by both
  const comap::Vector2<Scalar> alpha_only(Scalar(-1), Scalar(1));  // id 101
  const comap::Vector2<Scalar> beta_only(Scalar(3), Scalar(1.25)); // id 102
  const Scalar sigma = Scalar(0.05);
  std::vector<comap::Observation<Scalar>> alpha_seen = observeCorners(alpha, {1, 2, 3}, sigma);
  alpha_seen.push_back(test::observePoint(alpha, 101, alpha_only, sigma));
  alpha_seen.push_back(test::observePoint(alpha, 100, shared, sigma));
  std::vector<comap::Observation<Scalar>> beta_seen = {test::observePoint(beta, 102, beta_only, sigma)};
  for (const auto& observation : observeCorners(beta, {2, 3, 4}, sigma)) beta_seen.push_back(observation);
  beta_seen.push_back(test::observePoint(beta, 100, shared, Scalar(2) * sigma));
  REQUIRE(map.addRobot("alpha", alpha_seen));
  REQUIRE(map.addRobot("beta", beta_seen));

  CHECK_FALSE(map.solved());
  CHECK(map.unknownLandmarks().empty());
  CHECK(map.sharesInformation());  // both see 100
  comap::SharedMapOptions<Scalar> independent;
  independent.solver = comap::PoseSolver::kMaximumLikelihood;
  map.solve(independent);
  CHECK(map.solved());
  CHECK(std::string(comap::toString(map.solverUsed())) == "ml");

  const auto alpha_pose = map.robotPose("alpha");
  const auto beta_pose = map.robotPose("beta");
  REQUIRE(alpha_pose);
  REQUIRE(beta_pose);
  CHECK(test::near(alpha_pose->T_map_robot, alpha, tol));
  CHECK(test::near(beta_pose->T_map_robot, beta, tol));
  CHECK(alpha_pose->num_used == 3);  // known 1, 2, 3
  CHECK(beta_pose->num_used == 3);   // known 2, 3, 4
  CHECK(alpha_pose->rejected.empty());

  const auto& unknown = map.unknownLandmarks();
  REQUIRE(unknown.size() == 3);
  CHECK(unknown[0].id == 100);  // sorted by id
  CHECK(unknown[1].id == 101);
  CHECK(unknown[2].id == 102);
  CHECK(test::near(unknown[0].p_map, shared, tol));
  CHECK(test::near(unknown[1].p_map, alpha_only, tol));
  CHECK(test::near(unknown[2].p_map, beta_only, tol));
  CHECK(unknown[0].robots == std::vector<std::string>{"alpha", "beta"});
  REQUIRE(unknown[0].placements.size() == 2);
  CHECK(test::near(unknown[0].placements[0].p_map, shared, tol));
  CHECK(test::near(unknown[0].placements[1].p_map, shared, tol));
  CHECK(unknown[1].robots == std::vector<std::string>{"alpha"});
  CHECK(unknown[2].robots == std::vector<std::string>{"beta"});
  // A single placement is taken as it is.
  CHECK(test::near(unknown[1].covariance, unknown[1].placements[0].covariance, Scalar(0)));
  // Fusing two placements shrinks the covariance below each one's.
  CHECK(unknown[0].covariance.trace() < unknown[0].placements[0].covariance.trace());
  CHECK(unknown[0].covariance.trace() < unknown[0].placements[1].covariance.trace());

  SUBCASE("adding a robot clears solved()") {
    REQUIRE(map.addRobot("gamma", {}));
    CHECK_FALSE(map.solved());
  }
  SUBCASE("adding a known landmark clears solved()") {
    REQUIRE(map.addKnownLandmark(9, comap::Vector2<Scalar>(Scalar(5), Scalar(5))));
    CHECK_FALSE(map.solved());
  }
}

TEST_CASE_TEMPLATE("SharedMap fuses a landmark seen by two robots by information weighting", Scalar, float, double) {
  // Known landmarks seen almost exactly (sigma 1e-4), so the pose covariances add ~1e-8 m^2 only.
  // Unknown 100 at (1, 1.5): alpha (heading pi/2, robot-frame covariance diag(0.04, 0.01)) places it
  // at (1.1, 1.45) with map covariance diag(0.01, 0.04); beta (heading -pi/2, robot-frame
  // diag(0.01, 0.04)) places it at (0.95, 1.6) with map covariance diag(0.04, 0.01).
  // Fused: x = (1.1 / 0.01 + 0.95 / 0.04) / (1 / 0.01 + 1 / 0.04) = 0.8 * 1.1 + 0.2 * 0.95 = 1.07,
  // y = 0.2 * 1.45 + 0.8 * 1.6 = 1.57, covariance (100 + 25)^-1 I = diag(1/125, 1/125).
  comap::SharedMap<Scalar> map;
  addSquare(map);
  const comap::Pose2<Scalar> alpha = alphaPose<Scalar>();
  const comap::Pose2<Scalar> beta = betaPose<Scalar>();
  const Scalar precise = Scalar(1e-4);
  comap::Matrix2<Scalar> alpha_covariance;
  alpha_covariance << Scalar(0.04), Scalar(0), Scalar(0), Scalar(0.01);
  comap::Matrix2<Scalar> beta_covariance;
  beta_covariance << Scalar(0.01), Scalar(0), Scalar(0), Scalar(0.04);
  std::vector<comap::Observation<Scalar>> alpha_seen = observeCorners(alpha, {1, 2, 3}, precise);
  alpha_seen.push_back(comap::Observation<Scalar>::fromPoint(
      100, alpha.inverse() * comap::Vector2<Scalar>(Scalar(1.1), Scalar(1.45)), alpha_covariance));
  std::vector<comap::Observation<Scalar>> beta_seen = observeCorners(beta, {2, 3, 4}, precise);
  beta_seen.push_back(comap::Observation<Scalar>::fromPoint(
      100, beta.inverse() * comap::Vector2<Scalar>(Scalar(0.95), Scalar(1.6)), beta_covariance));
  REQUIRE(map.addRobot("alpha", alpha_seen));
  REQUIRE(map.addRobot("beta", beta_seen));
  map.solve();

  const auto* fused = findUnknown(map, 100);
  REQUIRE(fused != nullptr);
  REQUIRE(fused->placements.size() == 2);
  // In the map frame each robot's covariance has its axes swapped by the +-pi/2 rotation.
  CHECK(test::near(fused->placements[0].covariance, beta_covariance, Scalar(1e-6)));
  CHECK(test::near(fused->placements[1].covariance, alpha_covariance, Scalar(1e-6)));
  CHECK(fused->p_map.x() == doctest::Approx(1.07).epsilon(1e-5));
  CHECK(fused->p_map.y() == doctest::Approx(1.57).epsilon(1e-5));
  comap::Matrix2<Scalar> expected_covariance = comap::Matrix2<Scalar>::Identity() / Scalar(125);
  CHECK(test::near(fused->covariance, expected_covariance, Scalar(1e-6)));
}

TEST_CASE_TEMPLATE("fuzz finding: an observation covariance of 1.4e188 overflowed the fusion determinant to NaN", Scalar,
                   float, double) {
  // fuzz_shared_map: robot r3 saw mark 7 with covariance diag(1.4e188, 3.8); in the map frame the
  // placement's entries were all ~1e188, and the plain 2x2 inverse in the fusion computed
  // 1e188 * 1e188 - 1e188 * 1e188 = inf - inf. Here gamma (heading -0.9) sees mark 100 with the
  // robot-frame covariance diag(sqrt(max) * 10, 3.8), whose map-frame determinant overflows: it
  // carries no resolvable information, so the fused mark is alpha's placement, (1.1, 1.45) with
  // diag(0.01, 0.04).
  comap::SharedMap<Scalar> map;
  addSquare(map);
  const comap::Pose2<Scalar> alpha = alphaPose<Scalar>();
  const comap::Pose2<Scalar> gamma{Scalar(1.5), Scalar(0.5), Scalar(-0.9)};
  const Scalar precise = Scalar(1e-4);
  comap::Matrix2<Scalar> alpha_covariance;
  alpha_covariance << Scalar(0.04), Scalar(0), Scalar(0), Scalar(0.01);
  comap::Matrix2<Scalar> gamma_covariance;
  gamma_covariance << std::sqrt(std::numeric_limits<Scalar>::max()) * Scalar(10), Scalar(0), Scalar(0), Scalar(3.8);
  std::vector<comap::Observation<Scalar>> alpha_seen = observeCorners(alpha, {1, 2, 3}, precise);
  alpha_seen.push_back(comap::Observation<Scalar>::fromPoint(
      100, alpha.inverse() * comap::Vector2<Scalar>(Scalar(1.1), Scalar(1.45)), alpha_covariance));
  std::vector<comap::Observation<Scalar>> gamma_seen = observeCorners(gamma, {2, 3, 4}, precise);
  gamma_seen.push_back(comap::Observation<Scalar>::fromPoint(
      100, gamma.inverse() * comap::Vector2<Scalar>(Scalar(0.95), Scalar(1.6)), gamma_covariance));
  REQUIRE(map.addRobot("alpha", alpha_seen));
  REQUIRE(map.addRobot("gamma", gamma_seen));
  // Each robot's placement in the map: gamma's carries no resolvable information, so the fusion
  // gives alpha's, (1.1, 1.45) with diag(0.01, 0.04). The joint solver weighs gamma's observation
  // in gamma's own frame, where diag(1 / huge, 1 / 3.8) is exact, and so keeps the 1 / 3.8 m^-2
  // along gamma's y axis that the map-frame placement lost to rounding.
  const comap::Vector2<Scalar> p_alpha(Scalar(1.1), Scalar(1.45));
  const comap::Vector2<Scalar> p_gamma(Scalar(0.95), Scalar(1.6));
  comap::Matrix2<Scalar> alpha_information;
  alpha_information << Scalar(100), Scalar(0), Scalar(0), Scalar(25);
  const comap::Matrix2<Scalar> gamma_axes = gamma.rotation();
  const comap::Matrix2<Scalar> gamma_information =
      gamma_axes * comap::Vector2<Scalar>(Scalar(0), Scalar(1) / Scalar(3.8)).asDiagonal() * gamma_axes.transpose();
  const comap::Matrix2<Scalar> joint_covariance = (alpha_information + gamma_information).inverse();
  const comap::Vector2<Scalar> joint_p = joint_covariance * (alpha_information * p_alpha + gamma_information * p_gamma);
  for (const auto solver : {comap::PoseSolver::kAuto, comap::PoseSolver::kRobust, comap::PoseSolver::kClosedForm,
                            comap::PoseSolver::kStudyPairwise, comap::PoseSolver::kJoint}) {
    CAPTURE(std::string(comap::toString(solver)));
    comap::SharedMapOptions<Scalar> options;
    options.solver = solver;
    map.solve(options);
    const auto* fused = findUnknown(map, 100);
    REQUIRE(fused != nullptr);
    CHECK(fused->placements.size() == 2);
    const bool joint = map.solverUsed() == comap::PoseSolver::kJoint;
    CHECK(test::near(fused->p_map, joint ? joint_p : p_alpha, Scalar(1e-4)));
    CHECK(test::near(fused->covariance, joint ? joint_covariance : alpha_information.inverse().eval(), Scalar(1e-4)));
  }
}

TEST_CASE_TEMPLATE("SharedMap::addKnownLandmark reports each error", Scalar, float, double) {
  comap::SharedMap<Scalar> map;
  REQUIRE(map.addKnownLandmark(1, comap::Vector2<Scalar>(Scalar(0), Scalar(0))));
  SUBCASE("kDuplicateId") {
    CHECK(test::errorOf(map.addKnownLandmark(1, comap::Vector2<Scalar>(Scalar(1), Scalar(1)))) ==
          comap::Error::kDuplicateId);
  }
  SUBCASE("kNonFiniteInput") {
    CHECK(test::errorOf(map.addKnownLandmark(
              2, comap::Vector2<Scalar>(std::numeric_limits<Scalar>::quiet_NaN(), Scalar(1)))) ==
          comap::Error::kNonFiniteInput);
  }
  SUBCASE("kInvalidCovariance") {
    CHECK(test::errorOf(map.addKnownLandmark(2, comap::Vector2<Scalar>(Scalar(1), Scalar(1)),
                                             -comap::Matrix2<Scalar>::Identity())) == comap::Error::kInvalidCovariance);
  }
  CHECK(map.knownLandmarks().size() == 1);
  REQUIRE(map.knownLandmarks().find(1) != nullptr);
  CHECK(map.knownLandmarks().find(1)->p_map == comap::Vector2<Scalar>(Scalar(0), Scalar(0)));
}

TEST_CASE_TEMPLATE("SharedMap::addRobot reports each error and adds nothing", Scalar, float, double) {
  comap::SharedMap<Scalar> map;
  const comap::Vector2<Scalar> point(Scalar(1), Scalar(0.5));
  REQUIRE(map.addRobot("alpha", {comap::Observation<Scalar>::fromPoint(1, point, Scalar(0.05))}));
  std::vector<comap::Observation<Scalar>> observations = {
      comap::Observation<Scalar>::fromPoint(1, point, Scalar(0.05)),
      comap::Observation<Scalar>::fromPoint(2, point, Scalar(0.05))};
  SUBCASE("kEmptyInput") { CHECK(test::errorOf(map.addRobot("", observations)) == comap::Error::kEmptyInput); }
  SUBCASE("kDuplicateId") {
    SUBCASE("robot name taken") {
      CHECK(test::errorOf(map.addRobot("alpha", observations)) == comap::Error::kDuplicateId);
    }
    SUBCASE("one landmark id observed twice") {
      observations[1].id = 1;
      CHECK(test::errorOf(map.addRobot("beta", observations)) == comap::Error::kDuplicateId);
    }
  }
  SUBCASE("kNonFiniteInput") {
    observations[1].p_robot.y() = std::numeric_limits<Scalar>::quiet_NaN();
    CHECK(test::errorOf(map.addRobot("beta", observations)) == comap::Error::kNonFiniteInput);
  }
  SUBCASE("kInvalidId: id 0 is NAOqi's no-mark") {
    observations[1].id = 0;
    CHECK(test::errorOf(map.addRobot("beta", observations)) == comap::Error::kInvalidId);
  }
  SUBCASE("kInvalidCovariance") {
    observations[0].covariance.setZero();
    CHECK(test::errorOf(map.addRobot("beta", observations)) == comap::Error::kInvalidCovariance);
  }
  REQUIRE(map.robots().size() == 1);
  CHECK(map.robots()[0].name == "alpha");
  CHECK(map.robots()[0].observations.size() == 1);
}

TEST_CASE_TEMPLATE("SharedMap keeps a robot that sees one known landmark unlocalized and maps the others", Scalar,
                   float, double) {
  const Scalar tol = test::Tolerance<Scalar>::kPose;
  comap::SharedMap<Scalar> map;
  addSquare(map);
  const comap::Pose2<Scalar> alpha = alphaPose<Scalar>();
  const comap::Pose2<Scalar> lost{Scalar(1), Scalar(1), Scalar(1)};
  const comap::Vector2<Scalar> alpha_only(Scalar(-1), Scalar(1));  // id 101
  const comap::Vector2<Scalar> lost_only(Scalar(4), Scalar(4));    // id 103
  const comap::Vector2<Scalar> shared(Scalar(1), Scalar(1.5));     // id 100, seen by both
  const Scalar sigma = Scalar(0.05);
  std::vector<comap::Observation<Scalar>> alpha_seen = observeCorners(alpha, {1, 2, 4}, sigma);
  alpha_seen.push_back(test::observePoint(alpha, 101, alpha_only, sigma));
  alpha_seen.push_back(test::observePoint(alpha, 100, shared, sigma));
  const std::vector<comap::Observation<Scalar>> lost_seen = {
      test::observePoint(lost, 3, squareCorner<Scalar>(3), sigma), test::observePoint(lost, 103, lost_only, sigma),
      test::observePoint(lost, 100, shared, sigma)};
  REQUIRE(map.addRobot("alpha", alpha_seen));
  REQUIRE(map.addRobot("lost", lost_seen));

  SUBCASE("before solve() every robot is kRobotNotLocalized") {
    CHECK(test::errorOf(map.robotPose("alpha")) == comap::Error::kRobotNotLocalized);
    CHECK(test::errorOf(map.robotPose("lost")) == comap::Error::kRobotNotLocalized);
  }
  SUBCASE("after solve()") {
    comap::SharedMapOptions<Scalar> independent;
    independent.solver = comap::PoseSolver::kMaximumLikelihood;
    map.solve(independent);
    CHECK(test::errorOf(map.robotPose("lost")) == comap::Error::kTooFewLandmarks);
    const auto alpha_pose = map.robotPose("alpha");
    REQUIRE(alpha_pose);
    CHECK(test::near(alpha_pose->T_map_robot, alpha, tol));
    const auto& unknown = map.unknownLandmarks();
    REQUIRE(unknown.size() == 2);  // 103 was only seen by the lost robot
    CHECK(unknown[0].id == 100);
    CHECK(unknown[0].robots == std::vector<std::string>{"alpha"});
    CHECK(test::near(unknown[0].p_map, shared, tol));
    CHECK(unknown[1].id == 101);
    CHECK(test::near(unknown[1].p_map, alpha_only, tol));
    CHECK(findUnknown(map, 103) == nullptr);
  }
  SUBCASE("by default the map solves jointly: the shared mark 100 localizes the lost robot") {
    map.solve();
    CHECK(std::string(comap::toString(map.solverUsed())) == "joint");
    const auto lost_pose = map.robotPose("lost");
    REQUIRE(lost_pose);
    CHECK(test::near(lost_pose->T_map_robot, lost, Scalar(sizeof(Scalar) >= 8 ? 1e-8 : 1e-3)));
    const auto* only_lost = findUnknown(map, 103);
    REQUIRE(only_lost != nullptr);
    CHECK(test::near(only_lost->p_map, lost_only, Scalar(sizeof(Scalar) >= 8 ? 1e-8 : 1e-3)));
  }
}

TEST_CASE_TEMPLATE("SharedMap::robotPose, whereIs and whereIsRobot report each error", Scalar, float, double) {
  comap::SharedMap<Scalar> map;
  addSquare(map);
  const comap::Pose2<Scalar> alpha = alphaPose<Scalar>();
  REQUIRE(map.addRobot("alpha", observeCorners(alpha, {1, 2, 3}, Scalar(0.05))));
  REQUIRE(map.addRobot("lost", observeCorners(alpha, {1}, Scalar(0.05))));
  map.solve();
  REQUIRE(map.robotPose("alpha"));
  const comap::Vector2<Scalar> goal(Scalar(1), Scalar(1));

  SUBCASE("kUnknownRobot") {
    CHECK(test::errorOf(map.robotPose("nobody")) == comap::Error::kUnknownRobot);
    CHECK(test::errorOf(map.whereIs("nobody", goal)) == comap::Error::kUnknownRobot);
    CHECK(test::errorOf(map.whereIsRobot("nobody", "alpha")) == comap::Error::kUnknownRobot);
    CHECK(test::errorOf(map.whereIsRobot("alpha", "nobody")) == comap::Error::kUnknownRobot);
  }
  SUBCASE("kRobotNotLocalized") {
    CHECK(test::errorOf(map.whereIs("lost", goal)) == comap::Error::kRobotNotLocalized);
    CHECK(test::errorOf(map.whereIsRobot("lost", "alpha")) == comap::Error::kRobotNotLocalized);
    CHECK(test::errorOf(map.whereIsRobot("alpha", "lost")) == comap::Error::kRobotNotLocalized);
  }
  SUBCASE("kTooFewLandmarks: robotPose keeps the solver's own error") {
    CHECK(test::errorOf(map.robotPose("lost")) == comap::Error::kTooFewLandmarks);
  }
}

TEST_CASE_TEMPLATE("SharedMap::whereIs and whereIsRobot answer in the asking robot's frame", Scalar, float, double) {
  const Scalar tol = Scalar(10) * test::Tolerance<Scalar>::kPose;
  comap::SharedMap<Scalar> map;
  addSquare(map);
  const comap::Pose2<Scalar> alpha = alphaPose<Scalar>();  // (0.5, 0.5), facing +y
  const comap::Pose2<Scalar> beta = betaPose<Scalar>();    // (1.5, 0.5), facing -y
  REQUIRE(map.addRobot("alpha", observeCorners(alpha, {1, 2, 3, 4}, Scalar(0.05))));
  REQUIRE(map.addRobot("beta", observeCorners(beta, {1, 2, 3, 4}, Scalar(0.05))));
  map.solve();

  // Side by side, facing opposite ways: beta is 1 m east of alpha (alpha faces north): on alpha's
  // right; alpha is 1 m west of beta (beta faces south): on beta's right too.
  const auto beta_from_alpha = map.whereIsRobot("alpha", "beta");
  REQUIRE(beta_from_alpha);
  CHECK(test::near(beta_from_alpha->p_robot, comap::Vector2<Scalar>(Scalar(0), Scalar(-1)), tol));
  CHECK(test::near(beta_from_alpha->map_offset, comap::Vector2<Scalar>(Scalar(1), Scalar(0)), tol));
  CHECK(beta_from_alpha->distance == doctest::Approx(1.0).epsilon(1e-4));
  CHECK(beta_from_alpha->bearing == doctest::Approx(-comap::pi<double> / 2).epsilon(1e-4));
  const auto alpha_from_beta = map.whereIsRobot("beta", "alpha");
  REQUIRE(alpha_from_beta);
  CHECK(test::near(alpha_from_beta->p_robot, comap::Vector2<Scalar>(Scalar(0), Scalar(-1)), tol));
  CHECK(test::near(alpha_from_beta->map_offset, comap::Vector2<Scalar>(Scalar(-1), Scalar(0)), tol));

  // Landmark 3 at (2, 2) from beta at (1.5, 0.5) facing south: 1.5 behind, 0.5 to the left.
  const auto corner = map.whereIs("beta", squareCorner<Scalar>(3));
  REQUIRE(corner);
  CHECK(test::near(corner->p_robot, comap::Vector2<Scalar>(Scalar(-1.5), Scalar(0.5)), tol));
}
}

namespace {

/// Robots r0..r(n-1), each at one of alphaPose/betaPose, seeing all four corners and unknown
/// landmark 9 at @p truth, except that robots in @p misplaced see it 0.5 m off.
template <typename Scalar>
comap::SharedMap<Scalar> mapOfLandmark9(int robots, const std::vector<int>& misplaced, Scalar sigma) {
  comap::SharedMap<Scalar> map;
  addSquare(map);
  const comap::Vector2<Scalar> truth(Scalar(1), Scalar(1.5));
  for (int r = 0; r < robots; ++r) {
    const comap::Pose2<Scalar> pose = r % 2 == 0 ? alphaPose<Scalar>() : betaPose<Scalar>();
    auto observations = observeCorners<Scalar>(pose, {1, 2, 3, 4}, sigma);
    const bool off = std::find(misplaced.begin(), misplaced.end(), r) != misplaced.end();
    const comap::Vector2<Scalar> seen = truth + (off ? comap::Vector2<Scalar>(Scalar(0.5), Scalar(0)) : comap::Vector2<Scalar>::Zero());
    observations.push_back(test::observePoint(pose, 9, seen, sigma));
    REQUIRE(map.addRobot("r" + std::to_string(r), observations));
  }
  return map;
}

}  // namespace

TEST_CASE_TEMPLATE("a majority of agreeing placements is fused and the odd one listed as an outlier", Scalar, float, double) {
  auto map = mapOfLandmark9<Scalar>(5, {3}, Scalar(0.01));
  const Scalar tol = Scalar(sizeof(Scalar) >= 8 ? 1e-6 : 1e-3);
  for (const auto solver : {comap::PoseSolver::kMaximumLikelihood, comap::PoseSolver::kJoint}) {
    CAPTURE(std::string(comap::toString(solver)));
    comap::SharedMapOptions<Scalar> options;
    options.solver = solver;
    map.solve(options);
    const auto* landmark = findUnknown(map, 9);
    REQUIRE(landmark != nullptr);
    CHECK_FALSE(landmark->conflict);
    REQUIRE(landmark->outliers.size() == 1);
    CHECK(landmark->outliers[0] == 3);
    CHECK(test::near(landmark->p_map, comap::Vector2<Scalar>(Scalar(1), Scalar(1.5)), tol));
    // Fused from 4 placements: below each one's covariance.
    CHECK(landmark->covariance.trace() < landmark->placements[0].covariance.trace());
    // The misread left out, robot r3's pose is as exact as the others'.
    REQUIRE(map.robotPose("r3"));
    CHECK(test::near(map.robotPose("r3")->T_map_robot, betaPose<Scalar>(), tol));
  }
}

TEST_CASE_TEMPLATE("two placements that disagree stay a conflict with the most certain kept", Scalar, float, double) {
  auto map = mapOfLandmark9<Scalar>(2, {1}, Scalar(0.01));
  CHECK(map.sharesInformation());
  map.solve();
  CHECK(std::string(comap::toString(map.solverUsed())) == "joint");
  const auto* landmark = findUnknown(map, 9);
  REQUIRE(landmark != nullptr);
  CHECK(landmark->conflict);
  CHECK(landmark->outliers.empty());
  const auto& placements = landmark->placements;
  const auto& kept = placements[0].covariance.trace() < placements[1].covariance.trace() ? placements[0] : placements[1];
  CHECK(test::near(landmark->p_map, kept.p_map, Scalar(0)));
}

TEST_CASE_TEMPLATE("heading jitter widens the pose heading only, not the placements", Scalar, float, double) {
  auto map = mapOfLandmark9<Scalar>(1, {}, Scalar(0.02));
  map.solve();
  const auto plain = *map.robotPose("r0");
  const auto plain_placement = findUnknown(map, 9)->placements[0];
  comap::SharedMapOptions<Scalar> options;
  options.heading_jitter_sigma = Scalar(0.1);
  map.solve(options);
  const auto jittered = *map.robotPose("r0");
  CHECK(jittered.cov_pose(2, 2) == doctest::Approx(plain.cov_pose(2, 2) + 0.01).epsilon(1e-4));
  CHECK(test::near(jittered.cov_pose.template topLeftCorner<2, 2>().eval(),
                   plain.cov_pose.template topLeftCorner<2, 2>().eval(), Scalar(0)));
  CHECK(test::near(findUnknown(map, 9)->placements[0].covariance, plain_placement.covariance, Scalar(0)));
}

TEST_CASE_TEMPLATE("scale_by_fit widens a pose whose observations disagree, and max_position_sigma refuses it",
                   Scalar, float, double) {
  comap::SharedMap<Scalar> map;
  addSquare(map);
  const auto pose = alphaPose<Scalar>();
  auto observations = observeCorners<Scalar>(pose, {1, 2, 3, 4}, Scalar(0.01));
  observations[0].p_robot.x() += Scalar(0.05);  // 5 sigma off: cost far above its 5 degrees of freedom
  REQUIRE(map.addRobot("r", observations));
  comap::SharedMapOptions<Scalar> options;
  map.solve(options);
  const auto plain = *map.robotPose("r");
  const Scalar factor = plain.cost / Scalar(5);
  REQUIRE(factor > Scalar(1));
  options.scale_by_fit = true;
  map.solve(options);
  const auto scaled = *map.robotPose("r");
  CHECK(test::near(scaled.cov_pose, (plain.cov_pose * factor).eval(), Scalar(sizeof(Scalar) >= 8 ? 1e-12 : 1e-6) * plain.cov_pose.norm() * factor));
  options.max_position_sigma = std::sqrt(scaled.cov_pose(0, 0) + scaled.cov_pose(1, 1)) * Scalar(0.99);
  map.solve(options);
  CHECK(test::errorOf(map.robotPose("r")) == comap::Error::kDegenerateGeometry);
  options.scale_by_fit = false;
  map.solve(options);
  CHECK(map.robotPose("r"));  // unscaled, the pose is within the limit
}

TEST_CASE_TEMPLATE("the joint solver localizes a robot through landmarks the others mapped", Scalar, float, double) {
  comap::SharedMap<Scalar> map;
  addSquare(map);
  const comap::Vector2<Scalar> mark_a(Scalar(1), Scalar(1.5)), mark_b(Scalar(1.5), Scalar(0.8));
  const auto alpha = alphaPose<Scalar>(), beta = betaPose<Scalar>();
  const comap::Pose2<Scalar> gamma{Scalar(1.2), Scalar(0.3), Scalar(0.4)};
  auto alpha_seen = observeCorners<Scalar>(alpha, {1, 2, 3}, Scalar(0.01));
  alpha_seen.push_back(test::observePoint(alpha, 20, mark_a, Scalar(0.01)));
  alpha_seen.push_back(test::observePoint(alpha, 21, mark_b, Scalar(0.01)));
  auto beta_seen = observeCorners<Scalar>(beta, {2, 3, 4}, Scalar(0.01));
  beta_seen.push_back(test::observePoint(beta, 20, mark_a, Scalar(0.01)));
  beta_seen.push_back(test::observePoint(beta, 21, mark_b, Scalar(0.01)));
  auto gamma_seen = observeCorners<Scalar>(gamma, {1}, Scalar(0.01));  // one known landmark only
  gamma_seen.push_back(test::observePoint(gamma, 20, mark_a, Scalar(0.01)));
  gamma_seen.push_back(test::observePoint(gamma, 21, mark_b, Scalar(0.01)));
  REQUIRE(map.addRobot("alpha", alpha_seen));
  REQUIRE(map.addRobot("beta", beta_seen));
  REQUIRE(map.addRobot("gamma", gamma_seen));
  comap::SharedMapOptions<Scalar> options;
  options.solver = comap::PoseSolver::kMaximumLikelihood;
  map.solve(options);
  CHECK(test::errorOf(map.robotPose("gamma")) == comap::Error::kTooFewLandmarks);
  options.solver = comap::PoseSolver::kJoint;
  map.solve(options);
  const Scalar tol = Scalar(sizeof(Scalar) >= 8 ? 1e-8 : 1e-3);
  REQUIRE(map.robotPose("gamma"));
  CHECK(test::near(map.robotPose("gamma")->T_map_robot, gamma, tol));
  CHECK(test::near(map.robotPose("alpha")->T_map_robot, alpha, tol));
  const auto* fused = findUnknown(map, 20);
  REQUIRE(fused != nullptr);
  CHECK(fused->robots.size() == 3);
  CHECK(test::near(fused->p_map, mark_a, tol));
  CHECK(fused->covariance.determinant() > Scalar(0));
  CHECK(test::errorOf(map.addSighting("alpha", "nobody", mark_a, comap::Matrix2<Scalar>::Identity())) ==
        comap::Error::kUnknownRobot);
  CHECK(test::errorOf(map.addSighting("alpha", "alpha", mark_a, comap::Matrix2<Scalar>::Identity())) ==
        comap::Error::kDuplicateId);
  CHECK(map.addSighting("gamma", "alpha", gamma.inverse() * alpha.translation(),
                        Scalar(1e-4) * comap::Matrix2<Scalar>::Identity()));
  REQUIRE(map.sightings().size() == 1);
  CHECK(map.sightings()[0].observer == 2);
  CHECK(map.sightings()[0].target == 0);
  map.solve(options);
  REQUIRE(map.robotPose("gamma"));
  CHECK(map.robotPose("gamma")->num_used == 4);  // known 1, marks 20, 21, and the sighting of alpha
  CHECK(test::near(map.robotPose("gamma")->T_map_robot, gamma, tol));
}

TEST_CASE("when the joint solve fails the default solves each robot alone, and kJoint says why") {
  comap::SharedMap<double> map;
  addSquare(map);
  std::mt19937 rng(8);
  std::normal_distribution<double> normal(0.0, 0.05);
  const comap::Vector2<double> mark(1.0, 1.5);
  for (const auto& [name, pose] : {std::pair<std::string, comap::Pose2<double>>{"alpha", alphaPose<double>()},
                                   std::pair<std::string, comap::Pose2<double>>{"beta", betaPose<double>()}}) {
    auto seen = observeCorners<double>(pose, {1, 2, 3}, 0.05);
    seen.push_back(test::observePoint(pose, 20, mark, 0.05));
    for (auto& observation : seen) observation.p_robot += comap::Vector2<double>(normal(rng), normal(rng));
    REQUIRE(map.addRobot(name, seen));
  }
  comap::SharedMapOptions<double> options;
  options.joint.max_iterations = 0;  // the joint solve cannot converge
  map.solve(options);
  CHECK(std::string(comap::toString(map.solverUsed())) == "ml");
  CHECK(map.robotPose("alpha"));
  REQUIRE(findUnknown(map, 20) != nullptr);
  options.solver = comap::PoseSolver::kJoint;
  map.solve(options);
  CHECK(test::errorOf(map.robotPose("alpha")) == comap::Error::kNoConvergence);
  CHECK(map.unknownLandmarks().empty());
  options.joint.max_iterations = 100;
  options.scale_by_fit = true;
  map.solve(options);
  REQUIRE(map.robotPose("beta"));
  const comap::Pose2<double> beta = betaPose<double>();
  const auto result = map.robotPose("beta");
  const auto& estimate = *result;
  const Eigen::Vector3d error(estimate.T_map_robot.x - beta.x, estimate.T_map_robot.y - beta.y,
                              comap::wrapAngle(estimate.T_map_robot.heading - beta.heading));
  CHECK(error.dot(estimate.cov_pose.inverse() * error) < 16.27);  // 3-dof chi-square, 99.9 %
  CHECK(estimate.num_used == 4);
}

TEST_CASE("a sighting alone makes the default solve joint") {
  comap::SharedMap<double> map;
  addSquare(map);
  const auto alpha = alphaPose<double>(), beta = betaPose<double>();
  REQUIRE(map.addRobot("alpha", observeCorners<double>(alpha, {1, 2, 3}, 0.01)));
  REQUIRE(map.addRobot("beta", observeCorners<double>(beta, {2, 3, 4}, 0.01)));
  CHECK_FALSE(map.sharesInformation());
  map.solve();
  CHECK(std::string(comap::toString(map.solverUsed())) == "ml");
  REQUIRE(map.addSighting("alpha", "beta", alpha.inverse() * beta.translation(), 1e-4 * comap::Matrix2<double>::Identity()));
  CHECK(map.sharesInformation());
  map.solve();
  CHECK(std::string(comap::toString(map.solverUsed())) == "joint");
  REQUIRE(map.robotPose("beta"));
  CHECK(test::near(map.robotPose("beta")->T_map_robot, beta, 1e-8));
}

TEST_CASE("fuzz finding: an observation covariance near the largest double gave a landmark an infinite covariance") {
  // fuzz_shared_map: the study's solver accepted a pose whose covariance reached 1e306; placing
  // mark 9 (covariance 1.8e308) from it overflowed. A placement that overflows is left out.
  comap::SharedMap<double> map;
  comap::Matrix2<double> surveyed;
  surveyed << 0.057904408313333988, 0.50765931140631437, 0.50765931140631437, 9.9412530614063144;
  REQUIRE(map.addKnownLandmark(2, {8.9411770971491933, 9.9999999999999998e-13}, surveyed));
  REQUIRE(map.addKnownLandmark(7, {9.9958813190460205, 2.644914211705327}));
  const auto observation = [](comap::LandmarkId id, double x, double y, double xx, double xy, double yy) {
    comap::Matrix2<double> covariance;
    covariance << xx, xy, xy, yy;
    return comap::Observation<double>{id, {x, y}, covariance};
  };
  const double tiny = 4.9406564584124654e-324;
  REQUIRE(map.addRobot("r0", {observation(2, 9.9999999999999998e-13, 9.9607843114063144, 9.9607843114063144,
                                          4.9607843114063144, 9.9607837200164795),
                              observation(7, 9.9796305084601045, tiny, 1.0000000000000001e+300, tiny, tiny),
                              observation(9, tiny, tiny, 1.7976931348623157e+308, 2.7450980385765433, 2.7994193276390433)}));
  comap::SharedMapOptions<double> options;
  options.solver = comap::PoseSolver::kStudyPairwise;
  map.solve(options);
  REQUIRE(map.robotPose("r0"));  // the pose itself is finite
  for (const auto& landmark : map.unknownLandmarks()) {
    CHECK(landmark.p_map.allFinite());
    CHECK(landmark.covariance.allFinite());
  }
}
