/// @file
/// A small reader of the SVG that comap writes, for tests: elements with their attributes, tag balance.
#pragma once

#include <cstdlib>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace comap::test {

/// One start or empty-element tag: its name, attributes and, for <text>, its content (values and
/// content as written, entities kept).
struct SvgElement {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::string text;  ///< a <text> element's characters up to its end tag

  bool has(const std::string& key) const { return attributes.count(key) != 0; }
  std::string get(const std::string& key) const {
    const auto it = attributes.find(key);
    return it == attributes.end() ? std::string() : it->second;
  }
  /// The attribute as a number; NaN when absent or not entirely a number.
  double number(const std::string& key) const {
    const std::string written = get(key);
    char* end = nullptr;
    const double value = std::strtod(written.c_str(), &end);
    return (written.empty() || *end != '\0') ? std::numeric_limits<double>::quiet_NaN() : value;
  }
  /// Whether the class attribute lists @p css_class.
  bool hasClass(const std::string& css_class) const {
    std::istringstream classes(get("class"));
    std::string word;
    while (classes >> word) {
      if (word == css_class) return true;
    }
    return false;
  }
};

/// Every start and empty-element tag in document order (not the XML declaration, not end tags).
inline std::vector<SvgElement> svgElements(const std::string& svg) {
  std::vector<SvgElement> elements;
  for (std::size_t at = svg.find('<'); at != std::string::npos; at = svg.find('<', at + 1)) {
    if (at + 1 >= svg.size() || svg[at + 1] == '/' || svg[at + 1] == '?' || svg[at + 1] == '!') continue;
    const std::size_t end = svg.find('>', at);
    if (end == std::string::npos) break;
    const std::string tag = svg.substr(at + 1, end - at - 1);
    SvgElement element;
    std::size_t i = 0;
    while (i < tag.size() && tag[i] != ' ' && tag[i] != '/') element.name += tag[i++];
    while (i < tag.size()) {
      while (i < tag.size() && (tag[i] == ' ' || tag[i] == '/' || tag[i] == '\n')) ++i;
      std::string key;
      while (i < tag.size() && tag[i] != '=') key += tag[i++];
      if (i + 1 >= tag.size() || tag[i + 1] != '"') break;
      const std::size_t close = tag.find('"', i + 2);
      if (close == std::string::npos) break;
      element.attributes[key] = tag.substr(i + 2, close - i - 2);
      i = close + 1;
    }
    if (element.name == "text" && tag.back() != '/') {
      const std::size_t close = svg.find("</text>", end);
      if (close != std::string::npos) element.text = svg.substr(end + 1, close - end - 1);
    }
    elements.push_back(element);
  }
  return elements;
}

/// The contents of the <text> elements of @p elements whose class lists @p css_class, in order.
inline std::vector<std::string> textsOfClass(const std::vector<SvgElement>& elements, const std::string& css_class) {
  std::vector<std::string> texts;
  for (const auto& element : elements) {
    if (element.name == "text" && element.hasClass(css_class)) texts.push_back(element.text);
  }
  return texts;
}

/// @brief The elements inside the first group whose class lists @p css_class (nested groups
/// included), in document order; empty when there is no such group.
inline std::vector<SvgElement> elementsInGroup(const std::string& svg, const std::string& css_class) {
  for (std::size_t at = svg.find("<g "); at != std::string::npos; at = svg.find("<g ", at + 1)) {
    const std::size_t end = svg.find('>', at);
    if (end == std::string::npos) break;
    const auto opening = svgElements(svg.substr(at, end - at + 1));
    if (opening.empty() || !opening.front().hasClass(css_class)) continue;
    int depth = 1;
    std::size_t scan = end + 1;
    while (depth > 0) {
      const std::size_t open = svg.find("<g", scan), close = svg.find("</g>", scan);
      if (close == std::string::npos) return {};
      if (open != std::string::npos && open < close) {
        ++depth;
        scan = open + 2;
      } else {
        --depth;
        scan = close + 4;
      }
    }
    return svgElements(svg.substr(end + 1, scan - 4 - end - 1));
  }
  return {};
}

/// The elements of @p elements whose class lists @p css_class.
inline std::vector<SvgElement> ofClass(const std::vector<SvgElement>& elements, const std::string& css_class) {
  std::vector<SvgElement> found;
  for (const auto& element : elements) {
    if (element.hasClass(css_class)) found.push_back(element);
  }
  return found;
}

/// @brief Whether every start tag has its end tag, in nesting order, with one root element and
/// no stray '<' or '&' in text or attributes (outside tags and entities).
inline bool balancedTags(const std::string& svg) {
  std::vector<std::string> open;
  int roots = 0;
  std::size_t at = 0;
  while ((at = svg.find('<', at)) != std::string::npos) {
    const std::size_t end = svg.find('>', at);
    if (end == std::string::npos) return false;
    const std::string tag = svg.substr(at + 1, end - at - 1);
    if (tag.find('<') != std::string::npos) return false;
    at = end + 1;
    if (tag.empty() || tag[0] == '?' || tag[0] == '!') continue;
    std::string name;
    for (std::size_t i = tag[0] == '/' ? 1 : 0; i < tag.size() && tag[i] != ' ' && tag[i] != '/'; ++i) name += tag[i];
    if (tag[0] == '/') {
      if (open.empty() || open.back() != name) return false;
      open.pop_back();
    } else {
      if (open.empty()) ++roots;
      if (tag.back() != '/') open.push_back(name);
    }
  }
  for (std::size_t amp = svg.find('&'); amp != std::string::npos; amp = svg.find('&', amp + 1)) {
    const std::size_t semicolon = svg.find(';', amp);
    if (semicolon == std::string::npos || semicolon - amp > 6) return false;
  }
  return open.empty() && roots == 1;
}

}  // namespace comap::test
