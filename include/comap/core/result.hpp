/// @file
/// Error codes and Result<T, E>: a value or the reason there is none (std::expected's names).
#pragma once

#include <cassert>
#include <type_traits>
#include <utility>
#include <optional>

/// Programmer-error check; compiled out under NDEBUG. Data-dependent failure is a Result.
#define COMAP_ASSERT(condition) assert(condition)

namespace comap {

/// Why an operation produced no value. Every enumerator is documented in the README's catalogue.
enum class Error {
  kNonFiniteInput,        ///< a NaN or infinite number among the inputs
  kInvalidSize,           ///< a physical size (mark diameter) that is zero or negative
  kAngleOutOfRange,       ///< an angular size outside (0, pi)
  kInvalidDistance,       ///< a distance that is zero or negative
  kInvalidCovariance,     ///< a covariance that is not symmetric positive definite
  kInvalidTransform,      ///< a 4x4 transform whose rotation is not orthonormal or last row not 0 0 0 1
  kTooFewLandmarks,       ///< fewer than the two known landmarks a 2-D pose needs (or one oriented one)
  kCoincidentLandmarks,   ///< known landmarks at one point (in the map or as seen by the robot)
  kDegenerateGeometry,    ///< a pose not determined in practice: landmarks nearly coincident for their noise
  kNoConvergence,         ///< an iterative solver used its iterations without converging
  kInconsistentObservations,  ///< observations that no single pose explains: they fail the chi-square fit test, or a misread id no majority resolves
  kDuplicateId,           ///< an id (landmark or robot name) given twice where it must be unique
  kInvalidId,             ///< landmark id 0, which NAOqi uses for "no mark"
  kEmptyInput,            ///< nothing to work on (no angles to average, no sweeps to fuse)
  kInvalidWeight,         ///< a weight that is negative or non-finite, weights all zero, or a count mismatch
  kAmbiguousMean,         ///< angles that cancel out (e.g. 0 and pi): no mean direction exists
  kUnknownRobot,          ///< a robot name the shared map does not hold
  kRobotNotLocalized,     ///< the robot is in the map but has no pose (see its own error)
  kIoError,               ///< a file could not be written or renamed into place
  kMalformedInput,        ///< input without the documented layout: a CSV row or an SDK value of the wrong shape
  kInvalidGrid,           ///< a grid with a non-positive cell size or a value count unlike columns x rows
  kInvalidPolygon,        ///< a polygon with fewer than 3 vertices, zero area, repeated vertices or self-intersections
  kBearingOutOfRange,     ///< a bearing outside [-pi, pi] rad: most likely given in degrees
  kTimeOrder,             ///< timestamps going backwards, or a time interval that is zero or negative
  kTooOld,                ///< a measurement older than an online estimator's window (its lag): already marginalized
  kTooOblique,            ///< a planar mark seen too far off its normal for its pose to be trusted
  kTooSmall,              ///< a mark too small in the image (an edge under the minimum pixels) to be trusted
  kNoRoute,               ///< no collision-free route: the start or goal within the clearance of a wall, or walled off
};

/// @return a short English description of @p error, naming the problem.
constexpr const char* toString(Error error) noexcept {
  switch (error) {
    case Error::kNonFiniteInput: return "non-finite input (NaN or Inf)";
    case Error::kInvalidSize: return "mark size must be positive";
    case Error::kAngleOutOfRange: return "angular size must lie in (0, pi)";
    case Error::kInvalidDistance: return "distance must be positive";
    case Error::kInvalidCovariance: return "covariance is not symmetric positive definite";
    case Error::kInvalidTransform: return "transform is not a rigid motion";
    case Error::kTooFewLandmarks: return "fewer than 2 known landmarks seen";
    case Error::kCoincidentLandmarks: return "known landmarks coincide";
    case Error::kDegenerateGeometry: return "pose not determined: known landmarks too close together for their noise";
    case Error::kNoConvergence: return "solver did not converge";
    case Error::kInconsistentObservations: return "observations inconsistent: no single pose explains them within their noise";
    case Error::kDuplicateId: return "duplicate id";
    case Error::kInvalidId: return "landmark id 0 means no mark";
    case Error::kEmptyInput: return "empty input";
    case Error::kInvalidWeight: return "weights must be finite, >= 0, not all zero, one per value";
    case Error::kAmbiguousMean: return "angles cancel out, no mean direction";
    case Error::kUnknownRobot: return "no robot of that name in the map";
    case Error::kRobotNotLocalized: return "robot is not localized";
    case Error::kIoError: return "file could not be written";
    case Error::kMalformedInput: return "input does not have the documented layout";
    case Error::kInvalidGrid: return "grid cell size must be positive and values must number columns x rows";
    case Error::kInvalidPolygon: return "polygon needs 3 or more distinct vertices, non-zero area and no self-intersection";
    case Error::kBearingOutOfRange: return "bearing outside [-pi, pi] rad (given in degrees? comap takes radians)";
    case Error::kTimeOrder: return "timestamps out of order, or a time interval that is not positive";
    case Error::kTooOld: return "measurement older than the estimator's lag: its time was already marginalized";
    case Error::kTooOblique: return "mark seen too obliquely to trust its pose";
    case Error::kTooSmall: return "mark too small in the image to trust";
    case Error::kNoRoute: return "no route keeps the clearance from the walls to the goal";
  }
  return "unknown error";
}

/// Tag to construct a failed Result, as std::unexpected.
template <typename E> struct Unexpected {
  E error;
};
template <typename E> Unexpected(E) -> Unexpected<E>;

/// A value of type T or an error of type E. value() and operator* assert on an error; never throw.
/// Held as std::optional<T> beside an E (E must be default-constructible): the same interface as a
/// std::variant<T, E> at a fraction of its compile cost, which every file using comap pays for
/// each Result type it meets (about 5 MB of GCC's memory each).
template <typename T, typename E = Error> class [[nodiscard]] Result {
 public:
  using value_type = T;
  using error_type = E;

  Result(const T& value) : value_(value) {}                                             // NOLINT
  Result(T&& value) : value_(std::move(value)) {}                                       // NOLINT
  Result(E error) : error_(std::move(error)) {}                                         // NOLINT
  Result(Unexpected<E> unexpected) : error_(std::move(unexpected.error)) {}            // NOLINT

  bool has_value() const noexcept { return value_.has_value(); }
  explicit operator bool() const noexcept { return has_value(); }

  const T& value() const& { COMAP_ASSERT(has_value()); return *value_; }
  T& value() & { COMAP_ASSERT(has_value()); return *value_; }
  T&& value() && { COMAP_ASSERT(has_value()); return std::move(*value_); }
  const E& error() const { COMAP_ASSERT(!has_value()); return error_; }

  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

  template <typename U> T value_or(U&& fallback) const& {
    return has_value() ? value() : static_cast<T>(std::forward<U>(fallback));
  }

 private:
  std::optional<T> value_;
  E error_{};
};

/// Success or an error, for operations that produce no value.
template <typename E> class [[nodiscard]] Result<void, E> {
 public:
  using value_type = void;
  using error_type = E;

  Result() = default;
  Result(E error) : error_(std::move(error)), failed_(true) {}                         // NOLINT
  Result(Unexpected<E> unexpected) : error_(std::move(unexpected.error)), failed_(true) {}  // NOLINT

  bool has_value() const noexcept { return !failed_; }
  explicit operator bool() const noexcept { return has_value(); }
  const E& error() const { COMAP_ASSERT(failed_); return error_; }

 private:
  E error_{};
  bool failed_ = false;
};

using Status = Result<void, Error>;

}  // namespace comap
