/// @file
/// The Cramer-Rao bound of a robot pose predicted from known landmarks and a sensor model, with no
/// measurement: for planning where landmarks should go.
#pragma once

#include <comap/core/correspondence.hpp>
#include <comap/core/instantiation.hpp>
#include <comap/core/naomark.hpp>
#include <comap/core/observation.hpp>
#include <comap/core/pose2.hpp>
#include <comap/core/pose_estimate.hpp>
#include <comap/core/result.hpp>

#include <cmath>
#include <limits>
#include <vector>

namespace comap {

/// Range-bearing sensor: independent range and bearing noise [m, rad].
template <typename Scalar> struct RangeBearingModel {
  Scalar sigma_range = Scalar(0.05);
  Scalar sigma_bearing = Scalar(0.01);
  /// Covariance of a landmark seen at p_robot (Observation::fromRangeBearing).
  Matrix2<Scalar> covarianceAt(const Vector2<Scalar>& p_robot) const {
    return Observation<Scalar>::fromRangeBearing(0, p_robot.norm(), std::atan2(p_robot.y(), p_robot.x()), sigma_range,
                                                 sigma_bearing)
        .covariance;
  }
};

/// Naomark sensor: a camera camera_height above the floor turned to face the mark (alpha = 0),
/// marks of mark_diameter centred mark_height up, angular noise as NaomarkNoise.
template <typename Scalar> struct NaomarkModel {
  Scalar mark_diameter = Scalar(0.155);
  Scalar camera_height = Scalar(0.50);
  Scalar mark_height = Scalar(0.35);
  NaomarkNoise<Scalar> noise;
  /// Covariance of a mark seen at p_robot, from observeNaomark() of the noise-free detection.
  Matrix2<Scalar> covarianceAt(const Vector2<Scalar>& p_robot) const {
    const Scalar ground = p_robot.norm();
    const Scalar drop = camera_height - mark_height;
    MarkDetection<Scalar> detection;
    detection.beta = std::atan2(drop, ground);
    detection.size_x = Scalar(2) * std::atan(mark_diameter / (Scalar(2) * std::hypot(ground, drop)));
    detection.T_robot_camera = Isometry3<Scalar>::Identity();
    detection.T_robot_camera.linear() = Eigen::AngleAxis<Scalar>(std::atan2(p_robot.y(), p_robot.x()),
                                                                 Vector3<Scalar>::UnitZ())
                                            .toRotationMatrix();
    detection.T_robot_camera.translation() = Vector3<Scalar>(Scalar(0), Scalar(0), camera_height);
    const auto observation = observeNaomark(detection, mark_diameter, noise);
    return observation ? observation->covariance
                       : Matrix2<Scalar>::Constant(std::numeric_limits<Scalar>::quiet_NaN());
  }
};

/// @brief Cramer-Rao bound of (x, y, heading) at pose @p T from correspondences whose noise-free
/// robot-frame points and covariances are given: I^-1 with I = sum J_i^T J_i (poseInformation),
/// by covarianceFromInformation's equilibrated Cholesky.
/// Oriented correspondences add their heading information (poseInformation).
/// @return kTooFewLandmarks (< 2, none oriented), the errors of checkCorrespondence, or kDegenerateGeometry
/// (singular information: a pivot of the equilibrated information below 1e3 eps)
template <typename Scalar>
Result<Matrix3<Scalar>> poseCovarianceBound(const std::vector<Correspondence<Scalar>>& correspondences,
                                            const Pose2<Scalar>& T) {
  if (const Status enough = checkPoseCount(correspondences); !enough) return enough.error();
  if (!T.isFinite()) return Error::kNonFiniteInput;
  for (const auto& c : correspondences) {
    if (const Status valid = checkCorrespondence(c); !valid) return valid.error();
  }
  Matrix3<Scalar> root;
  if (!detail::informationInverseRoot(poseInformation(correspondences, T),
                                      Scalar(1e3) * std::numeric_limits<Scalar>::epsilon(), root)) {
    return Error::kDegenerateGeometry;
  }
  const Matrix3<Scalar> covariance = root.transpose() * root;
  return Matrix3<Scalar>(Scalar(0.5) * (covariance + covariance.transpose()));
}

/// @brief Cramer-Rao bound of (x, y, heading) at a hypothetical pose: I^-1 with
/// I = sum J_i^T J_i over the known landmarks (pose_estimate.hpp's poseInformation), each
/// seen with the model's covariance at its noise-free robot-frame position. An efficient
/// estimator (the ML solver) reaches it to first order.
/// @param model anything with `Matrix2<Scalar> covarianceAt(const Vector2<Scalar>& p_robot) const`
/// @return kTooFewLandmarks (< 2), kNonFiniteInput, kInvalidCovariance (the model's), or
/// kDegenerateGeometry (singular information: coincident landmarks)
template <typename Scalar, typename SensorModel>
Result<Matrix3<Scalar>> predictPoseCovariance(const Pose2<Scalar>& T_map_robot,
                                              const std::vector<Vector2<Scalar>>& landmarks_map,
                                              const SensorModel& model) {
  if (landmarks_map.size() < 2) return Error::kTooFewLandmarks;
  if (!T_map_robot.isFinite()) return Error::kNonFiniteInput;
  const Pose2<Scalar> T_robot_map = T_map_robot.inverse();
  std::vector<Correspondence<Scalar>> correspondences;
  correspondences.reserve(landmarks_map.size());
  for (const auto& p_map : landmarks_map) {
    if (!p_map.allFinite()) return Error::kNonFiniteInput;
    Correspondence<Scalar> c;
    c.p_map = p_map;
    c.p_robot = T_robot_map * p_map;
    c.cov_robot = model.covarianceAt(c.p_robot);
    if (!c.cov_robot.allFinite()) return Error::kInvalidCovariance;  // the model failed (e.g. bad sigmas)
    correspondences.push_back(c);
  }
  return poseCovarianceBound(correspondences, T_map_robot);
}

}  // namespace comap

#ifdef COMAP_CORE_INSTANCE
namespace comap {
COMAP_CORE_INSTANCE Result<Matrix3<float>> poseCovarianceBound(const std::vector<Correspondence<float>>&, const Pose2<float>&);
COMAP_CORE_INSTANCE Result<Matrix3<double>> poseCovarianceBound(const std::vector<Correspondence<double>>&, const Pose2<double>&);
COMAP_CORE_INSTANCE Result<Matrix3<float>> predictPoseCovariance(const Pose2<float>&, const std::vector<Vector2<float>>&, const RangeBearingModel<float>&);
COMAP_CORE_INSTANCE Result<Matrix3<double>> predictPoseCovariance(const Pose2<double>&, const std::vector<Vector2<double>>&, const RangeBearingModel<double>&);
COMAP_CORE_INSTANCE Result<Matrix3<float>> predictPoseCovariance(const Pose2<float>&, const std::vector<Vector2<float>>&, const NaomarkModel<float>&);
COMAP_CORE_INSTANCE Result<Matrix3<double>> predictPoseCovariance(const Pose2<double>&, const std::vector<Vector2<double>>&, const NaomarkModel<double>&);
}  // namespace comap
#endif
