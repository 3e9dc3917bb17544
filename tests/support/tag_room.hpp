// The study's room with AprilTags for its marks (sim::studyExperiment1's places and ids, as
// tag36h11 tags 0.16 m wide, their centres 0.35 m up), seen by its two robots' cameras turned
// to a few pans: the tags each view sees (in front, facing it, not behind a wall, inside the
// image), rendered by tag_render.hpp. Shared by the AprilTag tests and comap-render-tag-room.
#pragma once

#include "support/tag_render.hpp"

#include <comap/core/geometry.hpp>
#include <comap/core/pose2.hpp>
#include <comap/sim/scenario.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace comap::test {

struct RoomTag {
  LandmarkId id = 0;
  Eigen::Vector2d p_map = Eigen::Vector2d::Zero();
  double yaw_map = 0.0;  ///< its outward normal's direction [rad]
  bool known = false;
};

/// One picture: which robot took it, and the camera's pan from straight ahead [rad].
struct RoomView {
  std::string robot;
  double pan = 0.0;
};

struct TagRoom {
  std::vector<RoomTag> tags;
  std::vector<std::pair<std::string, Pose2<double>>> robots;
  std::vector<RoomView> views;
  std::vector<Segment2<double>> walls;
  comap::PinholeCamera camera{500.0, 500.0, 319.5, 239.5, {}};
  double camera_height = 0.45;  ///< [m], level, at the robot's origin
  double tag_height = 0.35;     ///< the tags' centres [m]
  double tag_size = 0.16;       ///< [m]
};

/// The study's experiment 1 with tags: 68 on the top wall and the free-standing 119 and 85 known
/// (with their yaws), 84, 107, 108, 112 and 114 on the walls unknown; bluenao at (0.75, 0.60)
/// and orangenao at (1.80, 0.40), both facing +y; bluenao takes 4 pictures (its last sees 68 and
/// 119 again, which it saw in the first two), orangenao 3.
inline TagRoom studyTagRoom() {
  const double pi = 3.14159265358979323846;
  TagRoom room;
  room.walls = sim::studyWalls<double>();
  room.tags = {{68, {1.11, 2.40}, -pi / 2, true},  {119, {1.60, 1.89}, -pi / 2, true}, {85, {0.75, 2.15}, -pi / 2, true},
               {84, {1.16, 0.84}, pi, false},      {107, {0.00, 0.50}, 0.0, false},    {108, {1.23, 0.40}, 0.0, false},
               {112, {1.23, 0.65}, 0.0, false},    {114, {2.40, 0.30}, pi, false}};
  room.robots = {{"bluenao", Pose2<double>{0.75, 0.60, 1.57}}, {"orangenao", Pose2<double>{1.80, 0.40, 1.57}}};
  room.views = {{"bluenao", 0.0},   {"bluenao", -1.05},  {"bluenao", 1.57}, {"bluenao", -0.5},
                {"orangenao", 0.0}, {"orangenao", 1.31}, {"orangenao", -1.57}};
  return room;
}

/// The camera's optical frame in the robot's: forwardCamera(@p height) turned by @p pan about z.
inline Eigen::Isometry3d pannedCamera(double height, double pan) {
  Eigen::Isometry3d pose = forwardCamera(height);
  pose.linear() = Eigen::AngleAxisd(pan, Eigen::Vector3d::UnitZ()).toRotationMatrix() * pose.linear();
  return pose;
}

/// The robot's pose in @p room by name (the first robot for an unknown name).
inline Pose2<double> robotPose(const TagRoom& room, const std::string& name) {
  for (const auto& [robot, pose] : room.robots) {
    if (robot == name) return pose;
  }
  return room.robots.front().second;
}

/// The tags @p view sees, placed for renderTags(): in front of the camera, facing it within
/// 70 deg, the line of sight to the centre crossing no wall (but the tag's own), all four corners
/// 4 px inside the image.
inline std::vector<PlacedTag> visibleTags(const TagRoom& room, const RoomView& view, apriltag_family_t* family) {
  const Pose2<double> robot = robotPose(room, view.robot);
  const Eigen::Isometry3d T_robot_camera = pannedCamera(room.camera_height, view.pan);
  const Eigen::Vector2d camera_map = robot * T_robot_camera.translation().head<2>();
  std::vector<PlacedTag> placed;
  for (const RoomTag& tag : room.tags) {
    const Eigen::Vector2d to_camera = camera_map - tag.p_map;
    const Eigen::Vector2d normal(std::cos(tag.yaw_map), std::sin(tag.yaw_map));
    if (!(normal.dot(to_camera) > std::cos(70.0 * 3.14159265358979323846 / 180.0) * to_camera.norm())) continue;
    const Segment2<double> sight{camera_map, tag.p_map + 0.01 * to_camera.normalized()};
    bool hidden = false;
    for (const auto& wall : room.walls) hidden = hidden || segmentsIntersect(sight, wall);
    if (hidden) continue;
    const Eigen::Vector2d centre_robot = robot.inverse() * tag.p_map;
    const Eigen::Isometry3d T_camera_tag =
        T_robot_camera.inverse() * robotTagPose({centre_robot.x(), centre_robot.y(), room.tag_height}, tag.yaw_map - robot.heading);
    bool inside = true;
    for (const auto& corner : comap::detail::squareCorners(room.tag_size)) {
      const Eigen::Vector3d c = T_camera_tag * corner;
      if (!(c.z() > 0.05)) {
        inside = false;
        break;
      }
      const Eigen::Vector2d pixel = room.camera.project(Eigen::Vector2d(c.x() / c.z(), c.y() / c.z()));
      inside = inside && pixel.x() >= 4.0 && pixel.x() <= 635.0 && pixel.y() >= 4.0 && pixel.y() <= 475.0;
    }
    if (inside) placed.push_back(PlacedTag{family, int(tag.id), T_camera_tag, room.tag_size});
  }
  return placed;
}

/// The picture @p view takes (the tags it sees on a plain grey wall, blurred and noisy).
inline GrayImage renderView(const TagRoom& room, const RoomView& view, apriltag_family_t* family, std::mt19937& rng) {
  return renderTags(room.camera, visibleTags(room, view, family), TagRenderOptions{}, rng);
}

}  // namespace comap::test
