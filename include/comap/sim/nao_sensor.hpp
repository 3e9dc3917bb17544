/// @file
/// A NAO-like Naomark sensor: head sweeps over marks at known map positions, producing what
/// ALLandMarkDetection gives (id, alpha, beta, sizeX, sizeY and the camera pose of the image).
#pragma once

#include <comap/angles.hpp>
#include <comap/angular_size.hpp>
#include <comap/naomark.hpp>
#include <comap/pose2.hpp>
#include <comap/transform_chain.hpp>
#include <comap/types.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace comap::sim {

/// Degrees to radians.
template <typename Scalar> constexpr Scalar degrees(double value) {
  return static_cast<Scalar>(value * pi<double> / 180.0);
}

/// NAO's head and top camera. Defaults: NAO V5 top camera (60.97 x 47.64 deg field of view),
/// head-to-camera offset of the V4+ head (x 0.05871, z 0.06364, tilt 1.2 deg), neck height chosen
/// so the camera is 0.50 m above the floor with the head level.
template <typename Scalar> struct NaoCamera {
  Scalar horizontal_fov = degrees<Scalar>(60.97);
  Scalar vertical_fov = degrees<Scalar>(47.64);
  Scalar neck_height = Scalar(0.43636);           ///< HeadYaw axis above the floor [m]
  Vector3<Scalar> p_head_camera = Vector3<Scalar>(Scalar(0.05871), Scalar(0), Scalar(0.06364));
  Scalar camera_tilt = Scalar(0.0209);            ///< camera pitch in the head frame [rad], > 0 down
};

/// @brief T_robot_camera for head angles (yaw > 0 left, pitch > 0 down):
/// Trans(0, 0, neck) * Rz(yaw) * Ry(pitch) * Trans(p_head_camera) * Ry(tilt).
template <typename Scalar>
Isometry3<Scalar> cameraInRobot(const NaoCamera<Scalar>& camera, Scalar head_yaw, Scalar head_pitch = Scalar(0)) {
  Isometry3<Scalar> T_robot_head = Isometry3<Scalar>::Identity();
  T_robot_head.translation() = Vector3<Scalar>(Scalar(0), Scalar(0), camera.neck_height);
  T_robot_head.linear() = from3DRotation(Scalar(0), head_pitch, head_yaw);
  Isometry3<Scalar> T_head_camera = Isometry3<Scalar>::Identity();
  T_head_camera.translation() = camera.p_head_camera;
  T_head_camera.linear() = from3DRotation(Scalar(0), camera.camera_tilt, Scalar(0));
  return T_robot_head * T_head_camera;
}

/// A printed mark fixed in the map: centre at (x, y) [m] and height above the floor [m].
template <typename Scalar> struct SimulatedMark {
  LandmarkId id = 0;
  Vector2<Scalar> p_map = Vector2<Scalar>::Zero();
  Scalar height = Scalar(0.10);
};

/// Options of simulateSweeps().
template <typename Scalar> struct SweepSimulationOptions {
  NaoCamera<Scalar> camera;
  Scalar mark_diameter = Scalar(0.155);  ///< printed disc diameter [m] (the study's marks)
  Scalar yaw_min = -pi<Scalar> / Scalar(2);
  Scalar yaw_max = pi<Scalar> / Scalar(2);
  int num_sweeps = 3;
  /// The head yaw at a sighting is drawn so the mark lies within (1 - border_fraction) of the half
  /// field of view; marks beyond the sweep limits are seen from the limit if they are in view.
  Scalar border_fraction = Scalar(0.1);
  /// Gaussian noise added to alpha, beta and sizeX [rad]; default half a QVGA pixel each.
  NaomarkNoise<Scalar> noise;
};

/// @brief Simulate the study's head sweeps by a robot at T_map_robot. A mark is seen in a sweep
/// when its bearing lies within the sweep plus half the horizontal field of view and it falls
/// inside the vertical field of view; the head yaw at the sighting is drawn uniformly among the
/// yaws that keep it in view. No occlusion, size window or tilt limit (see the simulator issue).
/// @return one vector of detections per sweep, noise added, in mark order
template <typename Scalar>
std::vector<std::vector<MarkDetection<Scalar>>> simulateSweeps(const Pose2<Scalar>& T_map_robot,
                                                               const std::vector<SimulatedMark<Scalar>>& marks,
                                                               const SweepSimulationOptions<Scalar>& options,
                                                               std::mt19937& rng) {
  std::normal_distribution<double> gaussian(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Pose2<Scalar> T_robot_map = T_map_robot.inverse();
  const Scalar half_hfov = options.camera.horizontal_fov / Scalar(2);
  const Scalar margin = (Scalar(1) - options.border_fraction) * half_hfov;
  std::vector<std::vector<MarkDetection<Scalar>>> sweeps(static_cast<std::size_t>(std::max(options.num_sweeps, 0)));
  for (auto& sweep : sweeps) {
    for (const auto& mark : marks) {
      const Vector2<Scalar> p_robot = T_robot_map * mark.p_map;
      const Scalar bearing = std::atan2(p_robot.y(), p_robot.x());
      const Scalar yaw_low = std::max(options.yaw_min, bearing - margin);
      const Scalar yaw_high = std::min(options.yaw_max, bearing + margin);
      const Scalar yaw = yaw_low <= yaw_high ? yaw_low + static_cast<Scalar>(unit(rng)) * (yaw_high - yaw_low)
                                             : std::clamp(bearing, options.yaw_min, options.yaw_max);
      const Isometry3<Scalar> T_robot_camera = cameraInRobot(options.camera, yaw);
      const Vector3<Scalar> p_camera =
          T_robot_camera.inverse() * Vector3<Scalar>(p_robot.x(), p_robot.y(), mark.height);
      const Scalar distance = p_camera.norm();
      const Scalar alpha = std::atan2(p_camera.y(), p_camera.x());
      const Scalar beta = std::atan2(-p_camera.z(), p_camera.template head<2>().norm());
      if (std::abs(beta) > options.camera.vertical_fov / Scalar(2) || std::abs(alpha) > half_hfov) continue;
      const auto size = angularSizeFromDistance(options.mark_diameter, distance);
      if (!size) continue;
      MarkDetection<Scalar> detection;
      detection.id = mark.id;
      detection.alpha = alpha + options.noise.sigma_alpha * static_cast<Scalar>(gaussian(rng));
      detection.beta = beta + options.noise.sigma_beta * static_cast<Scalar>(gaussian(rng));
      detection.size_x = *size + options.noise.sigma_size * static_cast<Scalar>(gaussian(rng));
      detection.size_y = detection.size_x;
      detection.T_robot_camera = T_robot_camera;
      sweep.push_back(detection);
    }
  }
  return sweeps;
}

}  // namespace comap::sim
