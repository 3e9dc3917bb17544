// AprilTag detections into comap, from pixels: tag36h11 tags rendered into 640x480 camera images
// (support/tag_render.hpp: libapriltag's own codes, anti-aliased, blurred, noisy), found by
// libapriltag's detector, converted by observeAprilTag(), checked against the truth.
#include <comap/adapters/apriltag.hpp>
#include <comap/adapters/apriltag_detector.hpp>

#include <comap/core/angles.hpp>
#include <comap/core/correspondence.hpp>
#include <comap/core/known_landmarks.hpp>
#include <comap/core/ml_pose_solver.hpp>
#include <comap/io/map_csv.hpp>
#include <comap/map/shared_map.hpp>

#include "support/error_checks.hpp"
#include "support/tag_render.hpp"
#include "support/tag_room.hpp"

#include <doctest/doctest.h>


#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <sstream>
#include <string>
#include <memory>
#include <random>
#include <vector>

namespace {

/// libapriltag's tag36h11 detector as the adapter documents it: full resolution, one thread.
std::vector<apriltag_detection_t> detectIn(const comap::AprilTagDetector& detector, const comap::test::GrayImage& image) {
  return detector.detect(image.pixels.data(), image.width, image.height, image.width);
}

const comap::PinholeCamera kCamera{500.0, 500.0, 319.5, 239.5, {}};

}  // namespace

TEST_SUITE("apriltag") {
TEST_CASE("rendered tag36h11 tags at 1 to 4 m and up to 60 deg off-axis: errors within the targets, NEES of 3 degrees") {
  const comap::AprilTagDetector detector(comap::AprilTagFamily::kTag36h11);
  const Eigen::Isometry3d T_robot_camera = comap::test::forwardCamera(0.5);
  comap::TagObservationOptions options;
  options.tag_size = 0.16;
  options.T_robot_camera = T_robot_camera;
  std::mt19937 rng(20261221);
  std::uniform_real_distribution<double> range_of(1.0, 4.0), bearing_of(-0.35, 0.35), turn_of(-M_PI / 3.0, M_PI / 3.0),
      height_of(-0.05, 0.05);
  // Renders until 200 are converted: a tag far and turned (4 m at 60 deg: 20 x 10 px) may go
  // undetected or be refused as too small (kTooSmall), which at most a tenth may.
  const int renders = 200, max_tries = 220;
  int found = 0, tries = 0, missed = 0, corner_count = 0, ambiguous = 0, oriented = 0;
  double nees = 0.0, range_squared = 0.0, range_budget = 0.0, bearing_squared = 0.0, yaw_squared = 0.0, corner_squared = 0.0;
  for (int k = 0; found < renders && tries < max_tries; ++k, ++tries) {
    CAPTURE(k);
    const double range = range_of(rng), bearing = bearing_of(rng), turn = turn_of(rng);
    const Eigen::Vector3d centre(range * std::cos(bearing), range * std::sin(bearing), 0.5 + height_of(rng));
    const double yaw = comap::wrapAngle(bearing + M_PI + turn);  // facing the robot, turned by `turn`
    const int index = 1 + k % 40;
    const Eigen::Isometry3d T_camera_tag = T_robot_camera.inverse() * comap::test::robotTagPose(centre, yaw);
    auto image = comap::test::renderTags(kCamera, {{detector.tags(), index, T_camera_tag, 0.16}}, {}, rng);
    const auto detections = detectIn(detector, image);
    REQUIRE(detections.size() <= 1);
    if (detections.empty()) {
      ++missed;
      continue;
    }
    REQUIRE(detections.front().id == index);
    // The corners' error: against the truth's corners, in the detection's order (nearest first).
    const auto square = comap::detail::squareCorners(0.16);
    for (const auto& p : detections.front().p) {
      double nearest = 1e9;
      for (const auto& corner : square) {
        const Eigen::Vector3d c = T_camera_tag * corner;
        // libapriltag's pixel convention, as observeAprilTag() corrects it
        const Eigen::Vector2d detected(p[0] - 0.5, p[1] - 0.5);
        nearest = std::min(nearest, (kCamera.project(Eigen::Vector2d(c.x() / c.z(), c.y() / c.z())) - detected).norm());
      }
      corner_squared += nearest * nearest / 2.0;  // per coordinate
      ++corner_count;
    }
    const auto measurement = comap::observeAprilTag(detections.front(), kCamera, options);
    if (!measurement && measurement.error() == comap::Error::kTooSmall) {
      ++missed;
      continue;
    }
    REQUIRE_MESSAGE(measurement, comap::test::messageOf(measurement));
    ++found;
    const auto& o = measurement->observation;
    CHECK(o.id == index);
    CHECK(o.oriented == !measurement->yaw_ambiguous);
    const Eigen::Vector3d error(o.p_robot.x() - centre.x(), o.p_robot.y() - centre.y(), comap::wrapAngle(o.yaw - yaw));
    if (measurement->yaw_ambiguous) {  // a point: its 2 degrees, scaled to 3 for the mean below
      ++ambiguous;
      nees += 1.5 * error.head<2>().dot(measurement->covariance.topLeftCorner<2, 2>().ldlt().solve(error.head<2>()));
    } else {
      nees += error.dot(measurement->covariance.ldlt().solve(error));
      yaw_squared += error.z() * error.z();
      ++oriented;
    }
    const double range_error = o.p_robot.norm() - centre.head<2>().norm();
    range_squared += range_error * range_error;
    range_budget += std::pow(0.01 * range + 0.01, 2);
    bearing_squared += std::pow(comap::wrapAngle(std::atan2(o.p_robot.y(), o.p_robot.x()) - bearing), 2);
    CHECK(measurement->obliquity <= M_PI / 3.0 + 0.4);
  }
  const double corner_rms = std::sqrt(corner_squared / corner_count);
  INFO("corners " << corner_rms << " px RMS; range " << std::sqrt(range_squared / renders) << " m (budget "
                     << std::sqrt(range_budget / renders) << "), bearing " << std::sqrt(bearing_squared / renders) * 180.0 / M_PI
                     << " deg, yaw " << std::sqrt(yaw_squared / oriented) * 180.0 / M_PI << " deg, NEES " << nees / renders
                     << ", missed " << missed << ", yaw ambiguous " << ambiguous);
  REQUIRE(found == renders);
  CHECK(missed <= 20);
  CHECK(corner_rms <= options.pixel_sigma);  // the documented default covers the detector's corners
  CHECK(corner_rms >= 0.3 * options.pixel_sigma);
  // Targets: RMS range error <= 1 % of the range + 0.01 m, bearing <= 0.5 deg, yaw <= 3 deg.
  CHECK(std::sqrt(range_squared / renders) <= std::sqrt(range_budget / renders));
  CHECK(std::sqrt(bearing_squared / renders) <= 0.5 * M_PI / 180.0);
  CHECK(std::sqrt(yaw_squared / oriented) <= 3.0 * M_PI / 180.0);  // of those given a yaw
  CHECK(ambiguous <= renders / 10);
  // The NEES mean of (x, y, yaw) within [0.7, 1.5] times its 3 degrees of freedom.
  CHECK(nees / renders >= 0.7 * 3.0);
  CHECK(nees / renders <= 1.5 * 3.0);
}

TEST_CASE("one known tag localizes a robot from its image, through a distorted lens") {
  const comap::AprilTagDetector detector(comap::AprilTagFamily::kTag36h11);
  comap::PinholeCamera camera = kCamera;
  camera.distortion = {-0.25, 0.08, 0.001, -0.0005, 0.0};  // a wide lens's barrel distortion
  const Eigen::Isometry3d T_robot_camera = comap::test::forwardCamera(0.5);
  // The robot at (1, 0.5, 0.4) in the map sees tag 7 2.6 m away, 22 deg to its left (near the
  // image's edge, where the lens bends most), turned 0.2 rad from facing it, its centre 0.5 m up.
  const comap::Pose2<double> truth{1.0, 0.5, 0.4};
  const Eigen::Vector2d tag_robot(2.4, 1.0);
  const double tag_yaw_robot = comap::wrapAngle(std::atan2(tag_robot.y(), tag_robot.x()) + M_PI + 0.2);
  const Eigen::Vector2d tag_map = truth * tag_robot;
  const double tag_yaw_map = comap::wrapAngle(tag_yaw_robot + truth.heading);
  const Eigen::Isometry3d T_camera_tag =
      T_robot_camera.inverse() * comap::test::robotTagPose({tag_robot.x(), tag_robot.y(), 0.5}, tag_yaw_robot);
  std::mt19937 rng(7);
  auto image = comap::test::renderTags(camera, {{detector.tags(), 7, T_camera_tag, 0.16}}, {}, rng);
  const auto detections = detectIn(detector, image);
  REQUIRE(detections.size() == 1);
  comap::TagObservationOptions options;
  options.tag_size = 0.16;
  options.T_robot_camera = T_robot_camera;
  const auto measurement = comap::observeAprilTag(detections.front(), camera, options);
  REQUIRE(measurement);
  CHECK(measurement->rms_reprojection <= 1.0);
  // Without the distortion model the same corners give a pose off by far more than its sigma.
  const auto ignoring = comap::observeAprilTag(detections.front(), kCamera, options);
  comap::KnownLandmarks<double> known;
  REQUIRE(known.addOriented(7, tag_map, tag_yaw_map));
  const auto pose = comap::solvePoseMaximumLikelihood(comap::associate(known, {measurement->observation}).known);
  REQUIRE(pose);
  const Eigen::Vector3d error(pose->T_map_robot.x - truth.x, pose->T_map_robot.y - truth.y, comap::wrapAngle(pose->T_map_robot.heading - truth.heading));
  CHECK(error.head<2>().norm() <= 0.05);
  CHECK(std::abs(error.z()) <= 0.03);
  CHECK(error.dot(pose->cov_pose.ldlt().solve(error)) <= 16.3);  // chi-square(3) at 0.999
  if (ignoring) {
    CHECK((ignoring->observation.p_robot - measurement->observation.p_robot).norm() >
          3.0 * std::sqrt(measurement->covariance.topLeftCorner<2, 2>().trace()));
  }
}

TEST_CASE("tags too small, too oblique or of a bad camera are refused with a named reason") {
  comap::TagObservationOptions options;
  options.tag_size = 0.16;
  const auto square = comap::detail::squareCorners(0.16);
  const auto cornersOf = [&](const Eigen::Isometry3d& T_camera_tag) {
    std::array<Eigen::Vector2d, 4> corners;
    for (std::size_t k = 0; k < 4; ++k) {
      const Eigen::Vector3d c = T_camera_tag * square[k];
      corners[k] = kCamera.project(Eigen::Vector2d(c.x() / c.z(), c.y() / c.z()));
    }
    return corners;
  };
  const auto facing = [](double distance, double turn) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::AngleAxisd(M_PI + turn, Eigen::Vector3d::UnitY()).toRotationMatrix();  // normal towards the camera
    pose.translation() = Eigen::Vector3d(0.0, 0.0, distance);
    return pose;
  };
  // Noise-free corners: the pose back exactly.
  const auto exact = comap::observeTagCorners(3, cornersOf(facing(2.0, 0.3)), kCamera, options);
  REQUIRE(exact);
  CHECK(exact->obliquity == doctest::Approx(0.3).epsilon(1e-6));
  CHECK(exact->T_camera_tag.translation().isApprox(Eigen::Vector3d(0.0, 0.0, 2.0), 1e-9));
  CHECK(exact->rms_reprojection <= 1e-6);
  CHECK(comap::test::errorOf(comap::observeTagCorners(3, cornersOf(facing(9.0, 0.0)), kCamera, options)) == comap::Error::kTooSmall);
  CHECK(comap::test::errorOf(comap::observeTagCorners(3, cornersOf(facing(1.0, 1.3)), kCamera, options)) == comap::Error::kTooOblique);
  auto bad = options;
  bad.tag_size = 0.0;
  CHECK(comap::test::errorOf(comap::observeTagCorners(3, cornersOf(facing(2.0, 0.3)), kCamera, bad)) == comap::Error::kInvalidSize);
  bad = options;
  bad.pixel_sigma = -1.0;
  CHECK(comap::test::errorOf(comap::observeTagCorners(3, cornersOf(facing(2.0, 0.3)), kCamera, bad)) == comap::Error::kInvalidCovariance);
  comap::PinholeCamera no_focal = kCamera;
  no_focal.fx = 0.0;
  CHECK(comap::test::errorOf(comap::observeTagCorners(3, cornersOf(facing(2.0, 0.3)), no_focal, options)) == comap::Error::kInvalidSize);
  auto corners = cornersOf(facing(2.0, 0.3));
  corners[2].x() = std::numeric_limits<double>::quiet_NaN();
  CHECK(comap::test::errorOf(comap::observeTagCorners(3, corners, kCamera, options)) == comap::Error::kNonFiniteInput);
  // A tag flat on the floor (normal up in the robot frame) has no yaw.
  comap::TagObservationOptions robot = options;
  robot.T_robot_camera = comap::test::forwardCamera(0.5);
  Eigen::Isometry3d floor_tag = Eigen::Isometry3d::Identity();
  floor_tag.translation() = Eigen::Vector3d(1.5, 0.0, 0.0);
  CHECK(comap::test::errorOf(comap::observeTagCorners(3, cornersOf(robot.T_robot_camera.inverse() * floor_tag), kCamera, robot)) ==
        comap::Error::kDegenerateGeometry);
}

TEST_CASE("two robots map the study's room from their images: pixels to map CSV") {
  const comap::test::TagRoom room = comap::test::studyTagRoom();
  const comap::AprilTagDetector detector(comap::AprilTagFamily::kTag36h11);
  comap::SharedMap<double> map;
  for (const auto& tag : room.tags) {
    if (tag.known) REQUIRE(map.addOrientedKnownLandmark(tag.id, tag.p_map, tag.yaw_map));
  }
  std::mt19937 rng(2017);
  comap::TagObservationOptions options;
  options.tag_size = room.tag_size;
  std::map<std::string, std::map<comap::LandmarkId, comap::Observation<double>>> seen;  // the most certain view of each
  int detected = 0, rendered = 0;
  for (const auto& view : room.views) {
    const auto placed = comap::test::visibleTags(room, view, detector.tags());
    rendered += int(placed.size());
    const auto image = comap::test::renderView(room, view, detector.tags(), rng);
    options.T_robot_camera = comap::test::pannedCamera(room.camera_height, view.pan);
    for (const auto& detection : detectIn(detector, image)) {
      const auto measurement = comap::observeAprilTag(detection, room.camera, options);
      REQUIRE_MESSAGE(measurement, comap::test::messageOf(measurement));
      ++detected;
      const auto& o = measurement->observation;
      auto& kept = seen[view.robot];
      if (kept.count(o.id) == 0 || o.covariance.trace() < kept.at(o.id).covariance.trace()) kept[o.id] = o;
    }
  }
  CHECK(detected == rendered);  // every tag in view found, nothing else
  for (const auto& [name, truth] : room.robots) {
    std::vector<comap::Observation<double>> observations;
    for (const auto& [id, observation] : seen[name]) observations.push_back(observation);
    REQUIRE(map.addRobot(name, observations));
  }
  map.solve();
  // Through the map CSV, as comap-tags writes it: 3 decimals, read back.
  std::istringstream csv(comap::io::mapCsvString(map));
  const auto rows = comap::io::readMapCsv<double>(csv, "map.csv");
  REQUIRE_MESSAGE(rows, comap::io::toString(rows.error()));
  REQUIRE(rows->robots.size() == room.robots.size());
  for (const auto& robot : rows->robots) {
    const comap::Pose2<double> truth = comap::test::robotPose(room, robot.name);
    INFO(robot.name << " at " << robot.T_map_robot.x << ", " << robot.T_map_robot.y << ", " << robot.T_map_robot.heading);
    CHECK(std::hypot(robot.T_map_robot.x - truth.x, robot.T_map_robot.y - truth.y) <= 0.05);
    CHECK(std::abs(comap::wrapAngle(robot.T_map_robot.heading - truth.heading)) <= 0.03);
  }
  int unknown = 0;
  for (const auto& tag : room.tags) unknown += tag.known ? 0 : 1;
  REQUIRE(int(rows->unknown_landmarks.size()) == unknown);  // each seen by one robot at least
  for (const auto& landmark : rows->unknown_landmarks) {
    const auto truth = std::find_if(room.tags.begin(), room.tags.end(), [&](const auto& tag) { return tag.id == landmark.id; });
    REQUIRE(truth != room.tags.end());
    INFO("tag " << landmark.id << " at " << landmark.p_map.transpose());
    CHECK((landmark.p_map - truth->p_map).norm() <= 0.05);
    REQUIRE(landmark.yaw.has_value());
    CHECK(std::abs(comap::wrapAngle(*landmark.yaw - truth->yaw_map)) <= 0.1);
  }
}

TEST_CASE("AprilTagDetector: families by name, and an empty image has no detections") {
  CHECK((comap::aprilTagFamilyNamed("tag36h11").value() == comap::AprilTagFamily::kTag36h11));
  CHECK(std::string(comap::toString(comap::AprilTagFamily::kTagStandard41h12)) == "tagStandard41h12");
  CHECK(comap::test::errorOf(comap::aprilTagFamilyNamed("36h11")) == comap::Error::kMalformedInput);
  CHECK(comap::aprilTagFamilyNames().find("tagCircle21h7") != std::string::npos);
  const comap::AprilTagDetector detector(comap::AprilTagFamily::kTag25h9);
  CHECK((detector.family() == comap::AprilTagFamily::kTag25h9));
  CHECK(detector.detect(nullptr, 0, 0, 0).empty());
  const std::vector<std::uint8_t> grey(64 * 48, 128);
  CHECK(detector.detect(grey.data(), 64, 48, 32).empty());  // a stride below the width
  CHECK(detector.detect(grey.data(), 64, 48, 64).empty());  // nothing in a plain image
}
}
