// MR.CLAM Dataset 7's odometry, every robot over 900 s: the commands and the noise fitted from
// the groundtruth, asserted on the shared data (here, in the optimized build, rather than in
// tests/io at -O0 under the sanitizers).
#include <comap/io/mrclam_odometry.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace comap;

namespace {

const fs::path kDataset7 = fs::path(COMAP_SHARED_DATA_DIR) / "mrclam" / "Dataset7";

/// Read once, without the measurement files (not needed here, and half the reading time).
const io::MrclamDataset& readDataset7Once() {
  static const io::MrclamDataset dataset = [] {
    auto read = io::readMrclamDataset(kDataset7.string(), [](const std::string& name) -> std::unique_ptr<std::istream> {
      if (name.find("_Measurement.dat") != std::string::npos) return std::make_unique<std::istringstream>("");
      return std::make_unique<std::ifstream>(kDataset7 / name, std::ios::binary);
    });
    REQUIRE(read);
    return *read;
  }();
  return dataset;
}

}  // namespace

TEST_SUITE("mrclam odometry on Dataset 7") {
TEST_CASE("Dataset 7: commands in time order with a few repeated times; the fitted noise and its NEES" *
          doctest::skip(!fs::exists(kDataset7))) {
  const io::MrclamDataset& dataset = readDataset7Once();
  const std::size_t repeated[] = {0, 4, 7, 7, 11};  // records at the time of the one before, robots 1 to 5
  for (std::size_t k = 0; k < dataset.robots.size(); ++k) {
    CAPTURE(k);
    const auto commands = io::mrclamVelocityCommands(dataset.robots[k]);
    REQUIRE(commands);
    CHECK(checkVelocityCommands(*commands));
    CHECK(dataset.robots[k].odometry.size() - commands->size() == repeated[k]);
  }
  const auto samples = io::mrclamOdometrySamples(dataset, 1.0);
  REQUIRE(samples);
  CHECK(samples->size() > 4000);
  const auto fitted = fitOdometryNoise(*samples);
  REQUIRE(fitted);
  const auto nees = odometryNoiseNees(*samples, *fitted);
  REQUIRE(nees);
  // The errors are heavy-tailed (commands, not wheel odometry): the robust fit describes their core,
  // so its median NEES is chi-square(3)'s (2.37) while the mean is the tail's.
  std::vector<double> each;
  for (const auto& sample : *samples) each.push_back(odometryNoiseNees(std::vector<OdometrySample<double>>{sample}, *fitted)->mean);
  std::nth_element(each.begin(), each.begin() + static_cast<std::ptrdiff_t>(each.size() / 2), each.end());
  const double median = each[each.size() / 2];
  CAPTURE(nees->mean);
  CHECK(median == doctest::Approx(2.37).epsilon(0.15));
  CHECK(nees->mean > 3.0);
  // The defaults are conservative for these robots: mean NEES 3 on the same windows.
  const auto with_defaults = odometryNoiseNees(*samples, OdometryNoise<double>{});
  REQUIRE(with_defaults);
  CHECK(with_defaults->mean == doctest::Approx(3.0).epsilon(0.1));
}


TEST_CASE("Dataset 7: each robot moves about 0.2 s after its command, at 0.87 to 0.93 of the speed asked (fitMrclamCommandResponses)" *
          doctest::skip(!fs::exists(kDataset7))) {
  const io::MrclamDataset& dataset = readDataset7Once();
  const auto responses = io::fitMrclamCommandResponses(dataset);
  REQUIRE(responses);
  REQUIRE(responses->size() == 5);
  for (std::size_t r = 0; r < responses->size(); ++r) {
    const CommandResponse& c = (*responses)[r];
    CAPTURE(r);
    MESSAGE("robot " << r + 1 << ": delay " << c.delay << " s, v x" << c.v_scale << ", w x" << c.w_scale);
    CHECK(c.delay >= 0.15);  // measured 0.195 to 0.265 s
    CHECK(c.delay <= 0.30);
    CHECK(c.v_scale >= 0.85);  // measured 0.872 to 0.909
    CHECK(c.v_scale <= 0.95);
    CHECK(c.w_scale >= 0.85);  // measured 0.883 to 0.932
    CHECK(c.w_scale <= 0.95);
  }
  // Taken out of the commands, the 1 s windows' turn errors shrink by more than a third.
  const auto as_logged = io::mrclamOdometrySamples(dataset, 1.0);
  const auto carried_out = io::mrclamOdometrySamples(dataset, 1.0, *responses);
  REQUIRE(as_logged);
  REQUIRE(carried_out);
  const auto rms_turn = [](const std::vector<OdometrySample<double>>& samples) {
    double sum = 0.0;
    for (const auto& sample : samples) sum += std::pow(odometrySampleError(sample)(2), 2);
    return std::sqrt(sum / double(samples.size()));
  };
  MESSAGE("turn error RMS over 1 s: " << rms_turn(*as_logged) << " rad as logged, " << rms_turn(*carried_out) << " carried out");
  CHECK(rms_turn(*carried_out) < 2.0 / 3.0 * rms_turn(*as_logged));  // measured 0.0308 against 0.0528 rad
}

TEST_CASE("Dataset 7: the odometry's errors repeat over seconds (mrclamOdometryRepeats)" * doctest::skip(!fs::exists(kDataset7))) {
  const io::MrclamDataset& dataset = readDataset7Once();
  const auto noise = io::fitMrclamOdometryNoise(dataset);
  REQUIRE(noise);
  const auto repeats = io::mrclamOdometryRepeats(dataset, *noise);
  REQUIRE(repeats);
  MESSAGE("forward, lateral, turn repeats " << repeats->transpose());  // measured 6.38, 9.55, 2.90
  CHECK((*repeats)(0) > 4.0);
  CHECK((*repeats)(0) < 9.0);
  CHECK((*repeats)(1) > 6.0);
  CHECK((*repeats)(1) < 13.0);
  CHECK((*repeats)(2) > 2.0);
  CHECK((*repeats)(2) < 4.5);
  // With the commands as carried out (fitMrclamCommandResponses), as calibratedMrclamTrackOptions
  // fits them: the systematic part gone, the white model is tighter and what is left repeats over
  // more of its variance.
  const auto responses = io::fitMrclamCommandResponses(dataset);
  REQUIRE(responses);
  const auto carried_noise = io::fitMrclamOdometryNoise(dataset, 1.0, {}, *responses);
  REQUIRE(carried_noise);
  const auto carried = io::mrclamOdometryRepeats(dataset, *carried_noise, 1.0, 40.0, *responses);
  REQUIRE(carried);
  MESSAGE("carried out: forward, lateral, turn repeats " << carried->transpose());
  CHECK((*carried)(0) > (*repeats)(0));
  CHECK((*carried)(2) > (*repeats)(2));
  CHECK((*carried)(2) < 6.0);
  CHECK(carried_noise->alpha4 < noise->alpha4);  // the turn noise from turning shrinks
}
}  // TEST_SUITE
