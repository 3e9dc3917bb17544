/// @file
/// The parsers' half of the contract: a failed parse says what is wrong, in which file and where.
#pragma once

#include "support/fuzz_input.hpp"

#include <comap/io/csv.hpp>

#include <string>

namespace comap::fuzz {

/// Checks that @p error names @p file, has a message, and is at a line >= 1 (0 only for an
/// empty input, which has no line) and a column >= 0.
inline void checkLocated(const io::ParseError& error, const std::string& file) {
  COMAP_FUZZ_CHECK(error.file == file);
  COMAP_FUZZ_CHECK(!error.message.empty());
  COMAP_FUZZ_CHECK(error.line >= 1 || error.error == Error::kEmptyInput);
  COMAP_FUZZ_CHECK(error.column >= 0);
}

}  // namespace comap::fuzz
