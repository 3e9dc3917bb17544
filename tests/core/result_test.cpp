#include <comap/core/result.hpp>
#include <comap/core/types.hpp>

#include "support/error_checks.hpp"

#include <doctest/doctest.h>

#include <cstring>
#include <iterator>
#include <memory>
#include <set>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace {

/// Every enumerator of comap::Error, in declaration order. Update with the enum.
constexpr comap::Error kAllErrors[] = {
    comap::Error::kNonFiniteInput,    comap::Error::kInvalidSize,         comap::Error::kAngleOutOfRange,
    comap::Error::kInvalidDistance,   comap::Error::kInvalidCovariance,   comap::Error::kInvalidTransform,
    comap::Error::kTooFewLandmarks,   comap::Error::kCoincidentLandmarks, comap::Error::kDegenerateGeometry,
    comap::Error::kNoConvergence,     comap::Error::kInconsistentObservations, comap::Error::kDuplicateId, comap::Error::kInvalidId,
    comap::Error::kEmptyInput,        comap::Error::kInvalidWeight,       comap::Error::kAmbiguousMean,
    comap::Error::kUnknownRobot,      comap::Error::kRobotNotLocalized,   comap::Error::kIoError,
    comap::Error::kMalformedInput,
    comap::Error::kInvalidGrid,
    comap::Error::kInvalidPolygon,
    comap::Error::kBearingOutOfRange,
    comap::Error::kTimeOrder,
    comap::Error::kTooOld,            comap::Error::kTooOblique,          comap::Error::kTooSmall,
    comap::Error::kNoRoute,
};

/// An error type other than comap::Error, as a parser's.
struct LineError {
  int line = 0;
};

comap::Result<int> halve(int value) {
  if (value % 2 != 0) return comap::Error::kInvalidWeight;
  return value / 2;
}

comap::Status requirePositive(double value) {
  if (!(value > 0.0)) return comap::Unexpected{comap::Error::kInvalidDistance};
  return {};
}

}  // namespace

static_assert(std::is_same_v<comap::Status, comap::Result<void, comap::Error>>);
static_assert(std::is_same_v<comap::Result<float>::value_type, float>);
static_assert(std::is_same_v<comap::Result<float>::error_type, comap::Error>);
static_assert(!std::is_convertible_v<comap::Result<float>, bool>, "operator bool must be explicit");
static_assert(!std::is_convertible_v<comap::Status, bool>, "operator bool must be explicit");
static_assert(comap::toString(comap::Error::kIoError)[0] != '\0', "toString is usable in constant expressions");

TEST_SUITE("result") {
TEST_CASE_TEMPLATE("Result<Scalar> holding a value", Scalar, float, double) {
  comap::Result<Scalar> result = Scalar(1.5);
  CHECK(result.has_value());
  CHECK(static_cast<bool>(result));
  CHECK(result.value() == Scalar(1.5));
  CHECK(*result == Scalar(1.5));
  CHECK(result.value_or(Scalar(-1)) == Scalar(1.5));
  result.value() = Scalar(2.5);  // mutable access
  CHECK(*result == Scalar(2.5));
  *result = Scalar(3.5);
  CHECK(result.value() == Scalar(3.5));
  const comap::Result<Scalar>& as_const = result;
  CHECK(as_const.value() == Scalar(3.5));
  CHECK(*as_const == Scalar(3.5));
}

TEST_CASE_TEMPLATE("Result<Scalar> holding an error", Scalar, float, double) {
  SUBCASE("from an Error") {
    const comap::Result<Scalar> result = comap::Error::kEmptyInput;
    CHECK_FALSE(result.has_value());
    CHECK_FALSE(static_cast<bool>(result));
    CHECK(comap::test::errorOf(result) == comap::Error::kEmptyInput);
    CHECK(result.value_or(Scalar(-1)) == Scalar(-1));
    CHECK(result.value_or(7) == Scalar(7));  // the fallback converts to Scalar
  }
  SUBCASE("from Unexpected") {
    const comap::Result<Scalar> result = comap::Unexpected{comap::Error::kIoError};
    CHECK_FALSE(result);
    CHECK(comap::test::errorOf(result) == comap::Error::kIoError);
  }
}

TEST_CASE_TEMPLATE("Result of an Eigen vector: operator-> and value_or", Scalar, float, double) {
  using Vector = comap::Vector2<Scalar>;
  comap::Result<Vector> result = Vector(Scalar(1), Scalar(2));
  REQUIRE(result);
  CHECK(result->x() == Scalar(1));
  CHECK(result->y() == Scalar(2));
  result->x() = Scalar(4);
  CHECK(result.value() == Vector(Scalar(4), Scalar(2)));
  const comap::Result<Vector> failed = comap::Error::kNonFiniteInput;
  CHECK(failed.value_or(Vector::Zero()) == Vector::Zero());
  CHECK(result.value_or(Vector::Zero()) == Vector(Scalar(4), Scalar(2)));
}

TEST_CASE("Result of a move-only type and of a string") {
  comap::Result<std::unique_ptr<int>> owner = std::make_unique<int>(42);
  REQUIRE(owner);
  CHECK(**owner == 42);
  const std::unique_ptr<int> taken = std::move(owner).value();
  REQUIRE(taken != nullptr);
  CHECK(*taken == 42);

  comap::Result<std::string> text = std::string("naomark");
  REQUIRE(text);
  CHECK(text->size() == 7);
  CHECK(text.value_or("none") == "naomark");
  const comap::Result<std::string> missing = comap::Error::kUnknownRobot;
  CHECK(missing.value_or("none") == "none");
  std::string moved = *std::move(text);
  CHECK(moved == "naomark");
}

TEST_CASE("Result with a custom error type") {
  const comap::Result<int, LineError> good = 3;
  const comap::Result<int, LineError> bad = LineError{12};
  const comap::Result<int, LineError> unexpected = comap::Unexpected<LineError>{LineError{7}};
  REQUIRE(good);
  CHECK(*good == 3);
  REQUIRE_FALSE(bad);
  CHECK(bad.error().line == 12);
  REQUIRE_FALSE(unexpected);
  CHECK(unexpected.error().line == 7);
  CHECK(bad.value_or(-1) == -1);
}

TEST_CASE("Result returned from functions") {
  const auto even = halve(10);
  REQUIRE(even);
  CHECK(*even == 5);
  CHECK(comap::test::errorOf(halve(3)) == comap::Error::kInvalidWeight);
}

TEST_CASE("Status: success or an error") {
  SUBCASE("default-constructed is success") {
    const comap::Status status;
    CHECK(status.has_value());
    CHECK(static_cast<bool>(status));
    const comap::Status braces = {};
    CHECK(braces.has_value());
  }
  SUBCASE("from an Error") {
    const comap::Status status = comap::Error::kDuplicateId;
    CHECK_FALSE(status.has_value());
    CHECK_FALSE(status);
    CHECK(comap::test::errorOf(status) == comap::Error::kDuplicateId);
  }
  SUBCASE("from Unexpected, returned from a function") {
    CHECK(requirePositive(1.0).has_value());
    CHECK(comap::test::errorOf(requirePositive(-1.0)) == comap::Error::kInvalidDistance);
    CHECK(comap::test::errorOf(requirePositive(0.0)) == comap::Error::kInvalidDistance);
  }
  SUBCASE("errorOf distinguishes each error") {
    for (const comap::Error error : kAllErrors) {
      CAPTURE(static_cast<int>(error));
      const comap::Status status = error;
      CHECK(comap::test::errorOf(status) == error);
      for (const comap::Error other : kAllErrors) {
        if (other != error) CHECK_FALSE(comap::test::errorOf(status) == other);
      }
    }
  }
}

TEST_CASE("toString gives a distinct non-empty text for every Error") {
  std::set<std::string> texts;
  for (const comap::Error error : kAllErrors) {
    CAPTURE(static_cast<int>(error));
    const char* text = comap::toString(error);
    REQUIRE(text != nullptr);
    CHECK(std::strlen(text) > 0);
    CHECK(std::string(text) != "unknown error");
    texts.insert(text);
  }
  CHECK(texts.size() == std::size(kAllErrors));
  // The list is complete: the enumerators are 0 .. N-1 and the next value is not an Error.
  for (std::size_t i = 0; i < std::size(kAllErrors); ++i) CHECK(static_cast<std::size_t>(kAllErrors[i]) == i);
  CHECK(std::string(comap::toString(static_cast<comap::Error>(std::size(kAllErrors)))) == "unknown error");
}
}
