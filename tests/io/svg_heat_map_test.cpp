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

io::HeatMapOptions fixedHeatMapOptions() {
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
  const auto svg = io::heatMapSvgString(smallGrid<Scalar>(), io::HeatMapOverlay<Scalar>{}, fixedHeatMapOptions());
  REQUIRE(svg);
  CHECK(test::balancedTags(*svg));
  const auto elements = test::svgElements(*svg);
  CHECK(elements.front().name == "svg");
  CHECK(elements.front().get("viewBox") == "0 0 " + elements.front().get("width") + " " + elements.front().get("height"));
  const auto cells = test::ofClass(elements, "cell");
  REQUIRE(cells.size() == 6);
  // Bounds [1, 2.5] x [2, 3] (no margin): u = 46 + (x - 1) 100, v = 14 + (3 - y) 100. Each cell
  // reaches across its right and upper neighbours (drawn after it): cell 0, x 1..1.5, y 2..2.5,
  // spans x 46..146 (to x = 2) and y 14..114 (to y = 3, the grid's top).
  CHECK(cells[0].number("x") == doctest::Approx(46.0));
  CHECK(cells[0].number("y") == doctest::Approx(14.0));
  CHECK(cells[0].number("width") == doctest::Approx(100.0));
  CHECK(cells[0].number("height") == doctest::Approx(100.0));
  CHECK(cells[1].number("width") == doctest::Approx(100.0));  // x 1.5..2.5: the grid's right edge
  CHECK(cells[5].number("x") == doctest::Approx(146.0));  // the top right cell: nothing beyond the grid
  CHECK(cells[5].number("y") == doctest::Approx(14.0));
  CHECK(cells[5].number("width") == doctest::Approx(50.0));
  CHECK(cells[5].number("height") == doctest::Approx(50.0));
  // Colour range 0..4 from the values: 0 darkest, 2 in the middle, 4 brightest.
  CHECK(cells[0].get("fill") == "#440154");
  CHECK(cells[3].get("fill") == "#21908c");
  CHECK(cells[5].get("fill") == "#fde725");
  CHECK(cells[1].get("fill") == io::svgColour(io::viridisColour(0.25)));
  const auto missing = test::ofClass(elements, "missing");
  REQUIRE(missing.size() == 1);
  CHECK(missing[0].get("fill") == io::kHeatMapMissingColour);
  CHECK(missing[0].number("x") == doctest::Approx(146.0));
  CHECK(missing[0].number("y") == doctest::Approx(14.0));
  CHECK(missing[0].number("width") == doctest::Approx(50.0));
  CHECK(test::ofClass(elements, "colour-bar").size() == 1);
  CHECK(test::ofClass(elements, "missing-swatch")[0].get("fill") == io::kHeatMapMissingColour);
  CHECK(svg->find("\"-0\"") == std::string::npos);
  CHECK(svg->find("nan") == std::string::npos);
}

TEST_CASE_TEMPLATE("a given colour range clamps the cells beyond it and says so", Scalar, float, double) {
  io::HeatMapOptions options = fixedHeatMapOptions();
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
  io::HeatMapOptions options = fixedHeatMapOptions();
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
  io::HeatMapOptions options = fixedHeatMapOptions();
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

TEST_CASE_TEMPLATE("the cells tile the grid without gaps at any scale", Scalar, float, double) {
  // 7 x 5 cells of 0.05 m x 0.03 m from an odd corner, at scales whose cell edges are not whole
  // pixels (227.27 px/m: comap-plan's study_exp2 picture, whose rounded edges left a white row).
  comap::Grid2<Scalar> grid;
  grid.min_corner = {Scalar(0.013), Scalar(-0.37)};
  grid.cell_size = {Scalar(0.05), Scalar(0.03)};
  grid.columns = 7;
  grid.rows = 5;
  for (int k = 0; k < grid.columns * grid.rows; ++k) grid.values.push_back(k % 4 == 0 ? std::numeric_limits<Scalar>::quiet_NaN() : Scalar(k));
  for (const double pixels_per_metre : {100.0, 227.27272727, 37.3, 1000.0 / 3.0, 61.7, 3001.0 / 7.0}) {
    CAPTURE(pixels_per_metre);
    io::HeatMapOptions options;
    options.pixels_per_metre = pixels_per_metre;
    const auto svg = io::heatMapSvgString(grid, io::HeatMapOverlay<Scalar>{}, options);
    REQUIRE(svg);
    const auto cells = test::ofClass(test::svgElements(*svg), "cell");
    REQUIRE(cells.size() == 35);
    const auto at = [&](int column, int row) { return cells[std::size_t(row) * std::size_t(grid.columns) + std::size_t(column)]; };
    const auto right = [](const test::SvgElement& cell) { return cell.number("x") + cell.number("width"); };
    const auto bottom = [](const test::SvgElement& cell) { return cell.number("y") + cell.number("height"); };
    const double tolerance = 1e-9;
    const double grid_left = at(0, 0).number("x"), grid_bottom = bottom(at(0, 0));
    const double grid_right = right(at(grid.columns - 1, 0)), grid_top = at(0, grid.rows - 1).number("y");
    // Nothing beyond the grid: its outer edges are the grid's, to the 0.01 px the document writes.
    CHECK(grid_right - grid_left == doctest::Approx(7 * 0.05 * pixels_per_metre).epsilon(1e-3).scale(1.0));
    CHECK(grid_bottom - grid_top == doctest::Approx(5 * 0.03 * pixels_per_metre).epsilon(1e-3).scale(1.0));
    for (int row = 0; row < grid.rows; ++row) {
      for (int column = 0; column < grid.columns; ++column) {
        CAPTURE(column);
        CAPTURE(row);
        const auto cell = at(column, row);
        CHECK(cell.number("x") >= grid_left - tolerance);
        CHECK(right(cell) <= grid_right + tolerance);
        CHECK(cell.number("y") >= grid_top - tolerance);
        CHECK(bottom(cell) <= grid_bottom + tolerance);
        // Its own area, what the cells drawn after it leave of it: left to the next column's
        // left edge, bottom up to the next row's bottom edge.
        const double own_right = column + 1 < grid.columns ? at(column + 1, row).number("x") : right(cell);
        const double own_top = row + 1 < grid.rows ? bottom(at(column, row + 1)) : cell.number("y");
        CHECK(own_right - cell.number("x") == doctest::Approx(0.05 * pixels_per_metre).epsilon(0.011 / (0.05 * pixels_per_metre)));
        CHECK(bottom(cell) - own_top == doctest::Approx(0.03 * pixels_per_metre).epsilon(0.011 / (0.03 * pixels_per_metre)));
        // No gap: the rectangle reaches its right and upper neighbours' edges or beyond.
        CHECK(right(cell) >= own_right - tolerance);
        CHECK(cell.number("y") <= own_top + tolerance);
        // Rows share their edges, and so do columns.
        if (column + 1 < grid.columns) CHECK(std::abs(bottom(cell) - bottom(at(column + 1, row))) < tolerance);
        if (row + 1 < grid.rows) CHECK(std::abs(cell.number("x") - at(column, row + 1).number("x")) < tolerance);
      }
    }
  }
}

TEST_CASE_TEMPLATE("the legend shows every kind of symbol drawn over the cells", Scalar, float, double) {
  io::HeatMapOverlay<Scalar> overlay;
  const auto legendTexts = [&]() {
    const auto svg = io::heatMapSvgString(smallGrid<Scalar>(), overlay, fixedHeatMapOptions());
    REQUIRE(svg);
    return test::textsOfClass(test::elementsInGroup(*svg, "legend"), "legend-text");
  };
  CHECK(legendTexts().empty());  // no overlay: the colour bar alone
  overlay.robots = {{"bluenao", comap::Pose2<Scalar>{Scalar(1.5), Scalar(2.2), Scalar(1.57)}}};
  CHECK(legendTexts() == std::vector<std::string>{"robot, heading"});
  overlay.known_landmarks = {{68, comap::Vector2<Scalar>(Scalar(1.5), Scalar(3))}};
  overlay.unknown_landmarks = {{107, comap::Vector2<Scalar>(Scalar(1), Scalar(2.5))}};
  overlay.walls = {{comap::Vector2<Scalar>(Scalar(1), Scalar(2)), comap::Vector2<Scalar>(Scalar(2.5), Scalar(2))}};
  overlay.area = {comap::Vector2<Scalar>(Scalar(1), Scalar(2)), comap::Vector2<Scalar>(Scalar(2.5), Scalar(2)),
                  comap::Vector2<Scalar>(Scalar(2.5), Scalar(3))};
  CHECK(legendTexts() == std::vector<std::string>{"robot, heading", "known landmark", "unknown landmark", "wall", "area outline"});
  const auto svg = io::heatMapSvgString(smallGrid<Scalar>(), overlay, fixedHeatMapOptions());
  REQUIRE(svg);
  const auto elements = test::svgElements(*svg);
  const auto legend = test::elementsInGroup(*svg, "legend");
  // The samples look like the symbols: the known landmark's fill, the robot's dark outline and white dashes.
  const auto known = test::ofClass(elements, "known-landmark");
  REQUIRE(known.size() == 1);
  bool known_sample = false, robot_outline = false, robot_dashes = false;
  for (const auto& element : test::ofClass(legend, "legend-symbol")) {
    known_sample = known_sample || (element.name == "circle" && element.get("fill") == known[0].get("fill"));
    robot_outline = robot_outline || (element.name == "circle" && element.get("stroke") == "#222222");
    robot_dashes = robot_dashes || (element.name == "circle" && element.get("stroke") == "#ffffff" && element.has("stroke-dasharray"));
  }
  CHECK(known_sample);
  CHECK(robot_outline);
  CHECK(robot_dashes);
  CHECK(test::ofClass(elements, "true-robot-halo").size() == 3);  // the robot's outline: body, shaft, head
  // Beside the plot, not over it, and inside the picture.
  const auto border = test::ofClass(elements, "plot-border");
  const auto box = test::ofClass(legend, "legend-box");
  REQUIRE(border.size() == 1);
  REQUIRE(box.size() == 1);
  CHECK(box[0].number("x") > border[0].number("x") + border[0].number("width"));
  CHECK(box[0].number("x") + box[0].number("width") <= elements.front().number("width"));
  CHECK(box[0].number("y") + box[0].number("height") <= elements.front().number("height"));
  CHECK(box[0].number("y") > test::ofClass(elements, "missing-swatch")[0].number("y") + 16.0);
}
}
