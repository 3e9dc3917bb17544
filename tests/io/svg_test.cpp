#include <comap/io/svg.hpp>

#include "support/svg_parse.hpp"

#include <doctest/doctest.h>

#include <clocale>
#include <cmath>
#include <locale>
#include <stdexcept>
#include <string>
#include <vector>

namespace io = comap::io;
namespace test = comap::test;

TEST_SUITE("io/svg") {
TEST_CASE("svgNumber is compact and never writes a negative zero") {
  CHECK(io::svgNumber(1.5) == "1.5");
  CHECK(io::svgNumber(2.0) == "2");
  CHECK(io::svgNumber(-3.0) == "-3");
  CHECK(io::svgNumber(123.456) == "123.46");
  CHECK(io::svgNumber(0.125, 3) == "0.125");
  CHECK(io::svgNumber(0.1 + 0.2) == "0.3");
  CHECK(io::svgNumber(-0.0) == "0");
  CHECK(io::svgNumber(-0.004) == "0");
  CHECK(io::svgNumber(-0.006) == "-0.01");
  CHECK(io::svgNumber(1234567.0) == "1234567");
  CHECK(io::svgNumber(7.25, 0) == "7");
}

TEST_CASE("svgNumber uses a decimal point whatever the global locale") {
  // A comma locale may not be installed; the check then covers the classic locale only.
  std::locale previous;
  for (const char* name : {"de_DE.UTF-8", "de_DE.utf8", "fr_FR.UTF-8"}) {
    try {
      std::locale::global(std::locale(name));
      std::setlocale(LC_ALL, name);
      break;
    } catch (const std::runtime_error&) {
    }
  }
  const std::string text = io::svgNumber(1234.5);
  std::locale::global(previous);
  std::setlocale(LC_ALL, "C");
  CHECK(text == "1234.5");
}

TEST_CASE("xmlEscape replaces the five XML special characters") {
  CHECK(io::xmlEscape("bluenao") == "bluenao");
  CHECK(io::xmlEscape("a<b&\"c\"'>") == "a&lt;b&amp;&quot;c&quot;&apos;&gt;");
}

TEST_CASE("svgColour writes lower-case hex and clamps channels") {
  CHECK(io::svgColour({68, 1, 84}) == "#440154");
  CHECK(io::svgColour({300, -5, 255}) == "#ff00ff");
}

TEST_CASE("viridisColour interpolates its samples and clamps t") {
  CHECK(io::svgColour(io::viridisColour(0.0)) == "#440154");
  CHECK(io::svgColour(io::viridisColour(1.0)) == "#fde725");
  CHECK(io::svgColour(io::viridisColour(0.5)) == "#21908c");
  CHECK(io::svgColour(io::viridisColour(-2.0)) == "#440154");
  CHECK(io::svgColour(io::viridisColour(7.0)) == "#fde725");
  // Half-way between samples 0 (68, 1, 84) and 1 (71, 45, 123): t = 1/16.
  const io::Rgb mid = io::viridisColour(1.0 / 16.0);
  CHECK(mid.r == 70);  // 69.5 rounds away from zero
  CHECK(mid.g == 23);
  CHECK(mid.b == 104);  // 103.5
  // Luminance-like brightness grows with t: the map reads low to high in grey as well.
  double previous = -1.0;
  for (int i = 0; i <= 20; ++i) {
    const io::Rgb c = io::viridisColour(i / 20.0);
    const double brightness = 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
    CHECK(brightness > previous);
    previous = brightness;
  }
}

TEST_CASE("niceStep picks 1, 2 or 5 times a power of ten") {
  CHECK(io::niceStep(0.93) == doctest::Approx(0.5));
  CHECK(io::niceStep(1.27) == doctest::Approx(1.0));
  CHECK(io::niceStep(1.0) == doctest::Approx(1.0));
  CHECK(io::niceStep(7.0) == doctest::Approx(5.0));
  CHECK(io::niceStep(0.03) == doctest::Approx(0.02));
  CHECK(io::niceStep(250.0) == doctest::Approx(200.0));
}

TEST_CASE("SvgFrame maps the map frame y up onto the picture y down") {
  io::SvgFrame frame;
  frame.bounds = {-0.5, -0.5, 2.5, 1.5, false};
  frame.pixels_per_metre = 100.0;
  frame.left = 46.0;
  frame.top = 14.0;
  CHECK(frame.u(0.0) == doctest::Approx(96.0));
  CHECK(frame.v(0.0) == doctest::Approx(164.0));
  CHECK(frame.u(2.0) == doctest::Approx(296.0));  // 46 + (2 + 0.5) 100
  CHECK(frame.v(1.0) == doctest::Approx(64.0));
  CHECK(frame.v(1.5) == doctest::Approx(14.0));  // the top of the map is the top of the plot
  CHECK(frame.width() == doctest::Approx(300.0));
  CHECK(frame.height() == doctest::Approx(200.0));
  CHECK(io::SvgFrame::rotationDegrees(3.14159265358979323846 / 2.0) == doctest::Approx(-90.0));
}

TEST_CASE("withMargin grows the bounds and never leaves them empty or flat") {
  io::MapBounds bounds;
  const io::MapBounds unit = io::withMargin(bounds, 0.25);
  CHECK(unit.min_x == doctest::Approx(-0.25));
  CHECK(unit.max_y == doctest::Approx(1.25));
  bounds.add(2.0, 3.0);
  bounds.add(4.0, 3.0);  // flat in y
  const io::MapBounds grown = io::withMargin(bounds, 0.1);
  CHECK(grown.min_x == doctest::Approx(1.9));
  CHECK(grown.max_x == doctest::Approx(4.1));
  CHECK(grown.min_y == doctest::Approx(2.4));
  CHECK(grown.max_y == doctest::Approx(3.6));
}

TEST_CASE("SvgDocument writes a well-formed document with a viewBox") {
  io::SvgDocument svg(320.5, 200.0);
  io::SvgStyle style;
  style.stroke = "#000000";
  svg.beginGroup("things");
  svg.line(0.0, 1.0, 2.0, 3.0, style, "a-line");
  svg.ellipse(10.0, 20.0, 5.0, 2.0, -30.0, style, "an-ellipse");
  svg.ellipse(10.0, 20.0, 5.0, 2.0, 0.0, style, "level");
  svg.text(5.0, 6.0, "x < y & \"z\"", io::SvgTextStyle{}, "words");
  svg.endGroup();
  const std::string text = svg.str();
  CHECK(text.rfind("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg ", 0) == 0);
  CHECK(test::balancedTags(text));
  const auto elements = test::svgElements(text);
  REQUIRE_FALSE(elements.empty());
  CHECK(elements.front().name == "svg");
  CHECK(elements.front().get("viewBox") == "0 0 320.5 200");
  CHECK(elements.front().get("width") == "320.5");
  CHECK(elements.front().get("xmlns") == "http://www.w3.org/2000/svg");
  const auto ellipses = test::ofClass(elements, "an-ellipse");
  REQUIRE(ellipses.size() == 1);
  CHECK(ellipses[0].get("transform") == "rotate(-30 10 20)");
  CHECK_FALSE(test::ofClass(elements, "level")[0].has("transform"));
  CHECK(text.find("x &lt; y &amp; &quot;z&quot;</text>") != std::string::npos);
}

TEST_CASE("balancedTags rejects what is not well-formed") {
  CHECK(test::balancedTags("<svg><g></g></svg>"));
  CHECK_FALSE(test::balancedTags("<svg><g></svg>"));
  CHECK_FALSE(test::balancedTags("<svg></svg><svg></svg>"));
  CHECK_FALSE(test::balancedTags("<svg><text>a & b</text></svg>"));
}

TEST_CASE("svgElements reads text contents, and elementsInGroup a group's elements with nested groups") {
  const std::string svg = "<svg><g class=\"other\"><text class=\"t\">no</text></g>"
                          "<g class=\"legend box\"><rect class=\"a\"/><g><text class=\"t\">1 &amp; 2</text></g>"
                          "<circle class=\"b\"/></g><text class=\"t\">after</text></svg>";
  const auto all = test::svgElements(svg);
  CHECK(test::textsOfClass(all, "t") == std::vector<std::string>{"no", "1 &amp; 2", "after"});
  const auto legend = test::elementsInGroup(svg, "legend");
  REQUIRE(legend.size() == 4);  // rect, the nested g, its text, circle
  CHECK(legend[0].get("class") == "a");
  CHECK(legend[2].text == "1 &amp; 2");
  CHECK(legend[3].get("class") == "b");
  CHECK(test::elementsInGroup(svg, "missing").empty());
}

TEST_CASE("LabelPlacer moves a label away from what it would cover") {
  io::LabelPlacer free_placer;
  const auto [x0, y0] = free_placer.place(100.0, 100.0, 5.0, "12", 12.0);
  CHECK(x0 > 100.0);  // upper right when nothing is in the way
  CHECK(y0 < 100.0);
  io::LabelPlacer placer;
  placer.addObstacleLine(110.0, 0.0, 110.0, 200.0);  // a wall just right of the anchor
  const auto [x, y] = placer.place(100.0, 100.0, 5.0, "12", 12.0);
  CHECK(x + 0.6 * 12.0 * 2.0 < 110.0);  // the whole label left of the wall
  (void)y;
}
}
