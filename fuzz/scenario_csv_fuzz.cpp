// readScenarioCsv from raw bytes: it fails with a located message, or writeScenarioCsv writes
// what it read and reading that again gives the same walls, marks, robots and area.
#include "support/fuzz_input.hpp"
#include "support/parse_checks.hpp"

#include <comap/io/scenario_csv.hpp>

#include <sstream>

namespace {

template <typename Scalar> bool sameMarks(const std::vector<comap::ScenarioMark<Scalar>>& a,
                                          const std::vector<comap::ScenarioMark<Scalar>>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (a[k].id != b[k].id || a[k].p_map != b[k].p_map) return false;
  }
  return true;
}

template <typename Scalar> void checkOne(const std::string& text) {
  std::istringstream in(text);
  const auto parsed = comap::io::readScenarioCsv<Scalar>(in, "fuzz.csv");
  if (!parsed) {
    comap::fuzz::checkLocated(parsed.error(), "fuzz.csv");
    return;
  }
  for (const auto& robot : parsed->robots) {
    if (robot.name.find_first_of("\r\n") != std::string::npos) return;  // documented: cannot be written back
  }
  const std::string written = comap::io::scenarioCsvString(*parsed);
  std::istringstream again(written);
  const auto reread = comap::io::readScenarioCsv<Scalar>(again, "fuzz.csv");
  COMAP_FUZZ_CHECK(reread);
  COMAP_FUZZ_CHECK(sameMarks(reread->known, parsed->known));
  COMAP_FUZZ_CHECK(sameMarks(reread->unknown, parsed->unknown));
  COMAP_FUZZ_CHECK(reread->robots.size() == parsed->robots.size());
  for (std::size_t k = 0; k < parsed->robots.size(); ++k) {
    COMAP_FUZZ_CHECK(reread->robots[k].name == parsed->robots[k].name);
    COMAP_FUZZ_CHECK(reread->robots[k].T_map_robot.x == parsed->robots[k].T_map_robot.x);
    COMAP_FUZZ_CHECK(reread->robots[k].T_map_robot.y == parsed->robots[k].T_map_robot.y);
    COMAP_FUZZ_CHECK(reread->robots[k].T_map_robot.heading == parsed->robots[k].T_map_robot.heading);
  }
  COMAP_FUZZ_CHECK(reread->walls.size() == parsed->walls.size());
  for (std::size_t k = 0; k < parsed->walls.size(); ++k) {
    COMAP_FUZZ_CHECK(reread->walls[k].a == parsed->walls[k].a && reread->walls[k].b == parsed->walls[k].b);
  }
  COMAP_FUZZ_CHECK(reread->area == parsed->area);
  COMAP_FUZZ_CHECK(comap::io::scenarioCsvString(*reread) == written);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  checkOne<double>(text);
  checkOne<float>(text);
  return 0;
}
