/// @file
/// libapriltag (Debian libapriltag-dev 3.3, CMake package `apriltag`) -> comap: an
/// apriltag_detection_t to an oriented comap Observation by observeTagCorners(). Optional
/// (COMAP_WITH_APRILTAG); no AprilTag type goes past this header.
#pragma once

#include <comap/adapters/tag_pose.hpp>
#include <comap/core/result.hpp>

#include <apriltag/apriltag.h>

#include <array>

namespace comap {

/// @brief observeTagCorners() of a libapriltag detection: its id and its 4 corners p[0..3]
/// (counter-clockwise, in the distorted image the detector ran on), moved by -0.5 px from
/// libapriltag's pixel convention (0 at a pixel's edge) to the camera model's (0 at its centre). libapriltag's own
/// estimate_tag_pose() is not used: it takes no distortion and gives no covariance. The comap id
/// is the tag's id plus @p id_offset: comap's id 0 means "no mark" (NAOqi's), so tag 0 needs an
/// offset (e.g. 1000 per family).
/// @return observeTagCorners()'s errors; kInvalidId for a negative id, or tag 0 without an offset
inline Result<TagMeasurement> observeAprilTag(const apriltag_detection_t& detection, const PinholeCamera& camera,
                                              const TagObservationOptions& options, LandmarkId id_offset = 0) {
  if (detection.id < 0 || static_cast<LandmarkId>(detection.id) + id_offset == 0) return Error::kInvalidId;
  // libapriltag puts (0, 0) at the top-left corner of the first pixel, the camera model (ROS,
  // OpenCV) at its centre: measured on rendered tags, its corners sit 0.48 px right and down.
  std::array<Eigen::Vector2d, 4> corners;
  for (std::size_t k = 0; k < 4; ++k) corners[k] = Eigen::Vector2d(detection.p[k][0] - 0.5, detection.p[k][1] - 0.5);
  return observeTagCorners(static_cast<LandmarkId>(detection.id) + id_offset, corners, camera, options);
}

}  // namespace comap
