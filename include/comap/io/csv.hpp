/// @file
/// A small CSV tokenizer for comap's readers: a header line, `#` comment lines, blank lines,
/// trimmed fields, RFC 4180 quotes, strict numbers; every error names file:line:column.
#pragma once

#include <comap/core/result.hpp>

#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <fstream>
#include <istream>
#include <string>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

namespace comap::io {

/// Why and where a text file did not parse. line and column are 1-based; 0 = not applicable.
struct ParseError {
  Error error = Error::kMalformedInput;  ///< the class of problem (kMalformedInput, kIoError, kDuplicateId, ...)
  std::string file;
  int line = 0;
  int column = 0;
  std::string message;
};

/// @brief "file:line:column: message" (":line" and ":column" left out when 0), as compilers print.
inline std::string toString(const ParseError& error) {
  std::string text = error.file;
  if (error.line > 0) text += ':' + std::to_string(error.line);
  if (error.line > 0 && error.column > 0) text += ':' + std::to_string(error.column);
  return text + ": " + error.message;
}

/// One field of a CSV line: its text (trimmed, unquoted) and the 1-based column of its first
/// character in the line (of the opening quote for a quoted field).
struct CsvField {
  std::string text;
  int column = 1;
};

/// One data line: where it came from and its fields.
struct CsvRow {
  std::string file;
  int line = 0;
  std::vector<CsvField> fields;

  std::size_t size() const { return fields.size(); }
  const std::string& operator[](std::size_t index) const { return fields[index].text; }
};

/// A parsed CSV file: the header line (when CsvOptions::has_header) and the data lines in order.
struct CsvTable {
  CsvRow header;
  std::vector<CsvRow> rows;
};

/// Options of readCsv().
struct CsvOptions {
  bool has_header = true;  ///< the first line that is neither blank nor a comment is the header
  char delimiter = ',';
  char comment = '#';      ///< a line whose first non-blank character is this is skipped
};

/// @brief A ParseError at field @p index of @p row (its column; past the end: the line's column 1).
inline ParseError fieldError(const CsvRow& row, std::size_t index, Error error, std::string message) {
  const int column = index < row.fields.size() ? row.fields[index].column : 1;
  return ParseError{error, row.file, row.line, column, std::move(message)};
}

namespace detail {
inline bool isBlank(char ch) { return ch == ' ' || ch == '\t'; }
}  // namespace detail

/// @brief Split one line (no line break) into fields: split at @p delimiter outside quotes, blanks
/// (space, tab) around a field trimmed; a field that starts with `"` runs to the closing quote,
/// `""` inside standing for one quote, and only blanks may follow it before the delimiter.
/// An empty line gives one empty field.
/// @return the row, or kMalformedInput for an unterminated quote or text after a closing quote
inline Result<CsvRow, ParseError> splitCsvLine(const std::string& line, const std::string& file, int line_number,
                                               char delimiter = ',') {
  CsvRow row;
  row.file = file;
  row.line = line_number;
  std::size_t i = 0;
  const std::size_t n = line.size();
  for (;;) {
    while (i < n && detail::isBlank(line[i])) ++i;
    CsvField field;
    field.column = static_cast<int>(i) + 1;
    if (i < n && line[i] == '"') {
      ++i;
      bool closed = false;
      while (i < n) {
        if (line[i] == '"') {
          if (i + 1 < n && line[i + 1] == '"') {
            field.text += '"';
            i += 2;
            continue;
          }
          ++i;
          closed = true;
          break;
        }
        field.text += line[i++];
      }
      if (!closed) return ParseError{Error::kMalformedInput, file, line_number, field.column, "unterminated quoted field"};
      while (i < n && detail::isBlank(line[i])) ++i;
      if (i < n && line[i] != delimiter) {
        return ParseError{Error::kMalformedInput, file, line_number, static_cast<int>(i) + 1,
                          "unexpected text after a closing quote"};
      }
    } else {
      const std::size_t start = i;
      while (i < n && line[i] != delimiter) ++i;
      std::size_t end = i;
      while (end > start && detail::isBlank(line[end - 1])) --end;
      field.text = line.substr(start, end - start);
    }
    row.fields.push_back(std::move(field));
    if (i >= n) break;
    ++i;  // the delimiter
  }
  return row;
}

/// @brief Read CSV text: lines split by splitCsvLine(); a trailing '\r' (CRLF files) and a UTF-8
/// byte-order mark on the first line are dropped; blank lines and comment lines are skipped (a
/// comment must start its line: `#` inside a field is data). @p file names the source in errors.
/// @return the table, kEmptyInput when a header is wanted and there is no line but comments and
/// blanks, or splitCsvLine's error
inline Result<CsvTable, ParseError> readCsv(std::istream& in, const std::string& file, const CsvOptions& options = {}) {
  CsvTable table;
  bool header_seen = !options.has_header;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line_number == 1 && line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.erase(0, 3);
    std::size_t first = 0;
    while (first < line.size() && detail::isBlank(line[first])) ++first;
    if (first == line.size() || line[first] == options.comment) continue;
    auto row = splitCsvLine(line, file, line_number, options.delimiter);
    if (!row) return row.error();
    if (!header_seen) {
      table.header = std::move(*row);
      header_seen = true;
    } else {
      table.rows.push_back(std::move(*row));
    }
  }
  if (!header_seen) return ParseError{Error::kEmptyInput, file, 0, 0, "no header line"};
  return table;
}

/// @brief readCsv() of the file at @p path (errors name it as given).
/// @return kIoError when it cannot be opened or read, else as readCsv()
inline Result<CsvTable, ParseError> readCsvFile(const std::string& path, const CsvOptions& options = {}) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return ParseError{Error::kIoError, path, 0, 0, "cannot open file for reading"};
  auto table = readCsv(file, path, options);
  if (file.bad()) return ParseError{Error::kIoError, path, 0, 0, "read error"};
  return table;
}

/// @brief Check that @p row has exactly @p count fields; @p what names the row kind in the message.
/// @return kMalformedInput at the first extra field, or at column 1 when fields are missing
inline Result<void, ParseError> expectFieldCount(const CsvRow& row, std::size_t count, const std::string& what) {
  if (row.size() == count) return {};
  const std::string message = what + " needs " + std::to_string(count) + " fields, found " + std::to_string(row.size());
  return fieldError(row, row.size() > count ? count : row.size(), Error::kMalformedInput, message);
}

/// @brief Field @p index of @p row as a finite floating-point number, parsed whole by
/// std::from_chars (locale-independent; one optional leading '+'; no hex, no spaces inside).
/// @param name what the field holds, for the message (e.g. "x")
/// @return kMalformedInput (missing, empty, not a number, trailing text, out of range) or
/// kNonFiniteInput (inf, nan) at the field's column
template <typename Scalar = double>
Result<Scalar, ParseError> parseNumberField(const CsvRow& row, std::size_t index, const std::string& name) {
  static_assert(std::is_floating_point_v<Scalar>, "comap: parseNumberField needs a floating-point type");
  if (index >= row.size()) return fieldError(row, index, Error::kMalformedInput, "missing field " + name);
  const std::string& text = row[index];
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (begin != end && *begin == '+') ++begin;
  Scalar value = Scalar(0);
  const auto [stop, status] = std::from_chars(begin, end, value);
  if (text.empty() || status == std::errc::invalid_argument || stop != end || (begin != text.data() && *begin == '-')) {
    return fieldError(row, index, Error::kMalformedInput, name + " is not a number: '" + text + "'");
  }
  if (status == std::errc::result_out_of_range) {
    return fieldError(row, index, Error::kMalformedInput, name + " is out of range: '" + text + "'");
  }
  if (!std::isfinite(value)) return fieldError(row, index, Error::kNonFiniteInput, name + " is not finite: '" + text + "'");
  return value;
}

/// @brief Field @p index of @p row as a decimal integer, parsed whole by std::from_chars (one
/// optional leading '+').
/// @return kMalformedInput (missing, empty, not an integer, trailing text, out of range)
inline Result<long long, ParseError> parseIntegerField(const CsvRow& row, std::size_t index, const std::string& name) {
  if (index >= row.size()) return fieldError(row, index, Error::kMalformedInput, "missing field " + name);
  const std::string& text = row[index];
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (begin != end && *begin == '+') ++begin;
  long long value = 0;
  const auto [stop, status] = std::from_chars(begin, end, value);
  if (text.empty() || status == std::errc::invalid_argument || stop != end || (begin != text.data() && *begin == '-')) {
    return fieldError(row, index, Error::kMalformedInput, name + " is not an integer: '" + text + "'");
  }
  if (status == std::errc::result_out_of_range) {
    return fieldError(row, index, Error::kMalformedInput, name + " is out of range: '" + text + "'");
  }
  return value;
}

/// @brief The shortest decimal text that reads back (std::from_chars) as exactly @p value
/// (std::to_chars, locale-independent), e.g. 1.11 -> "1.11", 1e-07 -> "1e-07".
template <typename Scalar> std::string shortestNumberText(Scalar value) {
  static_assert(std::is_floating_point_v<Scalar>, "comap: shortestNumberText needs a floating-point type");
  char buffer[64];
  const auto [stop, status] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  COMAP_ASSERT(status == std::errc());
  return std::string(buffer, stop);
}

/// @brief @p text as a field splitCsvLine() reads back unchanged: in quotes, with quotes doubled,
/// when it holds the delimiter ',', a quote or a line break (RFC 4180; splitCsvLine reads one line, so
/// such a field does not read back) or starts or ends with a blank; else as it is.
inline std::string quoteCsvField(const std::string& text) {
  const bool padded = !text.empty() && (detail::isBlank(text.front()) || detail::isBlank(text.back()));
  if (!padded && text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char ch : text) {
    if (ch == '"') quoted += '"';
    quoted += ch;
  }
  return quoted + '"';
}

}  // namespace comap::io
