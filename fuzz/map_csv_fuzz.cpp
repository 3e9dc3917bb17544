// readMapCsv from raw bytes: it fails with a located message, or what it read, written back with
// the shortest exact numbers (sigma columns kept), reads again as the same rows.
#include "support/fuzz_input.hpp"
#include "support/parse_checks.hpp"

#include <comap/io/map_csv.hpp>

#include <sstream>

namespace {

template <typename Scalar> bool sameLandmark(const comap::io::MapCsvLandmark<Scalar>& a, const comap::io::MapCsvLandmark<Scalar>& b) {
  return a.id == b.id && a.p_map == b.p_map && a.sigma == b.sigma && a.yaw == b.yaw && a.yaw_sigma == b.yaw_sigma;
}

template <typename Scalar> void checkOne(const std::string& text) {
  std::istringstream in(text);
  const auto parsed = comap::io::readMapCsv<Scalar>(in, "fuzz.csv");
  if (!parsed) {
    comap::fuzz::checkLocated(parsed.error(), "fuzz.csv");
    return;
  }
  bool with_std = false;
  for (const auto& robot : parsed->robots) {
    COMAP_FUZZ_CHECK(!robot.name.empty());
    COMAP_FUZZ_CHECK(std::isfinite(robot.T_map_robot.x) && std::isfinite(robot.T_map_robot.y));
    COMAP_FUZZ_CHECK(comap::fuzz::isWrappedHeading(robot.T_map_robot.heading));
    if (robot.sigma) COMAP_FUZZ_CHECK(robot.sigma->allFinite() && robot.sigma->minCoeff() >= Scalar(0));
    with_std = with_std || robot.sigma.has_value();
  }
  for (const auto* list : {&parsed->known_landmarks, &parsed->unknown_landmarks}) {
    for (const auto& landmark : *list) {
      COMAP_FUZZ_CHECK(landmark.id > 0 && landmark.p_map.allFinite());
      if (landmark.sigma) COMAP_FUZZ_CHECK(landmark.sigma->allFinite() && landmark.sigma->minCoeff() >= Scalar(0));
      with_std = with_std || landmark.sigma.has_value();
    }
  }
  comap::io::MapCsvOptions options;
  options.precision = -1;
  options.with_std = with_std;
  std::ostringstream out;
  comap::io::writeMapCsv(*parsed, out, options);
  std::istringstream again(out.str());
  const auto reread = comap::io::readMapCsv<Scalar>(again, "again.csv");
  COMAP_FUZZ_CHECK(reread);
  COMAP_FUZZ_CHECK(comap::fuzz::allSame(parsed->robots, reread->robots, [](const auto& a, const auto& b) {
    return a.name == b.name && a.T_map_robot.x == b.T_map_robot.x && a.T_map_robot.y == b.T_map_robot.y &&
           a.T_map_robot.heading == b.T_map_robot.heading && a.sigma == b.sigma;
  }));
  COMAP_FUZZ_CHECK(comap::fuzz::allSame(parsed->known_landmarks, reread->known_landmarks, sameLandmark<Scalar>));
  COMAP_FUZZ_CHECK(comap::fuzz::allSame(parsed->unknown_landmarks, reread->unknown_landmarks, sameLandmark<Scalar>));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  checkOne<double>(text);
  checkOne<float>(text);
  return 0;
}
