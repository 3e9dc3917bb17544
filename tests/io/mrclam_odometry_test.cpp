#include <comap/io/mrclam_odometry.hpp>

#include "support/error_checks.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <limits>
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

TEST_SUITE("io/mrclam_odometry") {

TEST_CASE("mrclamVelocityCommands keeps the last of records at one time and names a robot whose times go backwards") {
  io::MrclamRobot robot;
  robot.subject = 3;
  robot.odometry = {{1.0, 0.1, 0.0}, {2.0, 0.2, 0.1}, {2.0, 0.2, 0.3}, {3.0, 0.0, 0.0}};
  const auto commands = mrclamVelocityCommands(robot);
  REQUIRE(commands);
  REQUIRE(commands->size() == 3);
  CHECK((*commands)[1].w == 0.3);
  CHECK(checkVelocityCommands(*commands));
  robot.odometry.push_back({2.5, 0.0, 0.0});
  const auto backwards = mrclamVelocityCommands(robot);
  CHECK(test::errorOf(backwards) == Error::kTimeOrder);
  REQUIRE(!backwards);
  CHECK(backwards.error().file == "Robot3_Odometry.dat");
  CHECK(backwards.error().message.find("robot 3, odometry record 5") != std::string::npos);
  robot.odometry.back() = {4.0, std::numeric_limits<double>::quiet_NaN(), 0.0};
  CHECK(test::errorOf(mrclamVelocityCommands(robot)) == Error::kNonFiniteInput);
}

TEST_CASE("interpolateGroundtruth: linear in position, shortest arc in heading, nothing outside or across gaps") {
  const std::vector<io::MrclamPose> groundtruth = {{10.0, 0.0, 0.0, 3.0}, {10.1, 1.0, 2.0, -3.0}, {11.0, 2.0, 2.0, 0.0}};
  const auto middle = io::interpolateGroundtruth(groundtruth, 10.05);
  REQUIRE(middle);
  CHECK(middle->x == doctest::Approx(0.5));
  CHECK(middle->y == doctest::Approx(1.0));
  // From 3 to -3 rad the short way is through pi: halfway is pi.
  CHECK(std::abs(wrapAngle(middle->heading - pi<double>)) < 1e-12);
  const auto at_sample = io::interpolateGroundtruth(groundtruth, 10.1);
  REQUIRE(at_sample);
  CHECK(at_sample->heading == -3.0);
  CHECK(!io::interpolateGroundtruth(groundtruth, 9.99));
  CHECK(!io::interpolateGroundtruth(groundtruth, 11.01));
  CHECK(!io::interpolateGroundtruth(groundtruth, 10.5));  // a 0.9 s gap
  CHECK(io::interpolateGroundtruth(groundtruth, 10.5, 1.0));
  CHECK(!io::interpolateGroundtruth(groundtruth, std::nan("")));
  CHECK(!io::interpolateGroundtruth({}, 10.0));
}

TEST_CASE("mrclamOdometrySamples and fitMrclamOdometryNoise on a small simulated robot") {
  io::MrclamDataset dataset;
  io::MrclamRobot robot;
  robot.subject = 1;
  for (int k = 0; k <= 600; ++k) robot.odometry.push_back({0.05 * k, 0.2, k % 200 < 100 ? 0.3 : -0.3});
  const auto commands = mrclamVelocityCommands(robot);
  REQUIRE(commands);
  // Groundtruth: the commands dead-reckoned, then a slowly growing error, at 50 Hz.
  for (int k = 0; k <= 1500; ++k) {
    const double t = 0.02 * k;
    const auto odometry = integrateVelocityCommands(*commands, -1.0, t, OdometryNoise<double>::zero());
    REQUIRE(odometry);
    robot.groundtruth.push_back({t, odometry->delta.x + 0.01 * std::sin(t), odometry->delta.y, odometry->delta.heading});
  }
  dataset.robots.push_back(robot);
  const auto samples = io::mrclamOdometrySamples(dataset, 1.0);
  REQUIRE(samples);
  CHECK(samples->size() == 30);  // [0, 30] s in 1 s windows, the last one ending with the record
  CHECK((*samples)[0].v == doctest::Approx(0.2));
  CHECK(io::fitMrclamOdometryNoise(dataset, 1.0));
  CHECK(test::errorOf(io::mrclamOdometrySamples(dataset, 0.0)) == Error::kTimeOrder);
  CHECK(test::errorOf(io::fitMrclamOdometryNoise(dataset, -1.0)) == Error::kTimeOrder);
  CHECK(test::errorOf(io::fitMrclamOdometryNoise(io::MrclamDataset{}, 1.0)) == Error::kEmptyInput);
}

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

}  // TEST_SUITE
