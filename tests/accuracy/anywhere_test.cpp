// Every solver on the benchmark problem, in float and double, at the origin and kilometres from
// it: each must succeed and land within 5 sigma of the truth by its own covariance.
#include <comap/core/ml_pose_solver.hpp>
#include <comap/core/pose_solver.hpp>
#include <comap/core/robust_pose_solver.hpp>
#include <comap/core/study_pose_solver.hpp>
#include <comap/map/joint_solver.hpp>

#include <doctest/doctest.h>

#include "bench/support/problem.hpp"

#include <cmath>
#include <string>
#include <vector>

namespace {

using comap::Pose2;

const Pose2<double> kPlaces[] = {{0.0, 0.0, 0.7}, {1000.0, -2000.0, 0.7}, {7000.0, 7000.0, 0.7}};

/// The pose error in units of the covariance's own sigmas, the largest of x, y and heading.
template <typename Scalar>
double sigmasOff(const Pose2<Scalar>& estimate, const comap::Matrix3<Scalar>& covariance, const Pose2<double>& truth) {
  const double dx = static_cast<double>(estimate.x) - truth.x;
  const double dy = static_cast<double>(estimate.y) - truth.y;
  const double dh = comap::wrapAngle(static_cast<double>(estimate.heading) - truth.heading);
  return std::max({std::abs(dx) / std::sqrt(static_cast<double>(covariance(0, 0))),
                   std::abs(dy) / std::sqrt(static_cast<double>(covariance(1, 1))),
                   std::abs(dh) / std::sqrt(static_cast<double>(covariance(2, 2)))});
}

template <typename Scalar>
void checkEstimate(const comap::Result<comap::PoseEstimate<Scalar>>& estimate, const Pose2<double>& truth) {
  REQUIRE_MESSAGE(estimate, std::string(comap::toString(estimate.error())));
  CHECK(sigmasOff(estimate->T_map_robot, estimate->cov_pose, truth) <= 5.0);
}

/// Two robots: the benchmark robot, and a second one 1 m ahead and turned, seeing the same
/// landmarks without noise; every second landmark unknown, so the landmarks are variables too.
template <typename Scalar>
comap::JointProblem<Scalar> jointProblemOf(const std::vector<comap::Correspondence<Scalar>>& problem,
                                           const Pose2<double>& second) {
  comap::JointProblem<Scalar> joint;
  joint.observations.resize(2);
  for (const auto& c : problem) {
    if (c.id % 2 == 1) REQUIRE(joint.known.add(c.id, c.p_map));
    joint.observations[0].push_back({c.id, c.p_robot, c.cov_robot});
    const comap::Vector2<double> seen = second.inverse() * c.p_map.template cast<double>();
    joint.observations[1].push_back({c.id, seen.template cast<Scalar>(), c.cov_robot});
  }
  return joint;
}

}  // namespace

TEST_SUITE("anywhere") {
  TEST_CASE_TEMPLATE("every solver solves the benchmark problem at the origin and kilometres from it", Scalar, float,
                     double) {
    for (const Pose2<double>& truth : kPlaces) {
      for (const int n : {3, 10, 100}) {
        CAPTURE(truth.x);
        CAPTURE(truth.y);
        CAPTURE(n);
        const auto problem = comap::bench::makeProblem<Scalar>(n, 7, truth);
        const auto ml = comap::solvePoseMaximumLikelihood(problem);
        checkEstimate(ml, truth);
        CHECK(ml->iterations <= 6);  // Gauss-Newton from the closed form: a few steps, anywhere
        checkEstimate(comap::solvePoseRobust(problem), truth);
        checkEstimate(comap::solvePose2(problem), truth);
        checkEstimate(comap::solvePoseStudy(problem), truth);
        if (n >= 10) {
          const auto misread = comap::bench::makeMisreadProblem<Scalar>(n, 7, truth);
          const auto robust = comap::solvePoseRobust(misread);
          checkEstimate(robust, truth);
          CHECK(robust->rejected.size() == static_cast<std::size_t>(n / 10));
        }

        const Pose2<double> second{truth.x + std::cos(truth.heading), truth.y + std::sin(truth.heading), 1.2};
        const auto joint = comap::solveJoint(jointProblemOf(problem, second));
        REQUIRE_MESSAGE(joint, std::string(comap::toString(joint.error())));
        CHECK(joint->converged);
        REQUIRE(joint->robots.size() == 2);
        for (std::size_t r = 0; r < 2; ++r) {
          const auto& robot = joint->robots[r];
          REQUIRE_MESSAGE(robot.pose, std::string(comap::toString(robot.pose.error())));
          CHECK(sigmasOff(*robot.pose, robot.covariance, r == 0 ? truth : second) <= 5.0);
        }
        for (const auto& landmark : joint->landmarks) {
          REQUIRE(landmark.determined);
          const auto& c = problem[static_cast<std::size_t>(landmark.id - 1)];
          for (int axis = 0; axis < 2; ++axis) {
            const double off = static_cast<double>(landmark.p_map(axis)) - static_cast<double>(c.p_map(axis));
            CHECK(std::abs(off) <= 5.0 * std::sqrt(static_cast<double>(landmark.covariance(axis, axis))));
          }
        }
      }
    }
  }
}
