// readKnownLandmarksCsv from raw bytes: it fails with a located message, or what it read,
// written back with the shortest exact numbers, reads again as the same landmarks (yaws included).
#include "support/fuzz_input.hpp"
#include "support/parse_checks.hpp"

#include <comap/io/known_landmarks_csv.hpp>

#include <sstream>
#include <string>

namespace {

template <typename Scalar> void checkOne(const std::string& text) {
  std::istringstream in(text);
  const auto parsed = comap::io::readKnownLandmarksCsv<Scalar>(in, "fuzz.csv");
  if (!parsed) {
    comap::fuzz::checkLocated(parsed.error(), "fuzz.csv");
    return;
  }
  std::ostringstream out;
  out << "id,x,y,yaw\n";
  for (const auto& landmark : parsed->all()) {
    COMAP_FUZZ_CHECK(landmark.id > 0);
    COMAP_FUZZ_CHECK(landmark.p_map.allFinite());
    COMAP_FUZZ_CHECK(!landmark.oriented || (landmark.yaw > -comap::pi<Scalar> && landmark.yaw <= comap::pi<Scalar>));
    out << landmark.id << ',' << comap::io::shortestNumberText(landmark.p_map.x()) << ','
        << comap::io::shortestNumberText(landmark.p_map.y()) << ','
        << (landmark.oriented ? comap::io::shortestNumberText(landmark.yaw) : std::string("-")) << '\n';
  }
  std::istringstream again(out.str());
  const auto reread = comap::io::readKnownLandmarksCsv<Scalar>(again, "again.csv");
  COMAP_FUZZ_CHECK(reread);
  COMAP_FUZZ_CHECK(reread->all().size() == parsed->all().size());
  for (std::size_t k = 0; k < parsed->all().size(); ++k) {
    COMAP_FUZZ_CHECK(reread->all()[k].id == parsed->all()[k].id);
    COMAP_FUZZ_CHECK(reread->all()[k].p_map == parsed->all()[k].p_map);
    COMAP_FUZZ_CHECK(reread->all()[k].oriented == parsed->all()[k].oriented);
    COMAP_FUZZ_CHECK(reread->all()[k].yaw == parsed->all()[k].yaw);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  checkOne<double>(text);
  checkOne<float>(text);
  return 0;
}
