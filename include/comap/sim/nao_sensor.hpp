/// @file
/// A NAO-like Naomark sensor: head sweeps over marks at known map positions among walls, producing
/// what ALLandMarkDetection gives (id, alpha, beta, sizeX, sizeY and the camera pose of the image),
/// with NAOqi's detectability limits (apparent size, tilt), occlusion, noise and misreads.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/angular_size.hpp>
#include <comap/core/geometry.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/naomark.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/transform_chain.hpp>
#include <comap/core/types.hpp>
#include <comap/map/scenario.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <random>
#include <vector>

namespace comap::sim {

/// Degrees to radians.
template <typename Scalar> constexpr Scalar degrees(double value) {
  return static_cast<Scalar>(value * pi<double> / 180.0);
}

/// NAO's head and top camera. Defaults: NAO V5 top camera (60.97 x 47.64 deg field of view) at
/// QVGA (320 x 240 px), head-to-camera offset of the V4+ head (x 0.05871, z 0.06364, tilt 1.2 deg),
/// neck height chosen so the camera is 0.50 m above the floor with the head level.
template <typename Scalar> struct NaoCamera {
  Scalar horizontal_fov = degrees<Scalar>(60.97);
  Scalar vertical_fov = degrees<Scalar>(47.64);
  int image_width = 320;                          ///< [px]; pixelAngle() = horizontal_fov / image_width
  int image_height = 240;                         ///< [px]
  Scalar neck_height = Scalar(0.43636);           ///< HeadYaw axis above the floor [m]
  Vector3<Scalar> p_head_camera = Vector3<Scalar>(Scalar(0.05871), Scalar(0), Scalar(0.06364));
  Scalar camera_tilt = Scalar(0.0209);            ///< camera pitch in the head frame [rad], > 0 down

  /// Angle one pixel spans across the image [rad]: horizontal_fov / image_width.
  Scalar pixelAngle() const { return horizontal_fov / static_cast<Scalar>(image_width); }
};

/// NAO V5 (and V4) top camera: 60.97 x 47.64 deg (Aldebaran's V5 video camera page).
template <typename Scalar> NaoCamera<Scalar> naoV5TopCamera() { return NaoCamera<Scalar>{}; }

/// NAO V6 top camera: 56.3 x 43.7 deg (SoftBank's V6 video camera page); same head geometry as V5.
template <typename Scalar> NaoCamera<Scalar> naoV6TopCamera() {
  NaoCamera<Scalar> camera;
  camera.horizontal_fov = degrees<Scalar>(56.3);
  camera.vertical_fov = degrees<Scalar>(43.7);
  return camera;
}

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

/// When ALLandMarkDetection finds a Naomark (NAOqi 2.x ALLandMarkDetection docs): apparent diameter
/// 14 to 160 px at QVGA (about 0.035 to 0.40 rad) and a tilt of at most 60 deg between the mark's
/// normal and the line of sight.
template <typename Scalar> struct NaomarkDetectability {
  Scalar min_size_px = Scalar(14);   ///< smallest detected apparent diameter [px at image_width]
  Scalar max_size_px = Scalar(160);  ///< largest detected apparent diameter [px at image_width]
  Scalar max_tilt = degrees<Scalar>(60);
};

/// Options of simulateSweeps() and sightMark().
template <typename Scalar> struct SweepSimulationOptions {
  NaoCamera<Scalar> camera;
  Scalar mark_diameter = Scalar(0.155);  ///< printed disc diameter [m] (the study's marks)
  Scalar yaw_min = -pi<Scalar> / Scalar(2);  ///< head-yaw sweep limits [rad], > 0 left
  Scalar yaw_max = pi<Scalar> / Scalar(2);
  int num_sweeps = 3;
  /// The head yaw at a sighting is drawn so the mark lies within (1 - border_fraction) of the half
  /// field of view; marks beyond the sweep limits are seen from the limit if they are in view.
  Scalar border_fraction = Scalar(0.1);
  /// Gaussian noise added to alpha, beta and sizeX [rad]; default half a QVGA pixel each.
  NaomarkNoise<Scalar> noise;
  NaomarkDetectability<Scalar> detectability;
  /// Probability that a detection reports another mark's id (uniform among the other marks given
  /// to simulateSweeps); 0 draws no random number for it.
  Scalar misread_probability = Scalar(0);
  /// A mark within this distance of a wall [m] lies on it: faces out of it, is not hidden by it.
  Scalar on_wall_tolerance = Scalar(0.01);
};

/// The distances [m] from the camera at which a mark of the given diameter has an apparent
/// diameter inside the detectable window: d = s / (2 tan(size / 2)) at max_size_px and min_size_px.
template <typename Scalar> struct RangeWindow {
  Scalar min_distance = Scalar(0);
  Scalar max_distance = Scalar(0);
};

/// @brief detectableRange: the range window of a mark of diameter @p mark_diameter [m] for the
/// camera's pixel angle and the detectability's size limits (V5, 0.155 m: 0.28 to 3.33 m).
template <typename Scalar>
RangeWindow<Scalar> detectableRange(const NaoCamera<Scalar>& camera, const NaomarkDetectability<Scalar>& detectability,
                                    Scalar mark_diameter) {
  const auto distanceAt = [&](Scalar size_px) {
    return mark_diameter / (Scalar(2) * std::tan(size_px * camera.pixelAngle() / Scalar(2)));
  };
  return {distanceAt(detectability.max_size_px), distanceAt(detectability.min_size_px)};
}

/// Which way a mark faces, as markFacing() derives it.
template <typename Scalar> struct MarkFacing {
  bool on_wall = false;  ///< within on_wall_tolerance of some wall
  std::size_t wall = 0;  ///< index of the first such wall (valid when on_wall)
  /// Unit horizontal normal of that wall on the viewer's side; zero for a free-standing mark.
  Vector2<Scalar> normal = Vector2<Scalar>::Zero();
};

/// @brief How a mark faces a viewer at @p p_viewer. The scenario gives no orientations, so: a mark
/// within @p tolerance of a wall lies on the first such wall and faces out of it: on the side of
/// the wall's line it is on when it is more than 1 mm off that line (so write a mark on a thin,
/// one-segment wall a few mm off it, on its printed side: from behind, the viewer sees its back),
/// else on the viewer's side (n = the wall's unit normal with n.(p_viewer - p_mark) >= 0: right
/// for the face of a thick wall, whose other faces hide it from behind); a free-standing mark (on
/// no wall) faces every way (a post with marks all round), so it is never too tilted.
template <typename Scalar>
MarkFacing<Scalar> markFacing(const Vector2<Scalar>& p_mark, const std::vector<Segment2<Scalar>>& walls,
                              const Vector2<Scalar>& p_viewer, Scalar tolerance = Scalar(0.01)) {
  MarkFacing<Scalar> facing;
  for (std::size_t i = 0; i < walls.size(); ++i) {
    if (!(distanceToSegment(p_mark, walls[i]) <= tolerance)) continue;
    const Vector2<Scalar> along = walls[i].b - walls[i].a;
    if (!(along.norm() > Scalar(0))) continue;
    facing.on_wall = true;
    facing.wall = i;
    facing.normal = Vector2<Scalar>(-along.y(), along.x()).normalized();
    // Off the wall's line by more than 1 mm: printed on that side only, so a viewer behind a thin
    // (one-segment) wall sees its back (tilt > 90 deg). On the line: the face toward the viewer.
    const Scalar offset = facing.normal.dot(p_mark - walls[i].a);
    const Scalar side = std::abs(offset) > Scalar(1e-3) ? offset : facing.normal.dot(p_viewer - p_mark);
    if (side < Scalar(0)) facing.normal = -facing.normal;
    return facing;
  }
  return facing;
}

/// @brief Whether the straight line from @p from to @p to crosses no wall (walls are full height;
/// touching a wall's end counts as crossing it). Walls within @p target_tolerance of @p to are
/// skipped: a mark on a wall is not hidden by the wall it lies on.
template <typename Scalar>
bool lineOfSightClear(const Vector2<Scalar>& from, const Vector2<Scalar>& to, const std::vector<Segment2<Scalar>>& walls,
                      Scalar target_tolerance = Scalar(0)) {
  const Segment2<Scalar> sight{from, to};
  for (const auto& wall : walls) {
    if (target_tolerance > Scalar(0) && distanceToSegment(to, wall) <= target_tolerance) continue;
    if (segmentsIntersect(sight, wall)) return false;
  }
  return true;
}

/// Why a mark is or is not seen during a sweep, in the order sightMark() tests.
enum class Visibility {
  kVisible,
  kOutsideSweep,         ///< no head yaw within the limits brings it inside the horizontal field of view
  kOutsideVerticalView,  ///< above or below the image with the head level
  kTooClose,             ///< apparent diameter above max_size_px
  kTooFar,               ///< apparent diameter below min_size_px
  kTooTilted,            ///< angle between its normal and the line of sight above max_tilt
  kOccluded,             ///< a wall (other than the one it lies on) crosses the line of sight
};

/// @return a short English description of @p visibility. (Not named toString: doctest would then
/// stringify Visibility through it by ADL and fail to compile CHECK(a == b).)
constexpr const char* describe(Visibility visibility) noexcept {
  switch (visibility) {
    case Visibility::kVisible: return "visible";
    case Visibility::kOutsideSweep: return "outside the head sweep";
    case Visibility::kOutsideVerticalView: return "outside the vertical field of view";
    case Visibility::kTooClose: return "too close (apparent size above the detector's maximum)";
    case Visibility::kTooFar: return "too far (apparent size below the detector's minimum)";
    case Visibility::kTooTilted: return "too tilted to the line of sight";
    case Visibility::kOccluded: return "hidden by a wall";
  }
  return "unknown visibility";
}

/// What sightMark() finds about one mark from one robot pose, noise-free.
template <typename Scalar> struct MarkSighting {
  Visibility visibility = Visibility::kOutsideSweep;
  Scalar bearing = Scalar(0);   ///< of the mark from the neck axis, robot frame [rad]
  Scalar head_yaw = Scalar(0);  ///< bearing clamped to [yaw_min, yaw_max]: the yaw that best centres it
  Scalar yaw_low = Scalar(0);   ///< yaws in [yaw_low, yaw_high] keep it inside (1 - border_fraction)
  Scalar yaw_high = Scalar(0);  ///< of the half field of view (empty, low > high, beyond the limits)
  Scalar distance = Scalar(0);  ///< camera centre to mark centre at head_yaw [m]
  Scalar size_px = Scalar(0);   ///< apparent diameter [px]
  Scalar tilt = Scalar(0);      ///< angle between the mark's normal and the line of sight [rad]
  /// The noise-free detection at head_yaw (always computed; a real one only when kVisible): feed
  /// it to observeNaomark() for the covariance a planner needs.
  MarkDetection<Scalar> detection;
};

namespace detail {
/// The noise-free detection of a mark at @p p_robot (3-D, robot frame) with the head at @p yaw.
template <typename Scalar>
MarkDetection<Scalar> detectAtYaw(const NaoCamera<Scalar>& camera, const Vector3<Scalar>& p_robot, Scalar mark_diameter,
                                  Scalar yaw, LandmarkId id) {
  MarkDetection<Scalar> detection;
  detection.id = id;
  detection.T_robot_camera = cameraInRobot(camera, yaw);
  const Vector3<Scalar> p_camera = detection.T_robot_camera.inverse() * p_robot;
  detection.alpha = std::atan2(p_camera.y(), p_camera.x());
  detection.beta = std::atan2(-p_camera.z(), p_camera.template head<2>().norm());
  detection.size_x = Scalar(2) * std::atan(mark_diameter / (Scalar(2) * p_camera.norm()));
  detection.size_y = detection.size_x;
  return detection;
}

template <typename Scalar> bool insideImage(const NaoCamera<Scalar>& camera, const MarkDetection<Scalar>& detection) {
  return std::abs(detection.alpha) <= camera.horizontal_fov / Scalar(2) &&
         std::abs(detection.beta) <= camera.vertical_fov / Scalar(2);
}
}  // namespace detail

/// @brief Can a robot at T_map_robot, sweeping its head between the yaw limits (pitch 0), see
/// @p mark? Tests in order: horizontal view at head_yaw = clamp(bearing, yaw_min, yaw_max)
/// (|alpha| <= hfov / 2), vertical view (|beta| <= vfov / 2), apparent size
/// size = 2 atan(s / 2d) within [min_size_px, max_size_px] * pixelAngle(), tilt
/// acos(n . u) <= max_tilt (n from markFacing(), u the unit 3-D line of sight from the mark to the
/// camera), and the 2-D line of sight from the camera to the mark crossing no wall
/// (lineOfSightClear, skipping walls the mark lies on). Deterministic, so a planner can use it.
template <typename Scalar>
MarkSighting<Scalar> sightMark(const Pose2<Scalar>& T_map_robot, const ScenarioMark<Scalar>& mark,
                               const std::vector<Segment2<Scalar>>& walls, const SweepSimulationOptions<Scalar>& options) {
  MarkSighting<Scalar> sighting;
  const Vector2<Scalar> p_robot = T_map_robot.inverse() * mark.p_map;
  const Scalar margin = (Scalar(1) - options.border_fraction) * options.camera.horizontal_fov / Scalar(2);
  sighting.bearing = std::atan2(p_robot.y(), p_robot.x());
  sighting.head_yaw = std::clamp(sighting.bearing, options.yaw_min, options.yaw_max);
  sighting.yaw_low = std::max(options.yaw_min, sighting.bearing - margin);
  sighting.yaw_high = std::min(options.yaw_max, sighting.bearing + margin);
  const Vector3<Scalar> p_robot_3d(p_robot.x(), p_robot.y(), mark.height);
  sighting.detection = detail::detectAtYaw(options.camera, p_robot_3d, options.mark_diameter, sighting.head_yaw, mark.id);
  const Vector3<Scalar> p_camera_robot = sighting.detection.T_robot_camera.translation();
  sighting.distance = (p_robot_3d - p_camera_robot).norm();
  sighting.size_px = sighting.detection.size_x / options.camera.pixelAngle();
  const Vector2<Scalar> p_camera_map = T_map_robot * Vector2<Scalar>(p_camera_robot.x(), p_camera_robot.y());
  const MarkFacing<Scalar> facing = markFacing(mark.p_map, walls, p_camera_map, options.on_wall_tolerance);
  if (facing.on_wall) {
    const Vector3<Scalar> to_camera(p_camera_map.x() - mark.p_map.x(), p_camera_map.y() - mark.p_map.y(),
                                    p_camera_robot.z() - mark.height);
    const Scalar cosine = std::clamp(facing.normal.dot(to_camera.template head<2>()) / to_camera.norm(), Scalar(-1),
                                     Scalar(1));
    sighting.tilt = std::acos(cosine);
  }
  if (std::abs(sighting.detection.alpha) > options.camera.horizontal_fov / Scalar(2)) {
    sighting.visibility = Visibility::kOutsideSweep;
  } else if (std::abs(sighting.detection.beta) > options.camera.vertical_fov / Scalar(2)) {
    sighting.visibility = Visibility::kOutsideVerticalView;
  } else if (sighting.size_px > options.detectability.max_size_px) {
    sighting.visibility = Visibility::kTooClose;
  } else if (sighting.size_px < options.detectability.min_size_px) {
    sighting.visibility = Visibility::kTooFar;
  } else if (sighting.tilt > options.detectability.max_tilt) {
    sighting.visibility = Visibility::kTooTilted;
  } else if (!lineOfSightClear(p_camera_map, mark.p_map, walls, facing.on_wall ? options.on_wall_tolerance : Scalar(0))) {
    sighting.visibility = Visibility::kOccluded;
  } else {
    sighting.visibility = Visibility::kVisible;
  }
  return sighting;
}

/// @brief sightMark(...).visibility == Visibility::kVisible.
template <typename Scalar>
bool canSee(const Pose2<Scalar>& T_map_robot, const ScenarioMark<Scalar>& mark,
            const std::vector<Segment2<Scalar>>& walls, const SweepSimulationOptions<Scalar>& options) {
  return sightMark(T_map_robot, mark, walls, options).visibility == Visibility::kVisible;
}

/// @brief The marks canSee() finds from T_map_robot, in the given order.
template <typename Scalar>
std::vector<ScenarioMark<Scalar>> visibleMarks(const Pose2<Scalar>& T_map_robot,
                                                const std::vector<ScenarioMark<Scalar>>& marks,
                                                const std::vector<Segment2<Scalar>>& walls,
                                                const SweepSimulationOptions<Scalar>& options) {
  std::vector<ScenarioMark<Scalar>> visible;
  for (const auto& mark : marks) {
    if (canSee(T_map_robot, mark, walls, options)) visible.push_back(mark);
  }
  return visible;
}

/// @brief Simulate the study's head sweeps by a robot at T_map_robot among @p walls. In every
/// sweep each mark that canSee() is detected once: the head yaw is drawn uniformly in
/// [yaw_low, yaw_high] (or is head_yaw when that is empty, or when the drawn yaw would put the mark
/// outside the image), the detection is taken there, Gaussian noise is added to alpha, beta and
/// sizeX (sizeY = sizeX), and with misread_probability its id becomes another mark's id (uniform
/// among @p marks' other entries). Random numbers per sweep and mark: one uniform for the yaw, then
/// for a visible mark three Gaussians, then (only if misread_probability > 0) one uniform and, on
/// a misread, one uniform index; so a fixed seed reproduces the run.
/// @return one vector of detections per sweep (max(num_sweeps, 0) of them), in mark order
template <typename Scalar>
std::vector<std::vector<MarkDetection<Scalar>>> simulateSweeps(const Pose2<Scalar>& T_map_robot,
                                                               const std::vector<ScenarioMark<Scalar>>& marks,
                                                               const std::vector<Segment2<Scalar>>& walls,
                                                               const SweepSimulationOptions<Scalar>& options,
                                                               std::mt19937& rng) {
  std::normal_distribution<double> gaussian(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<MarkSighting<Scalar>> sightings;
  sightings.reserve(marks.size());
  for (const auto& mark : marks) sightings.push_back(sightMark(T_map_robot, mark, walls, options));
  const Pose2<Scalar> T_robot_map = T_map_robot.inverse();
  std::vector<std::vector<MarkDetection<Scalar>>> sweeps(static_cast<std::size_t>(std::max(options.num_sweeps, 0)));
  for (auto& sweep : sweeps) {
    for (std::size_t i = 0; i < marks.size(); ++i) {
      const auto& sighting = sightings[i];
      const Scalar draw = static_cast<Scalar>(unit(rng));
      if (sighting.visibility != Visibility::kVisible) continue;
      MarkDetection<Scalar> detection = sighting.detection;
      if (sighting.yaw_low <= sighting.yaw_high) {
        const Vector2<Scalar> p_robot = T_robot_map * marks[i].p_map;
        const auto drawn = detail::detectAtYaw(options.camera, Vector3<Scalar>(p_robot.x(), p_robot.y(), marks[i].height),
                                               options.mark_diameter,
                                               sighting.yaw_low + draw * (sighting.yaw_high - sighting.yaw_low),
                                               marks[i].id);
        if (detail::insideImage(options.camera, drawn)) detection = drawn;
      }
      detection.alpha += options.noise.sigma_alpha * static_cast<Scalar>(gaussian(rng));
      detection.beta += options.noise.sigma_beta * static_cast<Scalar>(gaussian(rng));
      detection.size_x += options.noise.sigma_size * static_cast<Scalar>(gaussian(rng));
      detection.size_y = detection.size_x;
      if (options.misread_probability > Scalar(0) && marks.size() > 1 &&
          static_cast<Scalar>(unit(rng)) < options.misread_probability) {
        std::uniform_int_distribution<std::size_t> other(0, marks.size() - 2);
        const std::size_t pick = other(rng);
        detection.id = marks[pick >= i ? pick + 1 : pick].id;
      }
      sweep.push_back(detection);
    }
  }
  return sweeps;
}

/// @brief simulateSweeps() in an open area (no walls).
template <typename Scalar>
std::vector<std::vector<MarkDetection<Scalar>>> simulateSweeps(const Pose2<Scalar>& T_map_robot,
                                                               const std::vector<ScenarioMark<Scalar>>& marks,
                                                               const SweepSimulationOptions<Scalar>& options,
                                                               std::mt19937& rng) {
  return simulateSweeps(T_map_robot, marks, std::vector<Segment2<Scalar>>{}, options, rng);
}

}  // namespace comap::sim

#ifdef COMAP_SIM_INSTANCE
namespace comap::sim {
COMAP_SIM_INSTANCE std::vector<std::vector<MarkDetection<float>>> simulateSweeps(const Pose2<float>&, const std::vector<ScenarioMark<float>>&, const std::vector<Segment2<float>>&, const SweepSimulationOptions<float>&, std::mt19937&);
COMAP_SIM_INSTANCE std::vector<std::vector<MarkDetection<double>>> simulateSweeps(const Pose2<double>&, const std::vector<ScenarioMark<double>>&, const std::vector<Segment2<double>>&, const SweepSimulationOptions<double>&, std::mt19937&);
}  // namespace comap::sim
#endif
