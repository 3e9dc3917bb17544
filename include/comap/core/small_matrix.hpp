/// @file
/// Products and the Cholesky factorization of the small fixed-size matrices of every solver (2x2,
/// 2x3, 3x3, 2x5), by coefficient loops: Eigen's expression templates unroll each distinct product
/// into its own tree of instantiations, which with GCC costs about 15 MB of compiler memory and
/// 0.3 s each (Eigen's LLT of a 3x3: 118 MB, these loops: 4 MB), in every file that uses comap.
#pragma once

#include <comap/core/types.hpp>

#include <cmath>
#include <limits>

namespace comap {

/// @brief a b: (R x K) (K x C).
template <typename Scalar, int R, int K, int C>
Eigen::Matrix<Scalar, R, C> product(const Eigen::Matrix<Scalar, R, K>& a, const Eigen::Matrix<Scalar, K, C>& b) {
  Eigen::Matrix<Scalar, R, C> result;
  for (int i = 0; i < R; ++i) {
    for (int j = 0; j < C; ++j) {
      Scalar sum = Scalar(0);
      for (int k = 0; k < K; ++k) sum += a(i, k) * b(k, j);
      result(i, j) = sum;
    }
  }
  return result;
}

/// @brief a^T b: (K x R)^T (K x C).
template <typename Scalar, int R, int K, int C>
Eigen::Matrix<Scalar, R, C> transposeProduct(const Eigen::Matrix<Scalar, K, R>& a, const Eigen::Matrix<Scalar, K, C>& b) {
  Eigen::Matrix<Scalar, R, C> result;
  for (int i = 0; i < R; ++i) {
    for (int j = 0; j < C; ++j) {
      Scalar sum = Scalar(0);
      for (int k = 0; k < K; ++k) sum += a(k, i) * b(k, j);
      result(i, j) = sum;
    }
  }
  return result;
}

/// @brief a s a^T for a symmetric s (K x K), exactly symmetric: (R x K) (K x K) (K x R).
template <typename Scalar, int R, int K>
Eigen::Matrix<Scalar, R, R> congruence(const Eigen::Matrix<Scalar, R, K>& a, const Eigen::Matrix<Scalar, K, K>& s) {
  const Eigen::Matrix<Scalar, R, K> as = product(a, s);
  Eigen::Matrix<Scalar, R, R> result;
  for (int i = 0; i < R; ++i) {
    for (int j = 0; j <= i; ++j) {
      Scalar sum = Scalar(0);
      for (int k = 0; k < K; ++k) sum += as(i, k) * a(j, k);
      result(i, j) = sum;
      result(j, i) = sum;
    }
  }
  return result;
}

/// @brief a^T a: the Gram matrix of the columns of a (K x C), exactly symmetric.
template <typename Scalar, int K, int C> Eigen::Matrix<Scalar, C, C> gram(const Eigen::Matrix<Scalar, K, C>& a) {
  Eigen::Matrix<Scalar, C, C> result;
  for (int i = 0; i < C; ++i) {
    for (int j = 0; j <= i; ++j) {
      Scalar sum = Scalar(0);
      for (int k = 0; k < K; ++k) sum += a(k, i) * a(k, j);
      result(i, j) = sum;
      result(j, i) = sum;
    }
  }
  return result;
}

/// @brief The Cholesky factor of a small symmetric matrix, a = L L^T (Golub and Van Loan, "Matrix
/// Computations", 4th ed., Algorithm 4.2.1), reading the mean of a(i, j) and a(j, i).
/// @return false when a pivot is not above @p min_pivot (a is not positive definite to that margin)
template <typename Scalar, int N>
bool choleskyLower(const Eigen::Matrix<Scalar, N, N>& a, Scalar min_pivot, Eigen::Matrix<Scalar, N, N>& lower) {
  lower.setZero();
  for (int j = 0; j < N; ++j) {
    Scalar pivot = a(j, j);
    for (int k = 0; k < j; ++k) pivot -= lower(j, k) * lower(j, k);
    if (!(pivot > min_pivot)) return false;
    lower(j, j) = std::sqrt(pivot);
    for (int i = j + 1; i < N; ++i) {
      Scalar sum = Scalar(0.5) * (a(i, j) + a(j, i));
      for (int k = 0; k < j; ++k) sum -= lower(i, k) * lower(j, k);
      lower(i, j) = sum / lower(j, j);
    }
  }
  return true;
}

/// @brief L^-1 of a lower triangular @p lower with a positive diagonal, by forward substitution.
template <typename Scalar, int N> Eigen::Matrix<Scalar, N, N> lowerInverse(const Eigen::Matrix<Scalar, N, N>& lower) {
  Eigen::Matrix<Scalar, N, N> inverse = Eigen::Matrix<Scalar, N, N>::Zero();
  for (int i = 0; i < N; ++i) {
    inverse(i, i) = Scalar(1) / lower(i, i);
    for (int j = 0; j < i; ++j) {
      Scalar sum = Scalar(0);
      for (int k = j; k < i; ++k) sum -= lower(i, k) * inverse(k, j);
      inverse(i, j) = sum / lower(i, i);
    }
  }
  return inverse;
}

/// @brief The eigenvalues of a small symmetric matrix by the cyclic Jacobi method (Golub and Van
/// Loan, "Matrix Computations", 4th ed., Algorithm 8.5.3): sweeps of plane rotations, each zeroing
/// one off-diagonal entry with t = sign(zeta) / (|zeta| + sqrt(1 + zeta^2)), until the off-diagonal
/// part is below rounding of the diagonal (a few sweeps: convergence is quadratic), reading the
/// mean of a(i, j) and a(j, i). Accurate to rounding of the largest |eigenvalue|; unsorted.
template <typename Scalar, int N> Eigen::Matrix<Scalar, N, 1> symmetricEigenvalues(const Eigen::Matrix<Scalar, N, N>& a) {
  Eigen::Matrix<Scalar, N, N> m;
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) m(i, j) = Scalar(0.5) * (a(i, j) + a(j, i));
  }
  for (int sweep = 0; sweep < 32; ++sweep) {
    Scalar off = Scalar(0), diagonal = Scalar(0);
    for (int i = 0; i < N; ++i) {
      diagonal += m(i, i) * m(i, i);
      for (int j = i + 1; j < N; ++j) off += m(i, j) * m(i, j);
    }
    if (!(off > std::numeric_limits<Scalar>::epsilon() * std::numeric_limits<Scalar>::epsilon() * diagonal)) break;
    for (int p = 0; p < N; ++p) {
      for (int q = p + 1; q < N; ++q) {
        if (m(p, q) == Scalar(0)) continue;
        const Scalar zeta = (m(q, q) - m(p, p)) / (Scalar(2) * m(p, q));
        const Scalar t = (zeta >= Scalar(0) ? Scalar(1) : Scalar(-1)) / (std::abs(zeta) + std::hypot(Scalar(1), zeta));
        const Scalar c = Scalar(1) / std::hypot(Scalar(1), t);
        const Scalar s = t * c;
        for (int k = 0; k < N; ++k) {  // m <- J^T m J, J the rotation in the (p, q) plane
          const Scalar mkp = m(k, p), mkq = m(k, q);
          m(k, p) = c * mkp - s * mkq;
          m(k, q) = s * mkp + c * mkq;
        }
        for (int k = 0; k < N; ++k) {
          const Scalar mpk = m(p, k), mqk = m(q, k);
          m(p, k) = c * mpk - s * mqk;
          m(q, k) = s * mpk + c * mqk;
        }
      }
    }
  }
  Eigen::Matrix<Scalar, N, 1> eigenvalues;
  for (int i = 0; i < N; ++i) eigenvalues(i) = m(i, i);
  return eigenvalues;
}

}  // namespace comap
