// Every pose solver on correspondences decoded from the bytes (any floats, duplicate ids, zero,
// negative or huge covariances, coincident points): each returns an error, or a finite pose with
// its heading in (-pi, pi] and a finite, symmetric, positive semi-definite covariance.
#include "support/fuzz_input.hpp"

#include <comap/core/ml_pose_solver.hpp>
#include <comap/core/pose_solver.hpp>
#include <comap/core/robust_pose_solver.hpp>
#include <comap/core/study_pose_solver.hpp>

#include <vector>

#include <Eigen/Eigenvalues>

namespace {

template <typename Scalar>
void checkEstimate(const char* solver, const comap::Result<comap::PoseEstimate<Scalar>>& estimate) {
  if (!estimate) return;
  if (!comap::fuzz::isCovariance(estimate->cov_pose) || !comap::fuzz::isWrappedHeading(estimate->T_map_robot.heading)) {
    std::fprintf(stderr, "%s (%s): pose %g %g %g, covariance\n", solver, sizeof(Scalar) == 8 ? "double" : "float",
                 double(estimate->T_map_robot.x), double(estimate->T_map_robot.y), double(estimate->T_map_robot.heading));
    const comap::Matrix3<Scalar> c = estimate->cov_pose;
    std::fprintf(stderr, "  asymmetry %g, min eigenvalue %g\n", double((c - c.transpose()).cwiseAbs().maxCoeff()),
                 double(Eigen::SelfAdjointEigenSolver<comap::Matrix3<Scalar>>((c * Scalar(0.5) + c.transpose() * Scalar(0.5)).eval()).eigenvalues().minCoeff()));
    for (int r = 0; r < 3; ++r) {
      std::fprintf(stderr, "  %g %g %g\n", double(estimate->cov_pose(r, 0)), double(estimate->cov_pose(r, 1)),
                   double(estimate->cov_pose(r, 2)));
    }
  }
  const auto& pose = estimate->T_map_robot;
  COMAP_FUZZ_CHECK(std::isfinite(pose.x) && std::isfinite(pose.y));
  COMAP_FUZZ_CHECK(comap::fuzz::isWrappedHeading(pose.heading));
  COMAP_FUZZ_CHECK(comap::fuzz::isCovariance(estimate->cov_pose));
}

template <typename Scalar> void checkSolvers(comap::fuzz::FuzzInput in) {
  std::vector<comap::Correspondence<Scalar>> correspondences(in.count(9));
  for (auto& c : correspondences) {
    c.id = static_cast<comap::LandmarkId>(in.byte() % 6);
    c.p_robot = comap::Vector2<Scalar>(Scalar(in.number()), Scalar(in.number()));
    c.cov_robot = comap::fuzz::covarianceFrom<Scalar>(in);
    c.p_map = comap::Vector2<Scalar>(Scalar(in.number()), Scalar(in.number()));
    c.cov_map = in.byte() % 2 == 0 ? comap::Matrix2<Scalar>::Zero() : comap::fuzz::covarianceFrom<Scalar>(in);
  }
  checkEstimate("solvePose2", comap::solvePose2(correspondences));
  checkEstimate("solvePoseMaximumLikelihood", comap::solvePoseMaximumLikelihood(correspondences));
  checkEstimate("solvePoseRobust", comap::solvePoseRobust(correspondences));
  checkEstimate("solvePoseStudy", comap::solvePoseStudy(correspondences));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  checkSolvers<double>(comap::fuzz::FuzzInput(data, size));
  checkSolvers<float>(comap::fuzz::FuzzInput(data, size));
  return 0;
}
