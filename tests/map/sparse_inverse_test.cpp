#include <comap/map/sparse_inverse.hpp>

#include <doctest/doctest.h>

#include "support/error_checks.hpp"

#include <Eigen/Dense>

#include <random>
#include <vector>

TEST_SUITE("sparse inverse") {
TEST_CASE("SparseInverse matches the dense inverse on the factor's pattern: a chain of poses with a shared landmark") {
  // Information of 30 poses (3 each) tied in a chain and 2 landmarks (2 each) seen from many poses.
  const int poses = 30, n = poses * 3 + 4;
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(n, n);
  const auto add_factor = [&](const std::vector<int>& variables) {
    const int m = static_cast<int>(variables.size());
    Eigen::MatrixXd j(m + 1, m);
    for (int r = 0; r < m + 1; ++r) {
      for (int c = 0; c < m; ++c) j(r, c) = normal(rng);
    }
    const Eigen::MatrixXd h = j.transpose() * j;
    for (int r = 0; r < m; ++r) {
      for (int c = 0; c < m; ++c) dense(variables[static_cast<std::size_t>(r)], variables[static_cast<std::size_t>(c)]) += h(r, c);
    }
  };
  for (int k = 0; k < poses; ++k) {
    add_factor({3 * k, 3 * k + 1, 3 * k + 2});
    if (k + 1 < poses) add_factor({3 * k, 3 * k + 1, 3 * k + 2, 3 * k + 3, 3 * k + 4, 3 * k + 5});
    if (k % 4 == 0) add_factor({3 * k, 3 * k + 1, 3 * k + 2, 3 * poses, 3 * poses + 1});
    if (k % 7 == 3) add_factor({3 * k, 3 * k + 1, 3 * k + 2, 3 * poses + 2, 3 * poses + 3});
  }
  const Eigen::SparseMatrix<double> sparse = dense.sparseView();
  const auto computed = comap::sparseInverseOf(sparse);
  REQUIRE(computed);
  const comap::SparseInverse& inverse = *computed;
  const Eigen::MatrixXd truth = dense.inverse();
  double worst = 0.0;
  int compared = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (dense(i, j) == 0.0) continue;  // every pair H couples is in the pattern
      const double z = inverse(i, j);
      REQUIRE(std::isfinite(z));
      worst = std::max(worst, std::abs(z - truth(i, j)) / std::sqrt(truth(i, i) * truth(j, j)));
      ++compared;
    }
  }
  CHECK(compared > 3 * 9 * poses);
  CHECK(worst < 1e-10);
  const Eigen::Matrix3d block = inverse.block<3>(3 * 5, 3 * 6);
  CHECK((block - truth.block<3, 3>(15, 18)).norm() < 1e-10 * truth.block<3, 3>(15, 18).norm());
}

TEST_CASE("sparseInverseOf: an information matrix that is not positive definite is kDegenerateGeometry") {
  Eigen::MatrixXd dense = Eigen::MatrixXd::Identity(4, 4);
  dense(2, 2) = -1.0;
  CHECK(comap::test::errorOf(comap::sparseInverseOf(Eigen::SparseMatrix<double>(dense.sparseView()))) ==
        comap::Error::kDegenerateGeometry);
}
}
