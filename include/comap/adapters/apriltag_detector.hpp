/// @file
/// libapriltag's detector for one tag family, owned (RAII), chosen by name, its detections copied
/// out. Optional (COMAP_WITH_APRILTAG), like adapters/apriltag.hpp.
#pragma once

#include <comap/core/result.hpp>

#include <apriltag/apriltag.h>
#include <apriltag/common/image_u8.h>
#include <apriltag/common/zarray.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagCircle49h12.h>
#include <apriltag/tagCustom48h12.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace comap {

/// The tag families libapriltag 3 ships (tag36h10 left out: superseded by tag36h11).
enum class AprilTagFamily { kTag36h11, kTag25h9, kTag16h5, kTagStandard41h12, kTagStandard52h13, kTagCircle21h7, kTagCircle49h12, kTagCustom48h12 };

namespace detail {
struct AprilTagFamilyEntry {
  AprilTagFamily family;
  const char* name;
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};
inline const std::array<AprilTagFamilyEntry, 8>& aprilTagFamilies() {
  static const std::array<AprilTagFamilyEntry, 8> families = {{
      {AprilTagFamily::kTag36h11, "tag36h11", tag36h11_create, tag36h11_destroy},
      {AprilTagFamily::kTag25h9, "tag25h9", tag25h9_create, tag25h9_destroy},
      {AprilTagFamily::kTag16h5, "tag16h5", tag16h5_create, tag16h5_destroy},
      {AprilTagFamily::kTagStandard41h12, "tagStandard41h12", tagStandard41h12_create, tagStandard41h12_destroy},
      {AprilTagFamily::kTagStandard52h13, "tagStandard52h13", tagStandard52h13_create, tagStandard52h13_destroy},
      {AprilTagFamily::kTagCircle21h7, "tagCircle21h7", tagCircle21h7_create, tagCircle21h7_destroy},
      {AprilTagFamily::kTagCircle49h12, "tagCircle49h12", tagCircle49h12_create, tagCircle49h12_destroy},
      {AprilTagFamily::kTagCustom48h12, "tagCustom48h12", tagCustom48h12_create, tagCustom48h12_destroy},
  }};
  return families;
}
inline const AprilTagFamilyEntry& aprilTagFamilyEntry(AprilTagFamily family) {
  for (const auto& entry : aprilTagFamilies()) {
    if (entry.family == family) return entry;
  }
  return aprilTagFamilies().front();
}
}  // namespace detail

/// The family's name as libapriltag spells it ("tag36h11").
inline const char* toString(AprilTagFamily family) { return detail::aprilTagFamilyEntry(family).name; }

/// @brief The family named @p name (exactly as libapriltag spells it, e.g. "tag36h11").
/// @return kMalformedInput for a name libapriltag has no family of
inline Result<AprilTagFamily> aprilTagFamilyNamed(const std::string& name) {
  for (const auto& entry : detail::aprilTagFamilies()) {
    if (name == entry.name) return entry.family;
  }
  return Error::kMalformedInput;
}

/// The families' names, comma-separated ("tag36h11, tag25h9, ..."), for messages.
inline std::string aprilTagFamilyNames() {
  std::string names;
  for (const auto& entry : detail::aprilTagFamilies()) names += (names.empty() ? "" : ", ") + std::string(entry.name);
  return names;
}

/// Options of AprilTagDetector: libapriltag's apriltag_detector_t fields of the same names.
struct AprilTagDetectorOptions {
  /// Detect on an image this many times smaller, then refine at full resolution. 1 by default:
  /// on tests/adapters/apriltag_test.cpp's renders, 2 raised the yaw RMS from 1.9 to 4.4 deg and
  /// the NEES from 2.7 to 12 (the far tags' corners are fitted to too few pixels).
  float quad_decimate = 1.0f;
  float quad_sigma = 0.0f;   ///< Gaussian blur [px] before the quad search (noisy images)
  int threads = 1;
  int max_hamming = 1;       ///< bit errors corrected (libapriltag's default 2 costs memory for large families)
};

/// @brief libapriltag's detector for one family (apriltag_detector_create, _add_family_bits),
/// freed with the family on destruction; not copyable.
class AprilTagDetector {
 public:
  explicit AprilTagDetector(AprilTagFamily family, const AprilTagDetectorOptions& options = {})
      : family_(family), tags_(detail::aprilTagFamilyEntry(family).create()), detector_(apriltag_detector_create()) {
    apriltag_detector_add_family_bits(detector_, tags_, options.max_hamming);
    detector_->quad_decimate = options.quad_decimate;
    detector_->quad_sigma = options.quad_sigma;
    detector_->nthreads = options.threads;
  }
  ~AprilTagDetector() {
    apriltag_detector_destroy(detector_);
    detail::aprilTagFamilyEntry(family_).destroy(tags_);
  }
  AprilTagDetector(const AprilTagDetector&) = delete;
  AprilTagDetector& operator=(const AprilTagDetector&) = delete;

  AprilTagFamily family() const { return family_; }
  /// libapriltag's family record (its codes, for rendering or apriltag_to_image)
  apriltag_family_t* tags() const { return tags_; }

  /// @brief Every detection in the 8-bit grey image @p pixels (@p width x @p height, rows
  /// @p stride bytes apart), copied out of libapriltag's records (which are freed); their `H` is
  /// null, their `family` this detector's; none for an empty image or a stride < width. The image
  /// is copied first (libapriltag blurs its input in place when quad_sigma > 0). Not thread-safe:
  /// the detector keeps state between calls. @pre pixels holds stride * height bytes
  std::vector<apriltag_detection_t> detect(const std::uint8_t* pixels, int width, int height, int stride) const {
    if (pixels == nullptr || width <= 0 || height <= 0 || stride < width) return {};
    std::vector<std::uint8_t> copy(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
    for (int v = 0; v < height; ++v) {
      std::copy_n(pixels + static_cast<std::size_t>(v) * static_cast<std::size_t>(stride), static_cast<std::size_t>(width),
                  copy.begin() + static_cast<std::ptrdiff_t>(v) * width);
    }
    image_u8_t view{width, height, width, copy.data()};
    zarray_t* found = apriltag_detector_detect(detector_, &view);
    std::vector<apriltag_detection_t> detections;
    detections.reserve(static_cast<std::size_t>(zarray_size(found)));  // push_back below cannot throw
    for (int k = 0; k < zarray_size(found); ++k) {
      apriltag_detection_t* detection = nullptr;
      zarray_get(found, k, &detection);
      apriltag_detection_t record = *detection;
      record.H = nullptr;  // freed below with the rest
      detections.push_back(record);
    }
    apriltag_detections_destroy(found);
    return detections;
  }

  /// detect() on a libapriltag image (image_u8_create_from_pnm, pjpeg_to_u8_baseline).
  std::vector<apriltag_detection_t> detect(const image_u8_t& image) const {
    return detect(image.buf, image.width, image.height, image.stride);
  }

 private:
  AprilTagFamily family_;
  apriltag_family_t* tags_;
  apriltag_detector_t* detector_;
};

}  // namespace comap
