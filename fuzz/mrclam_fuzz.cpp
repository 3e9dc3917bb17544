// readMrclamDataset from raw bytes, cut at each NUL into the 17 files of a dataset (missing ones
// cannot be opened): it fails with a located message, or what it read, written back as .dat
// text with the shortest exact numbers, reads again as the same dataset.
#include "support/fuzz_input.hpp"

#include <comap/io/csv.hpp>
#include <comap/io/mrclam.hpp>

#include <array>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace {

using comap::io::MrclamDataset;
using comap::io::shortestNumberText;

std::vector<std::string> fileNames() {
  std::vector<std::string> names = {"Barcodes.dat", "Landmark_Groundtruth.dat"};
  for (int k = 1; k <= comap::io::kMrclamRobots; ++k) {
    for (const char* suffix : {"_Groundtruth.dat", "_Measurement.dat", "_Odometry.dat"}) {
      names.push_back("Robot" + std::to_string(k) + suffix);
    }
  }
  return names;
}

comap::io::MrclamFileOpener openerOf(const std::vector<std::string>& names, const std::vector<std::string>& texts) {
  return [&names, &texts](const std::string& name) -> std::unique_ptr<std::istream> {
    for (std::size_t k = 0; k < names.size() && k < texts.size(); ++k) {
      if (names[k] == name) return std::make_unique<std::istringstream>(texts[k]);
    }
    return nullptr;
  };
}

/// The dataset as the 17 files' text, every number written so that it reads back exactly.
std::vector<std::string> write(const MrclamDataset& dataset) {
  std::vector<std::string> texts;
  std::ostringstream barcodes;
  barcodes << "# Subject # Barcode #\n";
  for (const auto& [subject, barcode] : dataset.barcode_of_subject) barcodes << subject << ' ' << barcode << '\n';
  texts.push_back(barcodes.str());
  std::ostringstream landmarks;
  for (const auto& l : dataset.landmarks) {
    landmarks << l.subject << ' ' << shortestNumberText(l.x) << ' ' << shortestNumberText(l.y) << ' '
              << shortestNumberText(l.sigma_x) << '\t' << shortestNumberText(l.sigma_y) << '\n';
  }
  texts.push_back(landmarks.str());
  for (const auto& robot : dataset.robots) {
    std::ostringstream groundtruth, measurements, odometry;
    for (const auto& p : robot.groundtruth) {
      groundtruth << shortestNumberText(p.time) << ' ' << shortestNumberText(p.x) << ' ' << shortestNumberText(p.y)
                  << ' ' << shortestNumberText(p.heading) << '\n';
    }
    for (const auto& m : robot.measurements) {
      measurements << shortestNumberText(m.time) << ' ' << m.barcode << ' ' << shortestNumberText(m.range) << ' '
                   << shortestNumberText(m.bearing) << '\n';
    }
    for (const auto& o : robot.odometry) {
      odometry << shortestNumberText(o.time) << ' ' << shortestNumberText(o.v) << ' ' << shortestNumberText(o.w) << '\n';
    }
    texts.push_back(groundtruth.str());
    texts.push_back(measurements.str());
    texts.push_back(odometry.str());
  }
  return texts;
}

template <typename Records> bool sortedByTime(const Records& records) {
  for (std::size_t k = 1; k < records.size(); ++k) {
    if (records[k].time < records[k - 1].time) return false;
  }
  return true;
}

void checkSame(const MrclamDataset& a, const MrclamDataset& b) {
  COMAP_FUZZ_CHECK(a.barcode_of_subject == b.barcode_of_subject);
  COMAP_FUZZ_CHECK(a.subject_of_barcode == b.subject_of_barcode);
  COMAP_FUZZ_CHECK(comap::fuzz::allSame(a.landmarks, b.landmarks, [](const auto& p, const auto& q) {
    return p.subject == q.subject && p.x == q.x && p.y == q.y && p.sigma_x == q.sigma_x && p.sigma_y == q.sigma_y;
  }));
  COMAP_FUZZ_CHECK(a.robots.size() == b.robots.size());
  for (std::size_t r = 0; r < a.robots.size(); ++r) {
    const auto& p = a.robots[r];
    const auto& q = b.robots[r];
    COMAP_FUZZ_CHECK(p.subject == q.subject);
    COMAP_FUZZ_CHECK(comap::fuzz::allSame(p.groundtruth, q.groundtruth, [](const auto& u, const auto& v) {
      return u.time == v.time && u.x == v.x && u.y == v.y && u.heading == v.heading;
    }));
    COMAP_FUZZ_CHECK(comap::fuzz::allSame(p.measurements, q.measurements, [](const auto& u, const auto& v) {
      return u.time == v.time && u.barcode == v.barcode && u.range == v.range && u.bearing == v.bearing;
    }));
    COMAP_FUZZ_CHECK(comap::fuzz::allSame(p.odometry, q.odometry,
                             [](const auto& u, const auto& v) { return u.time == v.time && u.v == v.v && u.w == v.w; }));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::vector<std::string> names = fileNames();
  std::vector<std::string> texts(1);
  for (std::size_t k = 0; k < size; ++k) {
    if (data[k] == 0) {
      texts.emplace_back();
    } else {
      texts.back().push_back(static_cast<char>(data[k]));
    }
  }
  const auto read = comap::io::readMrclamDataset("fuzz", openerOf(names, texts));
  if (!read) {
    const auto& error = read.error();
    COMAP_FUZZ_CHECK(error.file.rfind("fuzz/", 0) == 0);
    COMAP_FUZZ_CHECK(!error.message.empty());
    COMAP_FUZZ_CHECK(error.line >= 1 || error.error == comap::Error::kIoError);
    COMAP_FUZZ_CHECK(error.column >= 0);
    return 0;
  }
  const MrclamDataset& dataset = *read;
  COMAP_FUZZ_CHECK(dataset.robots.size() == static_cast<std::size_t>(comap::io::kMrclamRobots));
  COMAP_FUZZ_CHECK(dataset.barcode_of_subject.size() == dataset.subject_of_barcode.size());
  for (const auto& landmark : dataset.landmarks) {
    COMAP_FUZZ_CHECK(std::isfinite(landmark.x) && std::isfinite(landmark.y));
    COMAP_FUZZ_CHECK(std::isfinite(landmark.sigma_x) && std::isfinite(landmark.sigma_y));
  }
  for (const auto& robot : dataset.robots) {
    COMAP_FUZZ_CHECK(sortedByTime(robot.groundtruth) && sortedByTime(robot.measurements) && sortedByTime(robot.odometry));
    for (const auto& m : robot.measurements) COMAP_FUZZ_CHECK(std::isfinite(m.range) && std::isfinite(m.bearing));
  }
  const std::vector<std::string> again = write(dataset);
  const auto reread = comap::io::readMrclamDataset("again", openerOf(names, again));
  COMAP_FUZZ_CHECK(reread);
  checkSame(dataset, *reread);
  return 0;
}
