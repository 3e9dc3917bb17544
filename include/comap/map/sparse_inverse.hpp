/// @file
/// SparseInverse: the entries of H^-1 on the sparsity pattern of H's Cholesky factor, from one
/// factorization (Takahashi, Fagan and Chen, 1973; Erisman and Tinney, CACM 18(3), 1975), so that
/// the marginal covariances of thousands of poses cost about as much as the factorization itself,
/// not one sparse solve per variable.
#pragma once

#include <comap/core/instantiation.hpp>
#include <comap/core/result.hpp>

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <type_traits>
#include <vector>

namespace comap {

/// The entries of Z = H^-1 wherever the factor L of P H P^T = L D L^T (Eigen's SimplicialLDLT) is
/// structurally non-zero, and on the diagonal. That pattern holds every pair of variables that
/// share a factor of H (a pose's own 3 x 3 block, two poses tied by odometry), so the marginal and
/// neighbouring cross-covariances are all there.
class SparseInverse {
 public:
  using Factorization = Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>>;

  /// @brief Takahashi's recursion, columns from last to first: for i > j in the pattern of column j,
  /// Z_ij = -sum_k L_kj Z_ik, and Z_jj = 1 / D_j - sum_k L_kj Z_kj (k over column j's pattern).
  /// @p ldlt must hold a successful factorization. Every Z_ik it needs is in the pattern (the rows
  /// of a column of L form a clique of the filled graph).
  explicit SparseInverse(const Factorization& ldlt) {
    const Eigen::SparseMatrix<double>& l = ldlt.matrixL().nestedExpression();
    const Eigen::VectorXd& d = ldlt.vectorD();
    const Eigen::Index n = l.cols();
    permutation_.resize(static_cast<std::size_t>(n));
    const auto& indices = ldlt.permutationP().indices();
    for (Eigen::Index i = 0; i < n; ++i) permutation_[static_cast<std::size_t>(i)] = indices(i);
    // Copy the strictly lower pattern, rows ascending, column by column.
    starts_.assign(static_cast<std::size_t>(n) + 1, 0);
    diagonal_.assign(static_cast<std::size_t>(n), 0.0);
    std::vector<std::pair<int, double>> column;
    std::vector<double> factor_values;
    for (Eigen::Index j = 0; j < n; ++j) {
      column.clear();
      for (Eigen::SparseMatrix<double>::InnerIterator it(l, j); it; ++it) {
        if (it.row() > j) column.emplace_back(static_cast<int>(it.row()), it.value());
      }
      std::sort(column.begin(), column.end());
      for (const auto& [row, value] : column) {
        rows_.push_back(row);
        factor_values.push_back(value);
      }
      starts_[static_cast<std::size_t>(j) + 1] = rows_.size();
    }
    values_.assign(rows_.size(), 0.0);
    for (Eigen::Index jj = n; jj-- > 0;) {
      const std::size_t j = static_cast<std::size_t>(jj);
      const std::size_t begin = starts_[j], end = starts_[j + 1];
      // Z_ij for the rows i of column j (all > j), from the Z_ik already known (i, k > j).
      for (std::size_t a = begin; a < end; ++a) {
        const int i = rows_[a];
        double sum = 0.0;
        for (std::size_t b = begin; b < end; ++b) sum += factor_values[b] * at(i, rows_[b]);
        values_[a] = -sum;
      }
      double diagonal = 1.0 / d(jj);
      for (std::size_t a = begin; a < end; ++a) diagonal -= factor_values[a] * values_[a];
      diagonal_[j] = diagonal;
    }
  }

  /// @brief (H^-1)_{ij} for variables i, j of H (unpermuted); NaN when the pair is outside the
  /// pattern (not computed).
  double operator()(int i, int j) const {
    return at(permutation_[static_cast<std::size_t>(i)], permutation_[static_cast<std::size_t>(j)]);
  }

  /// @brief The N x N block of H^-1 at variables first_row.. and first_col.. (unpermuted).
  template <int N> Eigen::Matrix<double, N, N> block(int first_row, int first_col) const {
    Eigen::Matrix<double, N, N> result;
    for (int r = 0; r < N; ++r) {
      for (int c = 0; c < N; ++c) result(r, c) = (*this)(first_row + r, first_col + c);
    }
    return result;
  }

 private:
  /// Z at permuted indices (either order).
  double at(int i, int j) const {
    if (i == j) return diagonal_[static_cast<std::size_t>(i)];
    if (i < j) std::swap(i, j);
    const std::size_t column = static_cast<std::size_t>(j);
    const auto begin = rows_.begin() + static_cast<std::ptrdiff_t>(starts_[column]);
    const auto end = rows_.begin() + static_cast<std::ptrdiff_t>(starts_[column + 1]);
    const auto found = std::lower_bound(begin, end, i);
    if (found == end || *found != i) return std::nan("");
    return values_[static_cast<std::size_t>(found - rows_.begin())];
  }

  std::vector<int> permutation_;    ///< variable of H -> its index in P H P^T
  std::vector<std::size_t> starts_;  ///< column j's entries are [starts_[j], starts_[j + 1])
  std::vector<int> rows_;
  std::vector<double> values_;
  std::vector<double> diagonal_;
};

/// @brief SparseInverse of the symmetric positive definite @p information (its lower triangle is
/// read), by one SimplicialLDLT factorization with AMD ordering.
/// @return kDegenerateGeometry when the factorization fails or a pivot is not positive (H not
/// positive definite: LDL^T itself exists for indefinite matrices too)
template <typename Scalar> Result<SparseInverse> sparseInverseOf(const Eigen::SparseMatrix<Scalar>& information) {
  static_assert(std::is_same_v<Scalar, double>, "comap: SparseInverse works in double");
  SparseInverse::Factorization ldlt(information);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0.0)) return Error::kDegenerateGeometry;
  return SparseInverse(ldlt);
}

}  // namespace comap

#ifdef COMAP_MAP_INSTANCE
namespace comap {
// The factorization compiled once, optimized, where the instances are (a Debug caller would
// otherwise bring its own unoptimized copy of Eigen's factorization, which the linker may pick).
COMAP_MAP_INSTANCE Result<SparseInverse> sparseInverseOf(const Eigen::SparseMatrix<double>&);
}  // namespace comap
#endif
