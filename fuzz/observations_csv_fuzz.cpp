// readObservationsCsv from raw bytes: it fails with a located message, or every observation has
// an id > 0 seen once, a finite position and a positive definite covariance; x, y files written
// back (shortest exact numbers, sigmas from the covariance) read again as the same observations.
#include "support/fuzz_input.hpp"
#include "support/parse_checks.hpp"

#include <comap/io/observations_csv.hpp>

#include <set>
#include <sstream>

namespace {

template <typename Scalar> void checkOne(const std::string& text) {
  std::istringstream in(text);
  const auto parsed = comap::io::readObservationsCsv<Scalar>(in, "fuzz.csv");
  if (!parsed) {
    comap::fuzz::checkLocated(parsed.error(), "fuzz.csv");
    return;
  }
  std::set<comap::LandmarkId> ids;
  bool diagonal = true;
  for (const auto& observation : *parsed) {
    COMAP_FUZZ_CHECK(observation.id > 0);
    COMAP_FUZZ_CHECK(ids.insert(observation.id).second);
    COMAP_FUZZ_CHECK(observation.p_robot.allFinite());
    COMAP_FUZZ_CHECK(comap::checkObservation(observation));
    COMAP_FUZZ_CHECK(comap::fuzz::isCovariance(observation.covariance));
    diagonal = diagonal && observation.covariance(0, 1) == Scalar(0);
  }
  if (!diagonal) return;  // range, bearing rows: their covariance has no x, y sigma columns
  std::ostringstream out;
  out << "id,x,y,sigma_x,sigma_y\n";
  for (const auto& observation : *parsed) {
    out << observation.id << ',' << comap::io::shortestNumberText(observation.p_robot.x()) << ','
        << comap::io::shortestNumberText(observation.p_robot.y()) << ','
        << comap::io::shortestNumberText(std::sqrt(observation.covariance(0, 0))) << ','
        << comap::io::shortestNumberText(std::sqrt(observation.covariance(1, 1))) << '\n';
  }
  std::istringstream again(out.str());
  const auto reread = comap::io::readObservationsCsv<Scalar>(again, "again.csv");
  COMAP_FUZZ_CHECK(reread);
  COMAP_FUZZ_CHECK(reread->size() == parsed->size());
  for (std::size_t k = 0; k < parsed->size(); ++k) {
    const auto& a = (*parsed)[k];
    const auto& b = (*reread)[k];
    COMAP_FUZZ_CHECK(a.id == b.id);
    COMAP_FUZZ_CHECK(a.p_robot == b.p_robot);
    const Scalar tolerance = Scalar(8) * std::numeric_limits<Scalar>::epsilon();
    COMAP_FUZZ_CHECK((a.covariance - b.covariance).cwiseAbs().maxCoeff() <= tolerance * a.covariance.cwiseAbs().maxCoeff());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  checkOne<double>(text);
  checkOne<float>(text);
  return 0;
}
