/// @file
/// Naomark detections (NAOqi's ShapeInfo plus the camera pose) to robot-frame Observations, with
/// the covariance propagated from angular noise through the distance formula and the camera chain.
#pragma once

#include <comap/core/angles.hpp>
#include <comap/core/angular_size.hpp>
#include <comap/core/observation.hpp>
#include <comap/core/result.hpp>
#include <comap/core/small_matrix.hpp>
#include <comap/core/transform_chain.hpp>
#include <comap/core/types.hpp>

#include <cmath>

namespace comap {

/// One mark in one image, as ALLandMarkDetection reports it: ShapeInfo [_, alpha, beta, sizeX,
/// sizeY, heading] [rad], ExtraInfo [MarkID], and T_robot_camera when the image was taken.
template <typename Scalar> struct MarkDetection {
  LandmarkId id = 0;
  Scalar alpha = Scalar(0);   ///< horizontal camera angle of the mark centre, > 0 left of the axis
  Scalar beta = Scalar(0);    ///< vertical camera angle of the mark centre, > 0 below the axis
  Scalar size_x = Scalar(0);  ///< angular diameter [rad]
  Scalar size_y = Scalar(0);  ///< angular height [rad] (NAOqi reports sizeY == sizeX in practice)
  Scalar heading = Scalar(0); ///< orientation about the vertical axis; unreliable, unused
  Isometry3<Scalar> T_robot_camera = Isometry3<Scalar>::Identity();
};

/// One pixel of the NAO top camera at QVGA, in angle: 60.97 deg / 320 px = 3.325e-3 rad.
template <typename Scalar> inline constexpr Scalar kQvgaPixelAngle = Scalar(60.97 / 320.0 * pi<double> / 180.0);

/// Standard deviations of a Naomark detection's angles [rad]. Defaults: half a QVGA pixel each
/// (1.66e-3 rad), the sub-pixel precision of a centre and diameter fitted to the mark's outline.
template <typename Scalar> struct NaomarkNoise {
  Scalar sigma_alpha = Scalar(0.5) * kQvgaPixelAngle<Scalar>;
  Scalar sigma_beta = Scalar(0.5) * kQvgaPixelAngle<Scalar>;
  Scalar sigma_size = Scalar(0.5) * kQvgaPixelAngle<Scalar>;
};

/// @brief A Naomark detection as a robot-frame Observation:
/// d = s / (2 tan(sizeX / 2)); p = [T_robot_camera * (d u(alpha, beta))]_xy  (transform_chain.hpp);
/// covariance = J diag(sa^2, sb^2, ss^2) J^T with J = d p / d(alpha, beta, sizeX), so that
/// sigma_range ~= d^2 ss / s: far marks are much less certain in range than in bearing.
/// @param mark_diameter printed diameter s of the black disc [m], e.g. 0.155
/// @return kNonFiniteInput, kInvalidSize, kAngleOutOfRange (sizeX outside (0, pi)),
/// kInvalidCovariance (negative or non-finite sigmas, or all of them zero)
template <typename Scalar>
Result<Observation<Scalar>> observeNaomark(const MarkDetection<Scalar>& detection, Scalar mark_diameter,
                                           const NaomarkNoise<Scalar>& noise = {}) {
  static_assert(detail::kIsSupportedScalar<Scalar>, "comap: Scalar must be float or double");
  if (!std::isfinite(detection.alpha) || !std::isfinite(detection.beta) ||
      !detection.T_robot_camera.matrix().allFinite()) {
    return Error::kNonFiniteInput;
  }
  const auto distance = distanceFromAngularSize(mark_diameter, detection.size_x);
  if (!distance) return distance.error();
  for (const Scalar sigma : {noise.sigma_alpha, noise.sigma_beta, noise.sigma_size}) {
    if (!std::isfinite(sigma) || sigma < Scalar(0)) return Error::kInvalidCovariance;
  }
  const Scalar d = *distance;
  const Scalar ca = std::cos(detection.alpha);
  const Scalar sa = std::sin(detection.alpha);
  const Scalar cb = std::cos(detection.beta);
  const Scalar sb = std::sin(detection.beta);
  const Vector3<Scalar> u = directionInCamera(detection.alpha, detection.beta);
  Matrix3<Scalar> jacobian_camera;  // columns: d p_camera / d alpha, d beta, d sizeX
  jacobian_camera.col(0) = d * Vector3<Scalar>(-cb * sa, cb * ca, Scalar(0));
  jacobian_camera.col(1) = d * Vector3<Scalar>(-sb * ca, -sb * sa, -cb);
  jacobian_camera.col(2) = distanceDerivativeByAngularSize(mark_diameter, detection.size_x) * u;
  const Matrix3<Scalar> rotation = detection.T_robot_camera.linear();
  const Matrix3<Scalar> jacobian_robot = product(rotation, jacobian_camera);
  Eigen::Matrix<Scalar, 2, 3> jacobian;  // its x and y rows: the floor plane
  jacobian << jacobian_robot(0, 0), jacobian_robot(0, 1), jacobian_robot(0, 2), jacobian_robot(1, 0),
      jacobian_robot(1, 1), jacobian_robot(1, 2);
  Matrix3<Scalar> variances = Matrix3<Scalar>::Zero();
  variances(0, 0) = noise.sigma_alpha * noise.sigma_alpha;
  variances(1, 1) = noise.sigma_beta * noise.sigma_beta;
  variances(2, 2) = noise.sigma_size * noise.sigma_size;
  Observation<Scalar> observation;
  observation.id = detection.id;
  observation.p_robot = landmarkInRobot(detection.T_robot_camera, d, detection.alpha, detection.beta).template head<2>();
  observation.covariance = congruence(jacobian, variances);
  if (const Status valid = checkObservation(observation); !valid) return valid.error();
  return observation;
}

}  // namespace comap
