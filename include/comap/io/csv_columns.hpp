/// @file
/// CsvColumns: a CSV header's column names matched (case-insensitively, in any order) to the names a reader knows.
#pragma once

#include <comap/core/result.hpp>
#include <comap/io/csv.hpp>

#include <cctype>
#include <cstddef>
#include <string>
#include <vector>

namespace comap::io {

/// Where each known column name sits in a header: position[k] is the field index of names[k], or
/// kAbsent when the header does not have that column.
struct CsvColumns {
  static constexpr std::size_t kAbsent = static_cast<std::size_t>(-1);

  std::vector<std::string> names;      ///< the names a reader knows, lower case, as given to findCsvColumns()
  std::vector<std::size_t> position;   ///< field index per name, or kAbsent
  std::size_t header_size = 0;         ///< fields in the header (so every row must have this many)

  /// @return the field index of column @p name, or kAbsent (also for a name not in names)
  std::size_t operator[](const std::string& name) const {
    for (std::size_t k = 0; k < names.size(); ++k) {
      if (names[k] == name) return position[k];
    }
    return kAbsent;
  }
  bool has(const std::string& name) const { return (*this)[name] != kAbsent; }
};

namespace detail {
inline std::string lowerCase(std::string text) {
  for (char& ch : text) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return text;
}

inline std::string joinNames(const std::vector<std::string>& names) {
  std::string text;
  for (std::size_t k = 0; k < names.size(); ++k) text += (k == 0 ? "" : ", ") + names[k];
  return text;
}
}  // namespace detail

/// @brief Match @p header's fields to @p known_names (lower case), ignoring ASCII case: `ID`, `Id`
/// and `id` are one column. Every header field must be one of the names, each at most once.
/// @return the positions, or a ParseError at the offending header field: kMalformedInput for an
/// unknown column name (the message lists the known ones) or a column given twice
inline Result<CsvColumns, ParseError> findCsvColumns(const CsvRow& header, const std::vector<std::string>& known_names) {
  CsvColumns columns;
  columns.names = known_names;
  columns.position.assign(known_names.size(), CsvColumns::kAbsent);
  columns.header_size = header.size();
  for (std::size_t field = 0; field < header.size(); ++field) {
    const std::string name = detail::lowerCase(header[field]);
    std::size_t k = 0;
    while (k < known_names.size() && known_names[k] != name) ++k;
    if (k == known_names.size()) {
      return fieldError(header, field, Error::kMalformedInput,
                        "unknown column '" + header[field] + "' (known columns: " + detail::joinNames(known_names) + ")");
    }
    if (columns.position[k] != CsvColumns::kAbsent) {
      return fieldError(header, field, Error::kMalformedInput, "column '" + header[field] + "' appears twice");
    }
    columns.position[k] = field;
  }
  return columns;
}

/// @brief Check that the header of @p columns has column @p name.
/// @return kMalformedInput at the header's line, column 1, naming the missing column and @p needed_for
inline Result<void, ParseError> requireCsvColumn(const CsvColumns& columns, const CsvRow& header, const std::string& name,
                                                 const std::string& needed_for) {
  if (columns.has(name)) return {};
  return ParseError{Error::kMalformedInput, header.file, header.line, 1,
                    "missing column '" + name + "' (" + needed_for + ")"};
}

}  // namespace comap::io
