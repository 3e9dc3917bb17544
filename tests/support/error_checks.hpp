/// @file
/// CHECK(test::errorOf(result) == comap::Error::kX): compares a Result's error (or its ParseError's
/// error) and prints it.
/// (doctest 2.4 cannot print `result.error() == Error::kX`: ADL finds comap::toString(Error), which
/// returns const char*, and doctest then adds two const char* together.)
#pragma once

#include <comap/core/result.hpp>

#include <ostream>
#include <string>

namespace comap::test {

/// A Result's outcome for comparison with an Error: equal only when the Result failed with it.
struct ErrorOf {
  bool has_value = true;
  Error error = Error::kNonFiniteInput;
};

/// The Error of an error value: itself, or the `error` member of a richer one (io::ParseError).
inline Error errorCode(Error error) { return error; }
template <typename E> auto errorCode(const E& error) -> decltype(Error(error.error)) { return error.error; }

template <typename R> ErrorOf errorOf(const R& result) {
  if (result) return ErrorOf{true, Error::kNonFiniteInput};
  return ErrorOf{false, errorCode(result.error())};
}

inline bool operator==(const ErrorOf& outcome, Error expected) {
  return !outcome.has_value && outcome.error == expected;
}

/// A failed Result's message through its error's toString (found by ADL: "file:line:column:
/// message" for an io::ParseError), or "" when it holds a value.
template <typename R> std::string messageOf(const R& result) {
  if (result) return std::string();
  return std::string(toString(result.error()));
}

inline std::ostream& operator<<(std::ostream& os, const ErrorOf& outcome) {
  return os << (outcome.has_value ? "a value (no error)" : toString(outcome.error));
}

}  // namespace comap::test
