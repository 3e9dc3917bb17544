/// @file
/// Turning a fuzzer's bytes into values, and checking the library's contract on what comes back:
/// a failed check prints what broke and aborts, which libFuzzer reports as a finding.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/types.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

/// Abort with the condition and where, when @p condition is false.
#define COMAP_FUZZ_CHECK(condition)                                                         \
  do {                                                                                      \
    if (!(condition)) {                                                                     \
      std::fprintf(stderr, "%s:%d: contract broken: %s\n", __FILE__, __LINE__, #condition); \
      std::abort();                                                                         \
    }                                                                                       \
  } while (false)

namespace comap::fuzz {

/// The fuzzer's bytes, read front to back; past the end every read gives zeros.
class FuzzInput {
 public:
  FuzzInput(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  bool empty() const { return position_ >= size_; }
  std::uint8_t byte() { return position_ < size_ ? data_[position_++] : std::uint8_t(0); }
  std::int32_t int32() {
    std::uint32_t value = 0;
    for (int k = 0; k < 4; ++k) value = (value << 8) | byte();
    std::int32_t result;
    std::memcpy(&result, &value, sizeof result);
    return result;
  }
  /// A small count in [0, limit].
  std::size_t count(std::size_t limit) { return byte() % (limit + 1); }
  /// A double: most often a plain value in [-10, 10] m, sometimes one of the values that break
  /// code (NaN, infinities, huge, denormal, signed zeros), sometimes any 64 bits.
  double number() {
    const std::uint8_t kind = byte();
    if (kind < 160) return (static_cast<double>(int32()) / 2147483648.0) * 10.0;
    if (kind < 224) {
      static constexpr double kSpecial[] = {std::numeric_limits<double>::quiet_NaN(),
                                            std::numeric_limits<double>::infinity(),
                                            -std::numeric_limits<double>::infinity(),
                                            std::numeric_limits<double>::max(),
                                            -std::numeric_limits<double>::max(),
                                            std::numeric_limits<double>::denorm_min(),
                                            std::numeric_limits<double>::min(),
                                            0.0,
                                            -0.0,
                                            1e-300,
                                            1e300,
                                            1e-12,
                                            1e12,
                                            pi<double>,
                                            pi<double> / 2,
                                            1.0};
      return kSpecial[byte() % (sizeof kSpecial / sizeof kSpecial[0])];
    }
    std::uint64_t bits = 0;
    for (int k = 0; k < 8; ++k) bits = (bits << 8) | byte();
    double value;
    std::memcpy(&value, &bits, sizeof value);
    return value;
  }
  /// A string of up to @p limit bytes.
  std::string text(std::size_t limit) {
    std::string value(count(limit), '\0');
    for (char& c : value) c = static_cast<char>(byte());
    return value;
  }
  /// The bytes not read yet.
  std::string rest() {
    const std::size_t from = position_ < size_ ? position_ : size_;
    position_ = size_;
    return std::string(reinterpret_cast<const char*>(data_ + from), size_ - from);
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t position_ = 0;
};

/// A 2x2 covariance from three numbers: [a b; b c] (anything, valid or not).
template <typename Scalar> Matrix2<Scalar> covarianceFrom(FuzzInput& in) {
  const double a = in.number(), b = in.number(), c = in.number();
  Matrix2<Scalar> covariance;
  covariance << Scalar(a), Scalar(b), Scalar(b), Scalar(c);
  return covariance;
}

/// True when @p m is finite, symmetric and positive semi-definite (to rounding relative to its size).
template <typename Derived> bool isCovariance(const Eigen::MatrixBase<Derived>& m) {
  using Scalar = typename Derived::Scalar;
  if (!m.allFinite()) return false;
  const Scalar scale = m.cwiseAbs().maxCoeff();
  if (scale == Scalar(0)) return true;
  const Scalar tolerance = Scalar(64) * std::numeric_limits<Scalar>::epsilon() * scale;
  if (!((m - m.transpose()).cwiseAbs().maxCoeff() <= tolerance)) return false;
  using Matrix = Eigen::Matrix<Scalar, Derived::RowsAtCompileTime, Derived::ColsAtCompileTime>;
  const Matrix symmetric = m * Scalar(0.5) + m.transpose() * Scalar(0.5);  // no overflow near the largest float
  const Eigen::SelfAdjointEigenSolver<Matrix> eigen(symmetric, Eigen::EigenvaluesOnly);
  return eigen.info() == Eigen::Success && eigen.eigenvalues().minCoeff() >= -tolerance;
}

/// True when @p a and @p b have one size and same(a[k], b[k]) holds for every k.
template <typename Records, typename Same> bool allSame(const Records& a, const Records& b, const Same& same) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (!same(a[k], b[k])) return false;
  }
  return true;
}

/// True when @p heading is finite and wrapped to (-pi, pi] (a rounding's worth of slack).
template <typename Scalar> bool isWrappedHeading(Scalar heading) {
  const Scalar slack = Scalar(8) * std::numeric_limits<Scalar>::epsilon();
  return std::isfinite(heading) && heading > -pi<Scalar> - slack && heading <= pi<Scalar> + slack;
}

}  // namespace comap::fuzz
