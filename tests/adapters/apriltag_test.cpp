// AprilTag detections into comap, from pixels: tag36h11 tags rendered into 640x480 camera images
// (support/tag_render.hpp: libapriltag's own codes, anti-aliased, blurred, noisy), found by
// libapriltag's detector, converted by observeAprilTag(), checked against the truth.
#include <comap/adapters/apriltag.hpp>

#include <comap/core/angles.hpp>
#include <comap/core/correspondence.hpp>
#include <comap/core/known_landmarks.hpp>
#include <comap/core/ml_pose_solver.hpp>

#include "support/error_checks.hpp"
#include "support/tag_render.hpp"

#include <doctest/doctest.h>

#include <apriltag/common/zarray.h>
#include <apriltag/tag36h11.h>

#include <Eigen/Cholesky>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

namespace {

/// libapriltag's detector for tag36h11 at full resolution, one thread.
class Tag36h11Detector {
 public:
  Tag36h11Detector() : family_(tag36h11_create()), detector_(apriltag_detector_create()) {
    apriltag_detector_add_family_bits(detector_, family_, 1);
    detector_->quad_decimate = 1.0f;  // at 2 (half resolution) the yaw RMS was 4.4 deg, NEES 12: far tags lose their corners
    detector_->nthreads = 1;
  }
  ~Tag36h11Detector() {
    apriltag_detector_destroy(detector_);
    tag36h11_destroy(family_);
  }
  Tag36h11Detector(const Tag36h11Detector&) = delete;
  Tag36h11Detector& operator=(const Tag36h11Detector&) = delete;

  apriltag_family_t* family() const { return family_; }

  /// Every detection in @p image, copied out (corners, id), with the detector's own records freed.
  std::vector<apriltag_detection_t> detect(comap::test::GrayImage& image) const {
    image_u8_t view{image.width, image.height, image.width, image.pixels.data()};
    zarray_t* found = apriltag_detector_detect(detector_, &view);
    std::vector<apriltag_detection_t> detections;
    for (int k = 0; k < zarray_size(found); ++k) {
      apriltag_detection_t* detection = nullptr;
      zarray_get(found, k, &detection);
      apriltag_detection_t copy = *detection;
      copy.H = nullptr;  // freed below with the rest
      detections.push_back(copy);
    }
    apriltag_detections_destroy(found);
    return detections;
  }

 private:
  apriltag_family_t* family_;
  apriltag_detector_t* detector_;
};

const comap::PinholeCamera kCamera{500.0, 500.0, 319.5, 239.5, {}};

}  // namespace

TEST_SUITE("apriltag") {
TEST_CASE("rendered tag36h11 tags at 1 to 4 m and up to 60 deg off-axis: errors within the targets, NEES of 3 degrees") {
  const Tag36h11Detector detector;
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
    auto image = comap::test::renderTags(kCamera, {{detector.family(), index, T_camera_tag, 0.16}}, {}, rng);
    const auto detections = detector.detect(image);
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
  const Tag36h11Detector detector;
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
  auto image = comap::test::renderTags(camera, {{detector.family(), 7, T_camera_tag, 0.16}}, {}, rng);
  const auto detections = detector.detect(image);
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
}
