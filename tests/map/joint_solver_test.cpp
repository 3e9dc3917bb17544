#include <comap/map/joint_solver.hpp>

#include "support/checks.hpp"
#include "support/error_checks.hpp"
#include "support/map_fixtures.hpp"

#include <doctest/doctest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <cmath>
#include <limits>
#include <random>
#include <utility>
#include <vector>

namespace test = comap::test;
using comap::Vector2;

namespace {

/// Three robots: A sees known 1, 2 and unknown 10, 11; B sees known 3, 4 and unknown 10, 11;
/// C sees only known 1 and the unknown 10, 11 that A and B map, so alone it cannot be localized.
template <typename Scalar> struct ThreeRobots {
  std::vector<Vector2<Scalar>> known{{Scalar(0), Scalar(0)}, {Scalar(4), Scalar(0)}, {Scalar(4), Scalar(4)},
                                     {Scalar(0), Scalar(4)}};
  std::vector<Vector2<Scalar>> unknown{{Scalar(2), Scalar(1.5)}, {Scalar(2.5), Scalar(2.5)}};
  std::vector<comap::Pose2<Scalar>> poses{{Scalar(1), Scalar(1), Scalar(0.3)},
                                          {Scalar(3), Scalar(3), Scalar(-2.5)},
                                          {Scalar(1.5), Scalar(3), Scalar(-1.2)}};
  std::vector<std::vector<comap::LandmarkId>> seen{{1, 2, 10, 11}, {3, 4, 10, 11}, {1, 10, 11}};

  Vector2<Scalar> point(comap::LandmarkId id) const {
    return id >= 10 ? unknown[static_cast<std::size_t>(id - 10)] : known[static_cast<std::size_t>(id - 1)];
  }

  /// The problem with each observation perturbed by N(0, sigma^2 I) from @p rng (none if null).
  comap::JointProblem<Scalar> problem(Scalar sigma, std::mt19937* rng) const {
    comap::JointProblem<Scalar> joint;
    for (comap::LandmarkId id = 1; id <= 4; ++id) REQUIRE(joint.known.add(id, point(id)));
    std::normal_distribution<double> normal(0.0, 1.0);
    for (std::size_t r = 0; r < poses.size(); ++r) {
      std::vector<comap::Observation<Scalar>> observations;
      for (const comap::LandmarkId id : seen[r]) {
        auto observation = test::observePoint(poses[r], id, point(id), sigma);
        if (rng != nullptr) {
          observation.p_robot += sigma * Vector2<Scalar>(Scalar(normal(*rng)), Scalar(normal(*rng)));
        }
        observations.push_back(observation);
      }
      joint.observations.push_back(observations);
    }
    return joint;
  }
};

}  // namespace

TEST_SUITE("joint_solver") {

TEST_CASE_TEMPLATE("the joint solve recovers every robot and landmark exactly from noise-free data", Scalar, float, double) {
  const ThreeRobots<Scalar> scene;
  const auto solution = comap::solveJoint(scene.problem(Scalar(0.02), nullptr));
  REQUIRE(solution);
  const Scalar tol = Scalar(sizeof(Scalar) >= 8 ? 1e-9 : 2e-4);
  for (std::size_t r = 0; r < 3; ++r) {
    REQUIRE(solution->robots[r].pose);
    CHECK(test::near(*solution->robots[r].pose, scene.poses[r], tol));
    CHECK(solution->robots[r].component == 0);
    CHECK(solution->robots[r].covariance.determinant() > Scalar(0));
    CHECK(solution->robots[r].factors == static_cast<int>(scene.seen[r].size()));
    CHECK(solution->robots[r].cost <= Scalar(sizeof(Scalar) >= 8 ? 1e-12 : 1e-3));
  }
  REQUIRE(solution->landmarks.size() == 2);
  CHECK(solution->landmarks[0].id == 10);
  CHECK(solution->landmarks[0].determined);
  CHECK(test::near(solution->landmarks[1].p_map, scene.unknown[1], tol));
  CHECK(solution->components == 1);
}

TEST_CASE("robot C alone cannot be localized: one known landmark, marks nobody else maps") {
  ThreeRobots<double> scene;
  auto problem = scene.problem(0.02, nullptr);
  problem.observations.resize(3);
  problem.observations[0].clear();
  problem.observations[1].clear();  // A and B saw nothing: 10 and 11 stay unplaced
  const auto solution = comap::solveJoint(problem);
  REQUIRE(solution);
  CHECK(test::errorOf(solution->robots[2].pose) == comap::Error::kRobotNotLocalized);
  CHECK(solution->robots[2].component == -1);
  CHECK_FALSE(solution->landmarks[0].determined);
  CHECK(solution->components == 0);
}

TEST_CASE("the joint errors are within 15 percent of the Cramer-Rao bound of the full problem") {
  const ThreeRobots<double> scene;
  const double sigma = 0.03;
  // The bound: the marginal covariances at the truth (noise-free data: the estimate is the truth).
  const auto at_truth = comap::solveJoint(scene.problem(sigma, nullptr));
  REQUIRE(at_truth);
  std::mt19937 rng(20261213);
  const int trials = 2000;
  std::vector<double> squared(3, 0.0), heading_squared(3, 0.0);
  comap::JointOptions<double> options;
  options.marginals = comap::JointMarginals::kNone;
  for (int trial = 0; trial < trials; ++trial) {
    const auto solution = comap::solveJoint(scene.problem(sigma, &rng), options);
    REQUIRE(solution);
    for (std::size_t r = 0; r < 3; ++r) {
      REQUIRE(solution->robots[r].pose);
      squared[r] += (solution->robots[r].pose->translation() - scene.poses[r].translation()).squaredNorm();
      const double dh = comap::wrapAngle(solution->robots[r].pose->heading - scene.poses[r].heading);
      heading_squared[r] += dh * dh;
    }
  }
  for (std::size_t r = 0; r < 3; ++r) {
    const auto& bound = at_truth->robots[r].covariance;
    const double position_rmse = std::sqrt(squared[r] / trials);
    const double position_bound = std::sqrt(bound(0, 0) + bound(1, 1));
    const double heading_rmse = std::sqrt(heading_squared[r] / trials);
    const double heading_bound = std::sqrt(bound(2, 2));
    MESSAGE("robot " << r << ": position RMSE " << position_rmse << " m, bound " << position_bound << "; heading RMSE "
                     << heading_rmse << ", bound " << heading_bound);
    CHECK(position_rmse == doctest::Approx(position_bound).epsilon(0.15));
    CHECK(heading_rmse == doctest::Approx(heading_bound).epsilon(0.15));
  }
}

TEST_CASE("the marginals at the truth equal the inverse Fisher information of the full problem") {
  // The bound computed independently of the solver: a numerical Jacobian of every observation
  // (22 rows) by every variable (3 robots x 3, landmarks 10 and 11 x 2), J^T W J inverted.
  const ThreeRobots<double> scene;
  const double sigma = 0.03;
  const auto at_truth = comap::solveJoint(scene.problem(sigma, nullptr));
  REQUIRE(at_truth);
  Eigen::Matrix<double, 13, 1> truth;
  for (int r = 0; r < 3; ++r) truth.segment<3>(3 * r) << scene.poses[r].x, scene.poses[r].y, scene.poses[r].heading;
  truth.segment<2>(9) = scene.unknown[0];
  truth.segment<2>(11) = scene.unknown[1];
  const auto predict = [&](const Eigen::Matrix<double, 13, 1>& v) {
    Eigen::Matrix<double, 22, 1> out;
    int row = 0;
    for (int r = 0; r < 3; ++r) {
      const comap::Pose2<double> pose{v(3 * r), v(3 * r + 1), v(3 * r + 2)};
      for (const comap::LandmarkId id : scene.seen[static_cast<std::size_t>(r)]) {
        const Vector2<double> p = id >= 10 ? Vector2<double>(v.segment<2>(9 + 2 * (id - 10))) : scene.point(id);
        out.segment<2>(row) = pose.inverse() * p;
        row += 2;
      }
    }
    return out;
  };
  const auto jacobian = test::numericalJacobian<22, 13>(predict, truth);
  const Eigen::Matrix<double, 13, 13> bound = (jacobian.transpose() * jacobian / (sigma * sigma)).inverse();
  for (std::size_t r = 0; r < 3; ++r) {
    const int o = 3 * static_cast<int>(r);
    CHECK((at_truth->robots[r].covariance - bound.block<3, 3>(o, o)).norm() <= 1e-6 * bound.block<3, 3>(o, o).norm());
  }
  for (std::size_t j = 0; j < 2; ++j) {
    const int o = 9 + 2 * static_cast<int>(j);
    CHECK((at_truth->landmarks[j].covariance - bound.block<2, 2>(o, o)).norm() <= 1e-6 * bound.block<2, 2>(o, o).norm());
  }
}

TEST_CASE("only the marginals asked for are computed, and they equal the full ones") {
  const ThreeRobots<double> scene;
  const auto problem = scene.problem(0.02, nullptr);
  const auto all = comap::solveJoint(problem);
  comap::JointOptions<double> options;
  options.marginals = comap::JointMarginals::kRequested;
  options.marginal_robots = {2, 9};       // 9: no such robot, ignored
  options.marginal_landmarks = {11, 99};  // 99: no such landmark, ignored
  const auto some = comap::solveJoint(problem, options);
  REQUIRE(all);
  REQUIRE(some);
  CHECK(some->robots[0].covariance.isZero(0.0));
  CHECK(some->robots[1].covariance.isZero(0.0));
  CHECK(some->robots[2].covariance.isApprox(all->robots[2].covariance, 1e-12));
  CHECK(some->landmarks[0].covariance.isZero(0.0));
  CHECK(some->landmarks[1].covariance.isApprox(all->landmarks[1].covariance, 1e-12));
  options.marginals = comap::JointMarginals::kRobots;
  const auto robots = comap::solveJoint(problem, options);
  REQUIRE(robots);
  CHECK(robots->robots[0].covariance.isApprox(all->robots[0].covariance, 1e-12));
  CHECK(robots->landmarks[1].covariance.isZero(0.0));
}

TEST_CASE("robot-to-robot sightings localize a robot that sees one known landmark") {
  ThreeRobots<double> scene;
  auto problem = scene.problem(0.02, nullptr);
  problem.observations[2] = {test::observePoint(scene.poses[2], 1, scene.point(1), 0.02)};
  // C sees A: A's position in C's frame.
  problem.sightings.push_back({2, 0, scene.poses[2].inverse() * scene.poses[0].translation(), 0.0004 * comap::Matrix2<double>::Identity()});
  const auto solution = comap::solveJoint(problem);
  REQUIRE(solution);
  REQUIRE(solution->robots[2].pose);
  CHECK(test::near(*solution->robots[2].pose, scene.poses[2], 1e-8));
}

TEST_CASE("a robot sighted by a localized robot is localized from one known landmark") {
  ThreeRobots<double> scene;
  auto problem = scene.problem(0.02, nullptr);
  problem.observations[2] = {test::observePoint(scene.poses[2], 1, scene.point(1), 0.02)};
  // A sees C: C's position in A's frame; C sees nothing but known landmark 1.
  problem.sightings.push_back({0, 2, scene.poses[0].inverse() * scene.poses[2].translation(), 0.0004 * comap::Matrix2<double>::Identity()});
  const auto solution = comap::solveJoint(problem);
  REQUIRE(solution);
  CHECK(solution->converged);
  REQUIRE(solution->robots[2].pose);
  CHECK(test::near(*solution->robots[2].pose, scene.poses[2], 1e-8));
  CHECK(solution->robots[2].covariance.determinant() > 0.0);
  // With noise, the estimate stays within its own covariance (3-dof chi-square, 99.9 %).
  std::mt19937 rng(11);
  auto noisy = scene.problem(0.02, &rng);
  std::normal_distribution<double> normal(0.0, 0.02);
  noisy.observations[2] = {test::observePoint(scene.poses[2], 1, scene.point(1), 0.02)};
  noisy.observations[2][0].p_robot += Vector2<double>(normal(rng), normal(rng));
  noisy.sightings = problem.sightings;
  noisy.sightings[0].p_robot += Vector2<double>(normal(rng), normal(rng));
  const auto estimated = comap::solveJoint(noisy);
  REQUIRE(estimated);
  REQUIRE(estimated->robots[2].pose);
  const comap::Pose2<double>& pose = *estimated->robots[2].pose;
  const Eigen::Vector3d error(pose.x - scene.poses[2].x, pose.y - scene.poses[2].y,
                              comap::wrapAngle(pose.heading - scene.poses[2].heading));
  CHECK(error.dot(estimated->robots[2].covariance.inverse() * error) < 16.27);
}

TEST_CASE("a solve that runs out of iterations says it did not converge") {
  const ThreeRobots<double> scene;
  std::mt19937 rng(3);
  comap::JointOptions<double> options;
  options.max_iterations = 1;
  const auto stopped = comap::solveJoint(scene.problem(0.05, &rng), options);
  REQUIRE(stopped);
  CHECK_FALSE(stopped->converged);
  CHECK(stopped->iterations == 1);
  const auto finished = comap::solveJoint(scene.problem(0.05, &rng));
  REQUIRE(finished);
  CHECK(finished->converged);
  CHECK(finished->degrees_of_freedom == 2 * 11 - 13);  // 11 observations, 3 robots x 3 + 2 marks x 2
}

TEST_CASE("a misread is held down by the Huber loss") {
  ThreeRobots<double> scene;
  std::mt19937 rng(5);
  auto problem = scene.problem(0.02, &rng);
  // A fourth robot sees all four known marks and both unknown ones, and misreads mark 3: it
  // reports 3's id where it sees a point 1.5 m away.
  const comap::Pose2<double> pose{2.0, 0.8, 1.2};
  std::vector<comap::Observation<double>> observations;
  for (const comap::LandmarkId id : {1, 2, 3, 4, 10, 11}) observations.push_back(test::observePoint(pose, id, scene.point(id), 0.02));
  observations[2].p_robot += Vector2<double>(1.5, 0.0);
  problem.observations.push_back(observations);
  comap::JointOptions<double> plain;
  plain.huber_scale = std::numeric_limits<double>::infinity();
  const auto robust = comap::solveJoint(problem);
  const auto least_squares = comap::solveJoint(problem, plain);
  REQUIRE(robust);
  REQUIRE(least_squares);
  REQUIRE(robust->robots[3].pose);
  REQUIRE(least_squares->robots[3].pose);
  const auto error = [&](const comap::JointSolution<double>& s) {
    return (s.robots[3].pose->translation() - pose.translation()).norm();
  };
  MESSAGE("misreading robot's error: Huber " << error(*robust) << " m, least squares " << error(*least_squares) << " m");
  CHECK(error(*robust) < 0.5 * error(*least_squares));
}

TEST_CASE("solveJoint says what is wrong with its input") {
  ThreeRobots<double> scene;
  auto problem = scene.problem(0.02, nullptr);
  auto bad = problem;
  bad.observations[0][0].id = 0;
  CHECK(test::errorOf(comap::solveJoint(bad)) == comap::Error::kInvalidId);
  bad = problem;
  bad.observations[0][1].id = bad.observations[0][0].id;
  CHECK(test::errorOf(comap::solveJoint(bad)) == comap::Error::kDuplicateId);
  bad = problem;
  bad.observations[1][0].p_robot.x() = std::nan("");
  CHECK(test::errorOf(comap::solveJoint(bad)) == comap::Error::kNonFiniteInput);
  bad = problem;
  bad.sightings.push_back({0, 7, Vector2<double>::Zero(), comap::Matrix2<double>::Identity()});
  CHECK(test::errorOf(comap::solveJoint(bad)) == comap::Error::kInvalidSize);
  bad = problem;
  bad.sightings.push_back({0, 1, Vector2<double>::Zero(), comap::Matrix2<double>::Zero()});
  CHECK(test::errorOf(comap::solveJoint(bad)) == comap::Error::kInvalidCovariance);
  CHECK(comap::solveJoint(comap::JointProblem<double>{}));  // nothing to solve is not an error
}

}  // TEST_SUITE

namespace {

/// Finite and symmetric, with a Cholesky factorization (Eigen's, independent of comap's): positive definite.
template <typename Matrix> bool positiveDefinite(const Matrix& m) {
  if (!m.allFinite() || !m.isApprox(m.transpose())) return false;
  const Eigen::LLT<Matrix> llt(m);
  return llt.info() == Eigen::Success;
}

}  // namespace

// Found by fuzz/shared_map_fuzz.cpp: robot r1's observation of the unknown landmark 5 has the
// covariance [4.2e80 0.625; 0.625 0.0025], legal but with a condition number near 1e83. The
// joint information matrix then mixes 1e-81 with 400, and its sparse LDLT gave landmark 5 the
// marginal "covariance" diag(-1.2e13, -1.8e19). A marginal that is not positive definite now
// marks its variable as not determined (a landmark) or kDegenerateGeometry (a robot).
TEST_CASE_TEMPLATE("fuzz finding: an observation covariance of condition 1e83 gave a landmark a negative marginal variance", Scalar,
                   float, double) {
  using Observation = comap::Observation<Scalar>;
  const comap::Matrix2<Scalar> sigma5cm = comap::Matrix2<Scalar>::Identity() * Scalar(0.0025000004097819328);
  const double huge = sizeof(Scalar) >= 8 ? 4.1870419468279588e+80 : 1e30;  // float: as ill-conditioned as it can be
  comap::Matrix2<Scalar> ill;
  ill << Scalar(huge), Scalar(0.625), Scalar(0.625), Scalar(0.0025000004097819328);
  comap::JointProblem<Scalar> problem;
  REQUIRE(problem.known.add(1, Vector2<Scalar>(Scalar(0), Scalar(0))));
  REQUIRE(problem.known.add(2, Vector2<Scalar>(Scalar(0), Scalar(1.499999794177711))));
  REQUIRE(problem.known.add(4, Vector2<Scalar>(Scalar(1.2000000011175871), Scalar(0))));
  problem.observations.push_back(
      {Observation{1, {Scalar(0.74952196795493364), Scalar(-0.60059705283492804)}, sigma5cm},
       Observation{2, {Scalar(-0.75047755613923073), Scalar(-0.59940256644040346)}, sigma5cm},
       Observation{3, {Scalar(-0.74952196795493364), Scalar(0.60059705283492804)}, sigma5cm},
       Observation{7, {Scalar(0.50031837075948715), Scalar(0.39960171096026897)}, sigma5cm},
       Observation{5, {Scalar(-0.27322292327880859), Scalar(0.30019898433238268)}, ill}});
  comap::Matrix2<Scalar> sigma7 = sigma5cm;
  sigma7(1, 1) = Scalar(0.0025011925026774406);
  problem.observations.push_back({Observation{1, {Scalar(-0.04330719355493784), Scalar(-0.5367722874507308)}, sigma5cm},
                                  Observation{7, {Scalar(0.83814924117177725), Scalar(-0.0024179555475711823)}, sigma7},
                                  Observation{5, {Scalar(0.52097544074058533), Scalar(0.68453238811343908)}, sigma5cm}});
  const auto solution = comap::solveJoint(problem, comap::JointOptions<Scalar>{});
  if (!solution) {
    CHECK(test::errorOf(solution) == comap::Error::kNoConvergence);
    return;
  }
  for (const auto& robot : solution->robots) {
    if (!robot.pose) continue;
    CHECK(positiveDefinite(robot.covariance));
  }
  for (const auto& landmark : solution->landmarks) {
    if (!landmark.determined) continue;
    CHECK(landmark.p_map.allFinite());
    CHECK(positiveDefinite(landmark.covariance));
  }
}

TEST_CASE_TEMPLATE("fuzz finding: a mark 1.6e77 m away left its robot a heading variance of -5e-142", Scalar, float,
                   double) {
  // fuzz_shared_map: robot r0 saw unknown mark 6 at 1.6e77 m, alone. The mark's factor in the
  // system cancels exactly, but rounding left the terms of 1e156 behind, and r0's heading variance
  // came out -5.2e-142 instead of 3.5e-3, which made every mark it placed far too certain. A mark
  // that one robot alone sees is now placed from that robot after the solve: the robot's marginal
  // is the one without that mark (here float takes the fourth root of its largest value, 4.3e9 m).
  const comap::Pose2<Scalar> pose{Scalar(0.6), Scalar(0.75), Scalar(-1.57)};
  const Scalar sigma = Scalar(0.05);
  comap::JointProblem<Scalar> problem;
  const std::vector<std::pair<comap::LandmarkId, Vector2<Scalar>>> known = {
      {1, {Scalar(0), Scalar(0)}}, {2, {Scalar(0), Scalar(1.5)}}, {4, {Scalar(1.2), Scalar(0)}}};
  problem.observations.emplace_back();
  for (const auto& [id, p_map] : known) {
    REQUIRE(problem.known.add(id, p_map));
    problem.observations[0].push_back(test::observePoint(pose, id, p_map, sigma));
  }
  problem.observations[0].push_back(test::observePoint(pose, 7, Vector2<Scalar>(Scalar(1), Scalar(0.25)), sigma));
  const auto without_far = comap::solveJoint(problem, comap::JointOptions<Scalar>{});
  const Scalar far = std::sqrt(std::sqrt(std::numeric_limits<Scalar>::max()));
  problem.observations[0].push_back(comap::Observation<Scalar>::fromPoint(6, Vector2<Scalar>(far, Scalar(0.2359)), sigma));
  const auto with_far = comap::solveJoint(problem, comap::JointOptions<Scalar>{});
  REQUIRE(without_far);
  REQUIRE(with_far);
  REQUIRE(with_far->robots[0].pose);
  CHECK(test::near(with_far->robots[0].covariance, without_far->robots[0].covariance, Scalar(1e-6)));
  CHECK(with_far->robots[0].covariance(2, 2) > Scalar(1e-4));
  CHECK(with_far->robots[0].factors == 5);
  REQUIRE(with_far->landmarks.size() == 2);
  const auto& near_mark = with_far->landmarks[1];  // by id: 6, then 7
  REQUIRE(near_mark.determined);
  CHECK(test::near(near_mark.covariance, without_far->landmarks[0].covariance, Scalar(1e-6)));
  const auto& far_mark = with_far->landmarks[0];  // placed from the robot: R l + t
  const Vector2<Scalar> far_truth = pose * Vector2<Scalar>(far, Scalar(0.2359));
  CHECK(test::near(far_mark.p_map, far_truth, far * Scalar(1e-5)));
}
