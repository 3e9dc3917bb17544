#include <comap/io/csv.hpp>

#include "support/error_checks.hpp"

#include <doctest/doctest.h>

#include <sstream>
#include <string>

namespace test = comap::test;

namespace {

comap::io::CsvRow rowOf(const std::string& line) {
  auto row = comap::io::splitCsvLine(line, "t.csv", 7);
  REQUIRE(row);
  return *row;
}

}  // namespace

TEST_SUITE("io/csv") {
TEST_CASE("splitCsvLine trims fields and records their columns") {
  const auto row = rowOf("  Wall , 1.5,,\t2 ");
  REQUIRE(row.size() == 4);
  CHECK(row[0] == "Wall");
  CHECK(row.fields[0].column == 3);
  CHECK(row[1] == "1.5");
  CHECK(row.fields[1].column == 10);
  CHECK(row[2] == "");
  CHECK(row[3] == "2");
  CHECK(row.fields[3].column == 16);
  CHECK(row.line == 7);
  CHECK(row.file == "t.csv");
  CHECK(rowOf("").size() == 1);
}

TEST_CASE("splitCsvLine reads quoted fields with doubled quotes and delimiters inside") {
  const auto row = rowOf("Robot, \"blue, \"\"nao\"\" \" ,1");
  REQUIRE(row.size() == 3);
  CHECK(row[1] == "blue, \"nao\" ");
  CHECK(row.fields[1].column == 8);
  CHECK(row[2] == "1");
  SUBCASE("an unterminated quote is an error at the opening quote") {
    const auto bad = comap::io::splitCsvLine("a,\"open", "t.csv", 3);
    CHECK(test::errorOf(bad) == comap::Error::kMalformedInput);
    CHECK(comap::io::toString(bad.error()) == "t.csv:3:3: unterminated quoted field");
  }
  SUBCASE("text after a closing quote is an error where it starts") {
    const auto bad = comap::io::splitCsvLine("\"a\" b,c", "t.csv", 3);
    CHECK(test::errorOf(bad) == comap::Error::kMalformedInput);
    CHECK(bad.error().column == 5);
  }
  CHECK(rowOf(comap::io::quoteCsvField(" a,\"b\" "))[0] == " a,\"b\" ");
  CHECK(comap::io::quoteCsvField("bluenao") == "bluenao");
}

TEST_CASE("readCsv skips comments and blank lines and separates the header") {
  std::istringstream in("\xEF\xBB\xBF# a comment\r\n\r\nType,A\r\n  # indented comment\nx,1\n\n y , 2 \n");
  const auto table = comap::io::readCsv(in, "f.csv");
  REQUIRE(table);
  CHECK(table->header.line == 3);
  CHECK(table->header[0] == "Type");
  REQUIRE(table->rows.size() == 2);
  CHECK(table->rows[0].line == 5);
  CHECK(table->rows[1].line == 7);
  CHECK(table->rows[1][0] == "y");
  CHECK(table->rows[1][1] == "2");
  SUBCASE("without a header every line is data") {
    std::istringstream again("a,b\nc,d\n");
    const auto rows = comap::io::readCsv(again, "f.csv", comap::io::CsvOptions{false, ',', '#'});
    REQUIRE(rows);
    CHECK(rows->rows.size() == 2);
  }
  SUBCASE("only comments: no header") {
    std::istringstream empty("# nothing\n\n");
    const auto none = comap::io::readCsv(empty, "f.csv");
    CHECK(test::errorOf(none) == comap::Error::kEmptyInput);
    CHECK(comap::io::toString(none.error()) == "f.csv: no header line");
  }
  SUBCASE("a missing file is an I/O error") {
    const auto missing = comap::io::readCsvFile("no/such/dir/file.csv");
    CHECK(test::errorOf(missing) == comap::Error::kIoError);
    CHECK(missing.error().file == "no/such/dir/file.csv");
  }
}

TEST_CASE_TEMPLATE("parseNumberField accepts whole finite numbers only", Scalar, float, double) {
  const auto row = rowOf("1.25,-3e-2,+7,abc,1.5m,inf,nan,,1e999,--1,+-1, 0x10");
  CHECK(*comap::io::parseNumberField<Scalar>(row, 0, "x") == Scalar(1.25));
  CHECK(*comap::io::parseNumberField<Scalar>(row, 1, "x") == Scalar(-3e-2));
  CHECK(*comap::io::parseNumberField<Scalar>(row, 2, "x") == Scalar(7));
  for (const std::size_t index : {3u, 4u, 7u, 8u, 9u, 10u, 11u}) {
    CAPTURE(index);
    CHECK(test::errorOf(comap::io::parseNumberField<Scalar>(row, index, "x")) == comap::Error::kMalformedInput);
  }
  CHECK(test::errorOf(comap::io::parseNumberField<Scalar>(row, 5, "x")) == comap::Error::kNonFiniteInput);
  CHECK(test::errorOf(comap::io::parseNumberField<Scalar>(row, 6, "x")) == comap::Error::kNonFiniteInput);
  const auto bad = comap::io::parseNumberField<Scalar>(row, 4, "y");
  CHECK(comap::io::toString(bad.error()) == "t.csv:7:19: y is not a number: '1.5m'");
  const auto missing = comap::io::parseNumberField<Scalar>(row, 40, "heading");
  CHECK(comap::io::toString(missing.error()) == "t.csv:7:1: missing field heading");
}

TEST_CASE("parseIntegerField accepts whole decimal integers only") {
  const auto row = rowOf("68,+5,-4,6.5,12a,99999999999999999999999");
  CHECK(*comap::io::parseIntegerField(row, 0, "id") == 68);
  CHECK(*comap::io::parseIntegerField(row, 1, "id") == 5);
  CHECK(*comap::io::parseIntegerField(row, 2, "id") == -4);
  for (const std::size_t index : {3u, 4u, 5u}) {
    CAPTURE(index);
    CHECK(test::errorOf(comap::io::parseIntegerField(row, index, "id")) == comap::Error::kMalformedInput);
  }
}

TEST_CASE("expectFieldCount points at the first extra field or the line start") {
  const auto row = rowOf("Wall,1,2,3,4,5");
  CHECK(comap::io::expectFieldCount(row, 6, "Wall"));
  const auto extra = comap::io::expectFieldCount(row, 5, "Wall");
  CHECK(test::errorOf(extra) == comap::Error::kMalformedInput);
  CHECK(extra.error().column == 14);
  CHECK(extra.error().message == "Wall needs 5 fields, found 6");
  CHECK(comap::io::expectFieldCount(row, 8, "Wall").error().column == 1);
}

TEST_CASE_TEMPLATE("shortestNumberText reads back exactly", Scalar, float, double) {
  CHECK(comap::io::shortestNumberText(Scalar(1.11)) == "1.11");
  CHECK(comap::io::shortestNumberText(Scalar(-0.5)) == "-0.5");
  for (const Scalar value : {Scalar(0.1) / Scalar(3), Scalar(1.57), Scalar(-2.0e-7), Scalar(12345.678)}) {
    const auto row = rowOf(comap::io::shortestNumberText(value));
    CHECK(*comap::io::parseNumberField<Scalar>(row, 0, "x") == value);
  }
}
}
