#include <comap/io/mrclam_snapshots.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>

namespace {

namespace io = comap::io;

/// Robot 1 still at (1, 2, 0.5) from t = 0 to 2.5 s, then driving off along x at 0.5 m/s;
/// groundtruth at 50 Hz; landmarks 6, 7, 8 (barcodes 60, 70, 80), robot 2 (barcode 20).
io::MrclamDataset stillThenMoving() {
  io::MrclamDataset dataset;
  for (const auto& [subject, barcode] : std::map<int, int>{{1, 10}, {2, 20}, {6, 60}, {7, 70}, {8, 80}}) {
    dataset.barcode_of_subject[subject] = barcode;
    dataset.subject_of_barcode[barcode] = subject;
  }
  io::MrclamRobot robot;
  robot.subject = 1;
  for (int i = 0; i <= 250; ++i) {
    const double t = 0.02 * i;
    const double x = t <= 2.5 ? 1.0 : 1.0 + 0.5 * (t - 2.5);
    // Still: a wobble of +-2 mm and +-2 mrad around the pose, mean zero over each 0.04 s.
    const double wobble = (i % 2 == 0 ? 1.0 : -1.0) * (t <= 2.5 ? 0.002 : 0.0);
    robot.groundtruth.push_back({t, x + wobble, 2.0, 0.5 + wobble});
  }
  // Every 0.1 s from t = 0.05: landmarks 6, 7, 8 in turn; at 0.35 s also robot 2 and a stray barcode.
  for (int i = 0; i < 40; ++i) {
    const double t = 0.05 + 0.1 * i;
    const int barcode = 60 + 10 * (i % 3);
    robot.measurements.push_back({t, barcode, 2.0 + 0.01 * (i % 2), 0.1 * (i % 3)});
  }
  robot.measurements.insert(robot.measurements.begin() + 4, {0.35, 20, 3.0, -0.2});
  robot.measurements.insert(robot.measurements.begin() + 5, {0.35, 99, 1.0, 0.0});
  dataset.robots.push_back(robot);
  return dataset;
}

}  // namespace

TEST_SUITE("io/mrclam_snapshots") {
TEST_CASE("mrclamSnapshots cuts windows of at most one second while the robot stands still") {
  const auto dataset = stillThenMoving();
  const auto snapshots = io::mrclamSnapshots(dataset, 0);
  // Still until 2.5 s: windows [0.05, 1.05], [1.15, 2.15], then [2.25, 2.45] (moving from 2.5 s,
  // 1 cm away by 2.52 s) sees landmarks 6, 7, 8 too; nothing after.
  REQUIRE(snapshots.size() == 3);
  CHECK(snapshots[0].begin == doctest::Approx(0.05));
  CHECK(snapshots[0].end == doctest::Approx(1.05));
  CHECK(snapshots[1].begin == doctest::Approx(1.15));
  CHECK(snapshots[1].end == doctest::Approx(2.15));
  CHECK(snapshots[2].begin == doctest::Approx(2.25));
  CHECK(snapshots[2].end <= 2.55);
  for (const auto& snapshot : snapshots) {
    CHECK(snapshot.robot == 1);
    CHECK(snapshot.truth.x == doctest::Approx(1.0).epsilon(1e-3));
    CHECK(snapshot.truth.y == doctest::Approx(2.0));
    CHECK(snapshot.truth.heading == doctest::Approx(0.5).epsilon(1e-3));
    REQUIRE(snapshot.landmarks.size() == 3);
    CHECK(snapshot.landmarks[0].subject == 6);
    CHECK(snapshot.landmarks[2].subject == 8);
  }
  // The first window fuses 11 measurements of 6, 7, 8 (4, 4, 3) plus robot 2 and one stray barcode.
  const auto& first = snapshots[0];
  CHECK(first.landmarks[0].count == 4);
  CHECK(first.landmarks[1].count == 4);
  CHECK(first.landmarks[2].count == 3);
  CHECK(first.landmarks[1].bearing == doctest::Approx(0.1));
  CHECK(first.landmarks[0].range == doctest::Approx(2.005));
  REQUIRE(first.robots.size() == 1);
  CHECK(first.robots[0].subject == 2);
  CHECK(first.robots[0].range == 3.0);
  CHECK(first.unknown_barcodes == 1);
}

TEST_CASE("mrclamSnapshots keeps only windows that saw enough distinct landmarks") {
  auto dataset = stillThenMoving();
  io::MrclamSnapshotOptions options;
  options.min_landmarks = 4;
  CHECK(io::mrclamSnapshots(dataset, 0, options).empty());
  options.min_landmarks = 3;
  options.max_translation = 0.001;  // the 2 mm wobble breaks every window
  CHECK(io::mrclamSnapshots(dataset, 0, options).empty());
  CHECK(io::mrclamSnapshots(dataset, 3).empty());  // no such robot
}

TEST_CASE("mrclamSnapshots on Dataset 7 finds still windows of every robot" *
          doctest::skip(!std::filesystem::exists(std::filesystem::path(COMAP_SHARED_DATA_DIR) / "mrclam" / "Dataset7"))) {
  const auto dataset =
      io::readMrclamDataset((std::filesystem::path(COMAP_SHARED_DATA_DIR) / "mrclam" / "Dataset7").string());
  REQUIRE(dataset);
  std::size_t total = 0;
  for (std::size_t k = 0; k < 5; ++k) {
    const auto snapshots = io::mrclamSnapshots(*dataset, k);
    MESSAGE("robot " << k + 1 << ": " << snapshots.size() << " snapshots");
    CHECK(snapshots.size() > 10);
    for (const auto& snapshot : snapshots) {
      CHECK(snapshot.end - snapshot.begin <= 1.0);
      CHECK(snapshot.landmarks.size() >= 3);
    }
    total += snapshots.size();
  }
  MESSAGE(total << " snapshots in all");
}
}  // TEST_SUITE
