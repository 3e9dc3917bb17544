/// @file
/// A square planar tag's four image corners -> a comap observation: the tag centre in the robot's
/// floor plane, its yaw, and their covariance from the corners' pixel noise. Sensor-agnostic (any
/// square fiducial: AprilTag, ArUco); adapters/apriltag.hpp feeds it libapriltag's detections.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/observation.hpp>
#include <comap/core/result.hpp>
#include <comap/core/types.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <limits>
#include <utility>
#include <cmath>

namespace comap {

/// A pinhole camera with ROS's plumb-bob distortion (camera_info `D = [k1, k2, p1, p2, k3]`):
/// x_d = x (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x y + p2 (r^2 + 2 x^2), y_d likewise with
/// p1 (r^2 + 2 y^2) + 2 p2 x y; u = fx x_d + cx, v = fy y_d + cy [px]. Optical frame: x right,
/// y down, z forward.
struct PinholeCamera {
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  std::array<double, 5> distortion{};  ///< k1, k2, p1, p2, k3

  /// The pixel of the normalized image point (x, y) = (X / Z, Y / Z).
  Eigen::Vector2d project(const Eigen::Vector2d& normalized) const {
    const double x = normalized.x(), y = normalized.y(), r2 = x * x + y * y;
    const auto& d = distortion;
    const double radial = 1.0 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
    const double xd = x * radial + 2.0 * d[2] * x * y + d[3] * (r2 + 2.0 * x * x);
    const double yd = y * radial + d[2] * (r2 + 2.0 * y * y) + 2.0 * d[3] * x * y;
    return {fx * xd + cx, fy * yd + cy};
  }

  /// @brief The normalized point whose project() is @p pixel, by the fixed-point iteration
  /// x = (x_d - tangential(x)) / radial(x) from x = x_d (OpenCV's undistortPoints).
  /// @return kNoConvergence when 50 iterations leave more than 1e-6 px between project() and @p pixel
  Result<Eigen::Vector2d> undistort(const Eigen::Vector2d& pixel) const {
    Eigen::Vector2d distorted((pixel.x() - cx) / fx, (pixel.y() - cy) / fy);
    const auto& d = distortion;
    if (d[0] == 0.0 && d[1] == 0.0 && d[2] == 0.0 && d[3] == 0.0 && d[4] == 0.0) return distorted;
    Eigen::Vector2d p = distorted;
    for (int iteration = 0; iteration < 50; ++iteration) {
      const double x = p.x(), y = p.y(), r2 = x * x + y * y;
      const double radial = 1.0 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
      const Eigen::Vector2d tangential(2.0 * d[2] * x * y + d[3] * (r2 + 2.0 * x * x), d[2] * (r2 + 2.0 * y * y) + 2.0 * d[3] * x * y);
      p = (distorted - tangential) / radial;
    }
    if (!p.allFinite() || !((project(p) - pixel).norm() <= 1e-6)) return Error::kNoConvergence;
    return p;
  }
};

/// @brief Is @p camera usable: finite, fx, fy > 0? @return kNonFiniteInput or kInvalidSize
inline Status checkCamera(const PinholeCamera& camera) {
  if (!std::isfinite(camera.fx) || !std::isfinite(camera.fy) || !std::isfinite(camera.cx) || !std::isfinite(camera.cy)) {
    return Error::kNonFiniteInput;
  }
  for (const double k : camera.distortion) {
    if (!std::isfinite(k)) return Error::kNonFiniteInput;
  }
  if (!(camera.fx > 0.0) || !(camera.fy > 0.0)) return Error::kInvalidSize;
  return {};
}

/// Options of observeTagCorners().
struct TagObservationOptions {
  double tag_size = 0.0;  ///< [m]: the side of the square whose corners are given (AprilTag: the black border's)
  /// Each corner coordinate's standard deviation [px], the errors taken as independent. On the
  /// rendered tag36h11 images of tests/adapters/apriltag_test.cpp (640 x 480, blur 0.8 px, noise
  /// 2 grey levels, 1 to 4 m, up to 60 deg off-axis) libapriltag's corners are off by 0.11 px RMS,
  /// correlated along the edges they are fitted to: 0.14 gives a NEES of 2.7 for 3 over 200
  /// renders. A blurrier or noisier camera needs more: measure yours.
  double pixel_sigma = 0.14;
  double max_obliquity = 70.0 * 3.14159265358979323846 / 180.0;  ///< refused beyond [rad], kTooOblique
  double min_side_pixels = 10.0;  ///< refused when an edge is shorter [px], kTooSmall
  /// The yaw is dropped (the observation a point, `yaw_ambiguous` set) when the mirrored pose fits
  /// the corners within this chi-square of the best one (and its yaw is 3 sigma away). On those
  /// renders 3.5 drops the yaw of 7 % of the tags (most 3 to 4 m away); 9 dropped 18 %, and 1 kept
  /// wrong yaws (RMS 7.8 deg).
  double min_mirror_gap = 3.5;
  /// The camera's optical frame in the robot's; by default a camera at the robot's origin looking
  /// along its x axis (optical z = robot x, optical x = robot -y, optical y = robot -z: REP-103).
  Eigen::Isometry3d T_robot_camera = forwardLookingCamera();

  static Eigen::Isometry3d forwardLookingCamera(double height = 0.0) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() << 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, -1.0, 0.0;
    pose.translation() = Eigen::Vector3d(0.0, 0.0, height);
    return pose;
  }
};

/// What observeTagCorners() found: the comap observation (its point's covariance and its yaw's
/// variance; their cross-covariance, in `covariance`, is dropped there), and the tag's pose.
struct TagMeasurement {
  Observation<double> observation;  ///< oriented: the tag centre in the robot's floor plane, its normal's yaw
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  ///< of (x, y, yaw), robot frame
  Eigen::Isometry3d T_camera_tag = Eigen::Isometry3d::Identity();  ///< tag frame: x, y in its plane, z its outward normal
  double obliquity = 0.0;           ///< angle between the normal and the line of sight [rad]
  double shortest_side = 0.0;       ///< [px]
  double rms_reprojection = 0.0;    ///< [px] at the estimate
  /// The mirrored pose's chi-square above the best's (infinity: it does not converge, or its yaw
  /// is within 3 sigma of the best's)
  double mirror_gap = std::numeric_limits<double>::infinity();
  bool yaw_ambiguous = false;  ///< mirror_gap < min_mirror_gap: the observation carries no yaw
};

namespace detail {

/// The corners of a square of side @p size in its own plane, in the cyclic order of the image corners.
inline std::array<Eigen::Vector3d, 4> squareCorners(double size) {
  const double h = 0.5 * size;
  return {Eigen::Vector3d(-h, h, 0.0), Eigen::Vector3d(h, h, 0.0), Eigen::Vector3d(h, -h, 0.0), Eigen::Vector3d(-h, -h, 0.0)};
}

/// The 8 pixel coordinates of @p corners under pose (R, t) with @p camera.
inline Eigen::Matrix<double, 8, 1> projectCorners(const PinholeCamera& camera, const Eigen::Matrix3d& r, const Eigen::Vector3d& t,
                                                   const std::array<Eigen::Vector3d, 4>& corners) {
  Eigen::Matrix<double, 8, 1> pixels;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d p = r * corners[static_cast<std::size_t>(k)] + t;
    pixels.segment<2>(2 * k) = camera.project(Eigen::Vector2d(p.x() / p.z(), p.y() / p.z()));
  }
  return pixels;
}

/// (R, t) perturbed by delta = (rotation vector on the left, translation).
inline void perturb(const Eigen::Matrix3d& r, const Eigen::Vector3d& t, const Eigen::Matrix<double, 6, 1>& delta, Eigen::Matrix3d& r_out,
                    Eigen::Vector3d& t_out) {
  const Eigen::Vector3d w = delta.head<3>();
  const double angle = w.norm();
  r_out = (angle > 0.0 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix() : Eigen::Matrix3d::Identity()) * r;
  t_out = t + delta.tail<3>();
}

/// The plane's pose from the homography of 4 point pairs (Zhang 2000: [r1 r2 t] ~ H for
/// normalized image points; with h33 = 1, an 8 x 8 linear system, since a plane in front of the
/// camera has h33 = t_z / scale > 0), its rotation [r1 r2 r1 x r2] from r1, r2 made orthonormal
/// symmetrically (the bisector of the two kept; Gauss-Newton refines the rest).
inline bool poseFromHomography(const std::array<Eigen::Vector3d, 4>& corners, const std::array<Eigen::Vector2d, 4>& normalized,
                               Eigen::Matrix3d& r, Eigen::Vector3d& t) {
  Eigen::Matrix<double, 8, 8> a = Eigen::Matrix<double, 8, 8>::Zero();
  Eigen::Matrix<double, 8, 1> b;
  for (int k = 0; k < 4; ++k) {
    const double X = corners[static_cast<std::size_t>(k)].x(), Y = corners[static_cast<std::size_t>(k)].y();
    const double u = normalized[static_cast<std::size_t>(k)].x(), v = normalized[static_cast<std::size_t>(k)].y();
    a.row(2 * k) << X, Y, 1.0, 0.0, 0.0, 0.0, -u * X, -u * Y;
    a.row(2 * k + 1) << 0.0, 0.0, 0.0, X, Y, 1.0, -v * X, -v * Y;
    b(2 * k) = u;
    b(2 * k + 1) = v;
  }
  const Eigen::FullPivLU<Eigen::Matrix<double, 8, 8>> lu(a);
  if (!lu.isInvertible()) return false;  // no homography with h33 != 0: a square seen edge-on
  const Eigen::Matrix<double, 8, 1> h = lu.solve(b);
  Eigen::Matrix3d homography;
  homography << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), 1.0;
  const double scale = 2.0 / (homography.col(0).norm() + homography.col(1).norm());
  if (!std::isfinite(scale)) return false;
  homography *= scale;
  const Eigen::Vector3d c1 = homography.col(0).normalized(), c2 = homography.col(1).normalized();
  if (!((c1 + c2).norm() > 1e-6) || !((c1 - c2).norm() > 1e-6)) return false;  // r1, r2 parallel: no plane
  const Eigen::Vector3d sum = (c1 + c2).normalized(), difference = (c1 - c2).normalized();
  r.col(0) = (sum + difference) / std::sqrt(2.0);
  r.col(1) = (sum - difference) / std::sqrt(2.0);
  r.col(2) = r.col(0).cross(r.col(1));
  t = homography.col(2);
  return r.allFinite() && t.allFinite() && t.z() > 0.0;
}

/// The shortest rotation taking unit vector a to unit vector b (Rodrigues: I + [k]x + [k]x^2 / (1 + a.b)
/// with k = a x b); false when they are opposite (no unique one).
inline bool rotationBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b, Eigen::Matrix3d& rotation) {
  const double c = a.dot(b);
  if (!(c > -1.0 + 1e-9)) return false;
  const Eigen::Vector3d k = a.cross(b);
  Eigen::Matrix3d skew;
  skew << 0.0, -k.z(), k.y(), k.z(), 0.0, -k.x(), -k.y(), k.x(), 0.0;
  rotation = Eigen::Matrix3d::Identity() + skew + skew * skew / (1.0 + c);
  return true;
}

/// (x, y, yaw) in the robot frame of the tag at (R, t): its centre, and the yaw of its normal
/// turned towards the camera.
inline Eigen::Vector3d floorPose(const Eigen::Isometry3d& T_robot_camera, const Eigen::Matrix3d& r, const Eigen::Vector3d& t,
                                 double reference_yaw) {
  Eigen::Vector3d normal = r.col(2);
  if (normal.dot(t) > 0.0) normal = -normal;
  const Eigen::Vector3d centre = T_robot_camera * t;
  const Eigen::Vector3d n = T_robot_camera.linear() * normal;
  const double yaw = std::atan2(n.y(), n.x());
  return {centre.x(), centre.y(), reference_yaw + wrapAngle(yaw - reference_yaw)};  // continuous near the reference
}

}  // namespace detail

/// @brief The observation of a square tag from its 4 image corners [px] (in cyclic order, as a
/// detector gives them): the pose (R, t) of the square by the homography of the undistorted
/// corners (Zhang 2000), refined by Gauss-Newton on the distorted reprojection error in pixels
/// (the maximum-likelihood pose for iid corner noise), its covariance sigma^2 (J^T J)^-1, and by
/// first-order propagation the covariance of (x, y, yaw): the tag centre in the robot frame
/// (T_robot_camera * t, dropped to the floor plane) and the yaw of its outward normal there. The
/// pose with the normal mirrored about the line of sight (the planar ambiguity of a small or
/// distant square) is refined too and the lower wins; when the two fit within min_mirror_gap of
/// each other and their yaws differ by more than 3 sigma, the yaw is not trusted: the observation
/// is its point alone (`yaw_ambiguous`).
/// @return kInvalidSize (tag_size or fx, fy <= 0), kNonFiniteInput, kInvalidCovariance
/// (pixel_sigma <= 0), kTooSmall (an edge shorter than min_side_pixels), kNoConvergence (a corner
/// that does not undistort, or the refinement), kDegenerateGeometry (corners that give no pose, or
/// a normal within 30 deg of vertical: a tag on the floor has no yaw), kTooOblique (seen at more
/// than max_obliquity from its normal)
inline Result<TagMeasurement> observeTagCorners(LandmarkId id, const std::array<Eigen::Vector2d, 4>& corners, const PinholeCamera& camera,
                                                const TagObservationOptions& options) {
  if (const Status valid = checkCamera(camera); !valid) return valid.error();
  if (!std::isfinite(options.tag_size) || !std::isfinite(options.pixel_sigma) || !options.T_robot_camera.matrix().allFinite()) {
    return Error::kNonFiniteInput;
  }
  if (!(options.tag_size > 0.0)) return Error::kInvalidSize;
  if (!(options.pixel_sigma > 0.0)) return Error::kInvalidCovariance;
  double shortest = std::numeric_limits<double>::infinity();
  std::array<Eigen::Vector2d, 4> normalized;
  for (std::size_t k = 0; k < 4; ++k) {
    if (!corners[k].allFinite()) return Error::kNonFiniteInput;
    shortest = std::min(shortest, (corners[k] - corners[(k + 1) % 4]).norm());
    const auto undistorted = camera.undistort(corners[k]);
    if (!undistorted) return undistorted.error();
    normalized[k] = *undistorted;
  }
  if (!(shortest >= options.min_side_pixels)) return Error::kTooSmall;
  const auto square = detail::squareCorners(options.tag_size);
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
  if (!detail::poseFromHomography(square, normalized, r, t)) return Error::kDegenerateGeometry;
  Eigen::Matrix<double, 8, 1> measured;
  for (int k = 0; k < 4; ++k) measured.segment<2>(2 * k) = corners[static_cast<std::size_t>(k)];
  // Gauss-Newton with central-difference Jacobians (8 x 6, cheap); the step in 1e-6 of a sigma ends it.
  const auto jacobianAt = [&](const Eigen::Matrix3d& r0, const Eigen::Vector3d& t0) {
    Eigen::Matrix<double, 8, 6> j;
    for (int i = 0; i < 6; ++i) {
      Eigen::Matrix<double, 6, 1> step = Eigen::Matrix<double, 6, 1>::Zero();
      step(i) = i < 3 ? 1e-6 : 1e-6 * std::max(1.0, t0.norm());
      Eigen::Matrix3d r_plus, r_minus;
      Eigen::Vector3d t_plus, t_minus;
      detail::perturb(r0, t0, step, r_plus, t_plus);
      detail::perturb(r0, t0, -step, r_minus, t_minus);
      j.col(i) = (detail::projectCorners(camera, r_plus, t_plus, square) - detail::projectCorners(camera, r_minus, t_minus, square)) /
                 (2.0 * step(i));
    }
    return j;
  };
  // Steps that raise the cost are halved; converged when a step moves the pose by less than 1e-4
  // of its sigma, or when no halving lowers the cost (the minimum, to the Jacobian's precision).
  // @return the final cost, or a negative value when it did not converge (or the pose degenerated)
  const auto refine = [&](Eigen::Matrix3d& r0, Eigen::Vector3d& t0) {
    bool done = false;
    double cost = (detail::projectCorners(camera, r0, t0, square) - measured).squaredNorm();
    for (int iteration = 0; iteration < 50 && !done; ++iteration) {
      const Eigen::Matrix<double, 8, 6> jacobian = jacobianAt(r0, t0);
      const Eigen::Matrix<double, 8, 1> residual = detail::projectCorners(camera, r0, t0, square) - measured;
      const Eigen::Matrix<double, 6, 6> information = jacobian.transpose() * jacobian;
      const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> solve(information);
      if (solve.info() != Eigen::Success) return -1.0;
      Eigen::Matrix<double, 6, 1> step = -solve.solve(jacobian.transpose() * residual);
      if (!step.allFinite()) return -1.0;
      done = step.dot(information * step) <= 1e-8 * options.pixel_sigma * options.pixel_sigma;
      bool lower = false;
      for (int halving = 0; halving < 12 && !lower; ++halving, step *= 0.5) {
        Eigen::Matrix3d r_next;
        Eigen::Vector3d t_next;
        detail::perturb(r0, t0, step, r_next, t_next);
        const double next = (detail::projectCorners(camera, r_next, t_next, square) - measured).squaredNorm();
        if (next <= cost) {
          r0 = r_next, t0 = t_next, cost = next;
          lower = true;
        }
      }
      done = done || !lower;
    }
    return done && t0.z() > 0.0 ? cost : -1.0;
  };
  // A small or distant square has two poses that fit its corners almost equally (the planar
  // ambiguity: its normal mirrored about the line of sight); both are refined, the lower wins.
  Eigen::Matrix3d r_mirror = r;
  Eigen::Vector3d t_mirror = t;
  const Eigen::Vector3d d = t.normalized();
  Eigen::Matrix3d mirror;  // none for a tag seen edge-on (its normal across the line of sight)
  const bool mirrored = detail::rotationBetween(r.col(2), 2.0 * r.col(2).dot(d) * d - r.col(2), mirror);
  if (mirrored) r_mirror = mirror * r;
  const double cost = refine(r, t);
  const double cost_mirror = mirrored ? refine(r_mirror, t_mirror) : -1.0;
  double mirror_gap = std::numeric_limits<double>::infinity();
  const bool both = cost >= 0.0 && cost_mirror >= 0.0;
  if (both) mirror_gap = std::abs(cost - cost_mirror) / (options.pixel_sigma * options.pixel_sigma);
  if (cost_mirror >= 0.0 && (cost < 0.0 || cost_mirror < cost)) {
    std::swap(r, r_mirror);
    std::swap(t, t_mirror);  // the loser kept in r_mirror, t_mirror
  }
  const bool converged = cost >= 0.0 || cost_mirror >= 0.0;
  Eigen::Matrix<double, 8, 6> j;
  if (!converged || !(t.z() > 0.0)) return Error::kNoConvergence;
  j = jacobianAt(r, t);
  const Eigen::Matrix<double, 8, 1> residual = detail::projectCorners(camera, r, t, square) - measured;
  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> information(j.transpose() * j);
  const Eigen::Matrix<double, 6, 6> cov_pose =
      options.pixel_sigma * options.pixel_sigma * information.solve(Eigen::Matrix<double, 6, 6>::Identity());

  TagMeasurement measurement;
  measurement.shortest_side = shortest;
  measurement.rms_reprojection = std::sqrt(residual.squaredNorm() / 4.0);
  Eigen::Vector3d normal = r.col(2);
  if (normal.dot(t) > 0.0) normal = -normal;
  measurement.obliquity = std::acos(std::clamp(-normal.dot(t) / t.norm(), -1.0, 1.0));
  const Eigen::Vector3d n_robot = options.T_robot_camera.linear() * normal;
  if (!(n_robot.head<2>().norm() >= 0.5)) return Error::kDegenerateGeometry;
  if (!(measurement.obliquity <= options.max_obliquity)) return Error::kTooOblique;
  // The tag frame with z along the outward normal (x flipped with it, to stay right-handed).
  Eigen::Matrix3d r_out = r;
  if (r.col(2).dot(normal) < 0.0) {
    r_out.col(0) = -r.col(0);
    r_out.col(2) = -r.col(2);
  }
  measurement.T_camera_tag.linear() = r_out;
  measurement.T_camera_tag.translation() = t;
  const Eigen::Vector3d y = detail::floorPose(options.T_robot_camera, r, t, 0.0);
  Eigen::Matrix<double, 3, 6> g;
  for (int i = 0; i < 6; ++i) {
    Eigen::Matrix<double, 6, 1> step = Eigen::Matrix<double, 6, 1>::Zero();
    step(i) = i < 3 ? 1e-6 : 1e-6 * std::max(1.0, t.norm());
    Eigen::Matrix3d r_plus, r_minus;
    Eigen::Vector3d t_plus, t_minus;
    detail::perturb(r, t, step, r_plus, t_plus);
    detail::perturb(r, t, -step, r_minus, t_minus);
    g.col(i) = (detail::floorPose(options.T_robot_camera, r_plus, t_plus, y.z()) -
                detail::floorPose(options.T_robot_camera, r_minus, t_minus, y.z())) /
               (2.0 * step(i));
  }
  measurement.covariance = g * cov_pose * g.transpose();
  measurement.covariance = 0.5 * (measurement.covariance + measurement.covariance.transpose()).eval();
  // Ambiguous only when the other minimum's yaw lies beyond 3 sigma of this one's: near a frontal
  // view the two are close, and the covariance covers both.
  const double separation = both ? std::abs(wrapAngle(detail::floorPose(options.T_robot_camera, r_mirror, t_mirror, y.z()).z() - y.z()))
                                 : 0.0;
  if (separation <= 3.0 * std::sqrt(measurement.covariance(2, 2))) mirror_gap = std::numeric_limits<double>::infinity();
  measurement.mirror_gap = mirror_gap;
  measurement.yaw_ambiguous = !(mirror_gap >= options.min_mirror_gap);
  measurement.observation = Observation<double>::fromPoint(id, y.head<2>(), Eigen::Matrix2d(measurement.covariance.topLeftCorner<2, 2>()));
  if (!measurement.yaw_ambiguous) measurement.observation = measurement.observation.withYaw(wrapAngle(y.z()), measurement.covariance(2, 2));
  if (const Status valid = checkObservation(measurement.observation); !valid) return Error::kDegenerateGeometry;
  return measurement;
}

}  // namespace comap
