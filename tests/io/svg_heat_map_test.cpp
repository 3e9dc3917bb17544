#include <comap/io/svg_heat_map.hpp>

#include "support/error_checks.hpp"
#include "support/svg_parse.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

namespace io = comap::io;
namespace test = comap::test;

namespace {

/// @brief 3 columns x 2 rows of 0.5 m cells from (1, 2): row 0 holds 0, 1, NaN; row 1 holds 2, 3, 4.
template <typename Scalar> comap::Grid2<Scalar> smallGrid() {
  comap::Grid2<Scalar> grid;
  grid.min_corner = {Scalar(1), Scalar(2)};
  grid.cell_size = {Scalar(0.5), Scalar(0.5)};
  grid.columns = 3;
  grid.rows = 2;
  grid.values = {Scalar(0), Scalar(1), std::numeric_limits<Scalar>::quiet_NaN(), Scalar(2), Scalar(3), Scalar(4)};
  return grid;
}

io::HeatMapOptions fixedOptions() {
  io::HeatMapOptions options;
  options.pixels_per_metre = 100.0;
  options.margin_m = 0.0;
  return options;
}

}  // namespace

TEST_SUITE("io/svg_heat_map") {
TEST_CASE_TEMPLATE("cellCentre is the middle of the cell, row 0 lowest", Scalar, float, double) {
  const auto grid = smallGrid<Scalar>();
  CHECK(grid.cellCentre(0, 0).x() == doctest::Approx(1.25));
  CHECK(grid.cellCentre(0, 0).y() == doctest::Approx(2.25));
  CHECK(grid.cellCentre(2, 1).x() == doctest::Approx(2.25));
  CHECK(grid.cellCentre(2, 1).y() == doctest::Approx(2.75));
}

TEST_CASE_TEMPLATE("heatMapSvgString draws one coloured rectangle per cell, NaN grey", Scalar, float, double) {
  const auto svg = io::heatMapSvgString(smallGrid<Scalar>(), io::HeatMapOverlay<Scalar>{}, fixedOptions());
  REQUIRE(svg);
  CHECK(test::balancedTags(*svg));
  const auto elements = test::svgElements(*svg);
  CHECK(elements.front().name == "svg");
  CHECK(elements.front().get("viewBox") == "0 0 " + elements.front().get("width") + " " + elements.front().get("height"));
  const auto cells = test::ofClass(elements, "cell");
  REQUIRE(cells.size() == 6);
  // Bounds [1, 2.5] x [2, 3] (no margin): u = 46 + (x - 1) 100, v = 14 + (3 - y) 100.
  CHECK(cells[0].number("x") == doctest::Approx(46.0));
  CHECK(cells[0].number("y") == doctest::Approx(64.0));  // top of row 0 is y = 2.5
  CHECK(cells[0].number("width") == doctest::Approx(50.0));
  CHECK(cells[0].number("height") == doctest::Approx(50.0));
  CHECK(cells[5].number("x") == doctest::Approx(146.0));
  CHECK(cells[5].number("y") == doctest::Approx(14.0));
  // Colour range 0..4 from the values: 0 darkest, 2 in the middle, 4 brightest.
  CHECK(cells[0].get("fill") == "#440154");
  CHECK(cells[3].get("fill") == "#21908c");
  CHECK(cells[5].get("fill") == "#fde725");
  CHECK(cells[1].get("fill") == io::svgColour(io::viridisColour(0.25)));
  const auto missing = test::ofClass(elements, "missing");
  REQUIRE(missing.size() == 1);
  CHECK(missing[0].get("fill") == io::kHeatMapMissingColour);
  CHECK(missing[0].number("x") == doctest::Approx(146.0));
  CHECK(missing[0].number("y") == doctest::Approx(64.0));
  CHECK(test::ofClass(elements, "colour-bar").size() == 1);
  CHECK(test::ofClass(elements, "missing-swatch")[0].get("fill") == io::kHeatMapMissingColour);
  CHECK(svg->find("\"-0\"") == std::string::npos);
  CHECK(svg->find("nan") == std::string::npos);
}

TEST_CASE_TEMPLATE("a given colour range clamps the cells beyond it and says so", Scalar, float, double) {
  io::HeatMapOptions options = fixedOptions();
  options.colour_min = 1.0;
  options.colour_max = 2.0;
  options.value_decimals = 1;
  const auto svg = io::heatMapSvgString(smallGrid<Scalar>(), io::HeatMapOverlay<Scalar>{}, options);
  REQUIRE(svg);
  const auto cells = test::ofClass(test::svgElements(*svg), "cell");
  REQUIRE(cells.size() == 6);
  CHECK(cells[0].get("fill") == "#440154");  // 0 <= 1
  CHECK(cells[1].get("fill") == "#440154");  // 1
  CHECK(cells[4].get("fill") == "#fde725");  // 3 >= 2
  CHECK(svg->find(">top: &gt;= 2</text>") != std::string::npos);
  CHECK(svg->find(">bottom: &lt;= 1</text>") != std::string::npos);
}

TEST_CASE_TEMPLATE("one colour end set beyond the data collapses the range onto it", Scalar, float, double) {
  io::HeatMapOptions options = fixedOptions();
  options.colour_min = 10.0;  // above every value (0 to 4): every cell takes the one colour of a flat range
  const auto above = io::heatMapSvgString(smallGrid<Scalar>(), io::HeatMapOverlay<Scalar>{}, options);
  REQUIRE(above);
  const auto cells = test::ofClass(test::svgElements(*above), "cell");
  REQUIRE(cells.size() == 6);
  for (const auto& cell : cells) {
    if (cell.get("fill") != io::kHeatMapMissingColour) CHECK(cell.get("fill") == cells[0].get("fill"));
  }
  options.colour_min = std::numeric_limits<double>::quiet_NaN();
  options.colour_max = -1.0;  // below every value
  CHECK(io::heatMapSvgString(smallGrid<Scalar>(), io::HeatMapOverlay<Scalar>{}, options));
  options.colour_min = 2.0;  // both set, inverted: the caller's mistake, reported
  CHECK(test::errorOf(io::heatMapSvgString(smallGrid<Scalar>(), io::HeatMapOverlay<Scalar>{}, options)) ==
        comap::Error::kInvalidGrid);
}

TEST_CASE_TEMPLATE("the overlay draws walls, landmarks and robots over the cells", Scalar, float, double) {
  io::HeatMapOverlay<Scalar> overlay;
  overlay.walls = {{comap::Vector2<Scalar>(Scalar(1), Scalar(2)), comap::Vector2<Scalar>(Scalar(2.5), Scalar(2))}};
  overlay.known_landmarks = {{68, comap::Vector2<Scalar>(Scalar(1.5), Scalar(3))}, {119, comap::Vector2<Scalar>(Scalar(2), Scalar(3))}};
  overlay.robots = {{"bluenao", comap::Pose2<Scalar>{Scalar(1.5), Scalar(2.2), Scalar(1.57)}}};
  io::HeatMapOptions options = fixedOptions();
  options.missing_label = "not localizable";
  const auto svg = io::heatMapSvgString(smallGrid<Scalar>(), overlay, options);
  REQUIRE(svg);
  CHECK(test::balancedTags(*svg));
  const auto elements = test::svgElements(*svg);
  const auto known = test::ofClass(elements, "known-landmark");
  REQUIRE(known.size() == 2);
  CHECK(known[0].number("cx") == doctest::Approx(96.0));
  CHECK(known[0].number("cy") == doctest::Approx(14.0));
  CHECK(test::ofClass(elements, "wall").size() == 1);
  CHECK(test::ofClass(elements, "true-robot").size() == 1);
  CHECK(svg->find(">bluenao</text>") != std::string::npos);
  CHECK(svg->find(">119</text>") != std::string::npos);
  CHECK(svg->find(">not localizable</text>") != std::string::npos);
}

TEST_CASE_TEMPLATE("a grid of NaN only or of one value still draws", Scalar, float, double) {
  auto grid = smallGrid<Scalar>();
  SUBCASE("all NaN") {
    for (auto& value : grid.values) value = std::numeric_limits<Scalar>::quiet_NaN();
    const auto svg = io::heatMapSvgString(grid);
    REQUIRE(svg);
    CHECK(test::ofClass(test::svgElements(*svg), "missing").size() == 6);
  }
  SUBCASE("one value") {
    for (auto& value : grid.values) value = Scalar(0.25);
    const auto svg = io::heatMapSvgString(grid);
    REQUIRE(svg);
    const auto cells = test::ofClass(test::svgElements(*svg), "cell");
    REQUIRE(cells.size() == 6);
    CHECK(cells[0].get("fill") == "#21908c");
    CHECK(svg->find(">0.25</text>") != std::string::npos);
  }
}

TEST_CASE_TEMPLATE("bad grids and non-finite values are reported and nothing is written", Scalar, float, double) {
  auto grid = smallGrid<Scalar>();
  io::HeatMapOverlay<Scalar> overlay;
  comap::Error expected = comap::Error::kNonFiniteInput;
  SUBCASE("no columns") {
    grid.columns = 0;
    expected = comap::Error::kEmptyInput;
  }
  SUBCASE("too few values") {
    grid.values.pop_back();
    expected = comap::Error::kInvalidGrid;
  }
  SUBCASE("zero cell size") {
    grid.cell_size.y() = Scalar(0);
    expected = comap::Error::kInvalidGrid;
  }
  SUBCASE("NaN cell size") {
    grid.cell_size.x() = std::numeric_limits<Scalar>::quiet_NaN();
    expected = comap::Error::kInvalidGrid;
  }
  SUBCASE("infinite value") { grid.values[1] = std::numeric_limits<Scalar>::infinity(); }
  SUBCASE("non-finite corner") { grid.min_corner.x() = -std::numeric_limits<Scalar>::infinity(); }
  SUBCASE("non-finite wall") {
    overlay.walls = {{comap::Vector2<Scalar>::Zero(), comap::Vector2<Scalar>(std::numeric_limits<Scalar>::quiet_NaN(), Scalar(0))}};
  }
  SUBCASE("non-finite landmark") {
    overlay.known_landmarks = {{1, comap::Vector2<Scalar>(Scalar(0), std::numeric_limits<Scalar>::infinity())}};
  }
  SUBCASE("non-finite robot") {
    overlay.robots = {{"r", comap::Pose2<Scalar>{Scalar(0), Scalar(0), std::numeric_limits<Scalar>::quiet_NaN()}}};
  }
  CHECK(test::errorOf(io::heatMapSvgString(grid, overlay)) == expected);
  std::ostringstream stream;
  CHECK(test::errorOf(io::writeHeatMapSvg(grid, stream, overlay)) == expected);
  CHECK(stream.str().empty());
  const auto path = std::filesystem::temp_directory_path() /
                    ("comap_heat_map_test_" + std::to_string(std::random_device{}()) + ".svg");
  CHECK(test::errorOf(io::writeHeatMapSvgFile(grid, path.string(), overlay)) == expected);
  CHECK_FALSE(std::filesystem::exists(path));
}

TEST_CASE_TEMPLATE("writeHeatMapSvgFile writes the string whole", Scalar, float, double) {
  const auto grid = smallGrid<Scalar>();
  const auto path = std::filesystem::temp_directory_path() /
                    ("comap_heat_map_test_" + std::to_string(std::random_device{}()) + ".svg");
  REQUIRE(io::writeHeatMapSvgFile(grid, path.string()));
  std::ifstream file(path, std::ios::binary);
  const std::string written((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  const auto expected = io::heatMapSvgString(grid);
  REQUIRE(expected);
  CHECK(written == *expected);
  CHECK_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  std::error_code error;
  std::filesystem::remove(path, error);
}
}
